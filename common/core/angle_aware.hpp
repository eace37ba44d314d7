// The three roles of the angle-aware mission as pure state machines, shared by the processes
// (simulator/, coordinator/, agent/) and by the single-process reference run, so that both
// compute the same numbers tick for tick.
//
// Tick k (lockstep, DESIGN.md): the simulator holds p_k; each agent computes u_k from p_k, its
// live neighbours' p_k and the patch of ψ_k the coordinator cut around p_{k−1}; the simulator
// steps p_{k+1} = p_k + sat(u_k)·dt; the coordinator folds p_k into ψ (ψ_{k+1}).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "common/core/controller.hpp"
#include "common/core/importance.hpp"
#include "common/core/virtual_field.hpp"

namespace vantage::core {

/// Everything the maths of one angle-aware mission needs, in core types.
struct AngleAwareSetup {
  VirtualFieldSpec target;
  double altitude_m = 1.0;  ///< z_c
  double field_cell_m = 0.03;
  ControllerParams controller;  ///< includes the field 𝒫 (field_x, field_y)
  double dt_s = 0.05;
  std::int64_t ticks = 0;      ///< K: commands u_0 … u_{K−1}
  std::vector<Vec2> starts;    ///< p_0 per drone (id = index + 1)
};

/// The drone-field grid 𝒳 of the setup.
Grid2D MakeFieldGrid(const AngleAwareSetup& setup);

/// ψ(t0) of (6) for φ(t0) = 1. Throws std::invalid_argument when some ζ(q_j) falls outside the
/// drone field 𝒫 (those cells could never be seen and Σψ(0) = m would fail).
CompressedImportance MakeInitialImportance(const AngleAwareSetup& setup);

/// Radius of the patch the coordinator cuts around p_{k−1} so that it covers the agent's
/// coverage window at p_k: truncation radius + the longest step √2·v·dt, with margin.
double PatchRadius(const AngleAwareSetup& setup);

/// p_{k+1} = p_k + sat(u_k)·dt with sat clamping each component to [−v, v] (the box 𝒰).
/// A non-finite command counts as zero (the drone hovers).
Vec2 StepKinematics(const Vec2& p, const Vec2& u, double speed_limit_mps, double dt_s);

/// The coordinator's share: ψ, J, the patches, the fold.
class AngleAwareCoordinatorCore {
 public:
  explicit AngleAwareCoordinatorCore(const AngleAwareSetup& setup);

  double J() const { return psi_.J(); }
  double J0() const { return j0_; }
  const CompressedImportance& importance() const { return psi_; }
  /// The patch of the current ψ around `centre` (an agent's last known position).
  PsiPatch PatchAround(const Vec2& centre) const;
  /// Folds one tick of the live cameras' positions into ψ.
  void Fold(std::span<const Vec2> live_cameras);
  /// J_near of Section VI: Σ ψ_k·A within 2σ of p.
  double JNear(const Vec2& p) const;

 private:
  AngleAwareSetup setup_;
  CompressedImportance psi_;
  double j0_;
  double patch_radius_;
};

/// One agent's controller state (scratch only; the controller itself is stateless).
class AngleAwareAgentCore {
 public:
  AngleAwareAgentCore(const AngleAwareSetup& setup, int id);
  int id() const { return id_; }
  /// u_k for this drone at p with the live neighbours `peers` and every other airborne drone
  /// `obstacles`, from ψ_k as seen through `psi`.
  ControlResult Step(const Vec2& p, std::span<const Peer> peers, std::span<const Vec2> obstacles,
                     const PsiView& psi);

 private:
  int id_;
  Grid2D grid_;
  ControllerParams params_;
  SeparableGaussian scratch_;
};

}  // namespace vantage::core
