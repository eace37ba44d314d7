// One walk along a straight segment over a height map, for line of sight and for path checks
// alike (Renzaglia et al. 2012, Section III: the terrain is a surface z = f(x, y)).
//
// The walk visits the segment's breakpoints in order of t (0 at a, 1 at b): the start, every
// point where the segment's projection crosses a line of the model, and the end. Between two
// consecutive breakpoints the model's surface under the segment is constant (columns) or linear
// (triangles), and so is the segment's height: their difference, the clearance, is linear
// there and takes its least value at a breakpoint. A test of every visit is therefore exact
// with respect to the model (up to rounding), with no sampling.
//
// Columns (each cell a flat-topped box): the lines are the cell boundaries. The ground at a
// point is the highest of the cells whose closed squares hold it: one inside a cell, two on a
// boundary, four at a corner (within 1e-9 of a cell of one). So a segment through a corner
// must clear all four cells, and a target cell must be entered from above its top.
//
// Triangles (a surface through the cell centres, as the paper's z = f(x, y) for smooth relief):
// each square of four neighbouring centres is split along the diagonal from its lower-left to
// its upper-right centre, and the surface is linear on each triangle; in the half-cell border
// outside the centres' hull it takes the height of the nearest hull point (it stays continuous
// and piecewise linear). The lines are the rows and columns of centres and the diagonals. The
// ground at a point is the interpolated height; the cells reported are the vertices it is
// interpolated from: the two ends of the edge a breakpoint lies on, or the three of the
// triangle holding an end point (a path check demands that all of them have been seen; the
// edges of consecutive breakpoints together hold every vertex of the triangle between them).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "common/core/geometry.hpp"

// The walk's per-breakpoint steps are small lambdas that GCC does not always inline on its own.
#if defined(__GNUC__)
#define VANTAGE_INLINE __attribute__((always_inline))
#else
#define VANTAGE_INLINE
#endif

