#include "common/core/cao_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "common/core/safety_filter.hpp"

namespace vantage::core {

KnownTerrain::KnownTerrain(const Grid2D& grid, SurfaceModel model)
    : grid_(grid),
      model_(model),
      seen_(static_cast<std::size_t>(grid.size()), 0),
      z_(static_cast<std::size_t>(grid.size()), 0.0) {}

void KnownTerrain::Report(std::span<const int> cells, std::span<const double> heights) {
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const int k = cells[i];
    if (!seen_[k]) ++seen_count_;
    seen_[k] = 1;
    z_[k] = heights[i];
  }
}

MeasuredCost ComputeMeasuredCost(const KnownTerrain& known, std::span<const int> visible,
                                 std::span<const Vec3> robots, double K) {
  const Grid2D& g = known.grid();
  const double area = g.cell_area();
  MeasuredCost out;
  for (int k : visible) {
    const Vec3 q(g.CentreX(k % g.nx()), g.CentreY(k / g.nx()), known.Height(k));
    double best = std::numeric_limits<double>::infinity();
    for (const Vec3& x : robots) best = std::min(best, (x - q).squaredNorm());
    out.distance_term += best * area;
    out.visible_area += area;
  }
  out.J = out.distance_term - K * out.visible_area;
  return out;
}

double HbarMax(const HeightMap& truth, const CaoConstraints& c, int robots) {
  const Grid2D& g = truth.grid();
  const int stride = std::max(1, static_cast<int>(std::ceil(std::sqrt(g.size() / 4096.0))));
  std::vector<Vec3> q;
  for (int iy = stride / 2; iy < g.ny(); iy += stride)
    for (int ix = stride / 2; ix < g.nx(); ix += stride)
      q.emplace_back(g.CentreX(ix), g.CentreY(iy), truth.At(ix, iy));
  auto f_per_area = [&](const std::vector<Vec3>& team) {
    double sum = 0.0;
    for (const Vec3& p : q) {
      double d2 = std::numeric_limits<double>::infinity();
      for (const Vec3& x : team) d2 = std::min(d2, (x - p).squaredNorm());
      sum += d2;
    }
    return sum / static_cast<double>(q.size());  // f / area: the mean over the cells
  };
  auto at = [&](double x, double y, double u) {  // u in [0, 1]: from h + d up to the band's top
    const double h = truth.SurfaceAt(x, y), lo = h + c.d;
    return Vec3(x, y, lo + u * std::max(0.0, TopAt(c, h) - lo));
  };
  std::vector<Vec3> team(static_cast<std::size_t>(std::max(robots, 1)));
  double best = 0.0;
  // The whole team at each corner at z_max (where the paper's teams start: far from most of
  // the terrain) ...
  for (const double x : {c.x.lo, c.x.hi})
    for (const double y : {c.y.lo, c.y.hi}) {
      std::fill(team.begin(), team.end(), at(x, y, 1.0));
      best = std::max(best, f_per_area(team));
    }
  // ... and 64 seeded random teams.
  std::mt19937_64 rng(20120101);
  std::uniform_real_distribution<double> ux(c.x.lo, c.x.hi), uy(c.y.lo, c.y.hi), u01(0.0, 1.0);
  for (int trial = 0; trial < 64; ++trial) {
    for (Vec3& x : team) {
      const double px = ux(rng), py = uy(rng);
      x = at(px, py, u01(rng));
    }
    best = std::max(best, f_per_area(team));
  }
  return best;
}

double DefaultK(const HeightMap& truth, const CaoConstraints& c, int robots) {
  return kKPerHbarMax * HbarMax(truth, c, robots);
}

double AlphaBasis(const CaoConstraints& c, double range_m) {
  const double side = std::min(c.x.length(), c.y.length());
  return std::isfinite(range_m) ? std::min(side, 2.0 * range_m) : side;
}

double DefaultAlpha(const CaoConstraints& c, double range_m) {
  return 0.1 * AlphaBasis(c, range_m);
}

