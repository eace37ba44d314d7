// How a robot of the CAO mission flies to its next waypoint: along the straight path the
// coordinator checked against the reported terrain, at the largest speed within the speed box
// that neither overshoots nor breaks the collision-avoidance CBF in 3-D against any other
// robot, 2(p − q)ᵀu + κ(‖p − q‖² − d_r²) ≥ 0 (the angle-aware mission's barrier). The barrier
// only slows the robot along its path (u = s·u_nom, s ∈ [0, 1]) and never steers it off: a
// deflection could leave the checked path, the area or the altitude band. A pair already
// closer than d_r (the paper's teams start 1 cm apart) may only separate ("do not get worse").
// With κ·dt ≤ 1/2 the barrier holds exactly between ticks: b_{k+1} ≥ (1 − 2κ·dt)·b_k ≥ 0.
// Two robots may block each other; the iteration's deadline (max_ticks_per_iteration) then
// ends the flight where they are.
#pragma once

#include <span>

#include "common/core/geometry.hpp"

namespace vantage::core {

struct FlightParams {
  double speed_limit_mps = 0.5;  ///< per axis
  double dt_s = 0.1;
  double d_r = 0.1;
  double collision_gain = 5.0;
};

/// The command for a robot at p heading for `waypoint`, with the other robots at `others`.
Vec3 FlightCommand(const Vec3& p, const Vec3& waypoint, std::span<const Vec3> others,
                   const FlightParams& f);

/// p + sat(u)·dt, each axis clamped to [−v, v]; a non-finite command counts as zero.
Vec3 StepKinematics3(const Vec3& p, const Vec3& u, double speed_limit_mps, double dt_s);

/// True once the robot is on its waypoint (to 10⁻⁹ m).
inline bool Arrived(const Vec3& p, const Vec3& waypoint) { return (p - waypoint).norm() <= 1e-9; }

}  // namespace vantage::core
