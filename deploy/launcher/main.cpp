// vantage-launch SCENARIO.yaml [--out DIR]: see launcher.hpp.
#include "common/cli.hpp"
#include "common/dds/options.hpp"
#include "common/process.hpp"
#include "deploy/launcher/launcher.hpp"

#include <cstdio>

int main(int argc, char** argv) {
  using namespace vantage;
  CLI::App app{"vantage-launch: run a vantage mission as separate processes on this host"};
  launch::LaunchOptions opt;
  bool no_plots = false;
  std::vector<std::string> kills, restarts, coordinator_kills, simulator_kills;
  app.add_option("scenario", opt.scenario_path, "scenario YAML file")->required()->check(CLI::ExistingFile);
  app.add_option("--out", opt.out_dir, "run directory (default: runs/<name>-<time>)");
  app.add_option("--set", opt.overrides, "override a scenario value: KEY=VALUE (repeatable)");
  app.add_flag("--in-process", opt.in_process, "run the same core code in this one process (reference run)");
  app.add_flag("--no-plots", no_plots, "skip the PNG plots");
  app.add_option("--kill-agent", kills, "fault injection: SIGKILL agent N at T s of mission time, as N@T (repeatable)");
  app.add_option("--restart-agent", restarts, "fault injection: start agent N again at T s, as N@T (it rejoins)");
  app.add_option("--kill-coordinator", coordinator_kills,
                 "fault injection: SIGKILL the coordinator at T s; it is restarted from its checkpoint");
  app.add_option("--kill-simulator", simulator_kills,
                 "fault injection: SIGKILL the simulator at T s; it is restarted from its checkpoint");
  std::vector<std::string> hosts;
  app.add_option("--hosts", hosts,
                 "run the processes in these network namespaces, NS=IP each (simulator on the first, coordinator on "
                 "the second, agents round-robin; see deploy/netns/)")
      ->delimiter(',');
  vantage::dds::AddDdsOptions(app, &opt.domain_id, &opt.transport, "DDS domain id (default: the scenario's)");
  if (const auto rc = process::ParseCommandLine(app, argc, argv)) return *rc;
  if (opt.transport.identity.empty()) opt.transport.identity = "launcher";
  opt.mission_id_given = app.count("--mission-id") > 0;
  opt.plots = !no_plots;
  try {
    using Action = config::FaultSpec::Action;
    for (const auto& k : kills) opt.faults.push_back(launch::ParseAgentFault("--kill-agent", k, Action::kKill));
    for (const auto& k : restarts) opt.faults.push_back(launch::ParseAgentFault("--restart-agent", k, Action::kRestart));
    for (const auto& k : coordinator_kills)
      opt.faults.push_back(launch::ParseProcessKill("--kill-coordinator", "coordinator", k));
    for (const auto& k : simulator_kills)
      opt.faults.push_back(launch::ParseProcessKill("--kill-simulator", "simulator", k));
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "vantage-launch: %s\n", e.what());
    return process::kExitBadInput;
  }
  for (const auto& h : hosts) {
    const auto eq = h.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == h.size()) {
      std::fprintf(stderr, "vantage-launch: --hosts %s: expected NETNS=IP, e.g. vt-h1=10.77.0.11\n", h.c_str());
      return process::kExitBadInput;
    }
    opt.hosts.push_back({h.substr(0, eq), h.substr(eq + 1)});
  }
  process::InstallStopHandler();
  try {
    if (opt.in_process) return launch::Launch(opt);
    process::LeaveWithoutGoodbye();  // common/process.hpp: a clean leave can abort a peer
    process::ExitNow(launch::Launch(opt));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vantage-launch: %s\n", e.what());
    return process::kExitFailure;
  }
}
