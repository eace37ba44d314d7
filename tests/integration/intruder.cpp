// vantage-intruder: a hostile participant for the security tests (and for trying a mission's
// defences by hand). It floods velocity commands and listens for poses until SIGTERM or
// --seconds, then writes what it achieved as JSON.
//
//   --as outsider   reads vantage/pose; commands every drone (1..--drones) from each drone's
//                   partition (those its permissions grant, with --secure: a PKI from another
//                   CA, say); without --secure, no security at all.
//   --as impostor   holds a real agent's identity (--secure PKI --identity agent_2): tries to
//                   open drone --target's partition, and commands drone --target from its own.
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/cli.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/options.hpp"
#include "common/dds/participant.hpp"
#include "common/process.hpp"
#include "vantagePubSubTypes.h"

int main(int argc, char** argv) {
  namespace dds = vantage::dds;
  namespace msg = vantage::msg;
  CLI::App app{"vantage-intruder: a hostile DDS participant for security tests"};
  int domain = 0, drones = 3, own = 2, target = 3;
  double seconds = 60.0;
  std::string as = "outsider", out;
  dds::TransportOptions transport;
  dds::AddDdsOptions(app, &domain, &transport);
  app.add_option("--as", as, "outsider or impostor")->check(CLI::IsMember({"outsider", "impostor"}));
  app.add_option("--drones", drones, "drones to command (outsider)")->check(CLI::Range(1, 1000));
  app.add_option("--own", own, "impostor: the drone whose identity it holds")->check(CLI::Range(1, 1000));
  app.add_option("--target", target, "impostor: the drone it tries to command")->check(CLI::Range(1, 1000));
  app.add_option("--seconds", seconds, "give up after this long")->check(CLI::PositiveNumber);
  app.add_option("--out", out, "JSON report")->required();
  if (const auto rc = vantage::process::ParseCommandLine(app, argc, argv)) return *rc;
  vantage::process::SetupLogging("intruder");
  vantage::process::InstallStopHandler();
  nlohmann::json report = {{"as", as}};
  try {
    dds::Participant p(domain, "intruder", transport);
    std::unique_ptr<dds::Reader<msg::PosePubSubType>> poses;
    std::vector<std::unique_ptr<dds::Writer<msg::VelocityCmdPubSubType>>> cmds;
    std::vector<int> commands;  // the drone id each writer claims
    if (as == "outsider") {
      poses = std::make_unique<dds::Reader<msg::PosePubSubType>>(p, dds::topic::kPose, dds::qos::Lockstep(), nullptr);
      int refused = 0;  // what its own permissions (from whatever CA) do not grant
      for (int i = 1; i <= drones; ++i) {
        try {
          cmds.push_back(std::make_unique<dds::Writer<msg::VelocityCmdPubSubType>>(
              p, dds::topic::kVelocityCmd, dds::qos::Lockstep(), dds::DronePartition(i)));
          commands.push_back(i);
        } catch (const std::runtime_error&) {
          ++refused;
        }
      }
      report["writers_refused"] = refused;
      report["writers"] = cmds.size();
    } else {
      bool refused = false;
      try {
        dds::Writer<msg::VelocityCmdPubSubType> w(p, dds::topic::kVelocityCmd, dds::qos::Lockstep(),
                                                  dds::DronePartition(target));
      } catch (const std::runtime_error&) {
        refused = true;
      }
      report["target_partition_refused"] = refused;
      cmds.push_back(std::make_unique<dds::Writer<msg::VelocityCmdPubSubType>>(
          p, dds::topic::kVelocityCmd, dds::qos::Lockstep(), dds::DronePartition(own)));
      commands.push_back(target);
    }
    std::int64_t sent = 0, poses_read = 0;
    int pose_matched = 0, cmd_matched = 0;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (!vantage::process::StopRequested() && std::chrono::steady_clock::now() < end) {
      for (std::int64_t tick = 0; tick < 20000; tick += 100) {
        for (std::size_t w = 0; w < cmds.size(); ++w) {
          cmds[w]->Write(dds::ToMsg(dds::CommandData{commands[w], tick, {1.0, -1.0}, 0.0}));
          ++sent;
        }
      }
      for (const auto& w : cmds) cmd_matched = std::max(cmd_matched, w->matched());
      if (poses) {
        poses_read += static_cast<std::int64_t>(poses->Drain().size());
        pose_matched = std::max(pose_matched, poses->matched());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    report["sent"] = sent;
    report["poses_read"] = poses_read;
    report["pose_reader_matched"] = pose_matched;
    report["command_writers_matched"] = cmd_matched;
    report["participant"] = "created";
  } catch (const std::exception& e) {
    report["participant"] = std::string("refused: ") + e.what();
  }
  std::ofstream(out) << report.dump(2) << '\n';
  return 0;
}
