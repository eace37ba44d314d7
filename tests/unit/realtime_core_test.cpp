// Real time's maths in the core: the fold over an actual interval between two pose stamps, and
// the collision margin the agents widen their barrier by (common/realtime.hpp derives it).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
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
  for (std::size_t i = 0; i < a.size(); ++i)
    worst = std::max(worst, std::abs(a[i] - b[i]) / std::max(b[i], 1e-300));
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

// The velocity tracker against its closed form: without the acceleration limit, a constant
// command s gives v(t) = s(1 − e^{−t/τ}) (the update is that response, so to rounding) and
// p(t) = s(t − τ(1 − e^{−t/τ})) (the trapezoid: to O(h²)).
TEST(VelocityTracker, FollowsTheFirstOrderLagsClosedForm) {
  const VelocityTracker t{0.1, 1e9};
  const double h = 0.005, s = 0.4;
  Vec2 p = Vec2::Zero(), v = Vec2::Zero();
  for (int k = 1; k <= 200; ++k) {
    StepTracker(t, Vec2(s, -s), 0.5, h, &p, &v);
    const double time = k * h, e = std::exp(-time / t.tau_s);
    ASSERT_NEAR(v.x(), s * (1.0 - e), 1e-12) << k;
    ASSERT_NEAR(v.y(), -s * (1.0 - e), 1e-12) << k;
    ASSERT_NEAR(p.x(), s * (time - t.tau_s * (1.0 - e)), 2e-5) << k;
  }
}

// With τ = 0 only the acceleration limit shapes the response: v grows by a·h a step up to the
// command (clamped to the speed box), and p is the trapezoid of that ramp, by hand.
TEST(VelocityTracker, TheAccelerationLimitMakesARamp) {
  const VelocityTracker t{0.0, 2.0};
  const double h = 0.01;
  Vec2 p = Vec2::Zero(), v = Vec2::Zero();
  double x = 0.0;
  for (int k = 1; k <= 50; ++k) {
    const double before = std::min(0.5, (k - 1) * 2.0 * h);
    StepTracker(t, Vec2(3.0, 0.0), 0.5, h, &p, &v);  // 3 m/s: clamped to the box's 0.5
    const double now = std::min(0.5, k * 2.0 * h);
    x += 0.5 * h * (before + now);
    ASSERT_NEAR(v.x(), now, 1e-12) << k;
    ASSERT_NEAR(p.x(), x, 1e-12) << k;
    ASSERT_EQ(v.y(), 0.0);
  }
}

// Invariants over random commands: the speed stays in the box, and a drone that stops being
// commanded travels at most speed·StoppingTime(speed) per axis (the margin realtime.hpp adds).
TEST(VelocityTracker, StaysInTheBoxAndStopsWithinItsStoppingTime) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0), tau(0.0, 0.3), acc(0.5, 5.0);
  for (int trial = 0; trial < 200; ++trial) {
    const VelocityTracker t{tau(rng), acc(rng)};
    const double vmax = 0.5, h = 0.005;
    Vec2 p = Vec2::Zero(), v = Vec2::Zero();
    for (int k = 0; k < 100; ++k) {
      StepTracker(t, Vec2(u(rng), u(rng)), vmax, h, &p, &v);
      ASSERT_LE(std::abs(v.x()), vmax + 1e-15);
      ASSERT_LE(std::abs(v.y()), vmax + 1e-15);
    }
    const Vec2 from = p, v0 = v;
    for (int k = 0; k < 4000; ++k) StepTracker(t, Vec2::Zero(), vmax, h, &p, &v);
    EXPECT_LE(std::abs(p.x() - from.x()),
              std::abs(v0.x()) * t.StoppingTime(std::abs(v0.x())) + 1e-9)
        << trial;
    EXPECT_LE(std::abs(p.y() - from.y()),
              std::abs(v0.y()) * t.StoppingTime(std::abs(v0.y())) + 1e-9)
        << trial;
  }
}

}  // namespace
}  // namespace vantage::core
