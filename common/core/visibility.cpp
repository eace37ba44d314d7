#include "common/core/visibility.hpp"

#include <algorithm>
#include <cmath>

namespace vantage::core {

bool Visible(const HeightMap& terrain, const Vec3& x, int tx, int ty, double range_m) {
  const Grid2D& g = terrain.grid();
  const Vec3 q(g.CentreX(tx), g.CentreY(ty), terrain.At(tx, ty));
  if ((q - x).squaredNorm() > range_m * range_m) return false;
  // Grid coordinates (cells of unit size) of both ends.
  const double x0 = (x.x() - g.x().lo) / g.cell_x(), y0 = (x.y() - g.y().lo) / g.cell_y();
  const double x1 = (q.x() - g.x().lo) / g.cell_x(), y1 = (q.y() - g.y().lo) / g.cell_y();
  int ix = std::clamp(static_cast<int>(std::floor(x0)), 0, g.nx() - 1);
  int iy = std::clamp(static_cast<int>(std::floor(y0)), 0, g.ny() - 1);
  const double dx = x1 - x0, dy = y1 - y0;
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double tdx = dx != 0 ? std::abs(1.0 / dx) : inf, tdy = dy != 0 ? std::abs(1.0 / dy) : inf;
  double tx_next = dx != 0 ? (dx > 0 ? (ix + 1 - x0) : (x0 - ix)) * tdx : inf;
  double ty_next = dy != 0 ? (dy > 0 ? (iy + 1 - y0) : (y0 - iy)) * tdy : inf;
  auto height = [&](double t) { return x.z() + t * (q.z() - x.z()); };
  double t = 0.0;
  for (int guard = 0; guard < g.nx() + g.ny() + 4; ++guard) {
    if (ix == tx && iy == ty) {
      // Over the target's own cell from the start, or entering it from above its top.
      return t == 0.0 ? x.z() > q.z() || (x.z() == q.z() && x.x() == q.x() && x.y() == q.y())
                      : height(t) > q.z();
    }
    const double t_out = std::min({tx_next, ty_next, 1.0});
    const double surface = terrain.At(ix, iy);
    if (std::min(height(t), height(t_out)) <= surface) return false;
    if (tx_next < ty_next) {
      ix += sx;
      t = tx_next;
      tx_next += tdx;
    } else {
      iy += sy;
      t = ty_next;
      ty_next += tdy;
    }
    if (ix < 0 || iy < 0 || ix >= g.nx() || iy >= g.ny()) return false;  // rounding at the edge
  }
  return false;
}

void VisibleCells(const HeightMap& terrain, const Vec3& x, double range_m, std::vector<int>* out) {
  out->clear();
  const Grid2D& g = terrain.grid();
  for (int iy = 0; iy < g.ny(); ++iy)
    for (int ix = 0; ix < g.nx(); ++ix)
      if (Visible(terrain, x, ix, iy, range_m)) out->push_back(g.Index(ix, iy));
}

double VisibilityCeiling(const HeightMap& terrain, double z_max, double d, double range_m, int stride) {
  const Grid2D& g = terrain.grid();
  std::vector<Vec3> views;
  for (int iy = stride / 2; iy < g.ny(); iy += stride)
    for (int ix = stride / 2; ix < g.nx(); ix += stride)
      if (terrain.At(ix, iy) + d <= z_max) views.emplace_back(g.CentreX(ix), g.CentreY(iy), z_max);
  int seen = 0;
  std::vector<std::pair<double, int>> order(views.size());
  for (int iy = 0; iy < g.ny(); ++iy) {
    for (int ix = 0; ix < g.nx(); ++ix) {
      const Vec2 c = g.Centre(ix, iy);
      for (std::size_t v = 0; v < views.size(); ++v) order[v] = {(views[v].head<2>() - c).squaredNorm(), static_cast<int>(v)};
      std::sort(order.begin(), order.end());
      for (const auto& [dist2, v] : order) {
        if (Visible(terrain, views[v], ix, iy, range_m)) {
          ++seen;
          break;
        }
      }
    }
  }
  return static_cast<double>(seen) / g.size();
}

}  // namespace vantage::core
