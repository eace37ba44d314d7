// vantage-agent in real time for the cao mission (`mission: cao`, `time.mode: real_time`): its
// own timer at 1/dt (flight.dt_s / time.rate of wall time), each command from the freshest pose
// and waypoint it has, waiting on nobody (DESIGN.md, Time; common/realtime.hpp).
//
// Reads:  vantage/pose (its own robot's newest, by stamp: its position and every other robot's),
//         vantage/waypoint (its newest), vantage/clock (the end)
// Writes: vantage/velocity_cmd (3-D, stamped with the step of the pose it was computed from),
//         vantage/agent_state (the same pose; the waypoint it heads for and the last it reached)
//
// Each firing, with a pose and a waypoint it has not reached: u = core::FlightCommand towards the
// waypoint — straight along the path the coordinator checked, slowed and never steered by the
// collision barrier, whose d_r is widened by the 3-D delay margin 2√3·v·τ (realtime.hpp) for
// the pose's age. A robot is on its waypoint once it is within flight.arrive_m of it (on the wall
// clock a command is flown for as long as the next one takes to come, so a robot does not land on
// the waypoint to the bit as it does in lockstep), once it has come no arrive_m closer for 20
// control periods (blocked: the barrier holds it behind another robot), or once it has flown
// towards it for flight.max_ticks_per_iteration · flight.dt_s (the lockstep's deadline);
// from then on it hovers (u = 0) and says so (agent_state.at_iteration), which is what the
// simulator's sensors wait for. Unlike the lockstep, every robot starts a flight when its own
// waypoint arrives: there is no tick at which all start together. On the final waypoint: done;
// the agent then says so each firing until the simulator's clock says the mission is over.
#pragma once

#include "agent/links.hpp"

namespace vantage::agent {

int RunRealTimeCaoAgent(const AgentLinks& io, dds::Reader<msg::WaypointPubSubType>& wp_reader);

}  // namespace vantage::agent
