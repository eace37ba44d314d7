#include "common/core/importance.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace vantage::core {
namespace {

// 2^-60: below this, 1 - x rounds to exactly 1.0 in double precision with a margin of 2^7.
constexpr double kNegligibleExponent = 0x1p-60;

// ψ_k ← ψ_k·factor, with values below 2⁻⁹⁶⁰ (≈ 10⁻²⁸⁹, some 10⁻²⁹⁶ of a fresh cell) set to 0:
// a cell a drone has hovered over decays through the subnormal range, where each multiply
// costs ~100 cycles on x86 and made the fold 3× slower.
inline void Decay(double& v, double factor) {
  v *= factor;
  if (v < 0x1p-960) v = 0.0;
}

}  // namespace

void SeparableGaussian::Compute(const Grid2D& grid, const Vec2& p, double sigma_m,
                                const CellWindow& w) {
  window = w;
  const double inv_two_sigma2 = 1.0 / (2.0 * sigma_m * sigma_m);
  gx.resize(static_cast<std::size_t>(w.width()));
  gy.resize(static_cast<std::size_t>(w.height()));
  for (int ix = w.ix0; ix < w.ix1; ++ix) {
    const double d = p.x() - grid.CentreX(ix);
    gx[ix - w.ix0] = std::exp(-d * d * inv_two_sigma2);
  }
  for (int iy = w.iy0; iy < w.iy1; ++iy) {
    const double d = p.y() - grid.CentreY(iy);
    gy[iy - w.iy0] = std::exp(-d * d * inv_two_sigma2);
  }
}

double DecayFactor(double rate, double h) {
  const double x = rate * h;
  // Most cells a camera reaches are far from it (x ≪ 1). There exp(−x) is its Taylor
  // polynomial, cut where the remainder lies far below half an ulp of the result (2⁻⁵⁴):
  // degree 2 below 2⁻¹⁸ (remainder x³/6 < 2⁻⁵⁶), degree 4 below 2⁻¹¹ (x⁵/120 < 2⁻⁶¹).
  // Within 1 ulp of std::exp (tested), at a fraction of its cost.
  if (x < 0x1p-18) return 1.0 - x * (1.0 - x * 0.5);
  if (x < 0x1p-11) return 1.0 - x * (1.0 - x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0))));
  return std::exp(-x);
}

double NegligibleRadius(double sigma_m, double delta, double dt_s) {
  // δ·dt·exp(−r²/2σ²) < 2^-60  ⇔  r > σ·sqrt(2·ln(δ·dt·2^60)).
  const double arg = delta * dt_s / kNegligibleExponent;
  if (!(arg > 1.0)) return 0.0;
  return sigma_m * std::sqrt(2.0 * std::log(arg));
}

CompressedImportance::CompressedImportance(const Grid2D& grid, std::vector<double> psi,
                                           double cell_volume)
    : grid_(grid), cell_volume_(cell_volume) {
  Restore(std::move(psi));
  if (!(cell_volume_ > 0.0) || !std::isfinite(cell_volume_)) {
    std::ostringstream os;
    os << "cell volume " << cell_volume_ << " must be positive and finite";
    throw std::invalid_argument(os.str());
  }
}

void CompressedImportance::Restore(std::vector<double> psi) {
  if (psi.size() != static_cast<std::size_t>(grid_.size())) {
    std::ostringstream os;
    os << "importance field has " << psi.size() << " values for a grid of " << grid_.size()
       << " cells";
    throw std::invalid_argument(os.str());
  }
  for (std::size_t k = 0; k < psi.size(); ++k) {
    if (!std::isfinite(psi[k]) || psi[k] < 0.0) {
      std::ostringstream os;
      os << "importance field value psi[" << k << "] = " << psi[k]
         << " must be finite and non-negative";
      throw std::invalid_argument(os.str());
    }
  }
  psi_ = std::move(psi);
}

double CompressedImportance::J() const {
  double s = 0.0;
  for (double v : psi_) s += v;
  return s * cell_volume_;
}

double CompressedImportance::SumWithin(const Vec2& p, double radius) const {
  const CellWindow w = grid_.WindowAround(p, radius);
  const double r2 = radius * radius;
  double s = 0.0;
  for (int iy = w.iy0; iy < w.iy1; ++iy) {
    for (int ix = w.ix0; ix < w.ix1; ++ix) {
      if ((p - grid_.Centre(ix, iy)).squaredNorm() < r2) s += psi_[grid_.Index(ix, iy)];
    }
  }
  return s * cell_volume_;
}

