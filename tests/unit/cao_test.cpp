#include "common/core/cao.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/core/cao_flight.hpp"
#include "common/core/cao_world.hpp"
#include "common/core/visibility.hpp"

namespace vantage::core {
namespace {

HeightMap Flat(double size = 10.0, double cell = 0.1) {
  const Grid2D g({0, size}, {0, size}, cell, cell);
  return HeightMap(g, std::vector<double>(g.size(), 0.0));
}

HeightMap WithBox(double x0, double x1, double y0, double y1, double h, double size = 10.0) {
  const Grid2D g({0, size}, {0, size}, 0.1, 0.1);
  std::vector<double> z(g.size(), 0.0);
  for (int iy = 0; iy < g.ny(); ++iy)
    for (int ix = 0; ix < g.nx(); ++ix)
      if (g.CentreX(ix) > x0 && g.CentreX(ix) < x1 && g.CentreY(iy) > y0 && g.CentreY(iy) < y1)
        z[g.Index(ix, iy)] = h;
  return HeightMap(g, z);
}

TEST(Visibility, FlatGroundWithinRangeIsAllVisible) {
  const HeightMap t = Flat();
  std::vector<int> cells;
  VisibleCells(t, Vec3(3.3, 7.1, 0.4), kUnlimitedRange, &cells);
  EXPECT_EQ(static_cast<int>(cells.size()), t.grid().size());
  // Range cuts off: exactly the cells within 2 m (the robot 0.4 m up).
  VisibleCells(t, Vec3(5.0, 5.0, 0.4), 2.0, &cells);
  int expect = 0;
  for (int iy = 0; iy < 100; ++iy)
    for (int ix = 0; ix < 100; ++ix)
      expect +=
          (Vec3(t.grid().CentreX(ix), t.grid().CentreY(iy), 0.0) - Vec3(5, 5, 0.4)).norm() <= 2.0;
  EXPECT_EQ(static_cast<int>(cells.size()), expect);
}

TEST(Visibility, AWallHidesWhatIsBehindIt) {
  const HeightMap t = WithBox(5.0, 5.2, 0.0, 10.0, 2.0);  // a 2 m wall across the area
  const Vec3 robot(2.0, 5.0, 1.0);
  const Grid2D& g = t.grid();
  EXPECT_TRUE(Visible(t, robot, g.ColumnOf(3.0), g.RowOf(5.0), kUnlimitedRange));
  EXPECT_TRUE(Visible(t, robot, g.ColumnOf(4.95), g.RowOf(5.0), kUnlimitedRange));
  EXPECT_FALSE(Visible(t, robot, g.ColumnOf(7.0), g.RowOf(5.0), kUnlimitedRange));
  EXPECT_FALSE(Visible(t, robot, g.ColumnOf(9.9), g.RowOf(1.0), kUnlimitedRange));
  EXPECT_FALSE(
      Visible(t, robot, g.ColumnOf(5.1), g.RowOf(5.0), kUnlimitedRange));  // its top, from below
  // Above the wall, the far side opens up.
  EXPECT_TRUE(Visible(t, Vec3(2.0, 5.0, 4.0), g.ColumnOf(9.0), g.RowOf(5.0), kUnlimitedRange));
  // From 4 m up at x = 2, ground just behind the wall is in its shadow: the ray to (5.3, 5)
  // crosses x = 5.2 at 4 − 4·3.2/3.3 ≈ 0.12 m < 2 m.
  EXPECT_FALSE(Visible(t, Vec3(2.0, 5.0, 4.0), g.ColumnOf(5.3), g.RowOf(5.0), kUnlimitedRange));
}

TEST(Visibility, BoxTopsAtZMaxAreBeyondTheCeiling) {
  // z_max = 1 m and a 1 m box: no allowed position sees its top (grazing is hidden).
  const HeightMap t = WithBox(4.0, 5.0, 4.0, 5.0, 1.0);
  const Grid2D& g = t.grid();
  for (const Vec3& v : {Vec3(2, 2, 1.0), Vec3(4.5, 3.0, 1.0), Vec3(0.5, 4.5, 0.99)}) {
    EXPECT_FALSE(Visible(t, v, g.ColumnOf(4.5), g.RowOf(4.5), kUnlimitedRange));
  }
  const double ceiling = VisibilityCeiling(t, 1.0, 0.1, kUnlimitedRange, 5);
  EXPECT_NEAR(ceiling, 1.0 - 100.0 / 10000.0, 1e-12);  // exactly the box's 100 top cells
}

TEST(CaoWorld, MeasuredCostByHand) {
  const Grid2D g({0, 1}, {0, 1}, 0.5, 0.5);  // four cells, centres (0.25|0.75, 0.25|0.75)
  KnownTerrain known(g, SurfaceModel::kColumns);
  const std::vector<int> cells = {0, 3};
  const std::vector<double> z = {0.0, 0.5};
  known.Report(cells, z);
  const std::vector<Vec3> robots = {{0.25, 0.25, 1.0}, {0.75, 0.75, 2.0}};
  const MeasuredCost c = ComputeMeasuredCost(known, cells, robots, 30.0);
  // cell 0: robot 1 at distance² 1; cell 3 at (0.75, 0.75, 0.5): robot 1 at
  // 0.25 + 0.25 + 0.25 = 0.75 (robot 2 is 1.5² = 2.25 away).
  EXPECT_NEAR(c.distance_term, (1.0 + 0.75) * 0.25, 1e-15);
  EXPECT_NEAR(c.visible_area, 0.5, 1e-15);
  EXPECT_NEAR(c.J, 1.75 * 0.25 - 30.0 * 0.5, 1e-12);
}

TEST(CaoWorld, NeverSeenIsNeverFree) {
  const HeightMap t = Flat();
  KnownTerrain known(t.grid(), t.model());
  CaoConstraints c;
  c.z_max = 2.0;
  const Vec3 a(1, 1, 0.5), b(2, 1, 0.5);
  EXPECT_FALSE(MoveFeasible(known, c, a, b));  // nothing reported yet
  std::vector<int> cells;
  VisibleCells(t, a, 0.8, &cells);  // sees within 0.8 m only: b's cell stays unseen
  known.Report(cells, std::vector<double>(cells.size(), 0.0));
  EXPECT_FALSE(MoveFeasible(known, c, a, b));
  EXPECT_TRUE(MoveFeasible(known, c, a, Vec3(1.5, 1.2, 0.4)));
  EXPECT_FALSE(MoveFeasible(known, c, a, Vec3(1.5, 1.2, 0.05)));  // closer than d to the ground
  EXPECT_FALSE(MoveFeasible(known, c, a, Vec3(1.5, 1.2, 2.5)));   // above z_max
  // A reported obstacle on the path blocks it.
  std::vector<int> mid = {t.grid().Index(12, 10)};
  known.Report(mid, std::vector<double>{0.6});
  EXPECT_FALSE(MoveFeasible(known, c, a, Vec3(1.5, 1.05, 0.5)));
}

TEST(Rule, KeepRobotAgainstDiscardCandidate) {
  const Configuration X = {{0, 0, 0}, {1, 0, 0}};
  Feasibility f;
  f.d_r = 0.3;
  f.move = [](int i, const Vec3&, const Vec3&) { return i == 0; };  // robot 2 may not move
  const Configuration c = {{0.1, 0, 0}, {1.1, 0, 0}};
  EXPECT_FALSE(ApplyRule(X, c, f, FeasibilityRule::kDiscardCandidate).has_value());
  const auto kept = ApplyRule(X, c, f, FeasibilityRule::kKeepRobot);
  ASSERT_TRUE(kept.has_value());
  EXPECT_EQ((*kept)[0], Vec3(0.1, 0, 0));
  EXPECT_EQ((*kept)[1], Vec3(1, 0, 0));
  // A mover that would end within d_r of a kept robot is kept back too; with nobody left
  // moving, the candidate is no candidate.
  EXPECT_FALSE(
      ApplyRule(X, {{0.8, 0, 0}, {1.1, 0, 0}}, f, FeasibilityRule::kKeepRobot).has_value());
  const Configuration three = {{0, 0, 0}, {1, 0, 0}, {5, 0, 0}};
  Feasibility f3 = f;
  f3.move = [](int i, const Vec3&, const Vec3&) { return i != 1; };
  const auto back =
      ApplyRule(three, {{0.8, 0, 0}, {1.1, 0, 0}, {5.5, 0, 0}}, f3, FeasibilityRule::kKeepRobot);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ((*back)[0], Vec3(0, 0, 0));
  EXPECT_EQ((*back)[2], Vec3(5.5, 0, 0));
  // Robots that start closer than d_r may spread, not close in.
  f.move = [](int, const Vec3&, const Vec3&) { return true; };
  const Configuration tight = {{0, 0, 0}, {0.01, 0, 0}};
  EXPECT_TRUE(
      ApplyRule(tight, {{-0.05, 0, 0}, {0.06, 0, 0}}, f, FeasibilityRule::kDiscardCandidate));
  EXPECT_FALSE(
      ApplyRule(tight, {{0.002, 0, 0}, {0.006, 0, 0}}, f, FeasibilityRule::kDiscardCandidate));
}

// CAO and friends on a smooth constrained test problem: two robots, J = Σ‖x_i − t_i‖², inside
// the box [0, 10]² × [0, z_max]. Target 2 lies above z_max, so the constrained minimiser is its
// projection onto z = z_max.
struct Bowl {
  Configuration targets = {{3.0, 4.0, 0.5}, {7.0, 6.0, 1.6}};
  double z_max = 1.0;
  double J(const Configuration& X) const {
    double s = 0;
    for (std::size_t i = 0; i < X.size(); ++i) s += (X[i] - targets[i]).squaredNorm();
    return s;
  }
  Configuration Minimiser() const {  // each target with its z clamped to z_max
    Configuration m = targets;
    for (Vec3& t : m) t.z() = std::min(t.z(), z_max);
    return m;
  }
};

double RunOn(OptimizerKind kind, int iterations, std::uint64_t seed, Configuration* final_x,
             Bowl bowl = {}, Vec3 offset = Vec3::Zero()) {
  OptimizerParams p;
  p.kind = kind;
  p.alpha = 0.5;
  p.eta = 0.45;  // a faster-decaying step than the default, so the walk settles in 1,000 steps
  p.area_x = {offset.x(), offset.x() + 10};
  p.area_y = {offset.y(), offset.y() + 10};
  p.z_max = bowl.z_max;
  p.seed = seed;
  for (Vec3& t : bowl.targets) t += offset;
  auto opt = MakeOptimizer(p, 2);
  Feasibility f;
  f.d_r = 0.1;
  f.move = [&](int, const Vec3&, const Vec3& t) {
    const Vec3 to = t - offset;
    return to.x() >= 0 && to.x() <= 10 && to.y() >= 0 && to.y() <= 10 && to.z() >= 0 &&
           to.z() <= bowl.z_max;
  };
  std::mt19937_64 rng(seed);
  Configuration X = {offset + Vec3(1.0, 1.0, 0.2), offset + Vec3(1.2, 1.0, 0.2)};
  for (int k = 0; k < iterations; ++k) {
    opt->Observe(X, bowl.J(X));
    const StepResult s = opt->Next(X, f, rng);
    for (const Vec3& x : s.next) EXPECT_TRUE(f.move(0, x, x)) << "infeasible step";
    X = s.next;
  }
  *final_x = X;
  double err = 0;
  const Configuration m = bowl.Minimiser();
  for (std::size_t i = 0; i < X.size(); ++i) err = std::max(err, (X[i] - m[i]).norm());
  return err;
}

// From ≈ 8 m away to within 0.6 m of the constrained minimiser in 1,000 measurements. CAO
// always moves to one of its N candidates (there is no "stay"), so it settles within about
// α_k·√3 of the minimiser rather than on it.
TEST(Cao, ConvergesToTheConstrainedMinimiserOfASmoothFunction) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Configuration x;
    EXPECT_LT(RunOn(OptimizerKind::kCao, 1000, seed, &x), 0.6) << "seed " << seed;
    EXPECT_LE(x[1].z(), 1.0);  // on the z_max boundary, not beyond
    EXPECT_GT(x[1].z(), 0.7);
  }
}

