// vantage-agent, cao mission: flies its drone to the coordinator's waypoints.
//
// Reads:  vantage/pose (own: its position, and every other drone's position, lockstep
//         membership and reported waypoint iteration, relayed by the simulator),
//         vantage/waypoint (own), vantage/agent_state (own partition: is the drone flown already?)
// Writes: vantage/agent_state (position, the waypoint iteration flown to and reached),
//         vantage/velocity_cmd (3-D)
//
// Tick k: pose p_k → publish state k → the command: core::FlightCommand towards the waypoint,
// around every other drone, if at tick k-1 every drone of the lockstep (this one included) was
// heading for the iteration this one heads for now, else hover. The rule starts every flight at
// the same tick in every agent, from what the pose says alone (all agents read the same relayed
// headings), so a restarted agent needs nothing from its peers: it joins at the newest pose
// that takes it into the lockstep, hovers one tick (it reported nothing at k-1), and flies on.
// Hovering does not move a drone, so the flown positions are those of the single-process run,
// whose flights start at once; only the tick count differs. On the final waypoint: done.
#pragma once

#include "agent/links.hpp"

namespace vantage::agent {

int RunCaoAgent(const AgentLinks& io, dds::Reader<msg::WaypointPubSubType>& wp_reader);

}  // namespace vantage::agent
