#include "common/core/visibility.hpp"

#include <algorithm>
#include <cmath>

namespace vantage::core {

bool Visible(const HeightMap& terrain, const Vec3& x, int tx, int ty, double range_m) {
  const Grid2D& g = terrain.grid();
  const Vec3 q(g.CentreX(tx), g.CentreY(ty), terrain.At(tx, ty));
  if ((q - x).squaredNorm() > range_m * range_m) return false;
  const std::vector<double>& z = terrain.heights();
  return WalkSegment(
      g, terrain.model(), x, q, [&](int k) { return z[k]; },
      [](const SegmentPoint& p) { return p.end || p.z > p.ground; });
}

void VisibleCells(const HeightMap& terrain, const Vec3& x, double range_m, std::vector<int>* out,
                  VisibilityMethod method) {
  out->clear();
  const Grid2D& g = terrain.grid();
  if (method == VisibilityMethod::kSweep) {
    thread_local std::vector<std::uint8_t> flags;
    SweepVisible(terrain, x, &flags);
    const double r2 = range_m * range_m;
    for (int iy = 0; iy < g.ny(); ++iy)
      for (int ix = 0; ix < g.nx(); ++ix) {
        const int k = g.Index(ix, iy);
        if (!flags[k]) continue;
        if (std::isfinite(range_m) &&
            (Vec3(g.CentreX(ix), g.CentreY(iy), terrain.AtIndex(k)) - x).squaredNorm() > r2) {
          continue;
        }
        out->push_back(k);
      }
    return;
  }
  for (int iy = 0; iy < g.ny(); ++iy)
    for (int ix = 0; ix < g.nx(); ++ix)
      if (Visible(terrain, x, ix, iy, range_m)) out->push_back(g.Index(ix, iy));
}

namespace {

constexpr double kNoHorizon = -std::numeric_limits<double>::infinity();
thread_local long g_sweep_exact = 0;

// The steepest slope (ground − x.z) / distance over the breakpoints of the exact walk from
// `from` to the centre q (its end excluded); `s_from` is the horizontal distance from x to
// `from`, which lies on the segment from x to q.
double HorizonAlong(const HeightMap& t, const Vec3& x, const Vec3& from, double s_from,
                    const Vec3& q, double s_q) {
  const std::vector<double>& z = t.heights();
  double h = kNoHorizon;
  WalkSegment(
      t.grid(), t.model(), from, q, [&](int k) { return z[k]; },
      [&](const SegmentPoint& p) {
        if (p.end) return true;
        const double s = s_from + p.t * (s_q - s_from);
        if (s > 0) {
          h = std::max(h, (p.ground - x.z()) / s);
        } else if (p.ground >= x.z()) {
          h = std::numeric_limits<double>::infinity();  // under the robot
        }
        return true;
      });
  return h;
}

// The model's ground at a point in centre coordinates (centre (i, j) at (i, j)), by the walk's
// own rules (segment.hpp): interpolated on the triangles, the highest closed cell for columns.
struct Ground {
  const Grid2D& g;
  const double* z;
  SurfaceModel model;

