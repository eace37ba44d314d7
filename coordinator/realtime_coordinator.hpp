// vantage-coordinator in real time (`time.mode: real_time`, the angle-aware mission): folds the
// poses as they arrive and publishes patches at its own rate, waiting on nobody (DESIGN.md,
// Time; common/realtime.hpp).
//
// Reads:  vantage/pose (drone 1's, which carries every drone's position and whether its agent
//         is alive, from the simulator only), vantage/agent_state (each drone's diagnostics and
//         its agent's liveliness)
// Writes: vantage/mission, vantage/importance_patch (every 1 / time.patch_hz of simulated time,
//         each drone's patch around its newest position, stamped with the step of the newest
//         pose folded), vantage/importance_map, vantage/metrics
//
// The fold: when a pose stamped s' arrives after the one held, stamped s, every live drone's
// camera is held at its position of s over Δ = (s' − s)·h — the actual interval between the two
// stamps, whatever was lost or delayed in between — and ψ ← ψ·exp(−δ·Δ·max_i h̄), exact for
// positions constant over it (as lockstep is for dt). The hold is trusted for at most
// H = max(1/pose_hz, σ/(2√2·v)): within H a drone stays within σ/2 of where the pose saw it
// (0.071 s, three and a half pose periods, in the paper's scenario). A longer gap (a burst of
// lost poses, a restarted simulator) folds H, and the rest — time nobody observed — is counted
// (`unobserved_s`), never credited: J errs only upward. A pose older than the one held (a link
// that reorders) is not folded and is counted. One metrics.csv row per fold, at the held pose's
// time. The mission ends with the pose of the simulator's last step.
//
// Faults: --resume replays the write-ahead log (state/realtime_coordinator.wal: every fold's
// interval, positions, liveness and diagnostics, and every fault) into the same field and the
// same metrics.csv rows, then holds the first pose that arrives without folding the gap since
// the last fold logged: nobody observed it, and the fault record (coordinator_restored,
// stale_s) says how long the field was stale. Nothing folded before the crash is lost; the
// agents fly on their last patches meanwhile. Not in real time: exact mode and completion
// mode (refused by the scenario).
#pragma once

#include "common/scenario.hpp"
#include "coordinator/coordinator_node.hpp"

namespace vantage::coordinator {

int RunRealTimeCoordinator(const CoordinatorOptions& options, const config::Scenario& s);

}  // namespace vantage::coordinator
