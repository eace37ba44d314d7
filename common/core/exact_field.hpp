// The exact 5-D importance field φ of Shimizu et al. 2022, Sections III–IV: one index per cell
// of the virtual field 𝒬 (m = 1.5·10⁷ in the paper's set-up), the decay (2) folded in per tick,
// and the terms ξ1, ξ2 of (5) summed over each drone's Voronoi-like set 𝒱_i of 5-D cells.
//
// Choices (also in docs/results.md):
// - φ is float32 (60 MB for the paper): φ ∈ [0, 1] decays multiplicatively, and float's 24-bit
//   mantissa (6·10⁻⁸ relative) is far below the paper's own discretisation error; J is summed
//   in double.
// - Only cells with ‖p_i − ζ(q_j)‖ ≤ r (the truncation radius, default 6σ) of some drone change
//   in a tick, as in the controller's sums: beyond it h < e⁻¹⁸ and a tick would change φ by a
//   factor within 4·10⁻⁹ of 1. Values below 10⁻³⁰ are set to 0 (no subnormal arithmetic).
// - Structure: within a layer (z, θh, θv), ζ(x, y) = (x, y) − offset, so drone i's disc of
//   radius r is a disc in the 100 × 100 ground grid of every layer; h separates into row and
//   column factors; and because h decreases with distance, max_i h(p_i, ζ) is the h of the
//   cell's Voronoi owner. One pass over each drone's disc, restricted per row to the column
//   interval the drone owns, sums the terms of (5) from φ before the step and decays φ.
// - Ties between drones go to the lower id, as in the compressed mode.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "common/core/coverage.hpp"
#include "common/core/geometry.hpp"
#include "common/core/virtual_field.hpp"

namespace vantage::core {

class ExactImportance {
 public:
  /// φ(t0) = phi0 on every cell.
  ExactImportance(const VirtualField& field, float phi0);

  const VirtualField& field() const { return field_; }
  std::int64_t size() const { return field_.size(); }
  /// J = Σ_j φ_j·A (3), tracked through the decrements of each step.
  double J() const { return j_; }
  /// Recomputes J from every cell (double accumulation) and returns it.
  double Recount();
  /// Number of cells with φ < threshold (the "well observed" count for threshold 0.1, tracked
  /// through each step).
  std::int64_t below_count() const { return below_; }
  static constexpr float kWellObserved = 0.1f;
  float At(int ix, int iy, int layer) const {
    return phi_[(static_cast<std::size_t>(layer) * field_.ny() + iy) * field_.nx() + ix];
  }
  std::size_t memory_bytes() const { return phi_.size() * sizeof(float); }
  /// φ over every cell, in storage order (layer, y, x), for checkpoints.
  std::span<const float> values() const { return phi_; }
  /// Replaces φ and the tracked J and count (a checkpoint's). Throws std::invalid_argument
  /// when the size does not match or a value is negative or not finite.
  void Restore(std::vector<float> phi, double j, std::int64_t below);

  /// One tick: terms of (5) for every drone of `drones` (their positions p_k) over its 𝒱_i
  /// within the truncation radius, from φ_k; then φ_{k+1} = φ_k·exp(−δ·dt·max_i h). `terms`
  /// gets one entry per drone, in order; `near` (optional) each drone's J_near: Σ φ·A over its
  /// own cells within 2σ (Section VI), from φ_k.
  void Step(std::span<const Peer> drones, const CoverageParams& params, double dt_s,
            std::vector<CoverageTerms>* terms, std::vector<double>* near = nullptr);
  /// The terms of (5) alone (φ unchanged).
  void Terms(std::span<const Peer> drones, const CoverageParams& params,
             std::vector<CoverageTerms>* terms);
  /// ψ of (6) from the current φ: Σ φ_j over the cells whose ζ falls in each drone-field cell.
  std::vector<double> Compress(const Grid2D& grid) const;

 private:
  template <bool kDecay>
  void Pass(std::span<const Peer> drones, const CoverageParams& params, double dt_s,
            std::vector<CoverageTerms>* terms, std::vector<double>* near);

  VirtualField field_;
  std::vector<float> phi_;
  std::vector<Vec2> offsets_;  // per layer
  double j_ = 0.0;
  std::int64_t below_ = 0;
};

}  // namespace vantage::core
