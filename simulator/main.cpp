// vantage-simulator: see simulator_node.hpp for the topics and the dataflow.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "common/cli.hpp"
#include "common/process.hpp"
#include "simulator/simulator_node.hpp"

int main(int argc, char** argv) {
  using namespace vantage;
  CLI::App app{"vantage-simulator: drone kinematics and the mission clock"};
  simulator::SimulatorOptions opt;
  double mission_timeout_s = 60.0;
  app.add_option("--domain", opt.domain_id, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--dds-interface", opt.transport.interfaces, "UDP interface IP (default: loopback only)");
  app.add_option("--dds-peer", opt.transport.peers, "unicast discovery peer IP");
  app.add_option("--mission-timeout", mission_timeout_s, "seconds to wait for the mission")
      ->check(CLI::PositiveNumber);
  if (const auto rc = process::ParseCommandLine(app, argc, argv)) return *rc;
  opt.mission_timeout = std::chrono::milliseconds(static_cast<long>(mission_timeout_s * 1000));
  process::SetupLogging("simulator");
  process::InstallStopHandler();
  try {
    return simulator::SimulatorNode(opt).Run();
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return process::kExitFailure;
  }
}