// Wherever the area lies (a UTM easting of 6·10⁵ m: the least squares stay conditioned; the
// paper's raw coordinates end 1.4-6.6 m off there) and with the minimiser at the area's middle,
// on the same budget. (Coordinates centred on the area pass this smooth bowl too; what they
// cost on terrain is measured in docs/terrain.md.)
TEST(Cao, ConvergesWhereverTheAreaLiesAndAtItsMiddle) {
  Bowl middle;
  middle.targets = {{5.0, 5.0, 0.5}, {5.0, 5.8, 0.5}};
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Configuration x;
    EXPECT_LT(RunOn(OptimizerKind::kCao, 1000, seed, &x, Bowl{}, Vec3(612000.0, 5111000.0, 0.0)),
              0.6)
        << "seed " << seed;
    EXPECT_LT(RunOn(OptimizerKind::kCao, 1000, seed, &x, middle), 0.6) << "seed " << seed;
  }
}

TEST(Cao, HybridSpsaAndRandomSearchConvergeToo) {
  for (OptimizerKind k : {OptimizerKind::kHybrid, OptimizerKind::kSpsa, OptimizerKind::kRandom}) {
    Configuration x;
    EXPECT_LT(RunOn(k, 1000, 4, &x), 0.6) << ToString(k);
  }
}

