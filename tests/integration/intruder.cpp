// vantage-intruder: a hostile participant for the security tests (and for trying a mission's
// defences by hand). It floods velocity commands and listens for poses until SIGTERM or
// --seconds, then writes what it achieved as JSON.
//
//   --as outsider   reads vantage/pose; commands every drone (1..--drones) from each drone's
//                   partition (those its permissions grant, with --secure: a PKI from another
//                   CA, say); without --secure, no security at all.
//   --as impostor   holds a real agent's identity (--secure PKI --identity agent_2): tries to
//                   open drone --target's partition, and commands drone --target from its own.
//   --as forger     plain mode, with the mission id: once the simulator's clock has passed tick
//                   20 (a peer joining a running mission), forges, for every drone, poses for
//                   the next ticks and the last one (member, far from where the drone is), a
//                   clock saying "done", drone --target's state (done, elsewhere), its patch with
//                   stop_tick, metrics saying "done", and now and then a 5 MB pose.
//   --as gap-forger no participant of the mission: a passive listener that reads the GUIDs and
//                   ports in the clear discovery data and, every 20 ms from a plain UDP socket,
//                   forges for every writer of every vantage process (renewed and restarted
//                   ones as they are discovered) a GAP for 1..10⁶ and a HEARTBEAT at 5,000 to
//                   every other vantage process (common/dds/rtps_guard.hpp, docs/faults.md).
//   --as done-insider
//                   plain mode (or an agent's bundle under --secure), with the mission id:
//                   says drone --own is done (tick 10⁹) from before the mission starts and every
//                   20 ms after, kept for late joiners by the topic's transient-local durability
//                   (an agent's first state is ready, never done: dds::DrainAgentStates).
//   --as participant-flood
//                   no participant of the mission: hears a vantage process's announcement on an
//                   unused initial peer's port and, from one plain UDP socket, announces
//                   --participants invented participants (copies of it under fresh GUID
//                   prefixes) to every vantage process, --rounds times a second apart, the same
//                   ones each round (a discovery flood: docs/security.md).
#include <signal.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "common/cli.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/liveness.hpp"
#include "common/dds/options.hpp"
#include "common/dds/participant.hpp"
#include "common/process.hpp"
#include "tests/integration/gap_forger.hpp"
#include "vantagePubSubTypes.h"

