// What vantage-agent gives the role it runs (agent_node.cpp), built once for every role (both
// missions, lockstep and real time): the drone's id, the participant and its notifier, the
// drone's own pose and agent-state readers (its partition only) and its state and command
// writers, the watch on the simulator's clock, the scenario, the sample limits and the drop
// counter. The mission's own readers (patches and terms, or waypoints) come beside it.
#pragma once

#include "common/dds/mission_link.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::agent {

struct AgentLinks {
  int id;
  dds::Participant& participant;
  dds::Notifier& notifier;
  dds::Reader<msg::PosePubSubType>& pose_reader;
  dds::Reader<msg::AgentStatePubSubType>&
      state_reader;  ///< own partition: is the drone flown already?
  dds::Writer<msg::AgentStatePubSubType>& state_writer;
  dds::Writer<msg::VelocityCmdPubSubType>& cmd_writer;
  dds::MissionEndWatch& end;  ///< the simulator's clock: the mission's end
  const config::Scenario& s;
  const dds::Limits& limits;
  dds::DropCounter& drops;
  dds::SecondFlyerWatch& second_flyer;  ///< another process flying the drone (mission_link.hpp)
};

}  // namespace vantage::agent
