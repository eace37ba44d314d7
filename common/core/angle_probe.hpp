// φ over every viewing angle of chosen target points, tracked exactly: the paper's Fig. 4.
//
// For each point, the 5-D cells of the target grid that contain it — one per (θh, θv) — are
// followed with (2) integrated exactly over each tick, ψ ← φ·exp(−δ·dt·max_i h(p_i, ζ(q))),
// over every drone and without truncation. In exact mode these are the same cells as the
// field's (up to its truncation at 6σ); in compressed mode they are the only φ values kept.
#pragma once

#include <span>
#include <vector>

#include "common/core/virtual_field.hpp"

namespace vantage::core {

class AngleProbe {
 public:
  /// Throws std::invalid_argument when a point lies outside the target box.
  AngleProbe(const VirtualField& field, std::span<const Vec3> points);

  int points() const { return static_cast<int>(points_.size()); }
  int ntheta_h() const { return nth_; }
  int ntheta_v() const { return ntv_; }
  const Vec3& point(int i) const { return points_[i]; }
  /// The centre of the cell that holds point i (what is tracked).
  const Vec3& cell_centre(int i) const { return centres_[i]; }
  double At(int point, int ith, int itv) const { return phi_[Index(point, ith, itv)]; }
  /// Share of point i's angle cells with φ < threshold.
  double ShareBelow(int point, double threshold) const;

  void Fold(std::span<const Vec2> cameras, double sigma_m, double delta, double dt_s);

  /// φ of every tracked cell, for checkpoints; Restore throws std::invalid_argument when the
  /// size does not match or a value is negative or not finite.
  std::span<const double> values() const { return phi_; }
  void Restore(std::vector<double> phi);

 private:
  std::size_t Index(int point, int ith, int itv) const {
    return (static_cast<std::size_t>(point) * nth_ + ith) * ntv_ + itv;
  }
  std::vector<Vec3> points_;
  std::vector<Vec3> centres_;
  int nth_ = 0, ntv_ = 0;
  std::vector<Vec2> zeta_;
  std::vector<double> phi_;
};

}  // namespace vantage::core
