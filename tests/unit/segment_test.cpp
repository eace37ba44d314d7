// The segment walk (segment.hpp) against independent sources: dense sampling of the surface
// computed another way, a closed-form ridge, and the cells a path check must have seen.
#include "common/core/segment.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "common/core/cao_world.hpp"
#include "common/core/visibility.hpp"

namespace vantage::core {
namespace {

// The triangulated surface computed independently: clamp to the centres' hull, find the
// triangle by which side of the square's diagonal the point is on, and intersect the vertical
// line with the plane through the triangle's three vertices (a cross product, not the walk's
// interpolation formula).
double Reference(const HeightMap& t, double x, double y) {
  const Grid2D& g = t.grid();
  const double cx = std::clamp(x, g.CentreX(0), g.CentreX(g.nx() - 1));
  const double cy = std::clamp(y, g.CentreY(0), g.CentreY(g.ny() - 1));
  int i = static_cast<int>(std::floor((cx - g.CentreX(0)) / g.cell_x()));
  int j = static_cast<int>(std::floor((cy - g.CentreY(0)) / g.cell_y()));
  i = std::clamp(i, 0, g.nx() - 2);
  j = std::clamp(j, 0, g.ny() - 2);
  const Vec3 a(g.CentreX(i), g.CentreY(j), t.At(i, j));
  const Vec3 c(g.CentreX(i + 1), g.CentreY(j + 1), t.At(i + 1, j + 1));
  // Below the diagonal a → c (in the square's own scaled coordinates) is the triangle with the
  // lower-right corner.
  const bool lower = (cx - a.x()) / g.cell_x() >= (cy - a.y()) / g.cell_y();
  const Vec3 b = lower ? Vec3(g.CentreX(i + 1), g.CentreY(j), t.At(i + 1, j))
                       : Vec3(g.CentreX(i), g.CentreY(j + 1), t.At(i, j + 1));
  const Vec3 ab = b - a, ac = c - a;
  const Vec3 n = ab.cross(ac);
  return a.z() - (n.x() * (cx - a.x()) + n.y() * (cy - a.y())) / n.z();
}

HeightMap Random(std::mt19937_64& rng, int nx, int ny, double cell_x, double cell_y,
                 SurfaceModel m) {
  const Grid2D g({-1.0, -1.0 + nx * cell_x}, {2.0, 2.0 + ny * cell_y}, cell_x, cell_y);
  std::uniform_real_distribution<double> h(0.0, 2.0);
  std::vector<double> z(g.size());
  for (double& v : z) v = h(rng);
  return HeightMap(g, z, m);
}

double MinClearance(const HeightMap& t, const Vec3& a, const Vec3& b) {
  double least = std::numeric_limits<double>::infinity();
  const std::vector<double>& z = t.heights();
  WalkSegment(
      t.grid(), t.model(), a, b, [&](int k) { return z[k]; },
      [&](const SegmentPoint& p) {
        least = std::min(least, p.z - p.ground);
        return true;
      });
  return least;
}

TEST(Segment, TriangleWalkFindsTheLeastClearanceThatDenseSamplingApproaches) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    const HeightMap t = Random(rng, 3 + trial % 7, 2 + trial % 5, 0.5 + 0.1 * (trial % 3), 0.4,
                               SurfaceModel::kTriangles);
    const Grid2D& g = t.grid();
    std::uniform_real_distribution<double> ux(g.x().lo, g.x().hi), uy(g.y().lo, g.y().hi),
        uz(0.0, 4.0);
    const Vec3 a(ux(rng), uy(rng), uz(rng)), b(ux(rng), uy(rng), uz(rng));
    const double walk = MinClearance(t, a, b);
    // The exact least clearance is at most every sample's; and the samples come within the
    // clearance's Lipschitz bound of it (slope of the surface ≤ 2 m / 0.4 m per metre).
    constexpr int kSamples = 20000;
    double dense = std::numeric_limits<double>::infinity();
    for (int s = 0; s <= kSamples; ++s) {
      const Vec3 p = a + (b - a) * (static_cast<double>(s) / kSamples);
      dense = std::min(dense, p.z() - Reference(t, p.x(), p.y()));
    }
    const double step = (b - a).norm() / kSamples;
    const double lipschitz = 1.0 + 2.0 * 2.0 / 0.4;
    EXPECT_LE(walk, dense + 1e-9) << "trial " << trial;
    EXPECT_GE(walk, dense - lipschitz * step - 1e-9) << "trial " << trial;
  }
}

