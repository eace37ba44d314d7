// The whole lockstep loop over DDS: vantage-launch runs the paper scenario as separate
// processes (simulator, coordinator, three agents) on this host, and the benchmark reports
// the mission's ticks per second from summary.json and each process's peak memory from
// processes.json. One iteration = one 200 s mission (4,000 ticks). Beside it the raw ping-pong
// ceiling (BM_RawPingPong, below). Not asserted anywhere.
#include <benchmark/benchmark.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "common/dds/participant.hpp"
#include "common/dds/qos.hpp"
#include "tests/test_domains.hpp"
#include "vantagePubSubTypes.h"

namespace {

double g_lockstep_tps = 0.0;  // BM_LockstepOverDds's ticks per second, for BM_RawPingPong

void BM_LockstepOverDds(benchmark::State& state) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("vantage_bench_" + std::to_string(getpid())))
          .string();
  const std::string domain = std::to_string(vantage::test_domains::ReservedDomainBlock(100, 20, 6));
  double tps = 0, rss_coord = 0, rss_agent = 0, rss_sim = 0;
  for (auto _ : state) {
    const pid_t pid = fork();
    if (pid == 0) {
      freopen("/dev/null", "w", stdout);
      const std::string exe = std::string(VANTAGE_BIN_DIR) + "/vantage-launch";
      const std::string scenario =
          std::string(VANTAGE_SOURCE_DIR) + "/deploy/scenarios/angle_aware_paper.yaml";
      execl(exe.c_str(), exe.c_str(), scenario.c_str(), "--out", dir.c_str(), "--domain",
            domain.c_str(), "--no-plots", static_cast<char*>(nullptr));
      _exit(127);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
      state.SkipWithError("vantage-launch failed");
      break;
    }
    std::ifstream s(dir + "/summary.json");
    tps = nlohmann::json::parse(s).value("ticks_per_second", 0.0);
    std::ifstream p(dir + "/processes.json");
    for (const auto& proc : nlohmann::json::parse(p)) {
      const double mb = proc["max_rss_kb"].get<double>() / 1024.0;
      const std::string role = proc["role"];
      if (role == "coordinator") rss_coord = mb;
      if (role == "simulator") rss_sim = mb;
      if (role.rfind("agent", 0) == 0) rss_agent = std::max(rss_agent, mb);
    }
  }
  state.counters["ticks_per_s"] = tps;
  g_lockstep_tps = tps;
  state.counters["coordinator_MB"] = rss_coord;
  state.counters["simulator_MB"] = rss_sim;
  state.counters["agent_MB"] = rss_agent;
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_LockstepOverDds)->Iterations(3)->Unit(benchmark::kSecond)->UseRealTime();

// The ceiling of the lockstep's critical path, in the same run: a raw ping-pong between two
// processes over the same transport (vantage's participant: UDP on loopback) and the same QoS
// (qos::Lockstep, in a drone's partition) — a Pose out, a VelocityCmd back, the next Pose only
// when the reply came: one simulator → agent → simulator round trip, which is what one
// lockstep tick must at least cost. Counter round_trips_per_s; round_trips_per_tick divides it
// by BM_LockstepOverDds's ticks_per_s (run in the same process, before this one), so the
// lockstep's figure reads on any machine: 1 would be a tick at the transport's ceiling.
void BM_RawPingPong(benchmark::State& state) {
  namespace dds = vantage::dds;
  namespace msg = vantage::msg;
  const int domain = vantage::test_domains::ReservedDomainBlock(100, 20, 6) + 1;
  const int rounds = static_cast<int>(state.range(0));
  const pid_t child = fork();
  if (child == 0) {  // the agent's side: answer each pose with a command of its tick
    dds::Participant p(domain, "pingpong-agent", dds::TransportOptions{});
    dds::Notifier notifier;
    dds::Reader<msg::PosePubSubType> poses(p, dds::topic::kPose, dds::qos::Lockstep(), &notifier,
                                           dds::DronePartition(1));
    dds::Writer<msg::VelocityCmdPubSubType> cmds(p, dds::topic::kVelocityCmd, dds::qos::Lockstep(),
                                                 dds::DronePartition(1));
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < give_up) {
      for (auto& sample : poses.Drain()) {
        if (sample.msg.tick() < 0) _exit(0);
        msg::VelocityCmd c;
        c.drone_id(1);
        c.tick(sample.msg.tick());
        cmds.Write(c);
      }
      notifier.WaitFor(std::chrono::milliseconds(20));
    }
    _exit(1);
  }
  dds::Participant p(domain, "pingpong-simulator", dds::TransportOptions{});
  dds::Notifier notifier;
  dds::Writer<msg::PosePubSubType> poses(p, dds::topic::kPose, dds::qos::Lockstep(),
                                         dds::DronePartition(1));
  dds::Reader<msg::VelocityCmdPubSubType> cmds(p, dds::topic::kVelocityCmd, dds::qos::Lockstep(),
                                               &notifier, dds::DronePartition(1));
  const auto matched_by = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while ((poses.matched() == 0 || cmds.matched() == 0) &&
         std::chrono::steady_clock::now() < matched_by)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  auto round_trip = [&](std::int64_t tick) {
    msg::Pose m;
    m.drone_id(1);
    m.tick(tick);
    poses.Write(m);
    while (true) {
      for (auto& sample : cmds.Drain())
        if (sample.msg.tick() == tick) return;
      notifier.WaitFor(std::chrono::milliseconds(20));
    }
  };
  double rtps = 0.0;
  std::int64_t tick = 0;
  if (poses.matched() == 0 || cmds.matched() == 0) {
    state.SkipWithError("the ping-pong processes did not match");
  } else {
    for (int i = 0; i < 50; ++i) round_trip(tick++);  // warm-up
    for (auto _ : state) {
      const auto t0 = std::chrono::steady_clock::now();
      for (int i = 0; i < rounds; ++i) round_trip(tick++);
      rtps = rounds / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  }
  msg::Pose stop;
  stop.drone_id(1);
  stop.tick(-1);
  poses.Write(stop);
  poses.WaitForAcks(std::chrono::milliseconds(1000));
  waitpid(child, nullptr, 0);
  state.counters["round_trips_per_s"] = rtps;
  if (g_lockstep_tps > 0) state.counters["round_trips_per_tick"] = rtps / g_lockstep_tps;
}
BENCHMARK(BM_RawPingPong)->Arg(4000)->Iterations(3)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
