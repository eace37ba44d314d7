// The angle-aware CBF/QP controller of Shimizu et al. 2022, eq. (8), for one drone:
//
//   (u*, w*) = argmin_{u ∈ U, w ∈ ℝ}  ε‖u − u_nom‖² + w²
//     s.t.  ξ̄1ᵀu + ξ̄2 ≥ w                                  (coverage, soft through w)
//           2(p_i − p_j)ᵀu + κ_ca·(‖p_i − p_j‖² − d_ca²) ≥ 0  (collision avoidance, β linear)
//           ±u_x + κ_b·(distance to the field's x edge) ≥ 0   (boundary of 𝒫, and likewise y)
//
// u_nom = 0 in the paper. Choices the paper leaves open (also in the README):
// - β(b) = κ_ca·b, linear, gain a parameter (default 5, the paper's a).
// - The paper constrains only the nearest drone. Default: one row for every other drone within
//   `collision_range_m`; CollisionMode::kNearestOnly keeps the paper's form.
// - Boundary CBF b = x − x_min etc. (linear, so p_{k+1} stays in 𝒫 exactly when κ_b·dt ≤ 1),
//   merged with the speed box into one bound per axis and side.
// - Fallback: with every barrier value ≥ 0, u = 0 satisfies every hard row, so the QP is
//   feasible. When discretisation has left a barrier negative and the rows conflict, the
//   controller re-solves with each violated barrier's β(b) replaced by β(0) = 0 ("do not get
//   worse"), which u = 0 always satisfies, and reports `relaxed`.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "common/core/coverage.hpp"
#include "common/core/small_qp.hpp"

namespace vantage::core {

enum class CollisionMode : std::uint8_t { kAllInRange = 0, kNearestOnly = 1 };

struct ControllerParams {
  CoverageParams coverage;
  double epsilon = 1e-4;
  double speed_limit_mps = 0.5;  ///< U = [−v, v]²
  double d_ca_m = 0.5;
  double collision_gain = 5.0;  ///< κ_ca of β(b) = κ_ca·b
  double collision_range_m = 1.5;
  CollisionMode collision_mode = CollisionMode::kAllInRange;
  bool boundary = true;
  double boundary_gain = 5.0;  ///< κ_b
  Interval field_x;
  Interval field_y;
};

/// Which constraint kinds are active at the optimum (bit flags).
enum ActiveBits : std::uint32_t {
  kActiveCoverage = 1u << 0,
  kActiveSpeed = 1u << 1,
  kActiveBoundary = 1u << 2,
  kActiveCollision = 1u << 3,
};

/// "C" coverage, "U" speed box, "B" boundary, "A" collision avoidance; "-" for none.
std::string ActiveString(std::uint32_t active);

struct ControlResult {
  Vec2 u = Vec2::Zero();
  double w = 0.0;
  CoverageTerms terms;
  QpStatus status = QpStatus::kOptimal;
  bool relaxed = false;        ///< the fallback of the header comment was used
  bool patch_missing = false;  ///< ψ did not cover the drone's window: u = 0
  std::uint32_t active = 0;    ///< ActiveBits
  int collision_rows = 0;
};

/// Solves (8) for a drone at p given its coverage terms (ξ̄1, ξ̄2 of (7), or ξ1, ξ2 of (5) in
/// exact mode): the collision rows for `obstacles`, the speed box and the boundary barrier.
ControlResult SolveControl(const CoverageTerms& terms, const Vec2& p,
                           std::span<const Vec2> obstacles, const ControllerParams& params,
                           const Vec2& u_nominal);

/// Computes (u*, w*) of (8) for drone (id, p). `voronoi_peers` are the other *live* drones
/// (they share the field); `obstacles` are every other drone still in the air, live or not
/// (collision avoidance). `psi` must cover CoverageWindow(grid, p, params.coverage); if it
/// does not, the result holds u = 0 and patch_missing.
ControlResult ComputeControl(const Grid2D& grid, const PsiView& psi, int id, const Vec2& p,
                             std::span<const Peer> voronoi_peers, std::span<const Vec2> obstacles,
                             const ControllerParams& params, const Vec2& u_nominal,
                             SeparableGaussian* scratch);

}  // namespace vantage::core