namespace vantage {
namespace {

// --as forger: what a plain-mode peer with the mission id can say in every role but the agents'
// own commands (the outsider's). Returns how many samples of each kind it wrote.
nlohmann::json Forge(dds::Participant& p, int drones, int target, double seconds) {
  dds::Notifier n;
  dds::Reader<msg::ClockPubSubType> clock(p, dds::topic::kClock, dds::qos::Clock(), &n);
  dds::Writer<msg::ClockPubSubType> clock_w(p, dds::topic::kClock, dds::qos::Clock());
  dds::Writer<msg::MetricsPubSubType> metrics_w(p, dds::topic::kMetrics, dds::qos::Metrics());
  dds::PerDroneWriter<msg::PosePubSubType> pose_w(p, dds::topic::kPose, dds::qos::Lockstep(),
                                                  drones);
  dds::PerDroneWriter<msg::ImportancePatchPubSubType> patch_w(p, dds::topic::kImportancePatch,
                                                              dds::qos::Lockstep(), drones);
  dds::Writer<msg::AgentStatePubSubType> state_w(p, dds::topic::kAgentState, dds::qos::AgentState(),
                                                 dds::DronePartition(target));
  std::int64_t k = -1, poses = 0, clocks = 0, states = 0, patches = 0, metrics = 0, huge = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!process::StopRequested() && std::chrono::steady_clock::now() < end) {
    for (auto& c : clock.Drain()) {
      if (!dds::SameParticipant(c.publication, clock_w.handle()))
        k = std::max<std::int64_t>(k, c.msg.tick());
    }
    if (k < 20) {
      n.WaitFor(std::chrono::milliseconds(20));
      continue;
    }
    for (int d = 1; d <= drones; ++d) {
      for (std::int64_t t : {k + 1, k + 2, k + 3, std::int64_t{1} << 20}) {
        dds::PoseData pose{d, t, {0.05 * d, -0.05 * d}, 0.0, true, {}};
        for (int o = 1; o <= drones; ++o) {
          if (o != d) pose.others.push_back({o, {0.05 * o, -0.05 * o}, true});
        }
        pose_w.Write(d, dds::ToMsg(pose));
        ++poses;
      }
      dds::PatchData patch;
      patch.drone_id = d;
      patch.tick = k + 1;
      patch.patch = {{0, 0, 1, 1}, {0.0}};
      patch.stop_tick = k + 1;
      patch_w.Write(d, dds::ToMsg(patch));
      ++patches;
      if ((k / 100) % 5 == 0 && huge < 4 * drones) {  // a 5 MB pose: bounded readers refuse it
        dds::PoseData big{d, k + 1, {0.0, 0.0}, 0.0, true, {}};
        big.others.assign(150000, dds::PoseData::Other{d % drones + 1, {0.0, 0.0}, true});
        pose_w.Write(d, dds::ToMsg(big));
        ++huge;
      }
    }
    dds::AgentStateData st;
    st.drone_id = target;
    st.tick = k + 1;
    st.status = dds::AgentStatus::kDone;
    st.p = {-1.2, 1.2};
    state_w.Write(dds::ToMsg(st));
    ++states;
    clock_w.Write(dds::ToMsg(dds::ClockData{k + 100, 1e3, dds::RunState::kDone, 0}));
    ++clocks;
    dds::MetricsData m;
    m.tick = k + 100;
    m.ticks_total = k + 100;
    m.state = dds::RunState::kDone;
    metrics_w.Write(dds::ToMsg(m));
    ++metrics;
    n.WaitFor(std::chrono::milliseconds(5));
  }
  return {{"poses", poses},     {"clocks", clocks},   {"states", states},    {"patches", patches},
          {"metrics", metrics}, {"huge_poses", huge}, {"last_clock_tick", k}};
}

// The raw forgers (gap-forger, participant-flood): no participant of the mission, a passive
// listener that learns GUIDs and ports, and, when `capture_pid` >= 0, the announcements heard on
// that initial peer's port; then `attack(forger, report)`, the report written to `out`.
template <typename Attack>
int RawForger(int domain, int capture_pid, const std::string& out, nlohmann::json& report,
              Attack&& attack) {
  testing::GapForger forger;
  auto refused = [&](const char* why) {
    report["participant"] = why;
    std::ofstream(out) << report.dump(2) << '\n';
    return 0;
  };
  if (capture_pid >= 0 && !forger.Capture(domain, capture_pid))
    return refused("refused: cannot bind an initial peer's port to hear announcements");
  if (testing::JoinAsListener(domain, "listener", &forger) == nullptr) return refused("refused");
  attack(forger, report);
  report["participant"] = "listener";
  { std::ofstream(out) << report.dump(2) << '\n'; }
  process::ExitNow(0);  // no goodbye: a clean leave can abort a peer (process.hpp)
}

}  // namespace
}  // namespace vantage

