// vantage-simulator: ground truth of the drones' kinematics and the mission clock.
//
// Reads:  vantage/mission (scenario), vantage/agent_state (readiness, liveliness, done) and
//         vantage/velocity_cmd, every drone's partition
// Writes: vantage/pose (drone i's in partition drone_i, with the others' positions and the
//         lockstep set), vantage/clock
//
// Lockstep: log the state of tick k (state_dir/simulator.wal) → publish p_k for every drone →
// wait for u_k of every drone in the lockstep set (deadline: run.stall_timeout_s) →
// p_{k+1} = p_k + sat(u_k)·dt → the set of k+1 is the agents alive now (a lost agent's drone
// hovers; a restarted one is back) → … until k = K. --resume starts from the log's last tick.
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
