#include "common/core/exact_field.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace vantage::core {
namespace {

constexpr float kFlushBelow = 1e-30f;

// v < kFlushBelow ? 0 : v for v ≥ 0, as a bit mask: non-negative floats order like their bit
// patterns. GCC vectorises this; the plain conditional made the row loop three times slower.
inline float FlushTiny(float v) {
  constexpr std::uint32_t kFlushBits = std::bit_cast<std::uint32_t>(kFlushBelow);
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(v);
  const std::uint32_t keep = 0u - static_cast<std::uint32_t>(bits >= kFlushBits);
  return std::bit_cast<float>(bits & keep);
}

// exp(−x) for 0 ≤ x ≤ 0.35 in float: Taylor to degree 7 (remainder x⁸/8! < 6·10⁻⁹), evaluated
// by Estrin's scheme: a dependency chain of 3 multiply-adds instead of Horner's 7, which
// matters on rows of ~50 cells where latency, not throughput, sets the pace.
inline float ExpNegSmall(float x) {
  const float x2 = x * x;
  const float x4 = x2 * x2;
  const float a0 = 1.0f - x;
  const float a1 = 0.5f - x * (1.0f / 6);
  const float a2 = 1.0f / 24 - x * (1.0f / 120);
  const float a3 = 1.0f / 720 - x * (1.0f / 5040);
  return (a0 + x2 * a1) + x4 * (a2 + x2 * a3);
}

// Gaussian factors exp(−(c0 + k·step − centre)²/2σ²), k = 0..n−1, by the recurrence
// g_{k+1} = g_k·ρ_k, ρ_{k+1} = ρ_k·exp(−step²/σ²): three exps per axis instead of n.
void GaussianRun(double first, double step, double centre, double sigma, int n, float* g,
                 float* d) {
  const double s2 = 2.0 * sigma * sigma;
  double dk = first - centre;
  double gk = std::exp(-dk * dk / s2);
  double rho = std::exp(-(2.0 * dk * step + step * step) / s2);
  const double c = std::exp(-2.0 * step * step / s2);
  for (int k = 0; k < n; ++k) {
    g[k] = static_cast<float>(gk);
    d[k] = static_cast<float>(dk);
    gk *= rho;
    rho *= c;
    dk += step;
  }
}

// Per-column accumulators of one drone's disc in one layer: the row loops add into them
// (no horizontal reduction per row, which cost more than the row's arithmetic) and the disc is
// reduced once, into double.
// cond ? v : 0 as a bit mask (vectorises; a conditional or a bool-to-float cast does not).
inline float KeepIf(bool cond, float v) {
  const std::uint32_t keep = 0u - static_cast<std::uint32_t>(cond);
  return std::bit_cast<float>(std::bit_cast<std::uint32_t>(v) & keep);
}

struct ColumnSums {
  std::vector<float> h, h2, dx, dy, drop, near;
  std::vector<int> crossed;
  explicit ColumnSums(int n) : h(n), h2(n), dx(n), dy(n), drop(n), near(n), crossed(n) {}
};

// The inner loops over one row's cells [lo, hi) of one drone (h = gx·g_row, dy = ζ_y − p_y):
// the sums of (5) from φ, and with the decay, φ ← φ·exp(−rate·h). Compiled for AVX2 and for
// baseline x86-64, picked at load time (target_clones); plain IEEE float, no contraction. Other
// processors (an ARM companion computer) get one plain build: the clones are x86's alone.
#if defined(__x86_64__) && defined(__GNUC__)
#define VANTAGE_SIMD_CLONES [[gnu::target_clones("avx2", "default")]]
#else
#define VANTAGE_SIMD_CLONES
#endif
VANTAGE_SIMD_CLONES void SumRow(const float* phi, const float* gx, const float* dx, float g_row,
                                float dy, float near_r2, int lo, int hi, ColumnSums* acc) {
  float* ah = acc->h.data();
  float* ah2 = acc->h2.data();
  float* adx = acc->dx.data();
  float* ady = acc->dy.data();
  float* anear = acc->near.data();
  const float dy2 = dy * dy;
#pragma omp simd
  for (int k = lo; k < hi; ++k) {
    const float h = gx[k] * g_row;
    const float hphi = h * phi[k];
    ah[k] += hphi;
    ah2[k] += h * hphi;
    adx[k] += dx[k] * hphi;
    ady[k] += dy * hphi;
    anear[k] += KeepIf(dx[k] * dx[k] + dy2 < near_r2, phi[k]);
  }
}

VANTAGE_SIMD_CLONES void SumDecayRow(float* phi, const float* gx, const float* dx, float g_row,
                                     float dy, float near_r2, float rate, int lo, int hi,
                                     ColumnSums* acc) {
  float* ah = acc->h.data();
  float* ah2 = acc->h2.data();
  float* adx = acc->dx.data();
  float* ady = acc->dy.data();
  float* anear = acc->near.data();
  float* adrop = acc->drop.data();
  int* acr = acc->crossed.data();
  const float dy2 = dy * dy;
#pragma omp simd
  for (int k = lo; k < hi; ++k) {
    const float h = gx[k] * g_row;
    const float old = phi[k];
    const float hphi = h * old;
    ah[k] += hphi;
    ah2[k] += h * hphi;
    adx[k] += dx[k] * hphi;
    ady[k] += dy * hphi;
    anear[k] += KeepIf(dx[k] * dx[k] + dy2 < near_r2, old);
    const float next = FlushTiny(old * ExpNegSmall(rate * h));
    adrop[k] += old - next;
    acr[k] += (old >= ExactImportance::kWellObserved) & (next < ExactImportance::kWellObserved);
    phi[k] = next;
  }
}

// The same with std::exp, for rates beyond the polynomial's range (δ·dt > 0.35).
void SumDecayRowExp(float* phi, const float* gx, const float* dx, float g_row, float dy,
                    float near_r2, float rate, int lo, int hi, ColumnSums* acc) {
  for (int k = lo; k < hi; ++k) {
    const float h = gx[k] * g_row;
    const float old = phi[k];
    const float hphi = h * old;
    acc->near[k] += KeepIf(dx[k] * dx[k] + dy * dy < near_r2, old);
    acc->h[k] += hphi;
    acc->h2[k] += h * hphi;
    acc->dx[k] += dx[k] * hphi;
    acc->dy[k] += dy * hphi;
    const float next = FlushTiny(old * std::exp(-rate * h));
    acc->drop[k] += old - next;
    acc->crossed[k] +=
        (old >= ExactImportance::kWellObserved) & (next < ExactImportance::kWellObserved);
    phi[k] = next;
  }
}

}  // namespace

