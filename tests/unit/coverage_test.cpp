#include "common/core/coverage.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "common/core/angle_aware.hpp"
#include "tests/unit/paper_setup.hpp"

namespace vantage::core {
namespace {

struct Fixture {
  Grid2D grid{{-1.5, 1.5}, {-1.5, 1.5}, 0.03, 0.03};
  std::vector<double> psi;
  CoverageParams params;
  SeparableGaussian scratch;

  explicit Fixture(std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 2000.0);
    psi.resize(grid.size());
    for (double& v : psi) v = u(rng);
    params.cell_volume = 4.386e-7;
    params.truncation_radius_m = 100.0;  // no truncation unless a test sets it
  }
  PsiView view() const { return {grid.All(), psi.data()}; }
  CoverageTerms Terms(int id, const Vec2& p, std::span<const Peer> peers) {
    return *ComputeCoverageTerms(grid, view(), id, p, peers, params, &scratch);
  }
};

TEST(Coverage, Xi1IsTheGradientOfI) {
  Fixture f(3);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> pos(-1.2, 1.2);
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Vec2 p(pos(rng), pos(rng));
    std::vector<Peer> peers;
    for (int j = 0; j < trial % 4; ++j) peers.push_back({j + 2, Vec2(pos(rng), pos(rng))});
    const CoverageTerms t = f.Terms(1, p, peers);
    const double h = 1e-6;
    Vec2 fd;
    bool same_cells = true;
    for (int axis = 0; axis < 2; ++axis) {
      Vec2 e = Vec2::Zero();
      e[axis] = h;
      const CoverageTerms tp = f.Terms(1, p + e, peers), tm = f.Terms(1, p - e, peers);
      same_cells = same_cells && tp.cells == t.cells && tm.cells == t.cells;
      fd[axis] = (tp.I - tm.I) / (2 * h);
    }
    if (!same_cells) continue;  // a cell crossed a Voronoi edge: I is not differentiable there
    ++checked;
    EXPECT_NEAR(t.xi1.x(), fd.x(), 1e-6 * (std::abs(fd.x()) + t.xi1.norm()) + 1e-12) << trial;
    EXPECT_NEAR(t.xi1.y(), fd.y(), 1e-6 * (std::abs(fd.y()) + t.xi1.norm()) + 1e-12) << trial;
  }
  EXPECT_GE(checked, 30);
}

TEST(Coverage, Xi2MatchesItsDefinition) {
  // ξ̄2 = dI/dt at u = 0 (ψ decaying under every camera) + a·(I − γ): Section IV and the
  // appendix. dI/dt by a forward difference of the exact fold over a short time τ.
  Fixture f(9);
  const std::vector<Vec2> cams = {{0.2, 0.1}, {-0.4, 0.5}, {0.9, -0.8}};
  std::vector<Peer> peers = {{2, cams[1]}, {3, cams[2]}};
  const CoverageTerms t0 = f.Terms(1, cams[0], peers);
  const double tau = 1e-7;
  CompressedImportance field(f.grid, f.psi, f.params.cell_volume);
  field.Fold(cams, f.params.sigma_m, f.params.delta, tau);
  const std::vector<double> before = f.psi;
  f.psi.assign(field.psi().begin(), field.psi().end());
  const CoverageTerms t1 = f.Terms(1, cams[0], peers);
  const double dI_dt = (t1.I - t0.I) / tau;
  const double expect = dI_dt + f.params.a * (t0.I - f.params.gamma);
  EXPECT_NEAR(t0.xi2, expect, 1e-5 * std::abs(dI_dt) + 1e-9);
  // And against the closed form summed cell by cell with the plain Gaussian.
  double s = 0.0;
  for (int iy = 0; iy < f.grid.ny(); ++iy) {
    for (int ix = 0; ix < f.grid.nx(); ++ix) {
      const Vec2 chi = f.grid.Centre(ix, iy);
      if (!InVoronoiSet(1, cams[0], peers, chi)) continue;
      const double h = std::exp(-(cams[0] - chi).squaredNorm() / (2 * 0.01));
      s += (-25.0 * h * h + 25.0 * h) * before[f.grid.Index(ix, iy)] * f.params.cell_volume;
    }
  }
  EXPECT_NEAR(t0.xi2, -0.5 + s, 1e-12 * std::abs(s) + 1e-14);
}

