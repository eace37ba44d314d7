#include "common/core/cao_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/core/safety_filter.hpp"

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

// Walks the cells the straight segment from → to crosses (an exact grid traversal), calling
// fn(cell, lowest path altitude within the cell); the path is straight, so its lowest point in
// a cell is at the entry or the exit. Where the segment passes within 1e-9 of a cell corner,
// both cells beside the corner are visited, so that the traversal of any piece of a segment
// visits only cells the traversal of the whole visited too. False as soon as fn is, or when
// the segment leaves the grid.
template <typename Fn>
bool AlongPath(const Grid2D& g, const Vec3& from, const Vec3& to, Fn&& fn) {
  const double x0 = (from.x() - g.x().lo) / g.cell_x(), y0 = (from.y() - g.y().lo) / g.cell_y();
  const double x1 = (to.x() - g.x().lo) / g.cell_x(), y1 = (to.y() - g.y().lo) / g.cell_y();
  auto inside = [&](int ix, int iy) { return ix >= 0 && iy >= 0 && ix < g.nx() && iy < g.ny(); };
  int ix = std::min(static_cast<int>(std::floor(x0)), g.nx() - 1);
  int iy = std::min(static_cast<int>(std::floor(y0)), g.ny() - 1);
  if (!inside(ix, iy) || !(g.x().Contains(to.x()) && g.y().Contains(to.y()))) return false;
  const double dx = x1 - x0, dy = y1 - y0;
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double tdx = dx != 0 ? std::abs(1.0 / dx) : inf, tdy = dy != 0 ? std::abs(1.0 / dy) : inf;
  double tx = dx != 0 ? (dx > 0 ? (ix + 1 - x0) : (x0 - ix)) * tdx : inf;
  double ty = dy != 0 ? (dy > 0 ? (iy + 1 - y0) : (y0 - iy)) * tdy : inf;
  auto z_at = [&](double t) { return from.z() + t * (to.z() - from.z()); };
  double t = 0.0;
  for (int guard = 0; guard < 2 * (g.nx() + g.ny()) + 8; ++guard) {
    const double t_out = std::min({tx, ty, 1.0});
    if (!fn(g.Index(ix, iy), std::min(z_at(t), z_at(t_out)))) return false;
    if (t_out >= 1.0) return true;
    if (std::abs(tx - ty) < 1e-9 * std::max(tdx, tdy) || std::abs(tx - ty) < 1e-12) {
      // Through a corner: both side cells, then the diagonal one.
      const double zc = z_at(t_out);
      if (inside(ix + sx, iy) && !fn(g.Index(ix + sx, iy), zc)) return false;
      if (inside(ix, iy + sy) && !fn(g.Index(ix, iy + sy), zc)) return false;
      ix += sx;
      iy += sy;
      t = t_out;
      tx += tdx;
      ty += tdy;
    } else if (tx < ty) {
      ix += sx;
      t = tx;
      tx += tdx;
    } else {
      iy += sy;
      t = ty;
      ty += tdy;
    }
    if (!inside(ix, iy)) return false;
  }
  return false;
}

}  // namespace

bool MoveFeasible(const KnownTerrain& known, const CaoConstraints& c, const Vec3& from, const Vec3& to) {
  if (!to.allFinite() || !c.x.Contains(to.x()) || !c.y.Contains(to.y()) || to.z() > c.z_max) return false;
  return AlongPath(known.grid(), from, to, [&](int k, double z) {
    return known.Seen(k) && z >= known.Height(k) + c.d;
  });
}

namespace {
// Whether robot i's step from a to b breaks a constraint of its own (box, ceiling, terrain).
bool StepViolates(const HeightMap& truth, const CaoConstraints& c, const Vec3& a, const Vec3& b) {
  if (!c.x.Contains(b.x()) || !c.y.Contains(b.y()) || b.z() > c.z_max + 1e-12) return true;
  return !AlongPath(truth.grid(), a, b, [&](int k, double z) { return z >= truth.AtIndex(k) + c.d - 1e-12; });
}
bool PairViolates(const CaoConstraints& c, const Configuration& from, const Configuration& to, std::size_t i,
                  std::size_t j) {
  const double now = (to[i] - to[j]).norm();
  return now < c.d_r - 1e-12 && now < (from[i] - from[j]).norm() - 1e-12;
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

int RefuseUnsafe(const HeightMap& truth, const CaoConstraints& c, const Configuration& from, Configuration* to) {
  return RefuseSteps(
      from, to, [&](std::size_t i) { return StepViolates(truth, c, from[i], (*to)[i]); },
      [&](std::size_t i, std::size_t j) { return PairViolates(c, from, *to, i, j); });
}

}  // namespace vantage::core
