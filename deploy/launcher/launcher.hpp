// vantage-launch: runs a mission as separate OS processes on this host.
//
// Reads:  vantage/metrics (progress). Writes: nothing on DDS.
// Starts vantage-coordinator (which publishes the mission), vantage-simulator and one
// vantage-agent per drone, each with its log in RUN/logs/, shows progress (sim time, J/J0,
// ticks per second), and ends the run when the coordinator has written the summary. A process
// that dies, or a mission that makes no progress for run.stall_timeout_s, ends the run with a
// message naming it and a non-zero exit. Exit codes: common/process.hpp.
#pragma once

#include <string>
#include <vector>

#include "common/dds/participant.hpp"
#include "common/scenario.hpp"

namespace vantage::launch {

struct LaunchOptions {
  std::string scenario_path;
  std::vector<std::string> overrides;
  std::string out_dir;  ///< empty: runs/<name>-<timestamp>
  int domain_id = -1;   ///< −1: the scenario's
  bool in_process = false;
  bool plots = true;
  dds::TransportOptions transport;
  /// Fault injection: SIGKILL agent `drone` once the mission's time reaches `at_s`.
  struct Kill {
    int drone = 0;
    double at_s = 0.0;
  };
  std::vector<Kill> kills;
};

/// Parses "N@T" (agent N at T seconds of mission time); throws std::invalid_argument.
LaunchOptions::Kill ParseKill(const std::string& text);

/// Runs the launch; returns the exit code.
int Launch(const LaunchOptions& options);

}  // namespace vantage::launch
