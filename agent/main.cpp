// vantage-agent --id N: see agent_node.hpp for the topics and the dataflow.
#include <spdlog/spdlog.h>

#include "agent/agent_node.hpp"
#include "common/cli.hpp"
#include "common/dds/options.hpp"
#include "common/process.hpp"

int main(int argc, char** argv) {
  using namespace vantage;
  CLI::App app{
      "vantage-agent: one drone of a mission. Angle-aware mission (Shimizu et al. 2022): its "
      "CBF/QP "
      "controller on its share of the importance field. Terrain mission, cao (Renzaglia et al. "
      "2012): "
      "it reports what its sensor sees and flies to the coordinator's waypoints. The mission comes "
      "over DDS; the agent needs only its id and the domain."};
  agent::AgentOptions opt;
  double mission_timeout_s = 60.0;
  app.add_option("--id", opt.id, "drone id (1..n)")->required()->check(CLI::Range(1, 65535));
  vantage::dds::AddDdsOptions(app, &opt.domain_id, &opt.transport);
  app.add_option("--mission-timeout", mission_timeout_s, "seconds to wait for the mission")
      ->check(CLI::PositiveNumber);
  if (const auto rc = process::ParseCommandLine(app, argc, argv)) return *rc;
  if (opt.transport.identity.empty()) opt.transport.identity = "agent_" + std::to_string(opt.id);
  opt.mission_timeout = std::chrono::milliseconds(static_cast<long>(mission_timeout_s * 1000));
  process::SetupLogging("agent-" + std::to_string(opt.id));
  process::InstallStopHandler();
  try {
    process::RunNode<agent::AgentNode>(opt);
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    process::ExitNow(process::kExitFailure);
  }
}
