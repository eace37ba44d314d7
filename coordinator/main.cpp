// vantage-coordinator: see coordinator_node.hpp for the topics and the dataflow.
#include <spdlog/spdlog.h>

#include "common/cli.hpp"
#include "common/dds/options.hpp"
#include "common/process.hpp"
#include "coordinator/coordinator_node.hpp"

int main(int argc, char** argv) {
  using namespace vantage;
  CLI::App app{"vantage-coordinator: the importance field, the mission and the run record"};
  coordinator::CoordinatorOptions opt;
  app.add_option("--scenario", opt.scenario_path, "scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--set", opt.overrides, "override a scenario value: KEY=VALUE (repeatable)");
  app.add_option("--out", opt.out_dir, "run directory")->required();
  vantage::dds::AddDdsOptions(app, &opt.domain_id, &opt.transport,
                              "DDS domain id (default: the scenario's)");
  app.add_flag("--resume", opt.resume,
               "restore the field and the run record from OUT/state/coordinator.wal and go on "
               "(after a crash)");
  if (const auto rc = process::ParseCommandLine(app, argc, argv)) return *rc;
  if (opt.transport.identity.empty()) opt.transport.identity = "coordinator";
  process::SetupLogging("coordinator");
  process::InstallStopHandler();
  try {
    process::RunNode<coordinator::CoordinatorNode>(opt);
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    process::ExitNow(process::kExitFailure);
  }
}
