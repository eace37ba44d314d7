// What vantage-simulator gives the role it runs (simulator_node.cpp): the participant and its
// notifier, the clock and pose writers, the command and agent-state readers, the mission, and
// where the state log goes. Every simulator role (both missions, lockstep and real time)
// takes these and nothing else from the node.
#pragma once

#include <string>

#include "common/dds/mission_link.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::simulator {

struct SimulatorLinks {
  dds::Participant& participant;
  dds::Notifier& notifier;
  dds::Writer<msg::ClockPubSubType>& clock_writer;
  dds::PerDroneWriter<msg::PosePubSubType>& pose_writer;
  dds::Reader<msg::VelocityCmdPubSubType>& cmd_reader;
  dds::Reader<msg::AgentStatePubSubType>& state_reader;
  const dds::MissionInfo& mission;
  std::string state_dir;  ///< where simulator.wal goes; empty: no checkpoint
  bool resume = false;    ///< restore from state_dir/simulator.wal
};

}  // namespace vantage::simulator
