#include "common/core/exact_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "common/core/importance.hpp"
#include "tests/unit/paper_setup.hpp"

namespace vantage::core {
namespace {

using std::numbers::pi;

// A small virtual field: 20 × 20 × 2 positions, 12 × 2 angles (19,200 cells).
VirtualField SmallField() {
  VirtualFieldSpec s;
  s.x = {-0.5, 0.5};
  s.y = {-0.5, 0.5};
  s.z = {0.0, 0.4};
  s.theta_h = {-pi, pi};
  s.theta_v = {pi / 3, pi / 2};
  s.cell_x_m = 0.05;
  s.cell_y_m = 0.05;
  s.cell_z_m = 0.2;
  s.cell_theta_h_rad = pi / 6;
  s.cell_theta_v_rad = pi / 12;
  return VirtualField(s, 1.0);
}

CoverageParams Params(const VirtualField& f, double r) {
  CoverageParams p;
  p.sigma_m = 0.1;
  p.delta = 5.0;
  p.a = 5.0;
  p.gamma = 0.1;
  p.truncation_radius_m = r;
  p.cell_volume = f.cell_volume();
  return p;
}

Vec2 ZetaOf(const VirtualField& f, int ix, int iy, int layer) {
  int iz, ith, itv;
  f.LayerIndices(layer, &iz, &ith, &itv);
  return Zeta(f.CentreX(ix), f.CentreY(iy), f.CentreZ(iz), f.CentreThetaH(ith), f.CentreThetaV(itv),
              f.z_c());
}

TEST(ExactField, StepIsTheExactExponentialOfTheNearestDroneWithinTheRadius) {
  const VirtualField f = SmallField();
  ExactImportance phi(f, 1.0f);
  const std::vector<Peer> drones = {{1, {0.1, 0.0}}, {2, {-0.3, 0.25}}};
  const CoverageParams params = Params(f, 0.6);
  std::vector<CoverageTerms> terms;
  std::vector<double> near;
  phi.Step(drones, params, 0.05, &terms, &near);
  int changed = 0;
  std::vector<double> near_expect(2, 0.0);
  for (int layer = 0; layer < f.layers(); ++layer)
    for (int iy = 0; iy < f.ny(); ++iy)
      for (int ix = 0; ix < f.nx(); ++ix) {
        const Vec2 z = ZetaOf(f, ix, iy, layer);
        double h = 0.0, dmin = 1e9;
        for (const Peer& d : drones) {
          h = std::max(h, std::exp(-(d.p - z).squaredNorm() / (2 * 0.01)));
          dmin = std::min(dmin, (d.p - z).norm());
        }
        const double expect = dmin <= 0.6 ? std::exp(-5.0 * 0.05 * h) : 1.0;
        // J_near (Section VI): φ before the step (1 here) over the drone's own cells within 2σ.
        const int owner = (drones[0].p - z).norm() <= (drones[1].p - z).norm() ? 0 : 1;
        if ((drones[owner].p - z).norm() < 0.2) near_expect[owner] += f.cell_volume();
        ASSERT_NEAR(phi.At(ix, iy, layer), expect, 2e-7) << ix << "," << iy << "," << layer;
        changed += dmin <= 0.6;
      }
  EXPECT_GT(changed, 1000);
  // Every cell within r of a drone is counted by exactly one drone.
  EXPECT_EQ(terms[0].cells + terms[1].cells, changed);
  ASSERT_EQ(near.size(), 2u);
  EXPECT_NEAR(near[0], near_expect[0], 1e-6 * near_expect[0]);
  EXPECT_NEAR(near[1], near_expect[1], 1e-6 * near_expect[1]);
  EXPECT_GT(near_expect[0], 0.0);
}

TEST(ExactField, Xi1IsTheGradientOfIAndXi2ItsDefinition) {
  const VirtualField f = SmallField();
  ExactImportance phi(f, 1.0f);
  // No truncation edge (r = 10) and the other drone far away: no cell changes owner or enters
  // the sums under a small move (the Theorem 1 assumption), so I is smooth in p_1.
  const CoverageParams params = Params(f, 10.0);
  // Some structure in φ first.
  std::vector<CoverageTerms> terms;
  phi.Step(std::vector<Peer>{{1, {0.0, 0.1}}, {2, {0.4, -0.3}}}, params, 1.0, &terms);
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> pos(-0.6, 0.6);
  int checked = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const Vec2 p1(pos(rng), pos(rng));
    std::vector<Peer> d = {{1, p1}, {2, p1 + Vec2(1.6, 0.9) * (trial % 2 ? 1.0 : -1.0)}};
    phi.Terms(d, params, &terms);
    const CoverageTerms t = terms[0];
    const double h = 1e-4;
    Vec2 fd;
    bool same = true;
    for (int axis = 0; axis < 2; ++axis) {
      std::vector<Peer> a = d, b = d;
      a[0].p[axis] += h;
      b[0].p[axis] -= h;
      std::vector<CoverageTerms> ta, tb;
      phi.Terms(a, params, &ta);
      phi.Terms(b, params, &tb);
      same = same && ta[0].cells == t.cells && tb[0].cells == t.cells;
      fd[axis] = (ta[0].I - tb[0].I) / (2 * h);
    }
    if (!same || t.cells == 0) continue;
    ++checked;
    const double scale = t.xi1.norm() + 1e-9;
    EXPECT_NEAR(t.xi1.x(), fd.x(), 2e-3 * scale) << trial;  // float φ, central difference
    EXPECT_NEAR(t.xi1.y(), fd.y(), 2e-3 * scale) << trial;
    // ξ2 = dI/dt at u = 0 + a(I − γ), dI/dt = −Σ δ²h²φA: from the sums, and by a short step.
    ExactImportance later = phi;
    const double tau = 1e-3;
    later.Step(d, params, tau, nullptr);
    std::vector<CoverageTerms> t1;
    later.Terms(d, params, &t1);
    const double dI = (t1[0].I - t.I) / tau;
    EXPECT_NEAR(t.xi2, dI + params.a * (t.I - params.gamma), 2e-3 * std::abs(dI) + 1e-6) << trial;
  }
  EXPECT_GE(checked, 25);
}

TEST(ExactField, JNeverIncreasesAndTracksTheRecount) {
  const VirtualField f = SmallField();
  ExactImportance phi(f, 1.0f);
  const CoverageParams params = Params(f, 0.6);
  EXPECT_NEAR(phi.J(), f.size() * f.cell_volume(), 1e-12);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> pos(-0.8, 0.8);
  double prev = phi.J();
  for (int k = 0; k < 300; ++k) {
    phi.Step(std::vector<Peer>{{1, {pos(rng), pos(rng)}}, {2, {pos(rng), pos(rng)}}}, params, 0.05,
             nullptr);
    ASSERT_LE(phi.J(), prev);
    prev = phi.J();
  }
  const double tracked = phi.J();
  const std::int64_t tracked_below = phi.below_count();
  EXPECT_NEAR(phi.Recount(), tracked, 1e-5 * tracked);
  EXPECT_EQ(phi.below_count(), tracked_below);
  EXPECT_GT(tracked_below, 0);
}

TEST(ExactField, AgreesWithTheCompressedFieldAsTheDroneGridIsRefined) {
  // Same φ(0) = 1; terms of (5) (exact) against (7) on grids of 0.08, 0.04, 0.02, 0.01 m: the
  // compression error ζ(q_j) ≈ χ_k shrinks with the cell.
  const VirtualField f = SmallField();
  ExactImportance exact(f, 1.0f);
  const CoverageParams params = Params(f, 0.6);
  const std::vector<Peer> drones = {{1, {0.12, -0.07}}, {2, {-0.45, 0.3}}};
  std::vector<CoverageTerms> te;
  exact.Terms(drones, params, &te);
  double prev_err = 1e300;
  for (double cell : {0.08, 0.04, 0.02, 0.01}) {
    const Grid2D grid({-1.2, 1.2}, {-1.2, 1.2}, cell, cell);
    std::int64_t outside = 0;
    const CompressedImportance psi(grid, CompressUniform(f, grid, 1.0, &outside), f.cell_volume());
    ASSERT_EQ(outside, 0);
    SeparableGaussian scratch;
    const std::vector<Peer> peers = {drones[1]};
    const auto tc =
        *ComputeCoverageTerms(grid, psi.view(), 1, drones[0].p, peers, params, &scratch);
    const double err =
        std::abs(tc.I - te[0].I) / te[0].I + (tc.xi1 - te[0].xi1).norm() / te[0].xi1.norm();
    EXPECT_LT(err, prev_err) << "cell " << cell;
    prev_err = err;
  }
  EXPECT_LT(prev_err, 0.02);
}

TEST(ExactField, PaperFieldSizeAndMemory) {
  const auto s = vantage::testing::PaperSetup();
  const VirtualField f(s.target, s.altitude_m);
  ExactImportance phi(f, 1.0f);
  EXPECT_EQ(phi.size(), 15'000'000);
  EXPECT_EQ(phi.memory_bytes(), 60'000'000u);
  EXPECT_NEAR(phi.Recount(), 15e6 * f.cell_volume(), 1e-6);
}

}  // namespace
}  // namespace vantage::core
