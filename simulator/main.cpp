// vantage-simulator: see simulator_node.hpp for the topics and the dataflow.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>

#include "common/cli.hpp"
#include "common/dds/options.hpp"
#include "common/process.hpp"
#include "simulator/simulator_node.hpp"

int main(int argc, char** argv) {
  using namespace vantage;
  CLI::App app{"vantage-simulator: drone kinematics and the mission clock"};
  simulator::SimulatorOptions opt;
  double mission_timeout_s = 60.0;
  vantage::dds::AddDdsOptions(app, &opt.domain_id, &opt.transport);
  app.add_option("--mission-timeout", mission_timeout_s, "seconds to wait for the mission")
      ->check(CLI::PositiveNumber);
  app.add_option("--state-dir", opt.state_dir,
                 "directory of the simulator's checkpoint log (default: none)");
  app.add_flag("--resume", opt.resume,
               "restore the state from --state-dir and go on (after a crash)");
  if (const auto rc = process::ParseCommandLine(app, argc, argv)) return *rc;
  if (opt.transport.identity.empty()) opt.transport.identity = "simulator";
  opt.mission_timeout = std::chrono::milliseconds(static_cast<long>(mission_timeout_s * 1000));
  process::SetupLogging("simulator");
  process::InstallStopHandler();
  try {
    process::RunNode<simulator::SimulatorNode>(opt);
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    process::ExitNow(process::kExitFailure);
  }
}
