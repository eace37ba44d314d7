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
  std::vector<std::string> kills;
  app.add_option("scenario", opt.scenario_path, "scenario YAML file")->required()->check(CLI::ExistingFile);
  app.add_option("--out", opt.out_dir, "run directory (default: runs/<name>-<time>)");
  app.add_option("--set", opt.overrides, "override a scenario value: KEY=VALUE (repeatable)");
  app.add_flag("--in-process", opt.in_process, "run the same core code in this one process (reference run)");
  app.add_flag("--no-plots", no_plots, "skip the PNG plots");
  app.add_option("--kill-agent", kills, "fault injection: SIGKILL agent N at T s of mission time, as N@T (repeatable)");
  vantage::dds::AddDdsOptions(app, &opt.domain_id, &opt.transport, "DDS domain id (default: the scenario's)");
  if (const auto rc = process::ParseCommandLine(app, argc, argv)) return *rc;
  opt.plots = !no_plots;
  try {
    for (const auto& k : kills) opt.kills.push_back(launch::ParseKill(k));
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "vantage-launch: %s\n", e.what());
    return process::kExitBadInput;
  }
  process::InstallStopHandler();
  try {
    return launch::Launch(opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vantage-launch: %s\n", e.what());
    return process::kExitFailure;
  }
}