// CAO explores (random feasible candidates) until its window holds E = L measurements, then
// estimates; optimizer.explore sets a smaller E (by minimum norm until L exist), never above L.
TEST(Cao, ExploresUntilTheEstimatorHasData) {
  for (const auto& [M, explore, expected] :
       {std::tuple{1, 0, 7}, {2, 0, 13}, {1, 4, 4}, {1, 50, 7}, {4, 13, 13}}) {
    OptimizerParams p;
    p.explore = explore;
    EXPECT_EQ(RegressorSize(p, M), 6 * M + 1);
    EXPECT_EQ(ExplorationIterations(p, M), expected) << M << " robots, explore " << explore;
    auto opt = MakeOptimizer(p, M);
    Feasibility f;
    f.move = [](int, const Vec3&, const Vec3&) { return true; };
    std::mt19937_64 rng(1);
    Configuration X;
    for (int i = 0; i < M; ++i) X.push_back({2.0 + 2.0 * i, 5, 0.5});
    for (int k = 0; k < expected + 3; ++k) {
      double J = 0;
      for (const Vec3& x : X) J += x.squaredNorm();
      opt->Observe(X, J);
      const StepResult s = opt->Next(X, f, rng);
      EXPECT_EQ(s.status, k + 1 < expected ? StepStatus::kExploring : StepStatus::kMoved) << k;
      X = s.next;
    }
    f.move = [](int, const Vec3&, const Vec3&) { return false; };
    const StepResult stuck = opt->Next(X, f, rng);
    EXPECT_EQ(stuck.status, StepStatus::kNoFeasibleCandidate);
    EXPECT_EQ(stuck.next, X);
  }
  OptimizerParams even;
  even.L = 10;
  EXPECT_EQ(RegressorSize(even, 3), 11);  // made odd, as the paper's
  EXPECT_THROW(MakeOptimizer(OptimizerParams{.alpha = 0.0}, 1), std::invalid_argument);
  EXPECT_THROW(MakeOptimizer(OptimizerParams{.z_max = 1.0, .z_lo = 1.0}, 1), std::invalid_argument);
}

