// The reconstruction score against brute force and hand cases; the similarity fit against a
// known transform.
#include "common/core/surface_score.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace vantage::core {
namespace {

TEST(PointGrid, NearestIsTheBruteForceNearest) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < 3000; ++i) pts.emplace_back(u(rng), u(rng), 0.3 * u(rng));
  const PointGrid grid(pts, 0.05);
  for (int q = 0; q < 2000; ++q) {
    const Vec3 x(1.2 * u(rng), 1.2 * u(rng), 0.5 * u(rng));
    const double radius = 0.02 + 0.2 * (u(rng) + 1.0);
    int best = -1;
    double bd = radius;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double d = (pts[i] - x).norm();
      if (d <= bd && (best < 0 || d < bd)) {
        bd = d;
        best = static_cast<int>(i);
      }
    }
    double d = 0;
    const int got = grid.Nearest(x, radius, &d);
    ASSERT_EQ(got >= 0, best >= 0) << q;
    if (best >= 0) {
      EXPECT_NEAR(d, bd, 1e-15) << q;
    }
  }
}

// A flat true ground of 1 m² sampled every 1 cm, and a wall of 0.5 m × 1 m.
std::vector<Scene::Point> Truth() {
  std::vector<Scene::Point> t;
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j)
      t.push_back(
          {Vec3(0.005 + 0.01 * i, 0.005 + 0.01 * j, 0), Vec3::UnitZ(), SurfaceKind::kGround});
  for (int i = 0; i < 100; ++i)
    for (int k = 0; k < 50; ++k)
      t.push_back(
          {Vec3(1.0, 0.005 + 0.01 * i, 0.005 + 0.01 * k), Vec3::UnitX(), SurfaceKind::kWallPosX});
  return t;
}

TEST(SurfaceScore, HandCases) {
  const auto truth = Truth();
  const double tau = 0.02;
  // The ground's points lifted by 1.5 cm (< τ) over its left half: accuracy 1, completeness of
  // the ground ≈ ½ (the right half is ≥ 2 cm from every reconstructed point but for a rim of one
  // sampling step), the wall untouched (0): the all-kinds figures follow from the counts.
  std::vector<Vec3> recon;
  for (const auto& p : truth)
    if (p.kind == SurfaceKind::kGround && p.p.x() < 0.5) recon.push_back(p.p + Vec3(0, 0, 0.015));
  const SurfaceScore s = ScoreSurface(truth, recon, tau);
  EXPECT_EQ(s.all.recon_points, 5000);
  EXPECT_DOUBLE_EQ(s.all.accuracy(), 1.0);
  const KindScore& g = s.by_kind[static_cast<int>(SurfaceKind::kGround)];
  // Covered: x < 0.5, plus the columns within √(τ² − 1.5²) = 1.32 cm of x = 0.495: one more column.
  EXPECT_EQ(g.truth_covered, 5100);
  EXPECT_EQ(g.truth_points, 10000);
  EXPECT_EQ(s.by_kind[static_cast<int>(SurfaceKind::kWallPosX)].truth_covered, 0);
  EXPECT_DOUBLE_EQ(s.all.completeness(), 5100.0 / 15000.0);
  EXPECT_NEAR(s.all.f_score(), 2 * (5100.0 / 15000.0) / (1 + 5100.0 / 15000.0), 1e-15);
  EXPECT_NEAR(s.median_error_m, 0.015, 1e-12);
  // Every point 3 cm off the ground (> τ): nothing accurate, nothing complete.
  std::vector<Vec3> far;
  for (const auto& p : truth)
    if (p.kind == SurfaceKind::kGround && p.p.x() < 0.9) far.push_back(p.p + Vec3(0, 0, 0.03));
  const SurfaceScore f = ScoreSurface(truth, far, tau);
  EXPECT_EQ(f.all.recon_accurate, 0);
  EXPECT_EQ(f.all.truth_covered, 0);
  EXPECT_EQ(f.all.f_score(), 0.0);
  // The truth itself: everything, both ways.
  std::vector<Vec3> same;
  for (const auto& p : truth) same.push_back(p.p);
  const SurfaceScore t = ScoreSurface(truth, same, tau);
  EXPECT_DOUBLE_EQ(t.all.f_score(), 1.0);
  EXPECT_DOUBLE_EQ(t.by_kind[static_cast<int>(SurfaceKind::kWallPosX)].accuracy(), 1.0);
  EXPECT_THROW(ScoreSurface(truth, same, 0.0), std::invalid_argument);
}

TEST(SurfaceScore, CountsAgreeWithBruteForceOnRandomClouds) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Scene::Point> truth;
  for (int i = 0; i < 1500; ++i)
    truth.push_back({Vec3(u(rng), u(rng), 0.1 * u(rng)), Vec3::UnitZ(),
                     static_cast<SurfaceKind>(i % kSurfaceKinds)});
  std::vector<Vec3> recon;
  for (int i = 0; i < 800; ++i) recon.emplace_back(u(rng), u(rng), 0.2 * u(rng) - 0.05);
  const double tau = 0.03;
  const SurfaceScore s = ScoreSurface(truth, recon, tau);
  std::int64_t covered = 0, accurate = 0;
  for (const auto& p : truth) {
    for (const Vec3& q : recon)
      if ((q - p.p).norm() <= tau) {
        ++covered;
        break;
      }
  }
  for (const Vec3& q : recon) {
    for (const auto& p : truth)
      if ((q - p.p).norm() <= tau) {
        ++accurate;
        break;
      }
  }
  EXPECT_EQ(s.all.truth_covered, covered);
  EXPECT_EQ(s.all.recon_accurate, accurate);
  std::int64_t per_kind = 0;
  for (const KindScore& k : s.by_kind) per_kind += k.truth_covered;
  EXPECT_EQ(per_kind, covered);
}

TEST(Similarity, RecoversAKnownTransform) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0.0, 1.0);
  const Mat3 R = Eigen::AngleAxisd(0.7, Vec3(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  const double scale = 2.5;
  const Vec3 t(0.4, -1.2, 3.0);
  std::vector<Vec3> a, b;
  for (int i = 0; i < 50; ++i) {
    a.emplace_back(g(rng), g(rng), g(rng));
    b.push_back(scale * (R * a.back()) + t);
  }
  const Similarity s = FitSimilarity(a, b);
  EXPECT_NEAR(s.s, scale, 1e-12);
  EXPECT_NEAR((s.R - R).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s.t - t).norm(), 0.0, 1e-11);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR((s.Apply(a[i]) - b[i]).norm(), 0.0, 1e-11);
  // A mirror image is fitted by a rotation, never a reflection.
  std::vector<Vec3> m;
  for (const Vec3& p : b) m.emplace_back(p.x(), p.y(), -p.z());
  EXPECT_NEAR(FitSimilarity(a, m).R.determinant(), 1.0, 1e-12);
  EXPECT_THROW(FitSimilarity({Vec3::Zero(), Vec3::Zero()}, {Vec3::Zero(), Vec3::Zero()}),
               std::invalid_argument);
  EXPECT_THROW(FitSimilarity(std::vector<Vec3>(4, Vec3::Ones()), b), std::invalid_argument);
}

}  // namespace
}  // namespace vantage::core
