#include "common/core/virtual_field.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace vantage::core {

Vec2 Zeta(double x, double y, double z, double theta_h, double theta_v, double z_c) {
  const double r = (z_c - z) * std::tan(std::numbers::pi / 2.0 - theta_v);
  return {x - r * std::cos(theta_h), y - r * std::sin(theta_h)};
}

VirtualField::VirtualField(const VirtualFieldSpec& spec, double z_c_m)
    : spec_(spec),
      z_c_(z_c_m),
      nx_(WholeCells(spec.x.length(), spec.cell_x_m, "target x")),
      ny_(WholeCells(spec.y.length(), spec.cell_y_m, "target y")),
      nz_(WholeCells(spec.z.length(), spec.cell_z_m, "target z")),
      nth_(WholeCells(spec.theta_h.length(), spec.cell_theta_h_rad, "target theta_h")),
      ntv_(WholeCells(spec.theta_v.length(), spec.cell_theta_v_rad, "target theta_v")) {
  if (!(spec.z.hi <= z_c_m)) {
    std::ostringstream os;
    os << "target z top " << spec.z.hi << " m is above the drone altitude " << z_c_m << " m";
    throw std::invalid_argument(os.str());
  }
  if (!(spec.theta_v.lo >= 0.0 && spec.theta_v.hi <= std::numbers::pi / 2.0 + 1e-12)) {
    std::ostringstream os;
    os << "target theta_v [" << spec.theta_v.lo << ", " << spec.theta_v.hi
       << "] must lie within [0, pi/2]";
    throw std::invalid_argument(os.str());
  }
  if (!(spec.theta_h.lo >= -std::numbers::pi - 1e-12 &&
        spec.theta_h.hi <= std::numbers::pi + 1e-12)) {
    std::ostringstream os;
    os << "target theta_h [" << spec.theta_h.lo << ", " << spec.theta_h.hi
       << "] must lie within [-pi, pi]";
    throw std::invalid_argument(os.str());
  }
}

double VirtualField::cell_volume() const {
  return spec_.cell_x_m * spec_.cell_y_m * spec_.cell_z_m * spec_.cell_theta_h_rad *
         spec_.cell_theta_v_rad;
}

void VirtualField::LayerIndices(int layer, int* iz, int* ith, int* itv) const {
  *itv = layer % ntv_;
  *ith = (layer / ntv_) % nth_;
  *iz = layer / (ntv_ * nth_);
}

Vec2 VirtualField::LayerOffset(int layer) const {
  int iz = 0, ith = 0, itv = 0;
  LayerIndices(layer, &iz, &ith, &itv);
  // Same formula as Zeta, evaluated at (x, y) = (0, 0) and negated, so that
  // (x, y) - offset reproduces Zeta() for the layer's cells.
  const Vec2 z0 = Zeta(0.0, 0.0, CentreZ(iz), CentreThetaH(ith), CentreThetaV(itv), z_c_);
  return -z0;
}

std::vector<double> CompressUniform(const VirtualField& field, const Grid2D& grid, double phi0,
                                    std::int64_t* outside) {
  std::vector<double> counts(static_cast<std::size_t>(grid.size()), 0.0);
  std::vector<int> col(static_cast<std::size_t>(field.nx()));
  std::vector<int> row(static_cast<std::size_t>(field.ny()));
  std::int64_t lost = 0;
  for (int layer = 0; layer < field.layers(); ++layer) {
    const Vec2 off = field.LayerOffset(layer);
    // ζ separates: the column depends on x alone, the row on y alone.
    for (int ix = 0; ix < field.nx(); ++ix) col[ix] = grid.ColumnOf(field.CentreX(ix) - off.x());
    for (int iy = 0; iy < field.ny(); ++iy) row[iy] = grid.RowOf(field.CentreY(iy) - off.y());
    for (int iy = 0; iy < field.ny(); ++iy) {
      if (row[iy] < 0) {
        lost += field.nx();
        continue;
      }
      double* line = counts.data() + static_cast<std::size_t>(row[iy]) * grid.nx();
      for (int ix = 0; ix < field.nx(); ++ix) {
        if (col[ix] < 0) {
          ++lost;
        } else {
          line[col[ix]] += 1.0;
        }
      }
    }
  }
  if (phi0 != 1.0) {
    for (double& c : counts) c *= phi0;
  }
  if (outside != nullptr) *outside = lost;
  return counts;
}

}  // namespace vantage::core