TEST(Cao, RegressorHasThePapersShape) {
  std::mt19937_64 rng(3);
  const auto terms = MakeRegressor(25, 12, rng);  // M = 4: L = 6M + 1
  ASSERT_EQ(terms.size(), 25u);
  EXPECT_TRUE(terms[0].empty());
  for (int t = 1; t <= 12; ++t) EXPECT_EQ(terms[t].size(), 2u);
  for (int t = 13; t < 25; ++t) EXPECT_EQ(terms[t].size(), 3u);
  for (const auto& term : terms)
    for (int v : term) EXPECT_TRUE(v >= 0 && v < 12);
}

}  // namespace
}  // namespace vantage::core

namespace vantage::core {
namespace {

TEST(Flight, StraightAtTheWaypointAndNeverCloserThanDrInClosedLoop) {
  FlightParams f;  // v = 0.5, dt = 0.1, d_r = 0.1, κ = 5 (κ·dt = 1/2)
  // Alone: full speed along the line, landing exactly on the waypoint.
  Vec3 p(1, 1, 0.5);
  const Vec3 w(2, 1.5, 0.8);
  Vec3 u = FlightCommand(p, w, {}, f);
  EXPECT_NEAR(u.cwiseAbs().maxCoeff(), 0.5, 1e-15);
  EXPECT_NEAR((u.normalized() - (w - p).normalized()).norm(), 0.0, 1e-12);
  for (int k = 0; k < 100 && !Arrived(p, w); ++k)
    p = StepKinematics3(p, FlightCommand(p, w, {}, f), f.speed_limit_mps, f.dt_s);
  EXPECT_TRUE(Arrived(p, w));
  // Head-on swap: the barrier holds every tick and nobody leaves its own line.
  Vec3 a(0, 0, 1), b(2, 0.02, 1);
  const Vec3 wa(2, 0, 1), wb(0, 0.02, 1);
  for (int k = 0; k < 200; ++k) {
    const Vec3 ua = FlightCommand(a, wa, std::vector<Vec3>{b}, f);
    const Vec3 ub = FlightCommand(b, wb, std::vector<Vec3>{a}, f);
    a = StepKinematics3(a, ua, f.speed_limit_mps, f.dt_s);
    b = StepKinematics3(b, ub, f.speed_limit_mps, f.dt_s);
    ASSERT_GE((a - b).norm(), f.d_r - 1e-12) << "tick " << k;
    ASSERT_NEAR(a.y(), 0.0, 1e-15);  // on its path
    ASSERT_NEAR(b.y(), 0.02, 1e-15);
  }
  // A pair that starts closer than d_r may only separate.
  Vec3 c(0, 0, 1), d(0.01, 0, 1);
  const double before = (c - d).norm();
  const Vec3 uc = FlightCommand(c, Vec3(1, 0, 1), std::vector<Vec3>{d}, f);  // towards d: blocked
  EXPECT_EQ(uc, Vec3::Zero());
  const Vec3 ud = FlightCommand(d, Vec3(1, 0, 1), std::vector<Vec3>{c}, f);  // away from c: free
  EXPECT_GT(ud.x(), 0.0);
  EXPECT_GE((StepKinematics3(d, ud, 0.5, 0.1) - c).norm(), before);
}

}  // namespace
}  // namespace vantage::core

