// vantage-launch: runs a mission as separate OS processes on this host.
//
// Reads:  vantage/metrics (progress). Writes: nothing on DDS.
// Starts vantage-coordinator (which publishes the mission), vantage-simulator and one
// vantage-agent per drone, each with its log in RUN/logs/, shows progress (sim time, J/J0,
// ticks per second), and ends the run when the coordinator has written the summary. A process
// that dies, or a mission that makes no progress for run.stall_timeout_s, ends the run with a
// message naming it and a non-zero exit. Exit codes: common/process.hpp.
//
// Faults (scenario `faults:` and --kill-agent/--restart-agent/--kill-coordinator/
// --kill-simulator): an agent is SIGKILLed and, on request, started again (it rejoins); a
// coordinator or simulator is SIGKILLed and started again at once with --resume (it restores
// its checkpoint and write-ahead log). Each injection goes into summary.json
// ("injected_faults", with the wall-clock delay until the mission noticed it).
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
  /// Plot files to make after the run, "png", "png,pdf", …; empty: none (--no-plots).
  std::string plots = "png";
  dds::TransportOptions transport;
  /// transport.mission_id came from --mission-id; otherwise the launcher draws a fresh one
  /// (NAME-XXXXXXXX), so a second mission on the same domain never mixes with this one.
  bool mission_id_given = false;
  /// Simulated hosts (network namespaces, deploy/netns/hosts.sh) to spread the processes over.
  struct Host {
    std::string netns;
    std::string ip;
  };
  std::vector<Host> hosts;
  /// --view[=PORT]: start vantage-view on this port (0: any free one) beside the mission; −1: none.
  int view_port = -1;
  /// Fault injection from the command line, merged with the scenario's `faults:` (FaultSpec).
  std::vector<config::FaultSpec> faults;
};

/// Parses "N@T" (agent N at T seconds of mission time) for `option` (--kill-agent,
/// --restart-agent); throws std::invalid_argument naming the option and the text.
config::FaultSpec ParseAgentFault(const std::string& option, const std::string& text,
                                  config::FaultSpec::Action action);

/// Parses "T" for --kill-coordinator / --kill-simulator; throws std::invalid_argument.
config::FaultSpec ParseProcessKill(const std::string& option, const std::string& process,
                                   const std::string& text);

/// Runs the launch; returns the exit code.
int Launch(const LaunchOptions& options);

}  // namespace vantage::launch
