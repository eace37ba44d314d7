// vantage-coordinator: see coordinator_node.hpp for the topics and the dataflow.
#include <spdlog/spdlog.h>

#include "common/cli.hpp"
#include "common/process.hpp"
#include "coordinator/coordinator_node.hpp"

int main(int argc, char** argv) {
  using namespace vantage;
  CLI::App app{"vantage-coordinator: the importance field, the mission and the run record"};
  coordinator::CoordinatorOptions opt;
  app.add_option("--scenario", opt.scenario_path, "scenario YAML file")->required()->check(CLI::ExistingFile);
  app.add_option("--set", opt.overrides, "override a scenario value: KEY=VALUE (repeatable)");
  app.add_option("--out", opt.out_dir, "run directory")->required();
  app.add_option("--domain", opt.domain_id, "DDS domain id (default: the scenario's)")->check(CLI::Range(0, 232));
  app.add_option("--dds-interface", opt.transport.interfaces, "UDP interface IP (default: loopback only)");
  app.add_option("--dds-peer", opt.transport.peers, "unicast discovery peer IP");
  if (const auto rc = process::ParseCommandLine(app, argc, argv)) return *rc;
  process::SetupLogging("coordinator");
  process::InstallStopHandler();
  try {
    return coordinator::CoordinatorNode(opt).Run();
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return process::kExitFailure;
  }
}