namespace vantage::core {
namespace {

// The safety invariant of the flight: a move MoveFeasible accepts (judged on the whole
// segment) has no violation on any piece of it, as the robots fly it tick by tick.
void EveryPieceClear(SurfaceModel model, double agl);

TEST(CaoWorld, EveryPieceOfAFeasibleMoveIsClear) {
  for (const double agl : {std::numeric_limits<double>::infinity(), 0.8})
    for (const SurfaceModel m : {SurfaceModel::kColumns, SurfaceModel::kTriangles}) {
      SCOPED_TRACE(std::string(m == SurfaceModel::kColumns ? "columns" : "triangles") + ", agl " +
                   std::to_string(agl));
      EveryPieceClear(m, agl);
    }
}

void EveryPieceClear(SurfaceModel model, double agl) {
  TerrainSpec spec;
  spec.kind = TerrainSpec::Kind::kUnevenBoxes;
  spec.obstacles = 25;
  spec.height_m = 1.5;
  spec.surface = model;
  const HeightMap t = GenerateTerrain(spec);
  KnownTerrain known(t.grid(), t.model());
  std::vector<int> all(t.grid().size());
  for (int k = 0; k < t.grid().size(); ++k) all[k] = k;
  known.Report(all, t.heights());
  CaoConstraints c;
  c.z_max = 2.0;
  c.agl_max = agl;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 10.0), z(0.1, 2.0), frac(0.0, 1.0);
  int feasible = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    Vec3 a(u(rng), u(rng), z(rng));
    // Corner-grazing cases too: ends on cell corners, diagonal paths.
    if (trial % 4 == 0) a = Vec3(std::round(a.x() * 10) / 10, std::round(a.y() * 10) / 10, a.z());
    const Vec3 b = a + Vec3(frac(rng) - 0.5, frac(rng) - 0.5, 0.3 * (frac(rng) - 0.5)) *
                           (trial % 4 == 0 ? 1.0 : 2.0);
    if (!MoveFeasible(known, c, a, b)) continue;
    ++feasible;
    const int pieces = 1 + static_cast<int>(frac(rng) * 9);
    Configuration from = {a};
    for (int p = 1; p <= pieces; ++p) {
      const Configuration to = {a + (b - a) * (static_cast<double>(p) / pieces)};
      ASSERT_EQ(CountViolations(t, c, from, to), 0) << "trial " << trial << " piece " << p;
      from = to;
    }
  }
  EXPECT_GT(feasible, 1000);
}