ExactImportance::ExactImportance(const VirtualField& field, float phi0)
    : field_(field), phi_(static_cast<std::size_t>(field.size()), phi0) {
  offsets_.reserve(field_.layers());
  for (int l = 0; l < field_.layers(); ++l) offsets_.push_back(field_.LayerOffset(l));
  j_ = static_cast<double>(phi0) * static_cast<double>(field_.size()) * field_.cell_volume();
  below_ = phi0 < kWellObserved ? field_.size() : 0;
}

double ExactImportance::Recount() {
  double s = 0.0;
  std::int64_t below = 0;
  const std::size_t row = static_cast<std::size_t>(field_.nx());
  for (std::size_t start = 0; start < phi_.size(); start += row) {
    float r = 0.0f;
    for (std::size_t k = start; k < start + row; ++k) {
      r += phi_[k];
      below += phi_[k] < kWellObserved;
    }
    s += r;
  }
  j_ = s * field_.cell_volume();
  below_ = below;
  return j_;
}

void ExactImportance::Step(std::span<const Peer> drones, const CoverageParams& params, double dt_s,
                           std::vector<CoverageTerms>* terms, std::vector<double>* near) {
  Pass<true>(drones, params, dt_s, terms, near);
}

void ExactImportance::Terms(std::span<const Peer> drones, const CoverageParams& params,
                            std::vector<CoverageTerms>* terms) {
  Pass<false>(drones, params, 0.0, terms, nullptr);
}

std::vector<double> ExactImportance::Compress(const Grid2D& grid) const {
  std::vector<double> psi(static_cast<std::size_t>(grid.size()), 0.0);
  std::vector<int> col(field_.nx()), row(field_.ny());
  for (int layer = 0; layer < field_.layers(); ++layer) {
    const Vec2 off = offsets_[layer];
    for (int ix = 0; ix < field_.nx(); ++ix) col[ix] = grid.ColumnOf(field_.CentreX(ix) - off.x());
    for (int iy = 0; iy < field_.ny(); ++iy) row[iy] = grid.RowOf(field_.CentreY(iy) - off.y());
    for (int iy = 0; iy < field_.ny(); ++iy) {
      if (row[iy] < 0) continue;
      for (int ix = 0; ix < field_.nx(); ++ix) {
        if (col[ix] >= 0) psi[grid.Index(col[ix], row[iy])] += At(ix, iy, layer);
      }
    }
  }
  return psi;
}