TEST(Coverage, VoronoiSetsPartitionTheGrid) {
  Fixture f(1);
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> pos(-1.5, 1.5);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Peer> drones;
    const int n = 2 + trial % 7;
    for (int i = 0; i < n; ++i) drones.push_back({i + 1, Vec2(pos(rng), pos(rng))});
    if (trial % 3 == 0) {
      // Exact ties: a mirror pair, so grid centres on x = 0 are equidistant.
      drones[0].p = Vec2(0.3, 0.0);
      drones[1].p = Vec2(-0.3, 0.0);
    }
    int total = 0;
    for (int iy = 0; iy < f.grid.ny(); ++iy) {
      for (int ix = 0; ix < f.grid.nx(); ++ix) {
        int owners = 0;
        for (const Peer& d : drones)
          owners += InVoronoiSet(d.id, d.p, drones, f.grid.Centre(ix, iy));
        ASSERT_EQ(owners, 1) << "cell " << ix << "," << iy;
      }
    }
    for (const Peer& d : drones) total += f.Terms(d.id, d.p, drones).cells;
    EXPECT_EQ(total, f.grid.size());
  }
}

TEST(Coverage, TruncationErrorWithinAnalyticBound) {
  // Full sums against sums cut at r = 6σ; the tail is bounded by comparing each cell beyond r
  // with the Gaussian integral over the cell shifted inward by its half-diagonal d:
  //   Σ_{ρ_k>r} f(ρ_k) ≤ (2π/a_cell)·∫_{r−2d}^∞ f(t)·(t + d) dt   for f decreasing.
  const auto setup = vantage::testing::PaperSetup();
  const CompressedImportance psi0 = MakeInitialImportance(setup);
  const Grid2D& g = psi0.grid();
  CoverageParams full = setup.controller.coverage;
  full.truncation_radius_m = 100.0;
  CoverageParams cut = setup.controller.coverage;
  const double s = cut.sigma_m, r = cut.truncation_radius_m, A = cut.cell_volume;
  const double d = std::hypot(g.cell_x(), g.cell_y()) / 2.0, R = r - 2.0 * d;
  const double e = std::exp(-R * R / (2 * s * s));
  const double erfc_term =
      s * std::sqrt(std::numbers::pi / 2.0) * std::erfc(R / (s * std::sqrt(2.0)));
  const double k = 2.0 * std::numbers::pi / g.cell_area();
  const double tail_h = k * (s * s * e + d * erfc_term);                           // Σ h
  const double tail_rh = k * (s * s * R * e + s * s * erfc_term + d * s * s * e);  // Σ ρ·h
  double psi_max = 0.0;
  for (double v : psi0.psi()) psi_max = std::max(psi_max, v);
  SeparableGaussian scratch;
  for (const Vec2& p : {Vec2(0.0, 0.0), Vec2(1.0, 0.2), Vec2(-0.7, 0.9)}) {
    const std::vector<Peer> none;
    const auto tf = *ComputeCoverageTerms(g, psi0.view(), 1, p, none, full, &scratch);
    const auto tc = *ComputeCoverageTerms(g, psi0.view(), 1, p, none, cut, &scratch);
    const double dI = std::abs(tf.I - tc.I);
    const double dxi1 = (tf.xi1 - tc.xi1).norm();
    const double dxi2 = std::abs(tf.xi2 - tc.xi2);
    EXPECT_LE(dI, cut.delta * A * psi_max * tail_h);
    EXPECT_LE(dxi1, cut.delta * A * psi_max * tail_rh / (s * s));
    EXPECT_LE(dxi2, A * psi_max * (cut.delta * cut.delta + cut.a * cut.delta) * tail_h);
    // And the bound itself is small next to the terms it perturbs (paper's ψ(0)).
    EXPECT_LT(cut.delta * A * psi_max * tail_h, 1e-6 * tf.I);
  }
}

TEST(Coverage, MissingPatchIsReported) {
  Fixture f(2);
  f.params.truncation_radius_m = 0.6;
  const std::vector<double> small(25, 1.0);
  const PsiView view{{10, 10, 15, 15}, small.data()};
  EXPECT_FALSE(ComputeCoverageTerms(f.grid, view, 1, Vec2(0, 0), {}, f.params, &f.scratch));
}

}  // namespace
}  // namespace vantage::core