// The band's top above the ground, by hand: flat ground at 0 with a trench 2 m deep in the
// sixth column of cells, robots at 1.5 m with at most 2 m above the ground. Columns: the trench's
// whole cell is 3.5 m below the robot, and at its boundary the lowest cell counts. Triangles: the
// ground falls linearly from centre 4.5 (0) to centre 5.5 (−2), so it is −0.4 at x = 4.7 (1.9 m
// below the robot: allowed) and −0.6 at x = 4.8 (2.1 m: refused).
// A real model's coordinates carry rounding of their magnitude: a pair kept at d_r by the
// flight's barrier at eastings of 6·10⁴ m may end an ulp below it, which is no violation (it
// was counted as one on a 294 km model), while a micrometre below still is, as is a step a
// micrometre above z_max. The flight stack's filter decides the same (it refuses what is counted).
TEST(CaoWorld, AnUlpAtARealModelsCoordinatesIsNoViolation) {
  const Grid2D g({60000, 61000}, {0, 1000}, 10.0, 10.0);
  const HeightMap flat(g, std::vector<double>(g.size(), 0.0));
  const CaoConstraints c{{60000, 61000}, {0, 1000}, 1000.0, 30.0, 500.0};
  const Configuration from = {{60200, 500, 100}, {60800, 500, 100}};
  auto at = [](double x1, double z0 = 100) {
    return Configuration{{60200, 500, z0}, {x1, 500, 100}};
  };
  const double ulp_below = std::nextafter(60700.0, 0.0);  // 499.9999999999927 m apart
  EXPECT_LT((at(ulp_below)[1] - at(ulp_below)[0]).norm(), 500.0);
  EXPECT_EQ(CountViolations(flat, c, from, at(ulp_below)), 0);
  EXPECT_EQ(CountViolations(flat, c, from, at(60700.0 - 1e-6)), 1);
  EXPECT_EQ(CountViolations(flat, c, from, at(60800.0, 1000.0 + 1e-10)), 0);
  EXPECT_EQ(CountViolations(flat, c, from, at(60800.0, 1000.0 + 1e-6)), 1);
  Configuration to = at(ulp_below);
  EXPECT_EQ(RefuseUnsafe(flat, c, from, &to), 0);
  to = at(60700.0 - 1e-6);
  EXPECT_EQ(RefuseUnsafe(flat, c, from, &to), 1);  // the mover hovers (the other did not move)
  EXPECT_EQ(to, from);
}

TEST(CaoWorld, TheBandAboveTheGroundHoldsAtEveryBreakpoint) {
  const Grid2D g({0, 10}, {0, 3}, 1.0, 1.0);
  std::vector<double> z(30, 0.0);
  for (int iy = 0; iy < 3; ++iy) z[g.Index(5, iy)] = -2.0;
  CaoConstraints c;
  c.x = {0, 10};
  c.y = {0, 3};
  c.z_max = 10.0;
  c.d = 0.1;
  c.agl_max = 2.0;
  std::vector<int> all(30);
  for (int k = 0; k < 30; ++k) all[k] = k;
  const Vec3 a(2.5, 1.5, 1.5);
  for (const SurfaceModel m : {SurfaceModel::kColumns, SurfaceModel::kTriangles}) {
    const HeightMap t(g, z, m);
    KnownTerrain known(g, m);
    known.Report(all, z);
    EXPECT_FALSE(MoveFeasible(known, c, a, Vec3(8.5, 1.5, 1.5)));  // over the trench
    EXPECT_FALSE(MoveFeasible(known, c, a, Vec3(5.5, 1.5, 1.5)));  // ends over it
    // Down into it, 1.5 m above its floor: on triangles the slope leaves 1/6 m at x = 4.5; on
    // columns the path meets the trench's wall at x = 5 (at z = −1/6, below the rim's 0 + d).
    EXPECT_EQ(MoveFeasible(known, c, a, Vec3(5.5, 1.5, -0.5)), m == SurfaceModel::kTriangles);
    EXPECT_EQ(CountViolations(t, c, {a}, {Vec3(8.5, 1.5, 1.5)}), 1);
    EXPECT_EQ(CountViolations(t, c, {a}, {Vec3(4.4, 1.5, 1.5)}), 0);
  }
  const HeightMap tri(g, z, SurfaceModel::kTriangles);
  KnownTerrain known(g, SurfaceModel::kTriangles);
  known.Report(all, z);
  EXPECT_TRUE(MoveFeasible(known, c, a, Vec3(4.7, 1.5, 1.5)));
  EXPECT_FALSE(MoveFeasible(known, c, a, Vec3(4.8, 1.5, 1.5)));
  KnownTerrain cols(g, SurfaceModel::kColumns);
  cols.Report(all, z);
  EXPECT_TRUE(MoveFeasible(cols, c, a, Vec3(4.9, 1.5, 1.5)));  // still over the flat cell
  EXPECT_FALSE(
      MoveFeasible(cols, c, a, Vec3(5.0, 1.5, 1.5)));  // on the boundary: the trench counts
  // The flight stack's filter refuses the step the count would call a violation.
  Configuration to = {Vec3(8.5, 1.5, 1.5)};
  EXPECT_EQ(RefuseUnsafe(tri, c, {a}, &to), 1);
  EXPECT_EQ(to[0], a);
}

