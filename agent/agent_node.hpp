// vantage-agent --id N: one drone's angle-aware controller.
//
// Reads:  vantage/mission (scenario); in partition drone_N only: vantage/pose (own p_k, every
//         other drone's position and whether it is in the lockstep at k: the simulator plays
//         the paper's motion-capture system), vantage/importance_patch (in exact mode
//         vantage/coverage_terms, the terms of (5) the coordinator summed over φ), and
//         vantage/agent_state (only to see whether drone N is already flown)
// Writes: in partition drone_N: vantage/agent_state (p_k, and the diagnostics of step k−1),
//         vantage/velocity_cmd
//
// Tick k: pose p_k arrives → publish state k → once the patch (or terms) for k is here: u_k =
// QP (8) with the drones in the lockstep as Voronoi peers and every other drone as an
// obstacle → publish u_k. At k = K the agent publishes its last state and leaves once it has
// been acknowledged. Started late or restarted (after a SIGKILL), it joins at the newest tick
// whose pose says it is in the lockstep again.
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
