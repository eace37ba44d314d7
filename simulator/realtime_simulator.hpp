// vantage-simulator in real time (`time.mode: real_time`, the angle-aware mission): the
// drones fly on the wall clock, nobody waits for anybody (DESIGN.md, Time; common/realtime.hpp).
//
// Reads:  vantage/velocity_cmd (each drone's newest command, by its stamp), vantage/agent_state
//         (who its agent is: only that participant may command the drone)
// Writes: vantage/pose (every time.pose_hz: each drone's position, stamped with the physics
//         step, and every other drone's), vantage/clock (with each pose round; kDone at the end)
//
// Physics step s → s + 1 (h = 1 / time.physics_hz simulated seconds, due at wall time
// s·h / time.rate from the start): each drone flies its newest command while that is no older
// than time.command_timeout_s (from the pose it was computed from), else it hovers — what a
// flight controller does when its setpoints stop — and the timing out is counted; then the
// safety filter (safety_filter.hpp) as in lockstep; p ← p + sat(u)·h, or with
// dynamics.model: velocity_tracker the tracker's step (angle_aware.hpp; a step the filter
// refuses stops the drone dead, its velocity zeroed). Steps that fall behind
// the wall clock are caught up (time is not stretched); a pose round that goes out more than
// one pose period after its stamp counts as a deadline miss. A command that is already older
// than the time-out when it arrives is counted (commands_expired_on_arrival): a loop slower
// than the time-out flies nothing. The mission ends at time.duration_s.
//
// Faults: with --state-dir every pose round is logged (step, positions) before it goes out;
// --resume goes on from the last round logged — the drones held their positions while nothing
// flew them, and the clock resumes at that round's step (the mission's time stood still).
#pragma once

#include "simulator/links.hpp"

namespace vantage::simulator {

int RunRealTimeSimulator(const SimulatorLinks& io);

}  // namespace vantage::simulator