// α follows the area's shorter side, or a limited sensor's footprint (2·range) when smaller.
TEST(CaoWorld, TheDefaultAlphaIsATenthOfTheAreaOrOfTheFootprint) {
  const CaoConstraints c{{0, 34.4}, {5, 45.3}, 2.0, 0.1, 0.1};
  EXPECT_DOUBLE_EQ(DefaultAlpha(c, kUnlimitedRange), 3.44);
  EXPECT_DOUBLE_EQ(DefaultAlpha(c, 20.0), 3.44);  // a footprint of 40 m: wider than the area
  EXPECT_DOUBLE_EQ(DefaultAlpha(c, 3.0), 0.6);
  EXPECT_DOUBLE_EQ(DefaultAlpha(CaoConstraints{{0, 10}, {0, 10}, 1.0, 0.1, 0.1}, kUnlimitedRange),
                   1.0);  // the paper's α = 1
}

// ħ_max follows the terrain's size: the same terrain, robots and constraints at twice the scale
// in x, y and z give 4× (every distance doubles); so K does, as (3.11) needs. And its value by
// hand on flat ground.
TEST(CaoWorld, TheDefaultKScalesWithTheTerrain) {
  auto make = [](double k) {
    TerrainSpec spec;
    spec.kind = TerrainSpec::Kind::kFlatBoxes;
    spec.x = {0, 10 * k};
    spec.y = {0, 10 * k};
    spec.cell_m = 0.1 * k;
    spec.height_m = 1.0 * k;
    spec.min_size_m = 0.5 * k;
    spec.max_size_m = 1.5 * k;
    return GenerateTerrain(spec);
  };
  const HeightMap a = make(1.0), b = make(2.0);
  CaoConstraints ca{{0, 10}, {0, 10}, 1.5, 0.1, 0.1}, cb{{0, 20}, {0, 20}, 3.0, 0.2, 0.2};
  const double ha = HbarMax(a, ca, 4), hb = HbarMax(b, cb, 4);
  EXPECT_NEAR(hb / ha, 4.0, 1e-9);
  EXPECT_NEAR(DefaultK(a, ca, 4), 10.0 * ha, 1e-12);
  // By hand: on flat ground the largest f/area is the team in a corner at z_max, the mean over
  // the cell centres of dx² + dy² + z_max², with mean dx² = c²(n²/3 − 1/12) over n centres
  // (64 × 64 cells of 0.1 m: every cell counted).
  const Grid2D g({0, 6.4}, {0, 6.4}, 0.1, 0.1);
  const HeightMap flat(g, std::vector<double>(g.size(), 0.0));
  const CaoConstraints cf{{0, 6.4}, {0, 6.4}, 2.0, 0.1, 0.1};
  const double mean_dx2 = 0.01 * (64.0 * 64.0 / 3.0 - 1.0 / 12.0);
  EXPECT_NEAR(HbarMax(flat, cf, 5), 2 * mean_dx2 + 4.0, 1e-9);
}

// The ceiling's shortcuts (hover above, tall column tops, nearest viewpoints first) change no
// cell's answer: brute force over every viewpoint, for both surface models.
TEST(Visibility, TheCeilingIsWhatEveryViewpointTogetherSees) {
  for (const double agl : {std::numeric_limits<double>::infinity(), 0.5})
    for (const SurfaceModel m : {SurfaceModel::kColumns, SurfaceModel::kTriangles}) {
      TerrainSpec spec;
      spec.kind = TerrainSpec::Kind::kUnevenBoxes;
      spec.x = {0, 4};
      spec.y = {0, 4};
      spec.cell_m = 0.1;
      spec.height_m = 1.6;
      spec.obstacles = 6;
      spec.surface = m;
      const HeightMap t = GenerateTerrain(spec);
      const Grid2D& g = t.grid();
      const double z_max = 1.0, d = 0.1;
      const int stride = 3;
      int seen = 0;
      for (int iy = 0; iy < g.ny(); ++iy)
        for (int ix = 0; ix < g.nx(); ++ix) {
          // The band's top at a place whose ground is h.
          auto top = [&](double h) { return std::min(z_max, h + agl); };
          bool any = t.At(ix, iy) + d <= top(t.At(ix, iy));  // a robot may hover right above it
          for (int vy = stride / 2; !any && vy < g.ny(); vy += stride)
            for (int vx = stride / 2; !any && vx < g.nx(); vx += stride) {
              const double h = t.At(vx, vy);
              any = h + d <= top(h) &&
                    Visible(t, Vec3(g.CentreX(vx), g.CentreY(vy), top(h)), ix, iy, kUnlimitedRange);
            }
          seen += any;
        }
      EXPECT_NEAR(VisibilityCeiling(t, z_max, d, kUnlimitedRange, stride, agl),
                  static_cast<double>(seen) / g.size(), 1e-12);
      EXPECT_LT(seen, g.size());  // some tops stand above the ceiling
    }
}

