// The flight stack's last line of defence, in the simulator (Shimizu et al. 2022 keep the
// drones apart and inside the field with barriers in each agent's QP; this filter is what a
// flight controller adds for commands that do not come from such an agent — a peer that is not
// ours, a bug): a step that would take a drone out of the field, or bring a pair closer than
// d_ca (and closer than it was), is refused, and the drone hovers for that step instead.
//
// Tolerances: 1e-9 of the field's size at the fence and 1e-6 m at d_ca, so that a team whose
// barriers hold (to rounding) is never touched — lockstep runs stay byte-identical.
//
// The filter alters the flight of any controller whose barriers do not guarantee what it
// enforces — the paper's own among them: Shimizu et al. constrain only the nearest drone and
// have no field barrier, so their team can break d_ca and leave the field. `safety.filter: off`
// (Geofence::enforce = false) flies every command as it is, to reproduce the paper; the filter
// then only counts the steps it would have refused. Either way the count is reported (the
// `unsafe_steps` column of metrics.csv and summary.json): no step is altered unsaid.
#pragma once

#include <vector>

#include "common/core/geometry.hpp"

namespace vantage::core {

struct Geofence {
  Interval x, y;        ///< the drone field (m)
  double d_ca_m = 0;    ///< the separation that must hold (safety.d_ca_m)
  bool enforce = true;  ///< false (safety.filter: off): count the unsafe steps, refuse none
};

/// `next` holds every drone's position after the step from `p`; the drones whose step is
/// unsafe are put back at their `p` (when fence.enforce; otherwise `next` is left as it is).
/// Returns how many steps were unsafe: refused, or with enforce = false those the filter would
/// have refused. Hovering never brings a pair closer, so the pairwise pass ends within n rounds.
/// `at_fence`, when given, gets how many of them were unsafe for leaving the field (the rest:
/// for a pair).
int RefuseUnsafe(const std::vector<Vec2>& p, std::vector<Vec2>* next, const Geofence& fence,
                 int* at_fence = nullptr);

/// The filter's rule for any position type, shared by both missions' filters: a drone whose own
/// step `bad_step(i)` is refused (it hovers at `from[i]`); then, for up to n rounds, both drones
/// of a pair `bad_pair(i, j)` (evaluated on `*to` as it stands) hover, until no pair is. Returns
/// how many steps were refused.
template <typename P, typename BadStep, typename BadPair>
int RefuseSteps(const std::vector<P>& from, std::vector<P>* to, BadStep&& bad_step,
                BadPair&& bad_pair) {
  const std::size_t n = from.size();
  std::vector<bool> refused(n, false);
  auto refuse = [&](std::size_t i) {
    if (refused[i] || (*to)[i] == from[i]) return false;
    (*to)[i] = from[i];
    refused[i] = true;
    return true;
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (bad_step(i)) refuse(i);
  }
  for (std::size_t round = 0; round < n; ++round) {
    bool changed = false;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        if (!bad_pair(i, j)) continue;
        changed = refuse(i) | changed;
        changed = refuse(j) | changed;
      }
    if (!changed) break;
  }
  int count = 0;
  for (bool r : refused) count += r;
  return count;
}

}  // namespace vantage::core
