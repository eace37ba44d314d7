// vantage-coordinator: owns the importance field ψ, the run record and the mission.
//
// Reads:  vantage/agent_state (every drone's p_k and the diagnostics of its step k−1), vantage/pose
//         of drone 1 only (it lists every drone: who is in the lockstep at k, where a lost drone
//         hovers)
// Writes: vantage/mission (the scenario, transient-local), vantage/importance_patch (drone i's in
//         partition drone_i; in exact mode vantage/coverage_terms instead),
//         vantage/importance_map (low rate), vantage/metrics
//
// Tick k, once every drone's state k is here (or its pose says it hovers out of the lockstep):
// log what the fold uses (OUT/state/coordinator.wal); complete metrics row k−1 with the
// diagnostics; record J_k, p_k, J_near (row k, ψ snapshot and angle record if asked); fold p_k into
// the fields (ψ_{k+1}); publish each drone's patch of ψ_{k+1} around p_k for its step k+1 — or, in
// exact mode, the terms of (5) at p_k for its step k (vantage/coverage_terms). At k = K: write
// the summary, leave. Every run.checkpoint_period_s the whole state goes to
// OUT/state/coordinator.snap; --resume loads it and replays the log's later ticks.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "common/dds/participant.hpp"

namespace vantage::coordinator {

struct CoordinatorOptions {
  std::string scenario_path;
  std::vector<std::string> overrides;
  std::string out_dir;
  int domain_id = -1;  ///< −1: the scenario's dds.domain
  dds::TransportOptions transport;
  bool resume = false;  ///< restore from OUT/state/coordinator.wal
};

class CoordinatorNode {
 public:
  explicit CoordinatorNode(const CoordinatorOptions& options);
  int Run();

 private:
  CoordinatorOptions options_;
};

}  // namespace vantage::coordinator
