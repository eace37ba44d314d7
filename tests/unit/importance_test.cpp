#include "common/core/importance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/core/angle_aware.hpp"
#include "tests/unit/paper_setup.hpp"

namespace vantage::core {
namespace {

TEST(Fold, WindowedEqualsEveryCellBitForBit) {
  const auto setup = vantage::testing::PaperSetup();
  CompressedImportance a = MakeInitialImportance(setup);
  CompressedImportance b = a;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(-1.6, 1.6);  // some cameras outside the field too
  for (int step = 0; step < 60; ++step) {
    std::vector<Vec2> cams;
    const int n = 1 + step % 5;
    for (int i = 0; i < n; ++i) cams.emplace_back(pos(rng), pos(rng));
    if (step % 7 == 0 && n > 1) cams[1] = cams[0] + Vec2(0.01, 0.0);  // overlapping windows
    a.Fold(cams, 0.1, 5.0, 0.05);
    b.FoldEveryCell(cams, 0.1, 5.0, 0.05);
  }
  ASSERT_EQ(a.psi().size(), b.psi().size());
  for (std::size_t k = 0; k < a.psi().size(); ++k) {
    ASSERT_EQ(a.psi()[k], b.psi()[k]) << "cell " << k;
  }
}

TEST(Fold, ExactExponentialOfTheStrongestCamera) {
  const Grid2D g({0.0, 1.0}, {0.0, 1.0}, 0.1, 0.1);
  CompressedImportance psi(g, std::vector<double>(100, 3.0), 0.5);
  const std::vector<Vec2> cams = {{0.05, 0.05}, {0.95, 0.95}};
  const double sigma = 0.2, delta = 2.0, dt = 0.1;
  psi.Fold(cams, sigma, delta, dt);
  for (int iy = 0; iy < 10; ++iy) {
    for (int ix = 0; ix < 10; ++ix) {
      const Vec2 c = g.Centre(ix, iy);
      double h = 0.0;
      for (const Vec2& p : cams)
        h = std::max(h, std::exp(-(p - c).squaredNorm() / (2 * sigma * sigma)));
      EXPECT_NEAR(psi.psi()[g.Index(ix, iy)], 3.0 * std::exp(-delta * h * dt), 1e-14);
    }
  }
  // A camera on a cell centre: h = 1, the factor is e^{−δ·dt}.
  EXPECT_NEAR(psi.psi()[0], 3.0 * std::exp(-0.2), 1e-15);
}

TEST(Fold, NeverGrowsNeverNegativeAndComposes) {
  const Grid2D g({-1.0, 1.0}, {-1.0, 1.0}, 0.05, 0.05);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 5.0), pos(-1.0, 1.0);
  std::vector<double> init(g.size());
  for (double& v : init) v = u(rng);
  CompressedImportance psi(g, init, 1.0);
  std::vector<double> prev(init);
  for (int step = 0; step < 200; ++step) {
    const std::vector<Vec2> cams = {{pos(rng), pos(rng)}, {pos(rng), pos(rng)}};
    psi.Fold(cams, 0.1, 50.0, 0.5);  // hard decay: many cells go to tiny values
    for (std::size_t k = 0; k < prev.size(); ++k) {
      ASSERT_LE(psi.psi()[k], prev[k]);
      ASSERT_GE(psi.psi()[k], 0.0);
    }
    prev.assign(psi.psi().begin(), psi.psi().end());
  }
  // Two half steps at a fixed position equal one full step (the exact exponential composes).
  CompressedImportance one(g, init, 1.0), two(g, init, 1.0);
  const std::vector<Vec2> cam = {{0.1, -0.2}};
  one.Fold(cam, 0.1, 5.0, 0.1);
  two.Fold(cam, 0.1, 5.0, 0.05);
  two.Fold(cam, 0.1, 5.0, 0.05);
  for (std::size_t k = 0; k < init.size(); ++k) {
    EXPECT_NEAR(one.psi()[k], two.psi()[k], 1e-14 * init[k]);
  }
}

TEST(Fold, DecayFactorIsTheExponentialToOneUlp) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> e(-80.0, 3.0);
  for (int i = 0; i < 200000; ++i) {
    const double x = std::exp(e(rng));  // 1e-35 … 20, both sides of the polynomial's range
    const double f = DecayFactor(1.0, x), ref = std::exp(-x);
    ASSERT_LE(std::abs(f - ref), std::nextafter(ref, 2.0) - ref) << "x = " << x;
    ASSERT_GT(f, 0.0);
    ASSERT_LE(f, 1.0);
  }
  EXPECT_EQ(DecayFactor(0.25, 0.0), 1.0);
}

TEST(Fold, RefusesBadFields) {
  const Grid2D g({0.0, 1.0}, {0.0, 1.0}, 0.5, 0.5);
  EXPECT_THROW(CompressedImportance(g, {1, 2, 3}, 1.0), std::invalid_argument);
  EXPECT_THROW(CompressedImportance(g, {1, 2, 3, -1}, 1.0), std::invalid_argument);
  EXPECT_THROW(CompressedImportance(g, {1, 2, 3, NAN}, 1.0), std::invalid_argument);
  EXPECT_THROW(CompressedImportance(g, {1, 2, 3, 4}, 0.0), std::invalid_argument);
}

TEST(Patch, CutCopiesTheWindow) {
  const Grid2D g({0.0, 1.0}, {0.0, 1.0}, 0.1, 0.1);
  std::vector<double> v(100);
  for (int k = 0; k < 100; ++k) v[k] = k;
  const CompressedImportance psi(g, v, 1.0);
  const PsiPatch p = psi.Cut({-3, 2, 4, 5});
  EXPECT_EQ(p.window.ix0, 0);
  EXPECT_EQ(p.window.width(), 4);
  EXPECT_EQ(p.window.height(), 3);
  EXPECT_EQ(p.view().At(3, 4), 43.0);
  EXPECT_EQ(p.view().At(0, 2), 20.0);
}

}  // namespace
}  // namespace vantage::core
