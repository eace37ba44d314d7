// The flight stack's last line of defence, in the simulator (Shimizu et al. 2022 keep the
// drones apart and inside the field with barriers in each agent's QP; this filter is what a
// flight controller adds for commands that do not come from such an agent — a peer that is not
// ours, a bug): a step that would take a drone out of the field, or bring a pair closer than
// d_ca (and closer than it was), is refused, and the drone hovers for that step instead.
//
// Tolerances: 1e-9 of the field's size at the fence and 1e-6 m at d_ca, so that a team whose
// barriers hold (to rounding) is never touched — lockstep runs stay byte-identical.
#pragma once

#include <vector>

#include "common/core/geometry.hpp"

namespace vantage::core {

struct Geofence {
  Interval x, y;     ///< the drone field (m)
  double d_ca_m = 0;  ///< the separation that must hold (safety.d_ca_m)
};

/// `next` holds every drone's position after the step from `p`; the drones whose step is
/// refused are put back at their `p`. Returns how many were refused. Hovering never brings a
/// pair closer, so the pairwise pass ends within n rounds.
int RefuseUnsafe(const std::vector<Vec2>& p, std::vector<Vec2>* next, const Geofence& fence);

}  // namespace vantage::core
