#include "common/core/cao_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vantage::core {

KnownTerrain::KnownTerrain(const Grid2D& grid)
    : grid_(grid), seen_(static_cast<std::size_t>(grid.size()), 0), z_(static_cast<std::size_t>(grid.size()), 0.0) {}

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

namespace {

// Calls fn(cell index, path height) at points every quarter cell along from → to, both ends
// included; stops and returns false as soon as fn does, or at a point outside the grid.
template <typename Fn>
bool AlongPath(const Grid2D& g, const Vec3& from, const Vec3& to, Fn&& fn) {
  const double len = (to - from).head<2>().norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(len / (0.25 * std::min(g.cell_x(), g.cell_y())))));
  for (int s = 0; s <= steps; ++s) {
    const Vec3 p = from + (to - from) * (static_cast<double>(s) / steps);
    const int ix = g.ColumnOf(p.x()), iy = g.RowOf(p.y());
    if (ix < 0 || iy < 0) return false;
    if (!fn(g.Index(ix, iy), p.z())) return false;
  }
  return true;
}

}  // namespace

bool MoveFeasible(const KnownTerrain& known, const CaoConstraints& c, const Vec3& from, const Vec3& to) {
  if (!to.allFinite() || !c.x.Contains(to.x()) || !c.y.Contains(to.y()) || to.z() > c.z_max) return false;
  return AlongPath(known.grid(), from, to, [&](int k, double z) {
    return known.Seen(k) && z >= known.Height(k) + c.d;
  });
}

int CountViolations(const HeightMap& truth, const CaoConstraints& c, const Configuration& from,
                    const Configuration& to) {
  int v = 0;
  for (std::size_t i = 0; i < to.size(); ++i) {
    const Vec3& b = to[i];
    if (!c.x.Contains(b.x()) || !c.y.Contains(b.y()) || b.z() > c.z_max + 1e-12) {
      ++v;
      continue;
    }
    const bool clear = AlongPath(truth.grid(), from[i], b, [&](int k, double z) {
      return z >= truth.AtIndex(k) + c.d - 1e-12;
    });
    if (!clear) ++v;
  }
  for (std::size_t i = 0; i < to.size(); ++i)
    for (std::size_t j = i + 1; j < to.size(); ++j) {
      const double now = (to[i] - to[j]).norm();
      if (now < c.d_r - 1e-12 && now < (from[i] - from[j]).norm() - 1e-12) ++v;
    }
  return v;
}

}  // namespace vantage::core
