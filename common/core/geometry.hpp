// Small geometric value types shared by the core: intervals, 2-D regular grids
// and rectangular windows of grid cells.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace vantage::core {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

/// A closed interval [lo, hi].
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  double length() const { return hi - lo; }
  bool Contains(double v) const { return v >= lo && v <= hi; }
};

/// A half-open rectangle of grid cells: columns [ix0, ix1), rows [iy0, iy1).
struct CellWindow {
  int ix0 = 0;
  int iy0 = 0;
  int ix1 = 0;
  int iy1 = 0;
  int width() const { return ix1 > ix0 ? ix1 - ix0 : 0; }
  int height() const { return iy1 > iy0 ? iy1 - iy0 : 0; }
  bool empty() const { return width() == 0 || height() == 0; }
  bool Contains(int ix, int iy) const { return ix >= ix0 && ix < ix1 && iy >= iy0 && iy < iy1; }
  /// True when every cell of `inner` lies in this window.
  bool Covers(const CellWindow& inner) const {
    return inner.empty() ||
           (inner.ix0 >= ix0 && inner.ix1 <= ix1 && inner.iy0 >= iy0 && inner.iy1 <= iy1);
  }
};

/// A regular grid of nx × ny equal cells over [x.lo, x.hi] × [y.lo, y.hi] — the drone-field
/// grid 𝒳 of Section V-A (cells 𝒜_k, centres χ_k). Cell k = iy·nx + ix has its centre at
/// (x.lo + (ix + ½)·cell_x, y.lo + (iy + ½)·cell_y).
class Grid2D {
 public:
  /// Throws std::invalid_argument when an extent is not a positive whole number of cells
  /// (to 1e-9 relative): the paper assumes every cell has the same area.
  Grid2D(Interval x, Interval y, double cell_x_m, double cell_y_m);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int size() const { return nx_ * ny_; }
  double cell_x() const { return cell_x_; }
  double cell_y() const { return cell_y_; }
  double cell_area() const { return cell_x_ * cell_y_; }
  Interval x() const { return x_; }
  Interval y() const { return y_; }
  int Index(int ix, int iy) const { return iy * nx_ + ix; }
  double CentreX(int ix) const { return x_.lo + (ix + 0.5) * cell_x_; }
  double CentreY(int iy) const { return y_.lo + (iy + 0.5) * cell_y_; }
  Vec2 Centre(int ix, int iy) const { return {CentreX(ix), CentreY(iy)}; }
  /// Column / row whose cell contains the coordinate (the upper edge belongs to the last cell);
  /// -1 when outside the grid.
  int ColumnOf(double x) const;
  int RowOf(double y) const;
  /// The smallest window holding every cell whose centre may lie within `radius` of `centre`
  /// (clipped to the grid; possibly empty).
  CellWindow WindowAround(const Vec2& centre, double radius) const;
  /// The window of the whole grid.
  CellWindow All() const { return {0, 0, nx_, ny_}; }

 private:
  Interval x_;
  Interval y_;
  double cell_x_;
  double cell_y_;
  int nx_;
  int ny_;
};

/// Number of cells of size `cell` in `extent`, or throws std::invalid_argument naming `what`
/// when the extent is not a positive whole multiple of the cell (to 1e-9 relative).
int WholeCells(double extent, double cell, const char* what);

}  // namespace vantage::core