template <bool kDecay>
void ExactImportance::Pass(std::span<const Peer> drones, const CoverageParams& params, double dt_s,
                           std::vector<CoverageTerms>* terms, std::vector<double>* near) {
  const int n = static_cast<int>(drones.size());
  const int nx = field_.nx(), ny = field_.ny();
  const double cx = field_.spec().cell_x_m, cy = field_.spec().cell_y_m;
  const double x0 = field_.CentreX(0), y0 = field_.CentreY(0);
  const double r = params.truncation_radius_m;
  const float rate = static_cast<float>(params.delta * dt_s);
  const bool use_poly = rate <= 0.35f;
  const float near_r2 = static_cast<float>(4.0 * params.sigma_m * params.sigma_m);  // J_near: 2σ
  struct Sums {
    double h = 0, h2 = 0, dx = 0, dy = 0, near = 0;
    std::int64_t cells = 0;
  };
  std::vector<Sums> sums(n);
  std::vector<float> gx(nx), dxs(nx), gy(ny), dys(ny);
  ColumnSums col(nx);
  double j_drop = 0.0;
  std::int64_t newly_below = 0;
  const double inv_cx = 1.0 / cx;

  // The Voronoi boundary of each pair (lower id a, higher id b), once per pass, shared by both
  // drones so that they agree on every cell: ‖ζ − pa‖² − ‖ζ − pb‖² = A·ζ_x + K·ζ_y + D, and a
  // owns where that is ≤ 0. For A ≠ 0 the row boundary, in column units, is linear in the row
  // and the layer offset: t = t0 + ty·iy + tox·off.x + toy·off.y.
  struct Pair {
    bool i_first;  // i has the lower id
    double A, K, D;
    double t0, ty, toy;
  };
  std::vector<Pair> pairs(static_cast<std::size_t>(n) * n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      Pair& q = pairs[static_cast<std::size_t>(i) * n + j];
      q.i_first = drones[i].id < drones[j].id;
      const Vec2& pa = q.i_first ? drones[i].p : drones[j].p;
      const Vec2& pb = q.i_first ? drones[j].p : drones[i].p;
      q.A = 2.0 * (pb.x() - pa.x());
      q.K = 2.0 * (pb.y() - pa.y());
      q.D = pa.squaredNorm() - pb.squaredNorm();
      if (q.A != 0.0) {
        q.t0 = (-(q.K * y0 + q.D) / q.A - x0) * inv_cx;
        q.ty = -q.K * cy / q.A * inv_cx;
        q.toy = q.K / q.A * inv_cx;
      }
    }
  }

  for (int layer = 0; layer < field_.layers(); ++layer) {
    const Vec2 off = offsets_[layer];
    float* layer_phi = phi_.data() + static_cast<std::size_t>(layer) * nx * ny;
    for (int i = 0; i < n; ++i) {
      // Ground coordinates (x, y) of the layer whose ζ = (x, y) − off lies at the drone.
      const Vec2 c = drones[i].p + off;
      const int ix0 = std::max(0, static_cast<int>(std::ceil((c.x() - r - x0) * inv_cx)));
      const int ix1 = std::min(nx, static_cast<int>(std::floor((c.x() + r - x0) * inv_cx)) + 1);
      const int iy0 = std::max(0, static_cast<int>(std::ceil((c.y() - r - y0) / cy)));
      const int iy1 = std::min(ny, static_cast<int>(std::floor((c.y() + r - y0) / cy)) + 1);
      if (ix0 >= ix1 || iy0 >= iy1) continue;
      GaussianRun(x0 + ix0 * cx, cx, c.x(), params.sigma_m, ix1 - ix0, gx.data() + ix0,
                  dxs.data() + ix0);
      GaussianRun(y0 + iy0 * cy, cy, c.y(), params.sigma_m, iy1 - iy0, gy.data(), dys.data());
      Sums& acc = sums[i];
      for (int iy = iy0; iy < iy1; ++iy) {
        const double dy = dys[iy - iy0];  // ζ_y − p_y
        if (std::abs(dy) > r) continue;
        // Circle chord: |ζ_x − p_x| ≤ half.
        const double half = std::sqrt(r * r - dy * dy);
        int lo = std::max(ix0, static_cast<int>(std::ceil((c.x() - half - x0) * inv_cx)));
        int hi = std::min(ix1, static_cast<int>(std::floor((c.x() + half - x0) * inv_cx)) + 1);
        // Voronoi-like set: against each other drone j the row splits at one column boundary.
        for (int j = 0; j < n && lo < hi; ++j) {
          if (j == i) continue;
          const Pair& q = pairs[static_cast<std::size_t>(i) * n + j];
          if (q.A == 0.0) {
            const bool a_owns = q.K * (y0 + iy * cy - off.y()) + q.D <= 0.0;
            if (a_owns != q.i_first) hi = lo;  // the whole row is the other drone's
            continue;
          }
          const double t = q.t0 + q.ty * iy + off.x() * inv_cx + q.toy * off.y();
          if (q.A > 0.0) {  // a owns ζ_x ≤ T: columns ≤ floor(t)
            const int f =
                static_cast<int>(std::floor(std::clamp(t, -1.0, static_cast<double>(nx))));
            if (q.i_first)
              hi = std::min(hi, f + 1);
            else
              lo = std::max(lo, f + 1);
          } else {  // a owns ζ_x ≥ T: columns ≥ ceil(t)
            const int g =
                static_cast<int>(std::ceil(std::clamp(t, -1.0, static_cast<double>(nx) + 1)));
            if (q.i_first)
              lo = std::max(lo, g);
            else
              hi = std::min(hi, g);
          }
        }
        if (lo >= hi) continue;
        float* row = layer_phi + static_cast<std::size_t>(iy) * nx;
        const float g_row = gy[iy - iy0];
        const float dyf = static_cast<float>(dy);
        if (!kDecay) {
          SumRow(row, gx.data(), dxs.data(), g_row, dyf, near_r2, lo, hi, &col);
        } else if (use_poly) {
          SumDecayRow(row, gx.data(), dxs.data(), g_row, dyf, near_r2, rate, lo, hi, &col);
        } else {
          SumDecayRowExp(row, gx.data(), dxs.data(), g_row, dyf, near_r2, rate, lo, hi, &col);
        }
        acc.cells += hi - lo;
      }
      // Reduce the disc's columns into double and clear them for the next disc.
      for (int ix = ix0; ix < ix1; ++ix) {
        acc.h += col.h[ix];
        acc.h2 += col.h2[ix];
        acc.dx += col.dx[ix];
        acc.dy += col.dy[ix];
        acc.near += col.near[ix];
        j_drop += col.drop[ix];
        newly_below += col.crossed[ix];
        col.h[ix] = col.h2[ix] = col.dx[ix] = col.dy[ix] = col.drop[ix] = col.near[ix] = 0.0f;
        col.crossed[ix] = 0;
      }
    }
  }
  if (kDecay) {
    j_ = std::max(0.0, j_ - j_drop * field_.cell_volume());
    below_ += newly_below;
  }
  if (near) {
    near->clear();
    for (int i = 0; i < n; ++i) near->push_back(sums[i].near * field_.cell_volume());
  }
  if (terms) {
    terms->clear();
    for (int i = 0; i < n; ++i) {
      terms->push_back(TermsFromSums(
          sums[i].h, sums[i].h2, sums[i].dx, sums[i].dy,
          static_cast<int>(std::min<std::int64_t>(sums[i].cells, INT32_MAX)), params));
    }
  }
}

void ExactImportance::Restore(std::vector<float> phi, double j, std::int64_t below) {
  if (phi.size() != phi_.size()) {
    throw std::invalid_argument("exact field checkpoint has " + std::to_string(phi.size()) +
                                " cells, the field " + std::to_string(phi_.size()));
  }
  for (std::size_t k = 0; k < phi.size(); ++k) {
    if (!std::isfinite(phi[k]) || phi[k] < 0.0f) {
      throw std::invalid_argument("exact field checkpoint value phi[" + std::to_string(k) +
                                  "] is negative or not finite");
    }
  }
  if (!std::isfinite(j) || below < 0 || below > static_cast<std::int64_t>(phi.size())) {
    throw std::invalid_argument("exact field checkpoint has a bad J or count");
  }
  phi_ = std::move(phi);
  j_ = j;
  below_ = below;
}

}  // namespace vantage::core