namespace vantage::core {

/// How heights are read between cell centres. Scenario key terrain.surface.
enum class SurfaceModel {
  kColumns,    ///< flat-topped cells: exact for the box terrains
  kTriangles,  ///< piecewise linear through the cell centres: for hills and surveyed relief
};

/// A breakpoint of the walk.
struct SegmentPoint {
  double t = 0.0;       ///< 0 at the start, 1 at the end
  double z = 0.0;       ///< the segment's height there
  double ground = 0.0;  ///< the model's surface height there
  bool end = false;     ///< the segment's end point (t = 1)
  int n = 0;            ///< cells whose heights make `ground`
  std::array<int, 4> cells{};
};

namespace segment_detail {

inline double Snap(double u) {
  const double r = std::round(u);
  return std::abs(u - r) < 1e-9 ? r : u;
}

// The cells of the closed squares holding (u, v), in cell-edge coordinates.
inline void ColumnCells(const Grid2D& g, double u, double v, SegmentPoint* p) {
  // The nearest integers (floor(x + 1/2) is inlined where std::round is a libm call; they
  // differ only at half-integers, which are never within 1e-9 of an integer).
  const double ru = std::floor(u + 0.5), rv = std::floor(v + 0.5);
  const bool on_u = std::abs(u - ru) < 1e-9, on_v = std::abs(v - rv) < 1e-9;
  const int u_lo = on_u ? static_cast<int>(ru) - 1 : static_cast<int>(std::floor(u));
  const int v_lo = on_v ? static_cast<int>(rv) - 1 : static_cast<int>(std::floor(v));
  p->n = 0;
  for (int iy = v_lo; iy <= v_lo + (on_v ? 1 : 0); ++iy)
    for (int ix = u_lo; ix <= u_lo + (on_u ? 1 : 0); ++ix)
      if (ix >= 0 && iy >= 0 && ix < g.nx() && iy < g.ny()) p->cells[p->n++] = g.Index(ix, iy);
}

// The triangle holding (u, v), in cell-centre coordinates, and the height there.
template <typename HeightOf>
double TriangleGround(const Grid2D& g, double u, double v, HeightOf& h, SegmentPoint* p) {
  const double cu = std::clamp(u, 0.0, static_cast<double>(g.nx() - 1));
  const double cv = std::clamp(v, 0.0, static_cast<double>(g.ny() - 1));
  const int i = g.nx() > 1 ? std::min(static_cast<int>(cu), g.nx() - 2) : 0;
  const int j = g.ny() > 1 ? std::min(static_cast<int>(cv), g.ny() - 2) : 0;
  const int i1 = std::min(i + 1, g.nx() - 1), j1 = std::min(j + 1, g.ny() - 1);
  const double fu = cu - i, fv = cv - j;
  const int k00 = g.Index(i, j), k11 = g.Index(i1, j1);
  const double z00 = h(k00), z11 = h(k11);
  p->n = 3;
  if (fu >= fv) {
    const int k10 = g.Index(i1, j);
    const double z10 = h(k10);
    p->cells = {k00, k10, k11, 0};
    return z00 + fu * (z10 - z00) + fv * (z11 - z10);
  }
  const int k01 = g.Index(i, j1);
  const double z01 = h(k01);
  p->cells = {k00, k01, k11, 0};
  return z00 + fv * (z01 - z00) + fu * (z11 - z01);
}

// Columns: the highest of the cells whose closed squares hold (u, v), edge coordinates.
template <typename HeightOf>
double ColumnGround(const Grid2D& g, double u, double v, HeightOf& h, SegmentPoint* p) {
  ColumnCells(g, u, v, p);
  double ground = -std::numeric_limits<double>::infinity();
  for (int c = 0; c < p->n; ++c) ground = std::max(ground, static_cast<double>(h(p->cells[c])));
  return ground;
}

// The crossings of one family of lines {s = k, k integer} by s(t) = s0 + t·ds, in order.
struct Family {
  double s0 = 0.0, s1 = 0.0, ds = 0.0, inv = 0.0;
  double k = 0.0;  ///< the next line
  double step = 0.0;
  double t = std::numeric_limits<double>::infinity();  ///< where it is crossed
  Family(double s0_, double s1_) : s0(s0_), s1(s1_), ds(s1_ - s0_) {
    if (ds == 0.0) return;
    // Forward: the first line past s0; backward: the line at or below s0 (crossed at t = 0
    // when s0 is on it, leaving the cell above it).
    k = ds > 0 ? std::floor(s0) + 1 : std::floor(s0);
    step = ds > 0 ? 1.0 : -1.0;
    inv = 1.0 / ds;
    Set();
  }
  void Next() {
    k += step;
    Set();
  }
  // The end's own line is crossed at t = 1 exactly (an end on a line: the end's visit).
  void Set() { t = k == s1 ? 1.0 : (k - s0) * inv; }
};

}  // namespace segment_detail

/// Walks the segment a → b (both inside the grid's extent) over the model, calling
/// fn(const SegmentPoint&) at every breakpoint in order of t, the end last; `h(cell)` gives a
/// cell's height. False as soon as fn returns false, or when an end lies outside the grid.
template <typename HeightOf, typename Fn>
bool WalkSegment(const Grid2D& g, SurfaceModel model, const Vec3& a, const Vec3& b, HeightOf&& h,
                 Fn&& fn) {
  using namespace segment_detail;
  if (!(g.x().Contains(a.x()) && g.y().Contains(a.y()) && g.x().Contains(b.x()) &&
        g.y().Contains(b.y()))) {
    return false;
  }
  const double off = model == SurfaceModel::kTriangles ? 0.5 : 0.0;  // centre coordinates
  const double u0 = Snap((a.x() - g.x().lo) / g.cell_x() - off),
               v0 = Snap((a.y() - g.y().lo) / g.cell_y() - off);
  const double u1 = Snap((b.x() - g.x().lo) / g.cell_x() - off),
               v1 = Snap((b.y() - g.y().lo) / g.cell_y() - off);
  SegmentPoint p;
  const int nx = g.nx(), ny = g.ny();
  auto emit = [&](double t, bool end) VANTAGE_INLINE -> bool {
    p.t = t;
    p.end = end;
    p.z = end ? b.z() : a.z() + t * (b.z() - a.z());
    return fn(static_cast<const SegmentPoint&>(p));
  };
  // Any point: the generic rules.
  auto visit = [&](double t, double u, double v, bool end) {
    p.ground = model == SurfaceModel::kTriangles ? TriangleGround(g, u, v, h, &p)
                                                 : ColumnGround(g, u, v, h, &p);
    return emit(t, end);
  };
  // A point on a line between two cells (columns) or on an edge between two vertices
  // (triangles), c0 and c1, at fraction f from c0: the fast path of the walk.
  auto two = [&](double t, int c0, int c1, double f) VANTAGE_INLINE {
    p.n = 2;
    p.cells[0] = c0;
    p.cells[1] = c1;
    const double z0 = h(c0), z1 = h(c1);
    p.ground = model == SurfaceModel::kTriangles ? z0 + f * (z1 - z0) : std::max(z0, z1);
    return emit(t, false);
  };
  if (!visit(0.0, u0, v0, false)) return false;
  Family fu(u0, u1), fv(v0, v1);
  // The cell (columns) or square of centres (triangles) the walk is in: floor of u and v,
  // kept up at each crossing (a tie of two families leaves one of them a crossing behind;
  // the fast paths below stay exact on a tie, see `two`).
  int iu = static_cast<int>(std::floor(u0)), iv = static_cast<int>(std::floor(v0));
  auto cross_u = [&]() VANTAGE_INLINE {
    iu = static_cast<int>(fu.k) - (fu.step < 0 ? 1 : 0);
    fu.Next();
  };
  auto cross_v = [&]() VANTAGE_INLINE {
    iv = static_cast<int>(fv.k) - (fv.step < 0 ? 1 : 0);
    fv.Next();
  };
  if (model == SurfaceModel::kColumns) {
    // Between two cells of a row (a u-line) or of a column (a v-line); at a corner (the other
    // family's crossing within 1e-9 cell) or on a line, the generic rule.
    const bool along_u = fu.ds == 0.0 && u0 == std::floor(u0),
               along_v = fv.ds == 0.0 && v0 == std::floor(v0);
    while (true) {
      const double t = std::min(fu.t, fv.t);
      if (!(t < 1.0)) break;
      if (fu.t <= fv.t) {
        const int k = static_cast<int>(fu.k);
        const bool corner = along_v || std::abs(fv.t - t) * std::abs(fv.ds) < 1e-9;
        const bool ok = !corner && k >= 1 && k < nx && iv >= 0 && iv < ny;
        if (!(ok ? two(t, g.Index(k - 1, iv), g.Index(k, iv), 0.0)
                 : visit(t, fu.k, v0 + t * fv.ds, false))) {
          return false;
        }
        cross_u();
      } else {
        const int k = static_cast<int>(fv.k);
        const bool corner = along_u || std::abs(fu.t - t) * std::abs(fu.ds) < 1e-9;
        const bool ok = !corner && k >= 1 && k < ny && iu >= 0 && iu < nx;
        if (!(ok ? two(t, g.Index(iu, k - 1), g.Index(iu, k), 0.0)
                 : visit(t, u0 + t * fu.ds, fv.k, false))) {
          return false;
        }
        cross_v();
      }
    }
  } else {
    // On an edge of the triangulation: interpolated between its two vertices, where the point
    // is inside the centres' hull (outside it, the clamped surface by the generic rule). On a
    // tie the index of the other family may be one behind; the fraction is then 0 or 1 (to
    // rounding), which gives the vertex's own height all the same.
    Family fw(u0 - v0, u1 - v1);  // the diagonals u − v = k
    while (true) {
      const double t = std::min({fu.t, fv.t, fw.t});
      if (!(t < 1.0)) break;
      if (t == fu.t) {
        const double v = v0 + t * fv.ds;
        const int k = static_cast<int>(fu.k), j = std::min(iv, ny - 2);
        const bool ok = v >= 0 && v <= ny - 1 && j >= 0 && k >= 0 && k < nx;
        if (!(ok ? two(t, g.Index(k, j), g.Index(k, j + 1), std::clamp(v - j, 0.0, 1.0))
                 : visit(t, fu.k, v, false))) {
          return false;
        }
        cross_u();
      } else if (t == fv.t) {
        const double u = u0 + t * fu.ds;
        const int k = static_cast<int>(fv.k), i = std::min(iu, nx - 2);
        const bool ok = u >= 0 && u <= nx - 1 && i >= 0 && k >= 0 && k < ny;
        if (!(ok ? two(t, g.Index(i, k), g.Index(i + 1, k), std::clamp(u - i, 0.0, 1.0))
                 : visit(t, u, fv.k, false))) {
          return false;
        }
        cross_v();
      } else {
        const double u = u0 + t * fu.ds, v = u - fw.k;
        const int i = std::min(iu, nx - 2), j = i - static_cast<int>(fw.k);
        const bool ok =
            u >= 0 && u <= nx - 1 && v >= 0 && v <= ny - 1 && i >= 0 && j >= 0 && j + 1 < ny;
        if (!(ok ? two(t, g.Index(i, j), g.Index(i + 1, j + 1), std::clamp(u - i, 0.0, 1.0))
                 : visit(t, u, v, false))) {
          return false;
        }
        fw.Next();
      }
    }
  }
  return visit(1.0, u1, v1, true);
}

}  // namespace vantage::core