TEST(Segment, SurfaceAtIsTheInterpolatedSurface) {
  std::mt19937_64 rng(11);
  const HeightMap t = Random(rng, 6, 4, 0.5, 0.25, SurfaceModel::kTriangles);
  const Grid2D& g = t.grid();
  std::uniform_real_distribution<double> ux(g.x().lo, g.x().hi), uy(g.y().lo, g.y().hi);
  for (int s = 0; s < 2000; ++s) {
    const double x = ux(rng), y = uy(rng);
    EXPECT_NEAR(t.SurfaceAt(x, y), Reference(t, x, y), 1e-12);
  }
  for (int iy = 0; iy < g.ny(); ++iy)  // through every centre
    for (int ix = 0; ix < g.nx(); ++ix)
      EXPECT_NEAR(t.SurfaceAt(g.CentreX(ix), g.CentreY(iy)), t.At(ix, iy), 1e-12);
  // Columns: the cell's height inside a cell, the higher neighbour on a boundary.
  const HeightMap c = t.WithModel(SurfaceModel::kColumns);
  EXPECT_DOUBLE_EQ(c.SurfaceAt(g.CentreX(2) + 0.1, g.CentreY(1)), c.At(2, 1));
  EXPECT_DOUBLE_EQ(c.SurfaceAt(g.x().lo + 3 * g.cell_x(), g.CentreY(1)),
                   std::max(c.At(2, 1), c.At(3, 1)));
}

TEST(Segment, ColumnWalkMeetsEveryCellOfACornerItPassesThrough) {
  // A segment exactly through the corner shared by cells (1,1), (2,1), (1,2), (2,2): the walk
  // reports all four there, so a tall cell beside the diagonal blocks it.
  const Grid2D g({0, 4}, {0, 4}, 1, 1);
  std::vector<double> z(g.size(), 0.0);
  z[g.Index(2, 1)] = 3.0;  // beside the diagonal, touching it only at the corner (2, 2)
  const HeightMap t(g, z, SurfaceModel::kColumns);
  EXPECT_LE(MinClearance(t, Vec3(0.5, 0.5, 2.0), Vec3(3.5, 3.5, 2.0)), -1.0);
  EXPECT_FALSE(Visible(t, Vec3(0.5, 0.5, 2.0), 3, 3, kUnlimitedRange));
  z[g.Index(2, 1)] = 0.0;
  const HeightMap open(g, z, SurfaceModel::kColumns);
  EXPECT_TRUE(Visible(open, Vec3(0.5, 0.5, 2.0), 3, 3, kUnlimitedRange));
}

// A ridge z = h·max(0, 1 − |x − c|/w), the same for every y, with its crest and feet on lines
// of centres, so that the triangulated surface is the ridge itself (cells of 1/8 m: every
// height is exact). Its line of sight reduces to the (x, z) plane: a centre at x_q is visible
// from (x_r, y_r, z_r), x_r < c − w, z_r > h, iff x_q ≤ c or the ray passes above the crest:
// z_r + (c − x_r)/(x_q − x_r)·(f(x_q) − z_r) > h. The back slope (1 in 4) is seen by rays
// steeper than it; the columns, a staircase, need rays about twice as steep.
TEST(Segment, TheVisibleShareOfARidgeIsItsClosedFormValue) {
  const double cell = 0.125, w = 4.0, h = 1.0;
  const Grid2D g({0, 16}, {0, 4}, cell, cell);
  const double c = g.CentreX(64);
  auto f = [&](double x) { return h * std::max(0.0, 1.0 - std::abs(x - c) / w); };
  std::vector<double> z(g.size());
  for (int iy = 0; iy < g.ny(); ++iy)
    for (int ix = 0; ix < g.nx(); ++ix) z[g.Index(ix, iy)] = f(g.CentreX(ix));
  const HeightMap tri(g, z, SurfaceModel::kTriangles);
  const HeightMap col = tri.WithModel(SurfaceModel::kColumns);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> ux(0.3, 3.9), uy(0.0, 4.0), uz(1.3, 6.0);
  int expect_all = 0, columns_all = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3 robot(ux(rng), uy(rng), uz(rng));
    int expect = 0, got = 0, columns = 0;
    for (int iy = 0; iy < g.ny(); ++iy)
      for (int ix = 0; ix < g.nx(); ++ix) {
        const double xq = g.CentreX(ix);
        const double crest = robot.z() + (c - robot.x()) / (xq - robot.x()) * (f(xq) - robot.z());
        expect += xq <= c || crest > h;
        got += Visible(tri, robot, ix, iy, kUnlimitedRange);
        columns += Visible(col, robot, ix, iy, kUnlimitedRange);
      }
    EXPECT_EQ(got, expect) << robot.transpose();
    EXPECT_LE(columns, expect) << robot.transpose();
    expect_all += expect;
    columns_all += columns;
  }
  EXPECT_LT(columns_all, expect_all);
}