void CompressedImportance::Fold(std::span<const Vec2> cameras, double sigma_m, double delta,
                                double dt_s) {
  const double rate = delta * dt_s;
  const double reach = NegligibleRadius(sigma_m, delta, dt_s);
  const double threshold = kNegligibleExponent / rate;  // h below this cannot change ψ
  factors_.resize(cameras.size());
  int row_lo = grid_.ny(), row_hi = 0;
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    factors_[i].Compute(grid_, cameras[i], sigma_m, grid_.WindowAround(cameras[i], reach));
    const CellWindow& w = factors_[i].window;
    if (w.empty()) continue;
    row_lo = std::min(row_lo, w.iy0);
    row_hi = std::max(row_hi, w.iy1);
  }
  // For each row, the columns each drone can reach in it — where gx·gy ≥ threshold, an
  // interval around the drone (a chord of its circle) — merged, so that every cell is decayed
  // once however many drones reach it.
  struct Span {
    int ix0, ix1;
    std::size_t drone;
  };
  std::vector<Span> spans;
  spans.reserve(cameras.size());
  const double two_sigma2 = 2.0 * sigma_m * sigma_m;
  for (int iy = row_lo; iy < row_hi; ++iy) {
    spans.clear();
    for (std::size_t i = 0; i < cameras.size(); ++i) {
      const SeparableGaussian& f = factors_[i];
      if (f.window.empty() || iy < f.window.iy0 || iy >= f.window.iy1) continue;
      const double gy = f.gy[iy - f.window.iy0];
      if (gy < threshold) continue;
      // gx ≥ threshold/gy ⇔ |dx| ≤ sqrt(2σ²·ln(gy/threshold)); one column of slack each side,
      // the exact test is below.
      const double half = std::sqrt(two_sigma2 * std::log(gy / threshold));
      const int c0 =
          std::max(f.window.ix0, grid_.ColumnOf(std::max(cameras[i].x() - half, grid_.x().lo)) - 1);
      const int c1x = grid_.ColumnOf(std::min(cameras[i].x() + half, grid_.x().hi));
      const int c1 = std::min(f.window.ix1, (c1x < 0 ? f.window.ix1 - 1 : c1x) + 2);
      if (c0 < c1) spans.push_back({std::max(c0, 0), c1, i});
    }
    if (spans.empty()) continue;
    std::sort(spans.begin(), spans.end(),
              [](const Span& a, const Span& b) { return a.ix0 < b.ix0; });
    double* line = psi_.data() + static_cast<std::size_t>(iy) * grid_.nx();
    int done = 0;  // cells below this column are already decayed in this row
    for (const Span& s : spans) {
      for (int ix = std::max(s.ix0, done); ix < s.ix1; ++ix) {
        double h = 0.0;
        for (const Span& t : spans) {
          if (ix < t.ix0 || ix >= t.ix1) continue;
          h = std::max(h, factors_[t.drone].At(ix, iy));
        }
        if (h < threshold) continue;
        Decay(line[ix], DecayFactor(rate, h));
      }
      done = std::max(done, s.ix1);
    }
  }
}

void CompressedImportance::FoldEveryCell(std::span<const Vec2> cameras, double sigma_m,
                                         double delta, double dt_s) {
  const double rate = delta * dt_s;
  factors_.resize(cameras.size());
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    factors_[i].Compute(grid_, cameras[i], sigma_m, grid_.All());
  }
  for (int iy = 0; iy < grid_.ny(); ++iy) {
    for (int ix = 0; ix < grid_.nx(); ++ix) {
      double h = 0.0;
      for (const SeparableGaussian& f : factors_) h = std::max(h, f.At(ix, iy));
      Decay(psi_[grid_.Index(ix, iy)], DecayFactor(rate, h));
    }
  }
}

PsiPatch CompressedImportance::Cut(const CellWindow& w) const {
  PsiPatch patch;
  patch.window = {std::max(w.ix0, 0), std::max(w.iy0, 0), std::min(w.ix1, grid_.nx()),
                  std::min(w.iy1, grid_.ny())};
  patch.values.reserve(static_cast<std::size_t>(patch.window.width()) * patch.window.height());
  for (int iy = patch.window.iy0; iy < patch.window.iy1; ++iy) {
    for (int ix = patch.window.ix0; ix < patch.window.ix1; ++ix) {
      patch.values.push_back(psi_[grid_.Index(ix, iy)]);
    }
  }
  return patch;
}

}  // namespace vantage::core
