// vantage-launch SCENARIO.yaml [--out DIR]: see launcher.hpp.
#include <cstdio>

#include "common/cao_inprocess.hpp"
#include "common/cli.hpp"
#include "common/dds/options.hpp"
#include "common/process.hpp"
#include "common/scenario.hpp"
#include "deploy/launcher/launcher.hpp"

int main(int argc, char** argv) {
  using namespace vantage;
  CLI::App app{"vantage-launch: run a vantage mission as separate processes on this host"};
  launch::LaunchOptions opt;
  bool no_plots = false;
  std::vector<std::string> kills, restarts, coordinator_kills, simulator_kills;
  bool print_config = false, reference = false;
  std::string defaults_of;
  app.add_option("scenario", opt.scenario_path, "scenario YAML file")->check(CLI::ExistingFile);
  app.add_flag("--print-config", print_config,
               "print the effective scenario (every key: value, unit, meaning, default; --set "
               "applied) and exit");
  app.add_option("--mission", defaults_of,
                 "with --print-config and no scenario: print this mission's defaults")
      ->check(CLI::IsMember({"angle_aware", "cao"}));
  app.add_flag("--scenario-reference", reference,
               "print the scenario reference (docs/scenarios.md) and exit");
  app.add_option("--out", opt.out_dir, "run directory (default: runs/<name>-<time>)");
  app.add_option("--set", opt.overrides, "override a scenario value: KEY=VALUE (repeatable)");
  app.add_flag("--in-process", opt.in_process,
               "run the same core code in this one process (reference run)");
  bool real_time = false;
  app.add_flag("--real-time", real_time,
               "fly on the wall clock, nobody waiting for anybody (= --set time.mode=real_time; "
               "both missions)");
  std::vector<std::string> plot_formats{"png"};
  app.add_flag("--no-plots", no_plots, "make no plots");
  app.add_option("--plots", plot_formats,
                 "plot files to make after the run: png (a run page), pdf, svg (vector, for a "
                 "paper), e.g. png,pdf")
      ->delimiter(',')
      ->check(CLI::IsMember({"png", "pdf", "svg"}))
      ->capture_default_str();
  app.add_option("--kill-agent", kills,
                 "fault injection: SIGKILL agent N at T s of mission time, as N@T (repeatable)");
  app.add_option("--restart-agent", restarts,
                 "fault injection: start agent N again at T s, as N@T (it rejoins)");
  app.add_option(
      "--kill-coordinator", coordinator_kills,
      "fault injection: SIGKILL the coordinator at T s; it is restarted from its checkpoint");
  app.add_option(
      "--kill-simulator", simulator_kills,
      "fault injection: SIGKILL the simulator at T s; it is restarted from its checkpoint");
  app.add_option("--view", opt.view_port,
                 "watch the mission live in the browser: starts vantage-view on 127.0.0.1:PORT "
                 "(--view alone: 8080; "
                 "0: any free port); it stops with the mission (replay: vantage-view RUN_DIR)")
      ->expected(0, 1)
      ->default_str("8080")
      ->check(CLI::Range(0, 65535));
  std::vector<std::string> hosts;
  app.add_option("--hosts", hosts,
                 "run the processes in these network namespaces, NS=IP each (simulator on the "
                 "first, coordinator on "
                 "the second, agents round-robin; see deploy/netns/)")
      ->delimiter(',');
  vantage::dds::AddDdsOptions(app, &opt.domain_id, &opt.transport,
                              "DDS domain id (default: the scenario's)");
  if (const auto rc = process::ParseCommandLine(app, argc, argv)) return *rc;
  if (opt.transport.ros2_names && !opt.transport.pki_dir.empty()) {
    std::fprintf(stderr,
                 "vantage-launch: --ros2-names with --secure %s: the mission PKI's permissions "
                 "name the topics "
                 "without ROS 2's rt/ prefix; use one or the other\n",
                 opt.transport.pki_dir.c_str());
    return process::kExitBadInput;
  }
  if (real_time) opt.overrides.push_back("time.mode=real_time");
  if (reference) {
    std::fputs(config::ScenarioReference().c_str(), stdout);
    return 0;
  }
  if (!defaults_of.empty() && !print_config) {
    std::fprintf(stderr,
                 "vantage-launch: --mission %s: only with --print-config (a scenario file names "
                 "its mission)\n",
                 defaults_of.c_str());
    return process::kExitBadInput;
  }
  if (print_config) {
    if (!defaults_of.empty() && !opt.scenario_path.empty()) {
      std::fprintf(stderr,
                   "vantage-launch: --mission %s: give a scenario file or --mission, not both\n",
                   defaults_of.c_str());
      return process::kExitBadInput;
    }
    if (defaults_of.empty() && opt.scenario_path.empty()) {
      std::fprintf(
          stderr,
          "vantage-launch: --print-config needs a scenario file or --mission angle_aware|cao\n");
      return process::kExitBadInput;
    }
    try {
      const bool defaults = !defaults_of.empty();
      std::vector<std::string> overrides = opt.overrides;
      if (opt.domain_id >= 0) overrides.push_back("dds.domain=" + std::to_string(opt.domain_id));
      const config::Scenario s =
          defaults
              ? config::LoadScenarioText("mission: " + defaults_of + "\n", "defaults", overrides)
              : config::LoadScenarioFile(opt.scenario_path, overrides);
      std::fputs(
          config::DescribeScenario(s, defaults ? "the defaults of mission " + defaults_of
                                               : "effective scenario: " + opt.scenario_path +
                                                     (overrides.empty() ? "" : " with overrides"))
              .c_str(),
          stdout);
      if (s.mission == config::Mission::kCao) {
        try {  // K and α from the terrain, as the mission will derive them
          std::fputs(
              mission::DescribeDerived(s, mission::DeriveCao(s, mission::CaoTerrain(s))).c_str(),
              stdout);
        } catch (const std::invalid_argument& e) {  // the terrain file's reason
          std::fprintf(stderr, "vantage-launch: %s\n", e.what());
          return process::kExitBadInput;
        }
      }
      return 0;
    } catch (const config::ScenarioError& e) {
      std::fprintf(stderr, "vantage-launch: %s\n", e.what());
      return process::kExitBadInput;
    }
  }
  if (opt.scenario_path.empty()) {
    std::fprintf(stderr,
                 "vantage-launch: a scenario file is required (e.g. "
                 "deploy/scenarios/angle_aware_paper.yaml); "
                 "--help lists the options\n");
    return process::kExitBadInput;
  }
  if (opt.transport.identity.empty()) opt.transport.identity = "launcher";
  opt.mission_id_given = app.count("--mission-id") > 0;
  opt.plots.clear();
  if (!no_plots) {
    for (const auto& f : plot_formats) opt.plots += (opt.plots.empty() ? "" : ",") + f;
  }
  try {
    using Action = config::FaultSpec::Action;
    for (const auto& k : kills)
      opt.faults.push_back(launch::ParseAgentFault("--kill-agent", k, Action::kKill));
    for (const auto& k : restarts)
      opt.faults.push_back(launch::ParseAgentFault("--restart-agent", k, Action::kRestart));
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
      std::fprintf(stderr, "vantage-launch: --hosts %s: expected NETNS=IP, e.g. vt-h1=10.77.0.11\n",
                   h.c_str());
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