TEST(Segment, APathCheckNeedsEveryVertexOfEveryTriangleItCrosses) {
  const Grid2D g({0, 3}, {0, 3}, 1, 1);  // centres at 0.5, 1.5, 2.5
  const HeightMap flat(g, std::vector<double>(g.size(), 0.0), SurfaceModel::kTriangles);
  KnownTerrain known(g, SurfaceModel::kTriangles);
  const CaoConstraints cons{{0, 3}, {0, 3}, 5.0, 0.1, 0.1};
  const Vec3 from(0.8, 0.6, 1.0), to(0.9, 0.7, 1.0);  // inside the triangle (0,0) (1,0) (1,1)
  std::vector<int> cells = {g.Index(0, 0), g.Index(1, 0)};
  std::vector<double> heights = {0.0, 0.0};
  known.Report(cells, heights);
  EXPECT_FALSE(MoveFeasible(known, cons, from, to));  // (1,1) not seen
  cells = {g.Index(1, 1)};
  heights = {0.0};
  known.Report(cells, heights);
  EXPECT_TRUE(MoveFeasible(known, cons, from, to));
  EXPECT_FALSE(MoveFeasible(known, cons, from, Vec3(0.9, 0.7, 0.05)));  // below d at its end
}

// The sweep against the exact walk, robot by robot, on the terrains of the paper's kinds and a
// fractal relief: how many cells it decides differently.
struct SweepCase {
  TerrainSpec::Kind kind;
  double extent, cell, height;
};

double SweepDisagreement(const SweepCase& c, int robots, std::uint64_t seed, double* worst) {
  TerrainSpec spec;
  spec.kind = c.kind;
  spec.x = {0, c.extent};
  spec.y = {0, c.extent};
  spec.cell_m = c.cell;
  spec.height_m = c.height;
  spec.obstacles = 10;
  spec.min_size_m = c.kind == TerrainSpec::Kind::kFractal ? 4 * c.cell : 0.5;
  spec.max_size_m = c.kind == TerrainSpec::Kind::kFractal ? c.extent / 2 : 2.0;
  spec.seed = seed;
  spec.surface = DefaultSurface(c.kind);
  const HeightMap t = GenerateTerrain(spec);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, c.extent), up(0.3 * c.height, 1.5 * c.height);
  std::vector<std::uint8_t> sweep;
  long differ = 0, total = 0;
  *worst = 0;
  for (int r = 0; r < robots; ++r) {
    Vec3 x(u(rng), u(rng), 0.0);
    x.z() = t.SurfaceAt(x.x(), x.y()) + up(rng);
    SweepVisible(t, x, &sweep);
    long d = 0;
    for (int iy = 0; iy < t.grid().ny(); ++iy)
      for (int ix = 0; ix < t.grid().nx(); ++ix)
        d += (sweep[t.grid().Index(ix, iy)] != 0) != Visible(t, x, ix, iy, kUnlimitedRange);
    differ += d;
    total += t.grid().size();
    *worst = std::max(*worst, static_cast<double>(d) / t.grid().size());
  }
  return static_cast<double>(differ) / total;
}

