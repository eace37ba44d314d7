#include "common/core/controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/core/angle_aware.hpp"
#include "tests/unit/paper_setup.hpp"

namespace vantage::core {
namespace {

struct World {
  AngleAwareSetup setup = vantage::testing::PaperSetup();
  Grid2D grid = MakeFieldGrid(setup);
  SeparableGaussian scratch;
};

TEST(Controller, StaysPutOnFreshImportanceAndEscapesSeenGround) {
  World w;
  const CompressedImportance fresh = MakeInitialImportance(w.setup);
  const std::vector<Peer> peers = {{2, w.setup.starts[1]}, {3, w.setup.starts[2]}};
  const std::vector<Vec2> obstacles = {w.setup.starts[1], w.setup.starts[2]};
  const ControlResult r = ComputeControl(w.grid, fresh.view(), 1, w.setup.starts[0], peers,
                                         obstacles, w.setup.controller, Vec2::Zero(), &w.scratch);
  // I_1 ≫ γ: ξ̄2 > 0, the coverage row is slack, and the QP returns u = 0, w = 0.
  EXPECT_GT(r.terms.I, 2.0 * w.setup.controller.coverage.gamma);
  EXPECT_GT(r.terms.xi2, 0.0);
  EXPECT_EQ(r.u, Vec2::Zero());
  EXPECT_EQ(r.w, 0.0);
  EXPECT_EQ(r.active, 0u);

  // Drain ψ under drone 1 only (hold it there 30 s): now I_1 < γ and it must move, up the
  // gradient ξ̄1 of I_1 (positive rate of change of I).
  CompressedImportance seen = fresh;
  const std::vector<Vec2> cam = {w.setup.starts[0]};
  for (int k = 0; k < 600; ++k) seen.Fold(cam, 0.1, 5.0, 0.05);
  const ControlResult m = ComputeControl(w.grid, seen.view(), 1, w.setup.starts[0], peers,
                                         obstacles, w.setup.controller, Vec2::Zero(), &w.scratch);
  EXPECT_LT(m.terms.I, w.setup.controller.coverage.gamma);
  EXPECT_GT(m.u.norm(), 0.1);
  EXPECT_GT(m.terms.xi1.dot(m.u), 0.0);
  EXPECT_TRUE(m.active & kActiveCoverage);
  EXPECT_LE(std::abs(m.u.x()), 0.5 + 1e-12);
  EXPECT_LE(std::abs(m.u.y()), 0.5 + 1e-12);
}

// Closed loop against static obstacles with a strong nominal input towards them: the collision
// CBF must hold the distance (up to the Euler step), the boundary CBF must hold 𝒫 exactly.
TEST(Controller, CollisionAndBoundaryBarriersHoldInClosedLoop) {
  World w;
  ControllerParams params = w.setup.controller;
  params.epsilon = 1.0;  // let the nominal input dominate the (empty) coverage term
  const std::vector<double> zero(w.grid.size(), 0.0);
  const PsiView view{w.grid.All(), zero.data()};
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> pos(-1.4, 1.4), ang(-M_PI, M_PI);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Vec2> obstacles;
    for (int j = 0; j < 1 + trial % 4; ++j) obstacles.emplace_back(pos(rng), pos(rng));
    Vec2 p(pos(rng), pos(rng));
    bool clear = true;
    for (const Vec2& q : obstacles) clear = clear && (p - q).norm() > params.d_ca_m;
    if (!clear) continue;
    const double a = ang(rng);
    const Vec2 nominal(0.5 * std::cos(a), 0.5 * std::sin(a));
    for (int k = 0; k < 400; ++k) {
      const ControlResult r =
          ComputeControl(w.grid, view, 1, p, {}, obstacles, params, nominal, &w.scratch);
      ASSERT_EQ(r.status, QpStatus::kOptimal);
      p = StepKinematics(p, r.u, params.speed_limit_mps, w.setup.dt_s);
      ASSERT_GE(p.x(), params.field_x.lo);
      ASSERT_LE(p.x(), params.field_x.hi);
      ASSERT_GE(p.y(), params.field_y.lo);
      ASSERT_LE(p.y(), params.field_y.hi);
      for (const Vec2& q : obstacles) ASSERT_GT((p - q).norm(), params.d_ca_m - 0.005);
    }
  }
}

TEST(Controller, NearestOnlyConstrainsOneDroneAllInRangeEveryOne) {
  World w;
  const std::vector<double> zero(w.grid.size(), 0.0);
  const PsiView view{w.grid.All(), zero.data()};
  const std::vector<Vec2> obstacles = {{0.52, 0.0}, {0.0, 0.55}, {1.4, 1.4}};
  ControllerParams all = w.setup.controller;
  all.epsilon = 1.0;
  ControllerParams nearest = all;
  nearest.collision_mode = CollisionMode::kNearestOnly;
  const Vec2 p(0.0, 0.0), nominal(-0.5, 0.5);
  const ControlResult ra =
      ComputeControl(w.grid, view, 1, p, {}, obstacles, all, nominal, &w.scratch);
  const ControlResult rn =
      ComputeControl(w.grid, view, 1, p, {}, obstacles, nearest, nominal, &w.scratch);
  EXPECT_EQ(ra.collision_rows, 2);  // (1.4, 1.4) is beyond the 1.5 m range
  EXPECT_EQ(rn.collision_rows, 1);
  // Every row of the all-in-range QP holds at its solution; the nearest-only solution breaks
  // the second drone's barrier condition (it heads for it at full speed).
  auto cbf = [&](const Vec2& u, const Vec2& q) {
    const Vec2 d = p - q;
    return 2.0 * d.dot(u) + all.collision_gain * (d.squaredNorm() - all.d_ca_m * all.d_ca_m);
  };
  EXPECT_GE(cbf(ra.u, obstacles[0]), -1e-12);
  EXPECT_GE(cbf(ra.u, obstacles[1]), -1e-12);
  EXPECT_GE(cbf(rn.u, obstacles[0]), -1e-12);
  EXPECT_LT(cbf(rn.u, obstacles[1]), 0.0);
}

TEST(Controller, InfeasibleBarriersFallBackToDoNotGetWorse) {
  World w;
  const std::vector<double> zero(w.grid.size(), 0.0);
  const PsiView view{w.grid.All(), zero.data()};
  // Squeezed between two drones both closer than d_ca: the exact rows ask for more than the
  // speed box allows.
  const std::vector<Vec2> obstacles = {{0.3, 0.0}, {-0.3, 0.0}};
  const ControlResult r = ComputeControl(w.grid, view, 1, Vec2(0.0, 0.0), {}, obstacles,
                                         w.setup.controller, Vec2::Zero(), &w.scratch);
  EXPECT_TRUE(r.relaxed);
  ASSERT_EQ(r.status, QpStatus::kOptimal);
  for (const Vec2& q : obstacles) EXPECT_GE(2.0 * (Vec2(0, 0) - q).dot(r.u), -1e-12);
}

}  // namespace
}  // namespace vantage::core