  double operator()(double u, double v) const {
    SegmentPoint p;
    auto h = [this](int k) { return z[k]; };
    return model == SurfaceModel::kTriangles
               ? segment_detail::TriangleGround(g, u, v, h, &p)
               : segment_detail::ColumnGround(g, u + 0.5, v + 0.5, h, &p);  // edge coordinates
  }
};

// The steepest slope over the breakpoints of the segment from P = (up, vp) to Q = (uq, vq)
// (centre coordinates, Q excluded, P included), both on the segment from the robot at
// (ur, vr, zr): the crossings of the model's lines — rows and columns of centres and the
// diagonals for triangles, cell boundaries for columns — found family by family (the max
// needs no order). Distances in metres: s = s_p + t·(s_q − s_p).
double LocalHorizon(const Ground& ground, double zr, double up, double vp, double s_p, double uq,
                    double vq, double s_q) {
  double h =
      s_p > 0 ? (ground(up, vp) - zr) / s_p : (ground(up, vp) >= zr ? -kNoHorizon : kNoHorizon);
  const double du = uq - up, dv = vq - vp;
  auto family = [&](double c0, double c1, double off, auto&& at) {
    const double dc = c1 - c0;
    if (dc == 0.0) return;
    // Lines c = k + off strictly between c0 and c1.
    const double lo = std::min(c0, c1) - off, hi = std::max(c0, c1) - off;
    for (double k = std::floor(lo) + 1; k < hi; k += 1.0) {
      const double t = (k + off - c0) / dc;
      if (!(t > 0.0 && t < 1.0)) continue;
      const double s = s_p + t * (s_q - s_p);
      h = std::max(h, (at(t) - zr) / s);
    }
  };
  auto on_segment = [&](double t) { return ground(up + t * du, vp + t * dv); };
  const double off = ground.model == SurfaceModel::kTriangles ? 0.0 : 0.5;
  family(up, uq, off, on_segment);
  family(vp, vq, off, on_segment);
  if (ground.model == SurfaceModel::kTriangles) family(up - vp, uq - vq, 0.0, on_segment);
  return h;
}

// What the triangle strips of one sweep share: reciprocals of the distances, in minor
// coordinates and along the diagonals, from the robot's own line, so that a breakpoint's
// fraction along its segment and its distance need a product, not a division.
struct StripTables {
  const double* z;
  std::ptrdiff_t sa, sb;  ///< index steps along major and minor
  int n_minor;
  int diag_sign;  ///< the sign of u − v in (major − minor)
  double br, wr;  ///< the robot's minor coordinate and its diagonal coordinate d·(major − minor)
  const double* inv_minor;  ///< 1/(k − br) for minor line k
  const double* inv_half;  ///< 1/(k + 1/2 − br) for the cell boundary after minor line k (columns)
  const double* inv_diag;  ///< 1/(c − wr) for diagonal c, at c + diag_offset
  int diag_offset;
};

// LocalHorizon for triangles in the sweep's own coordinates, over the strip between line
// a − sign and the centre Q = (a, b): from P, where the robot's segment to Q crosses line
// a − sign at minor pb (inside the hull; included), to Q (excluded). Every breakpoint between
// them lies on a line of centres or a diagonal, where the triangles are linear between the two
// centres that end that edge, so the ground there is one interpolation: P on line a − sign; a
// crossing of minor line k between (a − sign, k) and (a, k); a crossing of a diagonal between
// the centres at its two ends in the strip. A breakpoint at fraction φ of the segment from the
// robot (m lines long, Q at distance s_q) is φ·s_q away; P is at φ = (m − 1)/m. The same
// breakpoints and grounds as LocalHorizon and the exact walk, without their point location.
double TriangleStripHorizon(const StripTables& st, int a, int sign, int b, double pb, double m,
                            double inv_sq, double zr, double inv_sp) {
  const int ap = a - sign;
  auto Z = [&](int ma, int mb) { return st.z[ma * st.sa + mb * st.sb]; };
  const int b0 = std::min(static_cast<int>(pb), st.n_minor - 2);  // pb >= 0
  const double fp = pb - b0;
  double h = (Z(ap, b0) + fp * (Z(ap, b0 + 1) - Z(ap, b0)) - zr) * inv_sp;
  // Minor lines k strictly between pb and b: φ = (k − br)/(b − br).
  const double dbr = b - st.br;
  if (b != pb && dbr != 0.0) {
    const double phi_k = st.inv_minor[b], s_k = inv_sq * dbr;
    const int k0 = b > pb ? static_cast<int>(pb) + 1 : b + 1;
    const int k1 = b > pb ? b : static_cast<int>(std::ceil(pb));
    for (int k = k0; k < k1; ++k) {
      const double t = (k - st.br) * phi_k * m - (m - 1.0);
      if (!(t > 0.0 && t < 1.0)) continue;
      h = std::max(h, (Z(ap, k) + t * (Z(a, k) - Z(ap, k)) - zr) * s_k * st.inv_minor[k]);
    }
  }
  // Diagonals u − v = c: w = d·(major − minor) runs from wr at the robot to wq at Q.
  const int wq = st.diag_sign * (a - b);
  const double wp = st.diag_sign * (ap - pb), dwr = wq - st.wr;
  if (wq != wp && dwr != 0.0) {
    const double phi_c = st.inv_diag[wq + st.diag_offset], s_c = inv_sq * dwr;
    const int lo_major = std::min(a, ap);
    const int c0 = wq > wp ? static_cast<int>(std::floor(wp)) + 1 : wq + 1;
    const int c1 = wq > wp ? wq : static_cast<int>(std::ceil(wp));
    for (int c = c0; c < c1; ++c) {
      const double t = (c - st.wr) * phi_c * m - (m - 1.0);
      if (!(t > 0.0 && t < 1.0)) continue;
      // The point: major = ap + sign·t, in [lo_major, lo_major + 1]; along the diagonal the
      // minor coordinate moves with the major one, so its edge runs from (lo_major,
      // lo_major − c·d) to (lo_major + 1, lo_major + 1 − c·d), d = diag_sign.
      const double f = ap + sign * t - lo_major;
      const int mb0 = lo_major - c * st.diag_sign;
      h = std::max(h, (Z(lo_major, mb0) + f * (Z(lo_major + 1, mb0 + 1) - Z(lo_major, mb0)) - zr) *
                          s_c * st.inv_diag[c + st.diag_offset]);
    }
  }
  return h;
}

// The same strip on columns: every breakpoint is on a cell boundary, where the ground is the
// highest of the cells whose closed squares hold the point (segment.hpp's ColumnCells, with its
// 1e-9 tolerance for "on a boundary"): P, in the middle of the cells of line a − sign; the
// boundary between lines a − sign and a, at t = 1/2; and each boundary k + 1/2 of minor cells
// strictly between pb and b, in cell a − sign before t = 1/2 and in cell a after it (both at a
// corner). P is at φ = (m − 1)/m of the segment, the major boundary at (m − 1/2)/m.
double ColumnStripHorizon(const StripTables& st, int a, int sign, int b, double pb, double m,
                          double inv_sq, double zr, double inv_sp, double inv_smid) {
  const int ap = a - sign;
  auto Z = [&](int ma, int mb) { return st.z[ma * st.sa + mb * st.sb]; };
  // The highest cell of major cell `ma` (and `ma2`) over the minor cells holding minor coordinate
  // w.
  auto high = [&](int ma, int ma2, double w) {
    const double e = w + 0.5, re = std::floor(e + 0.5);  // (floor is inlined; round is a libm call)
    int lo, hi;
    if (std::abs(e - re) < 1e-9) {
      lo = static_cast<int>(re) - 1;
      hi = static_cast<int>(re);
    } else {
      lo = hi = static_cast<int>(std::floor(e));
    }
    lo = std::max(lo, 0);
    hi = std::min(hi, st.n_minor - 1);
    double g = -std::numeric_limits<double>::infinity();
    for (int k = lo; k <= hi; ++k) g = std::max({g, Z(ma, k), Z(ma2, k)});
    return g;
  };
  double h = (high(ap, ap, pb) - zr) * inv_sp;
  h = std::max(h, (high(ap, a, pb + 0.5 * (b - pb)) - zr) * inv_smid);
  const double dbr = b - st.br;
  if (b != pb && dbr != 0.0) {
    const double phi_k = st.inv_minor[b], s_k = inv_sq * dbr;
    // Boundaries k + 1/2 strictly between pb and b.
    const int k0 = b > pb ? static_cast<int>(std::floor(pb + 0.5)) : b;
    const int k1 = b > pb ? b - 1 : static_cast<int>(std::ceil(pb - 0.5)) - 1;
    for (int k = k0; k <= k1; ++k) {
      const double w = k + 0.5;
      if (!((b > pb) ? (w > pb && w < b) : (w < pb && w > b))) continue;
      const double t = (w - st.br) * phi_k * m - (m - 1.0);
      if (!(t > 0.0 && t < 1.0)) continue;
      const bool corner = std::abs(t - 0.5) < 1e-9;
      const int ma = t < 0.5 && !corner ? ap : a, ma2 = corner ? ap : ma;
      h = std::max(h, (std::max({Z(ma, k), Z(ma, k + 1), Z(ma2, k), Z(ma2, k + 1)}) - zr) * s_k *
                          st.inv_half[k]);
    }
  }
  return h;
}

}  // namespace

long SweepExactCount() { return g_sweep_exact; }

// The sweep is compiled three times on x86-64 Linux and the loader picks the best the CPU has
// (GCC's function multiversioning, an ifunc): for AVX2, for SSE4.1 and for the x86-64 baseline.
// Its critical path is floor(): one roundsd with SSE4.1, a long sequence without it. Every
// call it makes is inlined into each copy (flatten), so the walks in doubt get the same
// instructions. No copy uses FMA, so that every copy computes the same numbers to the bit (a
// fused multiply-add rounds once where the source rounds twice); SweepVisibleBaseline is the
// baseline copy, for the test that the copy the CPU runs decides the same. Measured in
// docs/speed.md.
#if defined(__GNUC__) && defined(__x86_64__) && defined(__linux__)
#define VANTAGE_SWEEP_CLONES __attribute__((target_clones("avx2", "sse4.1", "default"), flatten))
#elif defined(__GNUC__)
#define VANTAGE_SWEEP_CLONES __attribute__((flatten))
#else
#define VANTAGE_SWEEP_CLONES
#endif

namespace {

void Sweep(const HeightMap& t, const Vec3& x, std::vector<std::uint8_t>* visible) {
  const Grid2D& g = t.grid();
  const int nx = g.nx(), ny = g.ny();
  visible->assign(static_cast<std::size_t>(g.size()), 0);
  if (!g.x().Contains(x.x()) || !g.y().Contains(x.y())) return;
  if (!(x.z() > t.SurfaceAt(x.x(), x.y()))) return;  // at or under the surface: sees nothing
  const Ground ground{g, t.heights().data(), t.model()};
  const double* z = t.heights().data();
  const bool fast_triangles = t.model() == SurfaceModel::kTriangles && nx > 1 && ny > 1;
  const bool fast_columns = t.model() == SurfaceModel::kColumns;
  const double cx = g.cell_x(), cy = g.cell_y(), zr = x.z();
  // Centre coordinates: centre (i, j) at (i, j).
  const double ur = (x.x() - g.x().lo) / cx - 0.5, vr = (x.y() - g.y().lo) / cy - 0.5;
  // Horizontal distance from the robot (sqrt of the squares: std::hypot's care for overflow
  // costs more than the rest of a cell here, and distances within a terrain cannot overflow).
  auto dist = [&](double u, double v) {
    const double du = (u - ur) * cx, dv = (v - vr) * cy;
    return std::sqrt(du * du + dv * dv);
  };
  auto exact = [&](int i, int j) {
    const Vec3 q(g.CentreX(i), g.CentreY(j), t.At(i, j));
    return HorizonAlong(t, x, x, 0.0, q, dist(i, j));
  };
  // The robot right above a centre: the sweeps below do not reach it.
  const int ri = static_cast<int>(std::lround(ur)), rj = static_cast<int>(std::lround(vr));
  if (ri >= 0 && rj >= 0 && ri < nx && rj < ny && std::abs(ri - ur) < 1e-12 &&
      std::abs(rj - vr) < 1e-12) {
    (*visible)[g.Index(ri, rj)] = zr > t.At(ri, rj);
  }
  thread_local std::vector<double> horizon;  // per sweep: every centre's horizon so far
  thread_local std::vector<int> line_lo, line_hi;
  thread_local std::vector<double> inv_minor, inv_half, inv_diag;
  for (int axis = 0; axis < 2; ++axis) {
    // Major: the coordinate the lines are spaced along (u for axis 0, v for axis 1).
    const int n_major = axis == 0 ? nx : ny, n_minor = axis == 0 ? ny : nx;
    const double ar = axis == 0 ? ur : vr, br = axis == 0 ? vr : ur;
    auto uv = [&](double a, double b) { return axis == 0 ? std::pair{a, b} : std::pair{b, a}; };
    // Index of centre (major a, minor b), and the sign of the diagonals u − v in (a, b).
    const std::ptrdiff_t sa = axis == 0 ? 1 : nx, sb = axis == 0 ? nx : 1;
    const int diag_sign = axis == 0 ? 1 : -1;
    for (const int sign : {1, -1}) {
      // Not cleared between sweeps: a line's horizons are written before the next line reads
      // them, and reads stay inside [line_lo, line_hi] of a line written in this sweep.
      horizon.resize(static_cast<std::size_t>(g.size()));
      // The strips' tables: minor lines for both models, the diagonals for triangles, the cell
      // boundaries for columns.
      inv_minor.resize(static_cast<std::size_t>(n_minor));
      for (int k = 0; k < n_minor; ++k) inv_minor[k] = 1.0 / (k - br);
      const int diag_offset = n_minor + 1;
      const double wr = diag_sign * (ar - br);
      if (fast_triangles) {
        inv_diag.resize(static_cast<std::size_t>(n_major + n_minor + 3));
        for (int c = -diag_offset; c <= n_major + 1; ++c)
          inv_diag[c + diag_offset] = 1.0 / (c - wr);
      }
      if (fast_columns) {
        inv_half.resize(static_cast<std::size_t>(n_minor));
        for (int k = 0; k < n_minor; ++k) inv_half[k] = 1.0 / (k + 0.5 - br);
      }
      const StripTables st{z,
                           sa,
                           sb,
                           n_minor,
                           diag_sign,
                           br,
                           wr,
                           inv_minor.data(),
                           inv_half.data(),
                           inv_diag.data(),
                           diag_offset};
      line_lo.assign(static_cast<std::size_t>(n_major), 0);
      line_hi.assign(static_cast<std::size_t>(n_major), -1);
      auto H = [&](int a, int b) { return horizon[static_cast<std::size_t>(a) * n_minor + b]; };
      // The horizon at the point of line `a` at minor coordinate pb, interpolated, and the two
      // horizons it lies between.
      auto at_line = [&](int a, double pb, double* lo, double* hi) {
        const int b0 = std::clamp(static_cast<int>(std::floor(pb)), line_lo[a], line_hi[a]);
        const int b1 = std::min(b0 + 1, line_hi[a]);
        const double f = std::clamp(pb - b0, 0.0, 1.0);
        const double h0 = H(a, b0), h1 = H(a, b1);
        *lo = std::min(h0, h1);
        *hi = std::max(h0, h1);
        return b1 == b0 ? h0 : h0 + f * (h1 - h0);
      };
      const int a0 =
          sign > 0 ? static_cast<int>(std::floor(ar)) + 1 : static_cast<int>(std::ceil(ar)) - 1;
      for (int a = a0; a >= 0 && a < n_major; a += sign) {
        const double m = std::abs(a - ar);                              // > 0
        const double ratio = (m - 1.0) / m, m_over_m1 = m / (m - 1.0);  // P at (m − 1)/m of the way
        const double m_over_mhalf = m / (m - 0.5);  // the boundary before line a
        // The line's own octant, |b − br| ≤ m, and the centres just beyond it that the next
        // line's octant interpolates between: that octant's segments cross this line at minor
        // pb = br + (b − br)·m/(m + 1), within m of br, between the centres floor(pb) and
        // floor(pb) + 1, both in [floor(br − m), ceil(br + m)] (and the doubt walks' lines lie
        // nearer still). A wider rim decides the same on the 144-robot check and costs 7 %.
        const int lo = std::max(0, static_cast<int>(std::floor(br - m)));
        const int hi = std::min(n_minor - 1, static_cast<int>(std::ceil(br + m)));
        line_lo[a] = lo;
        line_hi[a] = hi;
        for (int b = lo; b <= hi; ++b) {
          const auto [qu, qv] = uv(a, b);
          const int i = static_cast<int>(qu), j = static_cast<int>(qv);
          const double zq = t.At(i, j);
          const double s_q = dist(qu, qv);
          const double inv_sq = 1.0 / s_q;
          const double slope = (zq - zr) * inv_sq;
          double h;
          if (m < 3.0) {
            h = exact(i, j);
          } else {
            // The segment crosses the previous line at minor pb: the horizon there
            // (interpolated), then the exact breakpoints of the one line-spacing to the centre.
            const double pb = br + (b - br) * ratio;
            double h_lo, h_hi;
            const double hp = at_line(a - sign, pb, &h_lo, &h_hi);
            // The fast strips need the whole segment inside the hull of the centres.
            const bool inside = br >= 0.0 && br <= n_minor - 1;
            double local;
            if (fast_triangles && inside) {  // the strip from the previous line to the centre
              local = TriangleStripHorizon(st, a, sign, b, pb, m, inv_sq, zr, inv_sq * m_over_m1);
            } else if (fast_columns && inside) {
              local = ColumnStripHorizon(st, a, sign, b, pb, m, inv_sq, zr, inv_sq * m_over_m1,
                                         inv_sq * m_over_mhalf);
            } else {
              const auto [pu, pv] = uv(a - sign, pb);
              local = LocalHorizon(ground, zr, pu, pv, s_q * (m - 1.0) / m, qu, qv, s_q);
            }
            h = std::max(hp, local);
            // In doubt — the slope between the two horizons, so that the interpolation decides —
            // go back 2, 4, 8, … lines, walking the longer stretch exactly, until it is decided
            // or the walk starts at the robot.
            auto doubt = [&] {
              return slope > std::max(local, h_lo) && slope <= std::max(local, h_hi);
            };
            for (int back = 2; doubt(); back *= 2) {
              ++g_sweep_exact;
              if (m - back < 3.0) {
                h = exact(i, j);
                break;
              }
              const int pa = a - sign * back;
              const double pbd = br + (b - br) * (m - back) / m;
              const double hpd = at_line(pa, pbd, &h_lo, &h_hi);
              // The exact walk (its incremental crossings cost less per line than strips do).
              const auto [fu, fv] = uv(pa, pbd);  // where the walk starts, kept inside the grid
              const Vec3 from(std::clamp(g.x().lo + (fu + 0.5) * cx, g.x().lo, g.x().hi),
                              std::clamp(g.y().lo + (fv + 0.5) * cy, g.y().lo, g.y().hi), 0.0);
              local =
                  HorizonAlong(t, x, from, dist(fu, fv), Vec3(g.CentreX(i), g.CentreY(j), zq), s_q);
              h = std::max(hpd, local);
            }
          }
          horizon[static_cast<std::size_t>(a) * n_minor + b] = h;
          // Own octant: |d_major| ≥ |d_minor| for the u sweeps, > for the v sweeps.
          const double d_minor = std::abs(b - br);
          if (axis == 0 ? m >= d_minor : m > d_minor) (*visible)[g.Index(i, j)] = slope > h;
        }
      }
    }
  }
}

}  // namespace

VANTAGE_SWEEP_CLONES void SweepVisible(const HeightMap& t, const Vec3& x,
                                       std::vector<std::uint8_t>* visible) {
  Sweep(t, x, visible);
}

#if defined(__GNUC__)
__attribute__((flatten))
#endif
void SweepVisibleBaseline(const HeightMap& t, const Vec3& x, std::vector<std::uint8_t>* visible) {
  Sweep(t, x, visible);
}

double VisibilityCeiling(const HeightMap& terrain, double z_max, double d, double range_m,
                         int stride, double agl_max) {
  const Grid2D& g = terrain.grid();
  // Viewpoints: every stride-th centre (from stride / 2) where a robot may be, at the band's
  // top there (z_max, or agl_max above the ground when that is lower).
  auto top = [&](double h) { return std::min(z_max, h + agl_max); };
  const int vx = (g.nx() - stride / 2 + stride - 1) / stride,
            vy = (g.ny() - stride / 2 + stride - 1) / stride;
  auto view_ok = [&](int a, int b) {
    if (a < 0 || b < 0 || a >= vx || b >= vy) return false;
    const double h = terrain.At(stride / 2 + a * stride, stride / 2 + b * stride);
    return h + d <= top(h);
  };
  int seen = 0;
  for (int iy = 0; iy < g.ny(); ++iy) {
    for (int ix = 0; ix < g.nx(); ++ix) {
      const double h = terrain.At(ix, iy);
      if (h + d <= top(h)) {
        seen += range_m >= d && std::min(top(h), h + range_m) > h;  // from straight above
        continue;
      }
      if (terrain.model() == SurfaceModel::kColumns && h >= z_max) continue;
      // Nearest viewpoints first: rings of the viewpoint grid around the cell's own place in it.
      // (viewpoint a stands at cell stride / 2 + a·stride: the nearest to ix is ix / stride)
      const int ca = std::clamp(ix / stride, 0, vx - 1), cb = std::clamp(iy / stride, 0, vy - 1);
      bool found = false;
      int tried = 0;
      for (int r = 0; !found && r < std::max(vx, vy) && tried < kCeilingViews; ++r) {
        for (int b = cb - r; !found && b <= cb + r; ++b) {
          for (int a = ca - r; a <= ca + r; a += (b == cb - r || b == cb + r) ? 1 : 2 * r) {
            if (!view_ok(a, b)) continue;
            ++tried;
            const int va = stride / 2 + a * stride, vb = stride / 2 + b * stride;
            const Vec3 v(g.CentreX(va), g.CentreY(vb), top(terrain.At(va, vb)));
            if (Visible(terrain, v, ix, iy, range_m)) {
              found = true;
              break;
            }
          }
        }
      }
      seen += found;
    }
  }
  return static_cast<double>(seen) / g.size();
}

}  // namespace vantage::core