TEST(Sweep, DecidesAlmostEveryCellAsTheExactWalk) {
  for (const SweepCase& c : {SweepCase{TerrainSpec::Kind::kFlatBoxes, 10, 0.1, 1.0},
                             SweepCase{TerrainSpec::Kind::kUnevenBoxes, 20, 0.2, 2.0},
                             SweepCase{TerrainSpec::Kind::kHills, 20, 0.2, 2.0},
                             SweepCase{TerrainSpec::Kind::kFractal, 40, 0.2, 6.0}}) {
    double worst = 0;
    const long e0 = SweepExactCount();
    const double share = SweepDisagreement(c, 8, 3, &worst);
    std::printf("kind %d: %.4f %% of cells differ (worst robot %.4f %%), exact %.2f %%\n",
                static_cast<int>(c.kind), 100 * share, 100 * worst,
                100.0 * (SweepExactCount() - e0) / (8.0 * c.extent * c.extent / (c.cell * c.cell)));
    // docs/terrain.md's figures (0.07–0.45 %, worst robot 0.88 %), with room for other seeds.
    EXPECT_LT(share, 0.01) << "kind " << static_cast<int>(c.kind);
    EXPECT_LT(worst, 0.02) << "kind " << static_cast<int>(c.kind);
  }
}

// The sweep is compiled once per instruction set (visibility.cpp); the copy this CPU runs must
// decide every cell as the baseline copy does (on a CPU without SSE4.1 both are the baseline).
TEST(Sweep, EveryCompiledCopyDecidesTheSame) {
  for (const TerrainSpec::Kind kind :
       {TerrainSpec::Kind::kFlatBoxes, TerrainSpec::Kind::kUnevenBoxes, TerrainSpec::Kind::kHills,
        TerrainSpec::Kind::kFractal}) {
    TerrainSpec spec;
    spec.kind = kind;
    spec.x = {0, 20};
    spec.y = {0, 20};
    spec.cell_m = 0.2;
    spec.height_m = 3.0;
    spec.obstacles = 10;
    spec.min_size_m = kind == TerrainSpec::Kind::kFractal ? 0.8 : 0.5;
    spec.max_size_m = kind == TerrainSpec::Kind::kFractal ? 10.0 : 2.0;
    spec.seed = 11;
    spec.surface = DefaultSurface(kind);
    const HeightMap t = GenerateTerrain(spec);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.0, 20.0), up(0.5, 4.5);
    std::vector<std::uint8_t> best, baseline;
    for (int r = 0; r < 12; ++r) {
      Vec3 x(u(rng), u(rng), 0.0);
      x.z() = t.SurfaceAt(x.x(), x.y()) + up(rng);
      SweepVisible(t, x, &best);
      SweepVisibleBaseline(t, x, &baseline);
      long seen = 0;
      for (std::uint8_t f : baseline) seen += f;
      EXPECT_GT(seen, 0) << x.transpose();
      EXPECT_TRUE(best == baseline)
          << "kind " << static_cast<int>(kind) << ", robot at " << x.transpose();
    }
  }
}

// Where no horizon is interpolated wrongly the sweep is the exact walk: flat ground (every
// centre seen, from anywhere above it) and a straight wall across the area.
TEST(Sweep, IsExactOnFlatGroundAndBehindAWall) {
  const Grid2D g({0, 12}, {0, 8}, 0.1, 0.1);
  std::vector<double> flat(g.size(), 0.3), wall(g.size(), 0.0);
  for (int iy = 0; iy < g.ny(); ++iy)
    for (int ix = 60; ix < 62; ++ix) wall[g.Index(ix, iy)] = 1.5;
  for (const SurfaceModel m : {SurfaceModel::kColumns, SurfaceModel::kTriangles}) {
    for (const auto* z : {&flat, &wall}) {
      const HeightMap t(g, *z, m);
      for (const Vec3& x : {Vec3(3.33, 4.17, 1.0), Vec3(0.05, 0.05, 2.5), Vec3(11.9, 7.2, 0.8)}) {
        std::vector<std::uint8_t> sweep;
        SweepVisible(t, x, &sweep);
        int differ = 0, seen = 0;
        for (int iy = 0; iy < g.ny(); ++iy)
          for (int ix = 0; ix < g.nx(); ++ix) {
            const bool e = Visible(t, x, ix, iy, kUnlimitedRange);
            seen += e;
            differ += e != (sweep[g.Index(ix, iy)] != 0);
          }
        EXPECT_EQ(differ, 0) << x.transpose();
        if (z == &flat) {
          EXPECT_EQ(seen, g.size());
        }
      }
    }
  }
}

}  // namespace
}  // namespace vantage::core
