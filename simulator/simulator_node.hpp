// vantage-simulator: ground truth of the drones' kinematics and the mission clock.
//
// Reads:  vantage/mission (scenario), vantage/agent_state (readiness), vantage/velocity_cmd
// Writes: vantage/pose (per drone, tick k), vantage/clock
//
// Lockstep: publish p_k for every drone → wait for u_k of every drone (deadline:
// run.stall_timeout_s) → p_{k+1} = p_k + sat(u_k)·dt → publish p_{k+1} … until k = K.
#pragma once

#include <chrono>
#include <string>

#include "common/dds/participant.hpp"

namespace vantage::simulator {

struct SimulatorOptions {
  int domain_id = 42;
  dds::TransportOptions transport;
  std::chrono::milliseconds mission_timeout{60'000};
  std::string state_dir;  ///< where simulator.wal goes; empty: no checkpoint
  bool resume = false;    ///< restore from state_dir/simulator.wal
};

class SimulatorNode {
 public:
  explicit SimulatorNode(const SimulatorOptions& options);
  /// Runs the mission to the end; returns a process exit code (common/process.hpp).
  int Run();

 private:
  SimulatorOptions options_;
};

}  // namespace vantage::simulator
