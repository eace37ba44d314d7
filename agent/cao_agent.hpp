// vantage-agent, cao mission: flies its drone to the coordinator's waypoints.
//
// Reads:  vantage/pose (own), vantage/waypoint (own), vantage/agent_state (the others)
// Writes: vantage/agent_state (position, the waypoint iteration flown to and reached),
//         vantage/velocity_cmd (3-D)
//
// Tick k: pose p_k → publish state k → with every drone's state k: if every drone is heading for
// the same waypoint iteration (so that all start together, as in the single-process run), the
// command of core::FlightCommand, else hover → publish it. On the final waypoint: done.
#pragma once

#include "common/dds/mission_link.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::agent {

int RunCaoAgent(int id, dds::Participant& participant, dds::Notifier& notifier,
                dds::Reader<msg::PosePubSubType>& pose_reader, dds::Reader<msg::AgentStatePubSubType>& state_reader,
                dds::Writer<msg::AgentStatePubSubType>& state_writer,
                dds::Writer<msg::VelocityCmdPubSubType>& cmd_writer, const dds::MissionInfo& mission);

}  // namespace vantage::agent
