// The single-process reference run of the angle-aware mission: the same core code as the
// simulator, coordinator and agent processes, stepped in one loop with the same dataflow
// (the patch for tick k is cut from ψ_k around p_{k−1}). `vantage-launch --in-process` runs it;
// the integration tests compare a multi-process run against it tick for tick.
#pragma once

#include <cstdint>
#include <functional>
#include <set>
#include <string>

#include "common/scenario.hpp"

namespace vantage::mission {

/// Ticks at which ψ snapshots are written: round(t/dt) of each requested time, within 0..K.
std::set<std::int64_t> SnapshotTicks(const config::Scenario& s);
/// Ticks at which φ over the angle points is recorded (output.angle_times_s).
std::set<std::int64_t> AngleTicks(const config::Scenario& s);

struct InProcessResult {
  std::int64_t ticks = 0;
  double wall_time_s = 0.0;
  double final_j_ratio = 0.0;
  /// Steps the simulator's safety filter found unsafe (core::StepTeam): refused, or flown with
  /// safety.filter off; 0 while the barriers hold.
  std::int64_t unsafe_steps = 0;
  /// The progress callback said stop (a user's Ctrl-C): the run record holds the rows up to
  /// `ticks` and no summary.json.
  bool stopped = false;
};

/// Called after every tick; false stops the run there.
using ProgressFn = std::function<bool(std::int64_t tick, double t_s, double j_ratio)>;

/// Runs the scenario to the end (or until `progress` says stop), writing the run directory
/// `out_dir`. Throws std::runtime_error when the directory cannot be written.
InProcessResult RunAngleAwareInProcess(const config::Scenario& s, const std::string& out_dir,
                                       const ProgressFn& progress);

}  // namespace vantage::mission
