// The 5-D virtual field 𝒬 of Shimizu et al. 2022, Section III: target positions (x, y, z) in the
// box ℬ combined with viewing angles (θh, θv), discretised into m equal cells of volume A, and
// the map ζ : 𝒬 → 𝒫 from a virtual point to the drone position that views it.
//
// Choices the paper leaves open (also in the README):
// - Cells are the regular product grid over ℬ × Θh × Θv with the scenario's cell sizes; q_j is
//   the cell centre. With the paper's Section VI sizes this gives exactly m = 1.5·10⁷ and
//   A = 4π²/9·10⁻⁷ m³rad².
// - The target box must lie below the drone plane (z ≤ z_c) and θv ∈ (0, π/2], so ζ is the
//   intersection of the viewing ray with the plane, as in Fig. 1.
#pragma once

#include <cstdint>

#include "common/core/geometry.hpp"

namespace vantage::core {

/// The virtual field's extent and cell sizes (metres and radians).
struct VirtualFieldSpec {
  Interval x;
  Interval y;
  Interval z;
  Interval theta_h;
  Interval theta_v;
  double cell_x_m = 0.0;
  double cell_y_m = 0.0;
  double cell_z_m = 0.0;
  double cell_theta_h_rad = 0.0;
  double cell_theta_v_rad = 0.0;
};

/// ζ(q) of Section III-A: the point of the drone plane at altitude z_c from which the target
/// point (x, y, z) is seen along the direction (θh, θv):
///   ζ = (x − (z_c − z)·tan(π/2 − θv)·cos θh,  y − (z_c − z)·tan(π/2 − θv)·sin θh).
Vec2 Zeta(double x, double y, double z, double theta_h, double theta_v, double z_c);

/// The discretised virtual field 𝒬 = {q_j}. Cell j is indexed by (ix, iy, iz, ith, itv); the
/// three angle/height indices together form a "layer" (iz, ith, itv). Within one layer ζ is a
/// pure translation of (x, y): ζ(q) = (x, y) − LayerOffset(layer).
class VirtualField {
 public:
  /// Throws std::invalid_argument when an extent is not a whole number of cells, the box reaches
  /// above z_c, or θv leaves (0, π/2].
  VirtualField(const VirtualFieldSpec& spec, double z_c_m);

  const VirtualFieldSpec& spec() const { return spec_; }
  double z_c() const { return z_c_; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int nz() const { return nz_; }
  int ntheta_h() const { return nth_; }
  int ntheta_v() const { return ntv_; }
  int layers() const { return nz_ * nth_ * ntv_; }
  /// m, the number of 5-D cells.
  std::int64_t size() const { return static_cast<std::int64_t>(nx_) * ny_ * layers(); }
  /// A, the volume of one cell (m³·rad²).
  double cell_volume() const;

  double CentreX(int ix) const { return spec_.x.lo + (ix + 0.5) * spec_.cell_x_m; }
  double CentreY(int iy) const { return spec_.y.lo + (iy + 0.5) * spec_.cell_y_m; }
  double CentreZ(int iz) const { return spec_.z.lo + (iz + 0.5) * spec_.cell_z_m; }
  double CentreThetaH(int ith) const {
    return spec_.theta_h.lo + (ith + 0.5) * spec_.cell_theta_h_rad;
  }
  double CentreThetaV(int itv) const {
    return spec_.theta_v.lo + (itv + 0.5) * spec_.cell_theta_v_rad;
  }
  /// Layer index of (iz, ith, itv) and back.
  int Layer(int iz, int ith, int itv) const { return (iz * nth_ + ith) * ntv_ + itv; }
  void LayerIndices(int layer, int* iz, int* ith, int* itv) const;
  /// (x, y) − ζ(q) for every q of the layer: (z_c − z)·cot θv·(cos θh, sin θh).
  Vec2 LayerOffset(int layer) const;

 private:
  VirtualFieldSpec spec_;
  double z_c_;
  int nx_, ny_, nz_, nth_, ntv_;
};

/// ψ(t0) of eq. (6) for a uniform φ(t0) = phi0: ψ_k = phi0 · #{ j : ζ(q_j) ∈ 𝒜_k }.
/// Cells whose ζ falls outside the grid are not counted; their number goes to *outside.
std::vector<double> CompressUniform(const VirtualField& field, const Grid2D& grid, double phi0,
                                    std::int64_t* outside);

}  // namespace vantage::core
