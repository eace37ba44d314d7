// Real time's maths in the core: the fold over an actual interval between two pose stamps, and
// the collision margin the agents widen their barrier by (common/realtime.hpp derives it).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/core/angle_aware.hpp"
#include "common/core/controller.hpp"
#include "tests/unit/paper_setup.hpp"

namespace vantage::core {
namespace {

const std::vector<Peer> kHeld = {{1, {0.3, 0.1}}, {2, {-0.5, -0.4}}, {3, {0.1, 0.6}}};

// ψ ← ψ·exp(−δ·Δ·max h̄) for positions held over Δ: one fold over 3·dt is three folds over dt
// (exp(−3a) = exp(−a)³), to rounding — the identity that makes J exact for the poses a real-time
// coordinator got, however far apart their stamps are.
TEST(RealTimeFold, OneFoldOverAnIntervalIsTheFoldsOverItsParts) {
  const AngleAwareSetup s = vantage::testing::PaperSetup();
  AngleAwareCoordinatorCore once(s), thrice(s);
  CoordinatorTick out;
  once.Tick(kHeld, &out, 3.0 * s.dt_s);
  for (int k = 0; k < 3; ++k) thrice.Tick(kHeld, &out, s.dt_s);
  EXPECT_LT(once.J(), once.J0());
  EXPECT_NEAR(once.J(), thrice.J(), 1e-12 * once.J0());
  const std::vector<double> a = once.PsiSnapshot(), b = thrice.PsiSnapshot();
  ASSERT_EQ(a.size(), b.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]) / std::max(b[i], 1e-300));
  EXPECT_LT(worst, 1e-12);
}

// The lockstep tick is the interval form with dt, bit for bit (lockstep stays byte-identical).
TEST(RealTimeFold, TheLockstepTickIsTheIntervalTickWithDt) {
  const AngleAwareSetup s = vantage::testing::PaperSetup();
  AngleAwareCoordinatorCore a(s), b(s);
  CoordinatorTick out_a, out_b;
  for (int k = 0; k < 5; ++k) {
    a.Tick(kHeld, &out_a);
    b.Tick(kHeld, &out_b, s.dt_s);
    ASSERT_EQ(a.J(), b.J());
    ASSERT_EQ(out_a.j_near, out_b.j_near);
  }
  EXPECT_EQ(a.PsiSnapshot(), b.PsiSnapshot());
}

// A zero interval folds nothing (a repeated stamp changes no importance).
TEST(RealTimeFold, AZeroIntervalFoldsNothing) {
  const AngleAwareSetup s = vantage::testing::PaperSetup();
  AngleAwareCoordinatorCore a(s);
  CoordinatorTick out;
  a.Tick(kHeld, &out, 0.0);
  EXPECT_EQ(a.J(), a.J0());
}

// The margin widens the barrier: with it, the QP keeps a pair d_ca + margin apart. Two drones
// 0.6 m apart, d_ca 0.5: without a margin the one heading for the other may close in; with a
// 0.15 m margin (d_ca 0.65 > 0.6) the barrier asks it to move apart (ḣ ≥ −β·h > 0).
TEST(RealTimeMargin, TheWidenedBarrierPushesAPairApartInsideTheMargin) {
  AngleAwareSetup s = vantage::testing::PaperSetup();
  AngleAwareAgentCore agent(s, 1);
  const Vec2 me(0.0, 0.0), other(0.6, 0.0);
  const std::vector<Vec2> obstacles = {other};
  // ψ = 1 everywhere near x = +0.3: the coverage term pulls drone 1 towards +x, at the other.
  const Grid2D g = MakeFieldGrid(s);
  std::vector<double> psi(static_cast<std::size_t>(g.size()), 0.0);
  for (int iy = 0; iy < g.ny(); ++iy)
    for (int ix = 0; ix < g.nx(); ++ix)
      if (g.CentreX(ix) > 0.2) psi[g.Index(ix, iy)] = 1.0;
  const PsiView view{g.All(), psi.data()};
  const std::vector<Peer> peers = {{2, other}};
  const ControlResult free_run = agent.Step(me, peers, obstacles, view);
  agent.set_delay_margins(0.15, 0.0);
  const ControlResult widened = agent.Step(me, peers, obstacles, view);
  ASSERT_FALSE(free_run.patch_missing);
  // h = |p − q|² − d² and ḣ = 2(p − q)·u ≥ −β·h: with d = 0.65, h < 0, so u_x ≤ −β·|h| / (2·0.6)
  // = −0.26 m/s (inside the speed box: no relaxation).
  const double h = 0.6 * 0.6 - 0.65 * 0.65, beta = s.controller.collision_gain;
  EXPECT_FALSE(widened.relaxed);
  EXPECT_LE(widened.u.x(), -beta * std::abs(h) / (2.0 * 0.6) + 1e-9);
  EXPECT_GT(free_run.u.x(), widened.u.x());
  agent.set_delay_margins(0.0, 0.0);  // back to the paper's barriers
  EXPECT_EQ(agent.Step(me, peers, obstacles, view).u, free_run.u);
}

// The fence margin moves the boundary barrier inside the field: at x = 1.45 in a field to
// 1.5 with a 0.1 m margin the barrier's edge is 1.4, behind the drone, so u_x ≤ κ_b·(1.4 − 1.45)
// < 0 (back in); without it u_x ≤ κ_b·0.05 (by hand, controller.cpp's AxisBounds).
TEST(RealTimeMargin, TheFenceMarginMovesTheBoundaryBarrierInside) {
  AngleAwareSetup s = vantage::testing::PaperSetup();
  AngleAwareAgentCore agent(s, 1);
  const Grid2D g = MakeFieldGrid(s);
  std::vector<double> psi(static_cast<std::size_t>(g.size()), 0.0);
  for (int iy = 0; iy < g.ny(); ++iy)
    for (int ix = 0; ix < g.nx(); ++ix)
      if (g.CentreX(ix) > 1.3) psi[g.Index(ix, iy)] = 1.0;  // importance at the edge pulls +x
  const PsiView view{g.All(), psi.data()};
  const Vec2 me(1.45, 0.0);
  const double gain = s.controller.boundary_gain;
  const ControlResult paper = agent.Step(me, {}, {}, view);
  EXPECT_LE(paper.u.x(), gain * (1.5 - 1.45) + 1e-9);
  agent.set_delay_margins(0.0, 0.1);
  const ControlResult inside = agent.Step(me, {}, {}, view);
  EXPECT_LE(inside.u.x(), gain * (1.4 - 1.45) + 1e-9);
  EXPECT_LT(inside.u.x(), 0.0);
  // A margin wider than half the field stops at the middle: the barrier there (κ_b·(0 − 1.45))
  // asks more than the speed box allows, so the drone heads back at full speed.
  agent.set_delay_margins(0.0, 10.0);
  EXPECT_NEAR(agent.Step(me, {}, {}, view).u.x(), -s.controller.speed_limit_mps, 1e-9);
}

}  // namespace
}  // namespace vantage::core