namespace {
// The ground the band's top is measured from at a breakpoint: the surface itself on triangles
// (continuous); on columns the lowest of the cells there, where a step in the ground is.
template <typename HeightOf>
double LowGround(const SegmentPoint& p, SurfaceModel model, HeightOf&& h) {
  if (model == SurfaceModel::kTriangles || p.n == 0) return p.ground;
  double low = std::numeric_limits<double>::infinity();
  for (int i = 0; i < p.n; ++i) low = std::min(low, static_cast<double>(h(p.cells[i])));
  return low;
}
}  // namespace

bool MoveFeasible(const KnownTerrain& known, const CaoConstraints& c, const Vec3& from,
                  const Vec3& to) {
  if (!to.allFinite() || !c.x.Contains(to.x()) || !c.y.Contains(to.y()) || to.z() > c.z_max)
    return false;
  return WalkSegment(
      known.grid(), known.model(), from, to, [&](int k) { return known.Height(k); },
      [&](const SegmentPoint& p) {
        for (int i = 0; i < p.n; ++i)
          if (!known.Seen(p.cells[i])) return false;
        return p.n > 0 && p.z >= p.ground + c.d && p.z <= LowGround(p, known.model(), [&](int k) {
                                                            return known.Height(k);
                                                          }) + c.agl_max;
      });
}

namespace {
// Rounding: a coordinate of magnitude |x| is known to |x|·2⁻⁵², and the flight's barrier holds
// its margins only up to that (a pair kept at d_r = 500 m at eastings of 6·10⁴ m ends a few ulps
// below, 499.99999999999784 m). The checks allow 10⁻¹² of the largest magnitude in play (at
// least 1 m): thousands of ulps, and 10⁻⁸ m at a UTM northing of 10⁷ m, far below anything
// physical. An absolute 10⁻¹² m counted those ulps as violations on a 294 km model.
double Slack(const Vec3& a, const Vec3& b) {
  return 1e-12 * std::max({1.0, a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()});
}
// Whether robot i's step from a to b breaks a constraint of its own (box, ceiling, terrain).
bool StepViolates(const HeightMap& truth, const CaoConstraints& c, const Vec3& a, const Vec3& b) {
  const double slack = Slack(a, b);
  if (!c.x.Contains(b.x()) || !c.y.Contains(b.y()) || b.z() > c.z_max + slack) return true;
  const std::vector<double>& z = truth.heights();
  auto h = [&](int k) { return z[k]; };
  return !WalkSegment(truth.grid(), truth.model(), a, b, h, [&](const SegmentPoint& p) {
    return p.z >= p.ground + c.d - slack &&
           p.z <= LowGround(p, truth.model(), h) + c.agl_max + slack;
  });
}
bool PairViolates(const CaoConstraints& c, const Configuration& from, const Configuration& to,
                  std::size_t i, std::size_t j) {
  const double slack = std::max(Slack(to[i], to[j]), Slack(from[i], from[j]));
  const double now = (to[i] - to[j]).norm();
  return now < c.d_r - slack && now < (from[i] - from[j]).norm() - slack;
}
}  // namespace

int CountViolations(const HeightMap& truth, const CaoConstraints& c, const Configuration& from,
                    const Configuration& to) {
  int v = 0;
  for (std::size_t i = 0; i < to.size(); ++i) v += StepViolates(truth, c, from[i], to[i]);
  for (std::size_t i = 0; i < to.size(); ++i)
    for (std::size_t j = i + 1; j < to.size(); ++j) v += PairViolates(c, from, to, i, j);
  return v;
}

int RefuseUnsafe(const HeightMap& truth, const CaoConstraints& c, const Configuration& from,
                 Configuration* to) {
  return RefuseSteps(
      from, to, [&](std::size_t i) { return StepViolates(truth, c, from[i], (*to)[i]); },
      [&](std::size_t i, std::size_t j) { return PairViolates(c, from, *to, i, j); });
}

}  // namespace vantage::core
