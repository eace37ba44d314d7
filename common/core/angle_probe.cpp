#include "common/core/angle_probe.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace vantage::core {

AngleProbe::AngleProbe(const VirtualField& field, std::span<const Vec3> points)
    : points_(points.begin(), points.end()), nth_(field.ntheta_h()), ntv_(field.ntheta_v()) {
  const VirtualFieldSpec& s = field.spec();
  auto index = [](double v, const Interval& range, double cell, int n) {
    const int i = static_cast<int>(std::floor((v - range.lo) / cell));
    return std::min(i, n - 1);
  };
  for (const Vec3& q : points_) {
    if (!s.x.Contains(q.x()) || !s.y.Contains(q.y()) || !s.z.Contains(q.z())) {
      std::ostringstream os;
      os << "angle point (" << q.x() << ", " << q.y() << ", " << q.z()
         << ") is outside the target box";
      throw std::invalid_argument(os.str());
    }
    const int ix = index(q.x(), s.x, s.cell_x_m, field.nx());
    const int iy = index(q.y(), s.y, s.cell_y_m, field.ny());
    const int iz = index(q.z(), s.z, s.cell_z_m, field.nz());
    centres_.emplace_back(field.CentreX(ix), field.CentreY(iy), field.CentreZ(iz));
    for (int ith = 0; ith < nth_; ++ith) {
      for (int itv = 0; itv < ntv_; ++itv) {
        zeta_.push_back(Zeta(centres_.back().x(), centres_.back().y(), centres_.back().z(),
                             field.CentreThetaH(ith), field.CentreThetaV(itv), field.z_c()));
      }
    }
  }
  phi_.assign(zeta_.size(), 1.0);
}

double AngleProbe::ShareBelow(int point, double threshold) const {
  int below = 0;
  for (int ith = 0; ith < nth_; ++ith)
    for (int itv = 0; itv < ntv_; ++itv) below += At(point, ith, itv) < threshold;
  return static_cast<double>(below) / (nth_ * ntv_);
}

void AngleProbe::Fold(std::span<const Vec2> cameras, double sigma_m, double delta, double dt_s) {
  const double inv = 1.0 / (2.0 * sigma_m * sigma_m);
  for (std::size_t j = 0; j < zeta_.size(); ++j) {
    double h = 0.0;
    for (const Vec2& p : cameras) h = std::max(h, std::exp(-(p - zeta_[j]).squaredNorm() * inv));
    phi_[j] *= std::exp(-delta * dt_s * h);
  }
}

void AngleProbe::Restore(std::vector<double> phi) {
  if (phi.size() != phi_.size()) {
    throw std::invalid_argument("angle probe checkpoint has " + std::to_string(phi.size()) +
                                " values, expected " + std::to_string(phi_.size()));
  }
  for (double v : phi) {
    if (!std::isfinite(v) || v < 0.0)
      throw std::invalid_argument("angle probe checkpoint value is negative or not finite");
  }
  phi_ = std::move(phi);
}

}  // namespace vantage::core