// SPSA under the paper's discard rule, with one robot that may never move east: a refused
// perturbation is drawn again (so perturbations almost always move), and a step reports
// kNoFeasibleCandidate exactly when the team stays — never "moved" while it stays put.
TEST(Cao, SpsaRedrawsARefusedPerturbationAndSaysWhenItStays) {
  OptimizerParams p;
  p.kind = OptimizerKind::kSpsa;
  p.rule = FeasibilityRule::kDiscardCandidate;
  p.area_x = {0, 10};
  p.area_y = {0, 10};
  p.z_max = 5;
  auto opt = MakeOptimizer(p, 2);
  Feasibility f;
  f.d_r = 0.1;
  f.move = [](int robot, const Vec3& from, const Vec3& to) {
    return robot != 0 || to.x() <= from.x() + 1e-12;
  };
  std::mt19937_64 rng(4);
  Configuration x = {Vec3(8, 5, 2), Vec3(3, 5, 2)};
  int perturbations_stuck = 0, stays = 0, kept = 0, refused = 0;
  for (int k = 0; k < 200; ++k) {
    opt->Observe(x, (x[0] - Vec3(2, 2, 2)).squaredNorm() + (x[1] - Vec3(7, 7, 2)).squaredNorm());
    const StepResult r = opt->Next(x, f, rng);
    const bool stayed = r.next == x;
    EXPECT_EQ(stayed, r.status == StepStatus::kNoFeasibleCandidate || r.status == StepStatus::kKept)
        << "step " << k;
    EXPECT_LE(r.next[0].x(), x[0].x() + 1e-12) << "step " << k;  // never a refused move
    if (k % 2 == 0) perturbations_stuck += stayed;
    stays += stayed;
    kept += r.status == StepStatus::kKept;
    refused += r.status == StepStatus::kNoFeasibleCandidate;
    x = r.next;
  }
  EXPECT_EQ(perturbations_stuck, 0);  // each try is refused with probability 1/2; 12 tries
  // Every gradient step here either keeps a perturbation that lowered J or stays because its
  // mirror (robot 0 east) is refused at every halving.
  EXPECT_EQ(kept + refused, stays);
  EXPECT_GT(kept, 20);
  EXPECT_LT(refused, 100);
  // And it went where J is lower: robot 0 west towards (2, 2).
  EXPECT_LT(x[0].x(), 8.0);
}

// SPSA's step, by hand: with a ±1 perturbation the one-sided gradient estimate has the same
// magnitude in every component, and the step is normalised to α_k, so from the base b and the
// perturbed X = b + δ the step is b − δ when the perturbation raised J (the mirror point), and
// b + δ = X itself when it lowered J: then SPSA says kept and the team stays, to the bit.
TEST(Cao, SpsaKeepsAPerturbationThatLoweredJAndMirrorsOneThatRaisedIt) {
  OptimizerParams p;
  p.kind = OptimizerKind::kSpsa;
  p.area_x = {0, 10};
  p.area_y = {0, 10};
  p.z_max = 5;
  Feasibility f;
  f.d_r = 0.1;
  f.move = [](int, const Vec3&, const Vec3&) { return true; };
  for (const bool lower : {true, false}) {
    auto opt = MakeOptimizer(p, 2);
    std::mt19937_64 rng(11);
    const Configuration base = {Vec3(3, 4, 2), Vec3(6, 5, 1)};
    opt->Observe(base, 10.0);
    const StepResult perturb = opt->Next(base, f, rng);
    ASSERT_EQ(perturb.status, StepStatus::kMoved);
    const Configuration X = perturb.next;
    for (std::size_t i = 0; i < 2; ++i)
      for (int d = 0; d < 3; ++d)
        EXPECT_NEAR(std::abs(X[i][d] - base[i][d]), p.alpha, 1e-12);  // ±α_0
    opt->Observe(X, lower ? 9.0 : 11.0);
    const StepResult step = opt->Next(X, f, rng);
    if (lower) {
      EXPECT_EQ(step.status, StepStatus::kKept);
      EXPECT_EQ(step.next, X);
    } else {
      EXPECT_EQ(step.status, StepStatus::kMoved);
      for (std::size_t i = 0; i < 2; ++i)
        for (int d = 0; d < 3; ++d) EXPECT_NEAR(step.next[i][d], 2 * base[i][d] - X[i][d], 1e-12);
    }
  }
}

}  // namespace
}  // namespace vantage::core
