#include "common/core/importance.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace vantage::core {
namespace {

// 2^-60: below this, 1 - x rounds to exactly 1.0 in double precision with a margin of 2^7.
constexpr double kNegligibleExponent = 0x1p-60;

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

double DecayFactor(double rate, double h) { return std::exp(-rate * h); }

double NegligibleRadius(double sigma_m, double delta, double dt_s) {
  // δ·dt·exp(−r²/2σ²) < 2^-60  ⇔  r > σ·sqrt(2·ln(δ·dt·2^60)).
  const double arg = delta * dt_s / kNegligibleExponent;
  if (!(arg > 1.0)) return 0.0;
  return sigma_m * std::sqrt(2.0 * std::log(arg));
}

CompressedImportance::CompressedImportance(const Grid2D& grid, std::vector<double> psi,
                                           double cell_volume)
    : grid_(grid), psi_(std::move(psi)), cell_volume_(cell_volume) {
  if (psi_.size() != static_cast<std::size_t>(grid_.size())) {
    std::ostringstream os;
    os << "importance field has " << psi_.size() << " values for a grid of " << grid_.size()
       << " cells";
    throw std::invalid_argument(os.str());
  }
  for (std::size_t k = 0; k < psi_.size(); ++k) {
    if (!std::isfinite(psi_[k]) || psi_[k] < 0.0) {
      std::ostringstream os;
      os << "importance field value psi[" << k << "] = " << psi_[k]
         << " must be finite and non-negative";
      throw std::invalid_argument(os.str());
    }
  }
  if (!(cell_volume_ > 0.0) || !std::isfinite(cell_volume_)) {
    std::ostringstream os;
    os << "cell volume " << cell_volume_ << " must be positive and finite";
    throw std::invalid_argument(os.str());
  }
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
  // For each row, the column intervals of the drones that can reach it, merged, so that every
  // cell is decayed once however many windows overlap it.
  struct Span {
    int ix0, ix1;
  };
  std::vector<Span> spans;
  std::vector<std::size_t> reaching;
  spans.reserve(cameras.size());
  reaching.reserve(cameras.size());
  for (int iy = row_lo; iy < row_hi; ++iy) {
    spans.clear();
    reaching.clear();
    for (std::size_t i = 0; i < cameras.size(); ++i) {
      const SeparableGaussian& f = factors_[i];
      if (f.window.empty() || iy < f.window.iy0 || iy >= f.window.iy1) continue;
      if (f.gy[iy - f.window.iy0] < threshold) continue;
      reaching.push_back(i);
      spans.push_back({f.window.ix0, f.window.ix1});
    }
    if (spans.empty()) continue;
    std::sort(spans.begin(), spans.end(), [](const Span& a, const Span& b) { return a.ix0 < b.ix0; });
    double* line = psi_.data() + static_cast<std::size_t>(iy) * grid_.nx();
    int done = 0;  // cells below this column are already decayed in this row
    for (const Span& s : spans) {
      for (int ix = std::max(s.ix0, done); ix < s.ix1; ++ix) {
        double h = 0.0;
        for (std::size_t i : reaching) {
          const SeparableGaussian& f = factors_[i];
          if (ix >= f.window.ix0 && ix < f.window.ix1) h = std::max(h, f.At(ix, iy));
        }
        if (h < threshold) continue;
        line[ix] *= DecayFactor(rate, h);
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
      psi_[grid_.Index(ix, iy)] *= DecayFactor(rate, h);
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
