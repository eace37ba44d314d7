// vantage-agent --id N: one drone's angle-aware controller.
//
// Reads:  vantage/mission (scenario), vantage/pose (own drone), vantage/agent_state (the other
//         drones, peer to peer), vantage/importance_patch (own drone; in exact mode
//         vantage/coverage_terms, the terms of (5) the coordinator summed over φ)
//
// Pose and patch samples of other drones are dropped on arrival. A DDS content filter
// ("drone_id = N") would keep them off the wire, but on Fast DDS 2.9.1 it cut the lockstep from
// ~1,000 to ~30 ticks per second here (filtered samples seem to wait for heartbeat repair).
// Writes: vantage/agent_state (p_k, and the diagnostics of step k−1), vantage/velocity_cmd
//
// Tick k: pose p_k arrives → publish state k → once every other drone's state k and the patch
// (or terms) for k are here: u_k = QP (8) → publish u_k. At k = K the agent publishes its last state and
// leaves once it has been acknowledged.
#pragma once

#include <chrono>

#include "common/dds/participant.hpp"

namespace vantage::agent {

struct AgentOptions {
  int id = 0;
  int domain_id = 42;
  dds::TransportOptions transport;
  std::chrono::milliseconds mission_timeout{60'000};
};

class AgentNode {
 public:
  explicit AgentNode(const AgentOptions& options);
  int Run();

 private:
  AgentOptions options_;
};

}  // namespace vantage::agent
