// vantage-simulator in real time for the cao mission (`mission: cao`, `time.mode: real_time`):
// the robots fly to their waypoints on the wall clock, and the sensors report when the whole
// team stands on its waypoints — nobody waits for a tick (DESIGN.md, Time; common/realtime.hpp).
//
// Reads:  vantage/velocity_cmd (each robot's newest command, by its stamp), vantage/agent_state
//         (who its agent is; which waypoint it reached, heads for, or that it is done)
// Writes: vantage/pose (every time.pose_hz: each robot's 3-D position, stamped with the physics
//         step, and every other robot's with the waypoint it heads for), vantage/observation
//         (each robot's visible cells, when the team stands on waypoint i), vantage/clock
//
// Physics step s → s + 1 (h = 1 / time.physics_hz simulated seconds, due at wall time
// s·h / time.rate from the start), as in the angle-aware mission's real-time simulator
// (realtime_simulator.hpp): each robot flies its newest command while it is no older than
// time.command_timeout_s, else it hovers (counted); p ← p + sat(u)·h per axis; a step that would
// break a constraint (the terrain distance, z_max, the area, or come closer to another robot
// than d_r where it was not already) is refused and the robot holds (core::RefuseUnsafe, the
// flight stack's last line of defence); violations are counted as in lockstep.
//
// Observation i: at the first physics step at which every robot whose agent is live and not
// done has said (agent_state.at_iteration) that it stands on waypoint i, every robot's visible
// cells from where it stands then (its true position: the agent's arrival is within
// flight.arrive_m) go out, with member = false for a robot whose agent is lost (it hovers; CAO
// keeps it where it is). They are said again while a live robot has not headed past waypoint i
// (a lost observation). A robot whose agent says done hovers for good; the mission ends when every
// robot is done (or lost, one at least done).
//
// Faults: with --state-dir every pose round is logged (step, positions, observations sent and
// the last one's positions) before it goes out; --resume goes on from the last round — the robots
// held their positions meanwhile, the clock resumes at that round's step, and the last
// observation is said again (the coordinator takes a repeat as a no-op).
#pragma once

#include "simulator/links.hpp"

namespace vantage::simulator {

int RunRealTimeCaoSimulator(const SimulatorLinks& io);

}  // namespace vantage::simulator
