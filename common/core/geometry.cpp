#include "common/core/geometry.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace vantage::core {

int WholeCells(double extent, double cell, const char* what) {
  if (!(cell > 0.0) || !std::isfinite(cell)) {
    std::ostringstream os;
    os << what << ": cell size " << cell << " must be positive and finite";
    throw std::invalid_argument(os.str());
  }
  if (!(extent > 0.0) || !std::isfinite(extent)) {
    std::ostringstream os;
    os << what << ": extent " << extent << " must be positive and finite";
    throw std::invalid_argument(os.str());
  }
  const double n = std::round(extent / cell);
  if (n < 1.0 || std::abs(n * cell - extent) > 1e-9 * extent || n > 1e8) {
    std::ostringstream os;
    os << what << ": extent " << extent << " is not a whole number of cells of " << cell;
    throw std::invalid_argument(os.str());
  }
  return static_cast<int>(n);
}

Grid2D::Grid2D(Interval x, Interval y, double cell_x_m, double cell_y_m)
    : x_(x),
      y_(y),
      cell_x_(cell_x_m),
      cell_y_(cell_y_m),
      nx_(WholeCells(x.length(), cell_x_m, "grid x")),
      ny_(WholeCells(y.length(), cell_y_m, "grid y")) {}

int Grid2D::ColumnOf(double x) const {
  if (!(x >= x_.lo && x <= x_.hi)) return -1;
  const int ix = static_cast<int>(std::floor((x - x_.lo) / cell_x_));
  return ix >= nx_ ? nx_ - 1 : ix;
}

int Grid2D::RowOf(double y) const {
  if (!(y >= y_.lo && y <= y_.hi)) return -1;
  const int iy = static_cast<int>(std::floor((y - y_.lo) / cell_y_));
  return iy >= ny_ ? ny_ - 1 : iy;
}

CellWindow Grid2D::WindowAround(const Vec2& centre, double radius) const {
  // Centre of column ix is within radius of centre.x() iff
  // ix ∈ [(cx - r - x.lo)/cell - ½, (cx + r - x.lo)/cell - ½]; one cell of slack each side
  // keeps the window conservative against rounding. Bounds are clamped as doubles so a far
  // or huge centre cannot overflow the integer conversion.
  auto lo_bound = [](double g, int n) {
    const double v = std::floor(g) - 1.0;
    return v <= 0.0 ? 0 : (v >= n ? n : static_cast<int>(v));
  };
  auto hi_bound = [](double g, int n) {
    const double v = std::floor(g) + 2.0;
    return v <= 0.0 ? 0 : (v >= n ? n : static_cast<int>(v));
  };
  CellWindow w;
  const double gx0 = (centre.x() - radius - x_.lo) / cell_x_ - 0.5;
  const double gx1 = (centre.x() + radius - x_.lo) / cell_x_ - 0.5;
  const double gy0 = (centre.y() - radius - y_.lo) / cell_y_ - 0.5;
  const double gy1 = (centre.y() + radius - y_.lo) / cell_y_ - 0.5;
  if (!std::isfinite(gx0) || !std::isfinite(gx1) || !std::isfinite(gy0) || !std::isfinite(gy1)) {
    return w;
  }
  w.ix0 = lo_bound(gx0, nx_);
  w.ix1 = hi_bound(gx1, nx_);
  w.iy0 = lo_bound(gy0, ny_);
  w.iy1 = hi_bound(gy1, ny_);
  return w;
}

}  // namespace vantage::core