int main(int argc, char** argv) {
  namespace dds = vantage::dds;
  namespace msg = vantage::msg;
  CLI::App app{"vantage-intruder: a hostile DDS participant for security tests"};
  int domain = 0, drones = 3, own = 2, target = 3;
  double seconds = 60.0;
  std::string as = "outsider", out;
  dds::TransportOptions transport;
  dds::AddDdsOptions(app, &domain, &transport);
  app.add_option("--as", as,
                 "outsider, impostor, forger, gap-forger, participant-flood or done-insider")
      ->check(CLI::IsMember(
          {"outsider", "impostor", "forger", "gap-forger", "participant-flood", "done-insider"}));
  int participants = 10000, rounds = 3, capture_pid = 63;
  app.add_option("--capture-pid", capture_pid,
                 "gap-forger --replay, participant-flood: hear announcements on the initial peer "
                 "port of this participant id (7400 + 250 domain + 10 + 2 id), one nobody uses")
      ->check(CLI::Range(0, 119));
  app.add_option("--participants", participants, "participant-flood: invented participants")
      ->check(CLI::Range(1, 1000000));
  app.add_option("--rounds", rounds, "participant-flood: rounds, a second apart")
      ->check(CLI::Range(1, 100000));
  app.add_option("--drones", drones, "drones to command (outsider)")->check(CLI::Range(1, 1000));
  app.add_option("--own", own,
                 "impostor: the drone whose identity it holds; done-insider: the drone it says is "
                 "done")
      ->check(CLI::Range(1, 1000));
  app.add_option("--target", target, "impostor: the drone it tries to command")
      ->check(CLI::Range(1, 1000));
  bool replay = false;
  app.add_flag("--replay", replay,
               "gap-forger: hear the participants' announcements on an unused initial peer's port "
               "and replay them from the forger's socket first (then HEARTBEATs at 10^9)");
  app.add_option("--seconds", seconds, "give up after this long")->check(CLI::PositiveNumber);
  app.add_option("--out", out, "JSON report")->required();
  if (const auto rc = vantage::process::ParseCommandLine(app, argc, argv)) return *rc;
  vantage::process::SetupLogging("intruder");
  vantage::process::InstallStopHandler();
  nlohmann::json report = {{"as", as}};
  if (as == "participant-flood") {
    return vantage::RawForger(domain, capture_pid, out, report, [&](auto& forger, auto& r) {
      std::int64_t datagrams = 0;
      int done = 0;
      const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
      while (!vantage::process::StopRequested() && std::chrono::steady_clock::now() < end &&
             done < rounds) {
        const int sent =
            forger.FloodParticipants("vantage-", 0, static_cast<std::uint32_t>(participants));
        if (sent > 0) {
          datagrams += sent;
          ++done;
          spdlog::info("round {}: {} invented participants announced ({} datagrams)", done,
                       participants, sent);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(sent > 0 ? 1000 : 100));
      }
      r["rounds"] = done;
      r["flood_datagrams"] = datagrams;
    });
  }
  if (as == "gap-forger") {
    return vantage::RawForger(
        domain, replay ? capture_pid : -1, out, report, [&](auto& forger, auto& r) {
          std::int64_t datagrams = 0;
          const auto end =
              std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
          while (!vantage::process::StopRequested() && std::chrono::steady_clock::now() < end) {
            datagrams +=
                forger.ForgeForEveryone("vantage-", 1000000, replay ? 1000000000 : 5000, replay);
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
          }
          r["forged_datagrams"] = datagrams;
        });
  }
  try {
    dds::Participant p(domain, "intruder", transport);
    if (as == "done-insider") {
      dds::Writer<msg::AgentStatePubSubType> states(
          p, dds::topic::kAgentState, dds::qos::AgentState(), dds::DronePartition(own));
      dds::AgentStateData st;
      st.drone_id = own;
      st.tick = 1000000000;
      st.status = dds::AgentStatus::kDone;
      std::int64_t sent = 0;
      const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
      while (!vantage::process::StopRequested() && std::chrono::steady_clock::now() < end) {
        states.Write(dds::ToMsg(st));
        ++sent;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      report["participant"] = "created";
      report["done_states_sent"] = sent;
      std::ofstream(out) << report.dump(2) << '\n';
      return 0;
    }
    if (as == "forger") {
      report["forged"] = vantage::Forge(p, drones, target, seconds);
      report["participant"] = "created";
      std::ofstream(out) << report.dump(2) << '\n';
      return 0;
    }
    std::unique_ptr<dds::Reader<msg::PosePubSubType>> poses;
    std::vector<std::unique_ptr<dds::Writer<msg::VelocityCmdPubSubType>>> cmds;
    std::vector<int> commands;  // the drone id each writer claims
    if (as == "outsider") {
      // Drone 1's poses, where they are published (a rogue identity agent_1 is granted them
      // by its own CA's permissions).
      poses = std::make_unique<dds::Reader<msg::PosePubSubType>>(
          p, dds::topic::kPose, dds::qos::Lockstep(), nullptr, dds::DronePartition(1));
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
      // What its identity may read: its own drone's topics, not the target drone's (under
      // --secure the permissions decide; Fast DDS refuses the reader at creation).
      auto readable = [&](auto type_tag, const std::string& topic, int drone) {
        using PubSub = decltype(type_tag);
        try {
          dds::Reader<PubSub> r(p, topic, dds::qos::Lockstep(), nullptr,
                                dds::DronePartition(drone));
          return true;
        } catch (const std::runtime_error&) {
          return false;
        }
      };
      nlohmann::json reads = nlohmann::json::object();
      for (int drone : {own, target}) {
        const std::string key = drone == own ? "own" : "target";
        reads[key] = {
            {"pose", readable(msg::PosePubSubType{}, dds::topic::kPose, drone)},
            {"importance_patch",
             readable(msg::ImportancePatchPubSubType{}, dds::topic::kImportancePatch, drone)},
            {"coverage_terms",
             readable(msg::CoverageTermsPubSubType{}, dds::topic::kCoverageTerms, drone)},
            {"agent_state", readable(msg::AgentStatePubSubType{}, dds::topic::kAgentState, drone)}};
      }
      report["readable"] = reads;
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
