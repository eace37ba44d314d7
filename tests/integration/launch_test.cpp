// Real processes on localhost: vantage-launch starting the simulator, the coordinator and the
// agents, each test on its own DDS domain (from the pid), with deadlines on everything.
#include <arpa/inet.h>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>
#include <fastrtps/utils/IPLocator.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/convert.hpp"
#include "common/dds/participant.hpp"
#include "tests/integration/gap_forger.hpp"
#include "tests/test_domains.hpp"
#include "vantagePubSubTypes.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const std::string kBin = VANTAGE_BIN_DIR;
const std::string kPaper =
    std::string(VANTAGE_SOURCE_DIR) + "/deploy/scenarios/angle_aware_paper.yaml";

// Offsets 0..19 of a block of 20 domains this process holds (tests/test_domains.hpp): no other
// test process on the machine uses them while it runs.
int Domain(int offset) { return vantage::test_domains::ReservedDomainBlock(100, 20, 6) + offset; }

// A fresh directory for a test's run; DIR.out files beside it are removed with it at exit.
std::string TempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("vantage_it_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  static std::vector<fs::path> made;
  if (made.empty()) {
    std::atexit([] {
      for (const auto& d : made) {
        if (fs::exists(d)) continue;  // a failed test's run is kept for a look
        for (const auto& e : fs::directory_iterator(d.parent_path())) {
          if (e.path().filename().string().rfind(d.filename().string() + ".", 0) == 0)
            fs::remove(e.path());
        }
      }
    });
  }
  made.push_back(dir);
  return dir.string();
}

// Removes a test's run directory, unless the test has failed: then it stays, with its logs, and
// its path is printed (a failure under load must be diagnosable from what it leaves).
void KeepIfFailed(const std::string& dir) {
  if (!::testing::Test::HasFailure()) {
    fs::remove_all(dir);
  } else if (fs::exists(dir)) {
    std::fprintf(stderr, "kept for a look: %s\n", dir.c_str());
  }
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Proc {
  pid_t pid = -1;
  std::string out;  // file holding stdout+stderr
};

Proc Start(const std::vector<std::string>& argv, const std::string& out) {
  Proc p;
  p.out = out;
  p.pid = fork();
  if (p.pid == 0) {
    FILE* f = std::fopen(out.c_str(), "w");
    if (f) {
      dup2(fileno(f), 1);
      dup2(fileno(f), 2);
    }
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  return p;
}

// Waits for the process with a deadline; kills it (and fails) when the deadline passes.
int Wait(const Proc& p, std::chrono::seconds deadline) {
  const auto end = Clock::now() + deadline;
  while (Clock::now() < end) {
    int st = 0;
    if (waitpid(p.pid, &st, WNOHANG) == p.pid)
      return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(p.pid, SIGTERM);  // first the chance to clean up (run_multihost.sh removes its namespaces)
  const auto grace = Clock::now() + std::chrono::seconds(15);
  int st = 0;
  while (Clock::now() < grace && waitpid(p.pid, &st, WNOHANG) != p.pid) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (Clock::now() >= grace) {
    kill(p.pid, SIGKILL);
    waitpid(p.pid, nullptr, 0);
  }
  ADD_FAILURE() << "process " << p.pid << " did not finish within " << deadline.count() << " s";
  return -1;
}

// The pid of a child of `parent` whose command line contains `needle`, or -1.
pid_t ChildWith(pid_t parent, const std::string& needle) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string stat = Slurp(e.path() / "stat");
    const auto close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    char state;
    pid_t ppid;
    rest >> state >> ppid;
    if (ppid != parent) continue;
    std::string cmd = Slurp(e.path() / "cmdline");
    for (char& c : cmd)
      if (c == '\0') c = ' ';
    if (cmd.find(needle) != std::string::npos) return std::stoi(name);
  }
  return -1;
}

// The paper mission's processes under `launcher`: coordinator, simulator, agents 1-3 (0: not
// found).
std::vector<pid_t> PaperChildren(pid_t launcher) {
  std::vector<pid_t> out;
  for (const char* role : {"vantage-coordinator", "vantage-simulator", "vantage-agent --id 1",
                           "vantage-agent --id 2", "vantage-agent --id 3"}) {
    out.push_back(ChildWith(launcher, role));
  }
  return out;
}

std::vector<double> Column(const std::string& csv, const std::string& name) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  std::stringstream hs(line);
  std::string cell;
  while (std::getline(hs, cell, ',')) head.push_back(cell);
  const auto col = std::find(head.begin(), head.end(), name) - head.begin();
  std::vector<double> out;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    for (int i = 0; std::getline(ls, cell, ','); ++i)
      if (i == col) out.push_back(std::stod(cell));
  }
  return out;
}

// Waits (up to `limit`) until the file at `path` holds `text`; whether it does.
bool WaitForText(const std::string& path, const std::string& text,
                 std::chrono::seconds limit = std::chrono::seconds(30)) {
  const auto end = Clock::now() + limit;
  while (Slurp(path).find(text) == std::string::npos) {
    if (Clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

// Waits (up to a minute) until the run's metrics.csv holds `rows` rows: the mission is ticking.
void WaitForRows(const std::string& dir, std::size_t rows) {
  const auto end = Clock::now() + std::chrono::seconds(60);
  while (Clock::now() < end && Column(Slurp(dir + "/metrics.csv"), "J").size() < rows) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

TEST(Launch, ShortPaperRunAsProcessesMatchesTheInProcessRunTickForTick) {
  const std::string mp = TempDir("mp"), ip = TempDir("ip");
  const std::string domain = std::to_string(Domain(0));
  const Proc launch = Start({kBin + "/vantage-launch", kPaper, "--out", mp, "--domain", domain,
                             "--set", "time.duration_s=30", "--no-plots"},
                            mp + ".out");
  ASSERT_EQ(Wait(launch, std::chrono::seconds(120)), 0) << Slurp(mp + ".out");
  const Proc ref = Start({kBin + "/vantage-launch", kPaper, "--out", ip, "--in-process", "--set",
                          "time.duration_s=30", "--no-plots"},
                         ip + ".out");
  ASSERT_EQ(Wait(ref, std::chrono::seconds(60)), 0) << Slurp(ip + ".out");

  const std::string a = Slurp(mp + "/metrics.csv"), b = Slurp(ip + "/metrics.csv");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b) << "multi-process and in-process metrics.csv differ";
  const auto J = Column(a, "J");
  ASSERT_EQ(J.size(), 600u);
  for (std::size_t i = 1; i < J.size(); ++i) ASSERT_LE(J[i], J[i - 1]) << "tick " << i;
  const auto summary = nlohmann::json::parse(Slurp(mp + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  EXPECT_EQ(summary["mode"], "multi_process");
  EXPECT_GE(summary["min_separation_m"].get<double>(), 0.5 - 0.005);
  EXPECT_LT(summary["final_J_ratio"].get<double>(), 0.2);
  EXPECT_GT(summary["ticks_per_second"].get<double>(), 0.0);
  const auto ref_summary = nlohmann::json::parse(Slurp(ip + "/summary.json"));
  EXPECT_EQ(summary["final_J_ratio"], ref_summary["final_J_ratio"]);
  EXPECT_EQ(summary["min_separation_m"], ref_summary["min_separation_m"]);
  for (int i = 1; i <= 3; ++i) {
    EXPECT_TRUE(fs::exists(mp + "/logs/agent_" + std::to_string(i) + ".log"));
  }
  KeepIfFailed(mp);
  KeepIfFailed(ip);
}

// Runs the paper scenario with `overrides` as processes and in one process; returns both
// summaries after checking that metrics.csv is byte-identical.
std::pair<nlohmann::json, nlohmann::json> ProcessesAgainstInProcess(
    const std::string& name, int domain, const std::vector<std::string>& overrides,
    const std::string& scenario = kPaper, const std::string& metrics = "metrics.csv") {
  const std::string mp = TempDir(name + "_mp"), ip = TempDir(name + "_ip");
  std::vector<std::string> a = {kBin + "/vantage-launch", scenario,    "--out", mp, "--domain",
                                std::to_string(domain),   "--no-plots"};
  std::vector<std::string> b = {kBin + "/vantage-launch", scenario,    "--out", ip,
                                "--in-process",           "--no-plots"};
  for (const auto& o : overrides) {
    a.insert(a.end(), {"--set", o});
    b.insert(b.end(), {"--set", o});
  }
  const Proc pa = Start(a, mp + ".out");
  EXPECT_EQ(Wait(pa, std::chrono::seconds(180)), 0) << Slurp(mp + ".out");
  const Proc pb = Start(b, ip + ".out");
  EXPECT_EQ(Wait(pb, std::chrono::seconds(180)), 0) << Slurp(ip + ".out");
  EXPECT_FALSE(Slurp(mp + "/" + metrics).empty());
  EXPECT_EQ(Slurp(mp + "/" + metrics), Slurp(ip + "/" + metrics)) << name << ": runs differ";
  auto sa = nlohmann::json::parse(Slurp(mp + "/summary.json"));
  auto sb = nlohmann::json::parse(Slurp(ip + "/summary.json"));
  KeepIfFailed(mp);
  KeepIfFailed(ip);
  return {sa, sb};
}

TEST(Launch, ExactModeAsProcessesMatchesTheInProcessRun) {
  const auto [mp, ip] =
      ProcessesAgainstInProcess("exact", Domain(3), {"field=exact", "time.duration_s=3"});
  EXPECT_TRUE(mp["completed"].get<bool>());
  EXPECT_EQ(mp["field"], "exact");
  EXPECT_EQ(mp["share_5d_below_0_1"], ip["share_5d_below_0_1"]);
  EXPECT_GT(mp["share_5d_below_0_1"].get<double>(), 0.0);
  EXPECT_LT(mp["final_J_ratio"].get<double>(), 1.0);
}

// The paper's own choices (nearest-only collision barrier, no field barrier, β(b) = b) as
// processes, with the simulator's filter off (the paper's flight, pairs below d_ca) and on: the
// same rows as the in-process run, the unsafe_steps column included, and the same counts.
TEST(Launch, ThePapersChoicesAsProcessesMatchTheInProcessRunWithTheFilterOffOrOn) {
  for (const std::string filter : {"off", "refuse"}) {
    const auto [mp, ip] = ProcessesAgainstInProcess(
        "paper_choices_" + filter, Domain(4),
        {"safety.collision_mode=nearest", "safety.boundary=false", "safety.collision_gain=1",
         "safety.filter=" + filter, "time.duration_s=60"});
    EXPECT_TRUE(mp["completed"].get<bool>());
    EXPECT_EQ(mp["unsafe_steps"], ip["unsafe_steps"]);
    EXPECT_EQ(mp["refused_steps"], ip["refused_steps"]);
    EXPECT_GT(mp["unsafe_steps"].get<std::int64_t>(), 0) << filter;
    EXPECT_EQ(mp["refused_steps"].get<std::int64_t>(),
              filter == "off" ? 0 : mp["unsafe_steps"].get<std::int64_t>());
    EXPECT_EQ(mp["min_separation_m"], ip["min_separation_m"]);
  }
}

// The mapping pilot's survey (controller: lawnmower) as processes: each agent flies its block of
// lanes (every agent plans the same survey), the same rows as the in-process run.
TEST(Launch, TheLawnmowerAsProcessesMatchesTheInProcessRun) {
  const auto [mp, ip] = ProcessesAgainstInProcess("lawnmower", Domain(6),
                                                  {"controller=lawnmower", "time.duration_s=30"});
  EXPECT_TRUE(mp["completed"].get<bool>());
  EXPECT_EQ(mp["final_J_ratio"], ip["final_J_ratio"]);
  EXPECT_LT(mp["final_J_ratio"].get<double>(),
            0.5);  // the lanes cross the target: importance falls
  EXPECT_EQ(mp["unsafe_steps"].get<std::int64_t>(), 0);  // the blocks keep the drones apart
}

TEST(Launch, CompletionModeEndsTheMissionAtTheTargetAcrossProcesses) {
  const auto [mp, ip] = ProcessesAgainstInProcess(
      "completion", Domain(4),
      {"completion.enabled=true", "completion.target_J_ratio=0.05", "time.duration_s=100"});
  EXPECT_TRUE(mp["completed"].get<bool>());
  EXPECT_EQ(mp["stop_reason"], "completion target reached");
  EXPECT_LT(mp["final_J_ratio"].get<double>(), 0.05);
  EXPECT_EQ(mp["final_t_s"], ip["final_t_s"]);
  EXPECT_LT(mp["final_t_s"].get<double>(), 100.0);
}

TEST(Launch, CaoPaperCaseAsProcessesMatchesTheInProcessRun) {
  const std::string scenario = std::string(VANTAGE_SOURCE_DIR) + "/deploy/scenarios/cao_iv1_1.yaml";
  const auto [mp, ip] = ProcessesAgainstInProcess("cao", Domain(5), {"run.iterations=40"}, scenario,
                                                  "cao_metrics.csv");
  EXPECT_EQ(mp["mode"], "multi_process");
  EXPECT_EQ(mp["constraint_violations"], 0);
  EXPECT_EQ(mp["final_coverage_percent"], ip["final_coverage_percent"]);
  EXPECT_GT(mp["final_coverage_percent"].get<double>(),
            mp["initial_coverage_percent"].get<double>());
}

// A rogue participant on the mission's domain publishes malformed samples on every topic the
// processes read; each is dropped and counted, and the run is the in-process run to the byte.
TEST(Launch, HostileSamplesAreDroppedAndTheMissionIsUnharmed) {
  const std::string mp = TempDir("rogue_mp"), ip = TempDir("rogue_ip");
  const int domain = Domain(7);
  const Proc launch =
      Start({kBin + "/vantage-launch", kPaper, "--out", mp, "--domain", std::to_string(domain),
             "--set", "time.duration_s=60", "--no-plots", "--mission-id", "hostile-test"},
            mp + ".out");
  {
    vantage::dds::TransportOptions
        in_mission;  // a rogue that knows the mission id (it is no secret)
    in_mission.mission_id = "hostile-test";
    vantage::dds::Participant rogue(domain, "rogue", in_mission);
    // In drone 1's partition, which without --secure anyone may claim: what it says for other
    // drones must still be refused.
    vantage::dds::Writer<vantage::msg::AgentStatePubSubType> states(
        rogue, vantage::dds::topic::kAgentState, vantage::dds::qos::AgentState(),
        vantage::dds::DronePartition(1));
    vantage::dds::Writer<vantage::msg::VelocityCmdPubSubType> cmds(
        rogue, vantage::dds::topic::kVelocityCmd, vantage::dds::qos::Lockstep(),
        vantage::dds::DronePartition(1));
    vantage::dds::Writer<vantage::msg::PosePubSubType> poses(rogue, vantage::dds::topic::kPose,
                                                             vantage::dds::qos::Lockstep(),
                                                             vantage::dds::DronePartition(1));
    vantage::dds::Writer<vantage::msg::ImportancePatchPubSubType> patches(
        rogue, vantage::dds::topic::kImportancePatch, vantage::dds::qos::Lockstep(),
        vantage::dds::DronePartition(2));
    // Until the mission is over (or a minute passes), so the flood overlaps the whole run.
    const auto end = Clock::now() + std::chrono::seconds(60);
    int sent = 0, status = 0;
    bool exited = false;
    while (Clock::now() < end && !(exited = waitpid(launch.pid, &status, WNOHANG) == launch.pid)) {
      vantage::dds::AgentStateData st;
      st.drone_id = 99;  // not a drone of this mission
      st.tick = 5;
      states.Write(vantage::dds::ToMsg(st));
      st.drone_id = 1;
      st.p = {NAN, 0.0};  // non-finite
      states.Write(vantage::dds::ToMsg(st));
      vantage::dds::CommandData c{2, 1'000'000'000, {0.1, 0.1}, 0.0};  // a tick far in the future
      cmds.Write(vantage::dds::ToMsg(c));
      c = {3, 10, {INFINITY, 0.0}, 0.0};
      cmds.Write(vantage::dds::ToMsg(c));
      c = {3, 10, {0.1, 0.1}, 0.0};  // well-formed, but drone 3's command from drone 1's partition
      cmds.Write(vantage::dds::ToMsg(c));
      st.drone_id = 2;  // well-formed, but drone 2's state from drone 1's partition
      st.p = {0.0, 0.0};
      states.Write(vantage::dds::ToMsg(st));
      poses.Write(
          vantage::dds::ToMsg(vantage::dds::PoseData{1, 3, {1e9, 0.0}, 1.0}));  // out of range
      vantage::dds::PatchData pd;
      pd.drone_id = 2;
      pd.tick = 4;
      pd.patch.window = {90, 90, 200, 200};  // outside the grid
      pd.patch.values.assign(50, 1.0);
      patches.Write(vantage::dds::ToMsg(pd));
      sent += 8;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    EXPECT_GT(sent, 100);
    std::printf("hostile samples published into the running mission: %d\n", sent);
    if (!exited) {  // the mission should long be over
      kill(launch.pid, SIGKILL);
      waitpid(launch.pid, nullptr, 0);
    }
    ASSERT_TRUE(exited && WIFEXITED(status) && WEXITSTATUS(status) == 0) << Slurp(mp + ".out");
  }
  const Proc ref = Start({kBin + "/vantage-launch", kPaper, "--out", ip, "--in-process", "--set",
                          "time.duration_s=60", "--no-plots"},
                         ip + ".out");
  ASSERT_EQ(Wait(ref, std::chrono::seconds(60)), 0);
  EXPECT_EQ(Slurp(mp + "/metrics.csv"), Slurp(ip + "/metrics.csv"));
  const auto summary = nlohmann::json::parse(Slurp(mp + "/summary.json"));
  EXPECT_GT(summary["dropped_samples"].get<int>(), 0);  // the coordinator's own count
  std::string logs;
  for (const char* f : {"simulator", "agent_1", "agent_2", "agent_3", "coordinator"})
    logs += Slurp(mp + "/logs/" + f + ".log");
  EXPECT_NE(logs.find("dropped a sample on vantage/velocity_cmd"), std::string::npos);
  EXPECT_NE(logs.find("dropped a sample on vantage/importance_patch"), std::string::npos);
  EXPECT_NE(logs.find("dropped a sample on vantage/pose"), std::string::npos);
  EXPECT_NE(logs.find("drone_id 3 from a writer of drone_1"), std::string::npos);
  EXPECT_NE(logs.find("drone_id 2 from a writer of drone_1"), std::string::npos);
  KeepIfFailed(mp);
  KeepIfFailed(ip);
}

// A rogue that knows the mission id and follows the clock, in drone 1's partition (which
// without --secure anyone may claim), pre-fills drone 1's commands for the next ticks: full
// speed at drone 2, and out of the field. The simulator takes a command only for the tick whose
// poses are out, only from the participant of the drone's agent, and refuses any step that
// would break d_ca or leave the field: the mission completes, every pair keeps d_ca, every
// drone stays in the field, and the run is the crash-free one. (Before, a rogue command won the
// race for its tick, the simulator stepped before agent 1 had sent its state, and the lockstep
// stalled.) A rogue that knows the mission id floods drone 1's partition with commands stamped at
// and just ahead of the clock, towards drone 2 and alternately out of the field (drone 1 starts at
// (1, 0.2), drone 2 at (-1, -0.2)), ~5,000 a second, until `launch` exits or `seconds` pass.
// Returns how many it sent; *exited and *status say how the launcher ended.
// A participant named `name` in mission `mission_id` on `domain`, hearing the mission's clock.
struct MissionClock {
  static vantage::dds::TransportOptions InMission(const std::string& mission_id) {
    vantage::dds::TransportOptions t;
    t.mission_id = mission_id;
    return t;
  }
  MissionClock(int domain, const std::string& mission_id, const std::string& name)
      : participant(domain, name, InMission(mission_id)),
        clock(participant, vantage::dds::topic::kClock, vantage::dds::qos::Clock(), &notifier) {}
  // The newest tick heard so far.
  std::int64_t Newest() {
    for (auto& c : clock.Drain()) tick = std::max<std::int64_t>(tick, c.msg.tick());
    return tick;
  }
  vantage::dds::Participant participant;
  vantage::dds::Notifier notifier;
  vantage::dds::Reader<vantage::msg::ClockPubSubType> clock;
  std::int64_t tick = 0;
};

int FloodDrone1WithCommands(int domain, const std::string& mission_id, const Proc& launch,
                            int seconds, bool* exited, int* status) {
  MissionClock rogue(domain, mission_id, "rogue");
  vantage::dds::Writer<vantage::msg::VelocityCmdPubSubType> cmds(
      rogue.participant, vantage::dds::topic::kVelocityCmd, vantage::dds::qos::Lockstep(),
      vantage::dds::DronePartition(1));
  int sent = 0;
  const auto end = Clock::now() + std::chrono::seconds(seconds);
  while (Clock::now() < end && !(*exited = waitpid(launch.pid, status, WNOHANG) == launch.pid)) {
    const std::int64_t k = rogue.Newest();
    for (std::int64_t t = k; t < k + 5; ++t) {
      const vantage::core::Vec2 u =
          t % 2 ? vantage::core::Vec2(-0.5, -0.1) : vantage::core::Vec2(0.5, 0.0);
      cmds.Write(vantage::dds::ToMsg(vantage::dds::CommandData{1, t, u, 0.0}));
      ++sent;
    }
    rogue.notifier.WaitFor(std::chrono::milliseconds(1));
  }
  return sent;
}

TEST(Launch, ARoguesCommandsCannotBreakSeparationOrTheGeofence) {
  const std::string mp = TempDir("rogue_cmd");
  const int domain = Domain(13);
  const Proc launch =
      Start({kBin + "/vantage-launch", kPaper, "--out", mp, "--domain", std::to_string(domain),
             "--set", "time.duration_s=60", "--no-plots", "--mission-id", "rogue-cmd-test"},
            mp + ".out");
  // Beside it, a forger (vantage-intruder --as forger) that joins the running mission and
  // speaks in every other role: poses for future ticks and the last one, a clock and metrics
  // saying "done", drone 1's state, patches with stop_tick, 5 MB poses. Every process pins a
  // role to the participant first heard in it, so none of it counts.
  const Proc forger = Start({kBin + "/vantage-intruder", "--domain", std::to_string(domain),
                             "--mission-id", "rogue-cmd-test", "--as", "forger", "--target", "1",
                             "--seconds", "120", "--out", mp + ".forger.json"},
                            mp + ".forger.out");
  int status = 0;
  bool exited = false;
  const int sent = FloodDrone1WithCommands(domain, "rogue-cmd-test", launch, 90, &exited, &status);
  if (!exited) {
    kill(launch.pid, SIGKILL);
    waitpid(launch.pid, nullptr, 0);
  }
  kill(forger.pid, SIGTERM);
  EXPECT_EQ(Wait(forger, std::chrono::seconds(30)), 0);
  ASSERT_TRUE(exited && WIFEXITED(status) && WEXITSTATUS(status) == 0) << Slurp(mp + ".out");
  EXPECT_GT(sent, 1000);
  const auto forged = nlohmann::json::parse(Slurp(mp + ".forger.json"))["forged"];
  EXPECT_GT(forged["poses"].get<int>(), 1000) << forged;
  EXPECT_GT(forged["clocks"].get<int>(), 100) << forged;
  EXPECT_GT(forged["huge_poses"].get<int>(), 0) << forged;
  for (int a = 1; a <= 3; ++a) {
    const std::string agent_log = Slurp(mp + "/logs/agent_" + std::to_string(a) + ".log");
    EXPECT_NE(agent_log.find("not the simulator's"), std::string::npos) << "agent " << a;
  }
  EXPECT_NE(Slurp(mp + "/logs/coordinator.log").find("not the simulator's"), std::string::npos);
  EXPECT_NE(Slurp(mp + "/logs/simulator.log").find("not its agent's"), std::string::npos);
  const auto summary = nlohmann::json::parse(Slurp(mp + "/summary.json"));
  EXPECT_GE(summary["min_separation_m"].get<double>(), 0.5 - 1e-6);
  const std::string csv = Slurp(mp + "/metrics.csv");
  for (const char* c : {"x_1", "y_1", "x_2", "y_2", "x_3", "y_3"}) {
    for (double v : Column(csv, c)) ASSERT_TRUE(v >= -1.5 && v <= 1.5) << c << " = " << v;
  }
  const std::string log = Slurp(mp + "/logs/simulator.log");
  EXPECT_NE(log.find("from a participant that is not its agent's"), std::string::npos);
  // Every rogue command was dropped (its agent's state writer is known from start-up on): the
  // run is the in-process one to the byte.
  const std::string ip = TempDir("rogue_cmd_ip");
  ASSERT_EQ(Wait(Start({kBin + "/vantage-launch", kPaper, "--out", ip, "--in-process", "--set",
                        "time.duration_s=60", "--no-plots"},
                       ip + ".out"),
                 std::chrono::seconds(60)),
            0);
  EXPECT_EQ(csv, Slurp(ip + "/metrics.csv"));
  KeepIfFailed(mp);
  KeepIfFailed(ip);
}

// The mission `mission_id` on `domain` as its clock says: the first tick ≥ `tick` heard within
// 60 s (less if it never got there).
std::int64_t MissionTickReached(int domain, const std::string& mission_id, std::int64_t tick) {
  MissionClock watcher(domain, mission_id, "watcher");
  const auto end = Clock::now() + std::chrono::seconds(60);
  while (watcher.Newest() < tick && Clock::now() < end)
    watcher.notifier.WaitFor(std::chrono::milliseconds(1));
  return watcher.tick;
}

// Both the simulator's and the coordinator's logs in run directory `mp` say `text`.
void ExpectTheSimulatorAndCoordinatorLog(const std::string& mp, const std::string& text) {
  for (const char* log : {"/logs/simulator.log", "/logs/coordinator.log"}) {
    EXPECT_NE(Slurp(mp + log).find(text), std::string::npos) << log << ": no \"" << text << '"';
  }
}

// Calls `forge` every 20 ms until `launch` ends (120 s at most); returns its exit code.
int ForgeUntilItEnds(const Proc& launch, const std::function<void()>& forge) {
  std::atomic<bool> over{false};
  std::thread forging([&] {
    while (!over) {
      forge();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  const int rc = Wait(launch, std::chrono::seconds(120));
  over = true;
  forging.join();
  return rc;
}

// The in-process run of the paper scenario with `duration` (a --set), beside `mp`: its
// metrics.csv must be mp's to the byte.
void ExpectTheInProcessRun(const std::string& mp, const std::string& duration) {
  const std::string ip = mp + "_ip";
  ASSERT_EQ(Wait(Start({kBin + "/vantage-launch", kPaper, "--out", ip, "--in-process", "--set",
                        duration, "--no-plots"},
                       ip + ".out"),
                 std::chrono::seconds(60)),
            0);
  EXPECT_EQ(Slurp(mp + "/metrics.csv"), Slurp(ip + "/metrics.csv"));
  KeepIfFailed(ip);
}

// Plain mode, where anyone may write drone 2's partition: a rogue that knows the mission id
// says, from tick 1,500 on (agent 2 has flown for seconds), that drone 2 is running, with the
// clock's tick, every 20 ms. Agent 2 took one such state for a second process flying its drone
// and quit, and the run failed; now it logs the participant once and flies on (the simulator
// and the coordinator took the drone's role from agent 2, heard first), and the run is the
// in-process one to the byte.
TEST(Launch, AForgedRunningStateEvictsNoAgent) {
  const std::string mp = TempDir("second_flyer");
  const int domain = Domain(13);
  const std::string duration = "time.duration_s=300";
  const Proc launch =
      Start({kBin + "/vantage-launch", kPaper, "--out", mp, "--domain", std::to_string(domain),
             "--set", duration, "--no-plots", "--mission-id", "flyer-test"},
            mp + ".out");
  MissionClock rogue(domain, "flyer-test", "rogue");
  vantage::dds::Writer<vantage::msg::AgentStatePubSubType> states(
      rogue.participant, vantage::dds::topic::kAgentState, vantage::dds::qos::AgentState(),
      vantage::dds::DronePartition(2));
  int sent = 0;
  const int rc = ForgeUntilItEnds(launch, [&] {
    const std::int64_t k = rogue.Newest();
    if (k < 1500) return;
    vantage::dds::AgentStateData st;
    st.drone_id = 2;
    st.tick = k;
    st.status = vantage::dds::AgentStatus::kRunning;
    states.Write(vantage::dds::ToMsg(st));
    ++sent;
  });
  EXPECT_GT(sent, 10);
  ASSERT_EQ(rc, 0) << Slurp(mp + ".out");
  EXPECT_NE(Slurp(mp + "/logs/agent_2.log").find("a state for drone 2"), std::string::npos);
  EXPECT_TRUE(nlohmann::json::parse(Slurp(mp + "/summary.json")).at("faults").empty());
  ExpectTheInProcessRun(mp, duration);
  KeepIfFailed(mp);
}

// An insider (plain mode: anyone may write drone 2's partition; under --secure an agent_2
// bundle before its revocation) says drone 2 is done before the mission starts and goes on
// saying it every 20 ms: the simulator and the coordinator took it for drone 2's agent (the
// real one, whose duplicate check skips 'done', never noticed) and the mission failed naming
// no one.
// An agent's first state is ready, never done: the insider's are dropped, named, and the run is
// the in-process one to the byte.
TEST(Launch, AnInsidersDoneFromBeforeTheLaunchPinsNoOne) {
  const std::string mp = TempDir("done_insider");
  const int domain = Domain(14);
  const std::string duration = "time.duration_s=100";
  MissionClock rogue(domain, "done-test", "rogue");
  vantage::dds::Writer<vantage::msg::AgentStatePubSubType> states(
      rogue.participant, vantage::dds::topic::kAgentState, vantage::dds::qos::AgentState(),
      vantage::dds::DronePartition(2));
  auto say_done = [&] {
    vantage::dds::AgentStateData st;
    st.drone_id = 2;
    st.tick = 1999;  // the mission's last
    st.status = vantage::dds::AgentStatus::kDone;
    st.p = {-1.0, -0.2};
    states.Write(vantage::dds::ToMsg(st));
  };
  say_done();  // before anything of the mission runs (transient local: it is kept for them)
  const Proc launch =
      Start({kBin + "/vantage-launch", kPaper, "--out", mp, "--domain", std::to_string(domain),
             "--set", duration, "--no-plots", "--mission-id", "done-test"},
            mp + ".out");
  int sent = 1;
  const int rc = ForgeUntilItEnds(launch, [&] {
    say_done();
    ++sent;
  });
  EXPECT_GT(sent, 10);
  ASSERT_EQ(rc, 0) << Slurp(mp + ".out");
  for (const char* log : {"simulator", "coordinator"}) {
    EXPECT_NE(Slurp(mp + "/logs/" + log + ".log").find("an agent's first state is never 'done'"),
              std::string::npos)
        << log;
  }
  EXPECT_TRUE(nlohmann::json::parse(Slurp(mp + "/summary.json")).at("faults").empty());
  ExpectTheInProcessRun(mp, duration);
  KeepIfFailed(mp);
}

// Forged for agent 2's writers, to the simulator and the coordinator, every 20 ms from tick 100
// to the end, for every writer of agent 2's the listener knows (renewed ones included): a GAP for
// sequence numbers 1..10⁶ and a HEARTBEAT claiming the writers are at 5,000 with the largest
// count. Sent once, the GAP alone held the simulator's reader for seconds (~2.3 µs per sequence
// number in Fast DDS 2.9.1, gap_cost_bench) and the HEARTBEAT made the readers skip the writers'
// next ~4,800 samples, repeats included, until agent 2 renewed its writers; sent on and on, for
// the renewed writers too, it silenced the mission (it failed at the stall time-out). Now the
// readers' guard knows agent 2 speaks from another socket and drops every forged datagram whole
// (common/dds/rtps_guard.hpp), and the run is the in-process one to the byte. The listener also
// sees every process leave by its lease, none with a goodbye.
TEST(Launch, AForgerOfGapsAndHeartbeatsSilencesNoWriterAndStallsNoReader) {
  namespace fdds = eprosima::fastdds::dds;
  const std::string mp = TempDir("gap");
  const int domain = Domain(9);
  const Proc launch =
      Start({kBin + "/vantage-launch", kPaper, "--out", mp, "--domain", std::to_string(domain),
             "--set", "time.duration_s=60", "--no-plots", "--mission-id", "gap-test"},
            mp + ".out");
  vantage::testing::GapForger forger;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  auto* listener = vantage::testing::JoinAsListener(domain, "listener", &forger);
  ASSERT_NE(listener, nullptr);
  // Wait for the mission to run (its clock past tick 100), then forge once.
  ASSERT_GE(MissionTickReached(domain, "gap-test", 100), 100) << Slurp(mp + ".out");
  const std::set<std::string> topics = {"vantage/agent_state", "vantage/velocity_cmd"};
  const std::set<std::string> victims = {"vantage-simulator", "vantage-coordinator"};
  // The listener may not have learned agent 2's writers yet (discovery under load, CI run 34):
  // a forge that finds no writer sends nothing, and the loop goes on until the mission ends.
  int gaps = 0, heartbeats = 0;
  const int rc = ForgeUntilItEnds(launch, [&] {
    gaps += forger.Forge("vantage-agent-2", topics, victims, 1000000);
    heartbeats += forger.ForgeHeartbeat("vantage-agent-2", topics, victims, 5000);
  });
  EXPECT_GT(gaps, 100);
  EXPECT_GT(heartbeats, 100);
  // Every process left without a goodbye (common/process.hpp: a clean leave can abort a peer in
  // Fast DDS 2.9): each is dropped when its lease lapses, none is "removed".
  using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
  const std::vector<std::string> ours = {"vantage-coordinator", "vantage-simulator",
                                         "vantage-agent-1",     "vantage-agent-2",
                                         "vantage-agent-3",     "vantage-launch"};
  const auto until = Clock::now() + std::chrono::seconds(10);
  auto all_gone = [&] {
    const auto d = forger.departures();
    return std::all_of(ours.begin(), ours.end(), [&](const std::string& name) {
      const auto it = d.find(name);
      return it != d.end() && it->second != Status::DISCOVERED_PARTICIPANT &&
             it->second != Status::CHANGED_QOS_PARTICIPANT;
    });
  };
  while (!all_gone() && Clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  for (const auto& name : ours) {
    const auto d = forger.departures();
    ASSERT_TRUE(d.count(name)) << name;
    EXPECT_EQ(d.at(name), Status::DROPPED_PARTICIPANT) << name << " did not leave by its lease";
  }
  factory->delete_participant(listener);
  ASSERT_EQ(rc, 0) << Slurp(mp + ".out");
  ExpectTheSimulatorAndCoordinatorLog(
      mp, "dropped a datagram claiming a participant that speaks from another source");
  ExpectTheInProcessRun(mp, "time.duration_s=60");
  KeepIfFailed(mp);
}

// The issue's unprivileged forger: it binds an initial peer's port nobody uses, hears agent 2's
// announcement there and replays it, as it was, from its own socket (the guard then takes that
// socket for another of agent 2's: rtps_guard.hpp cannot tell a replay from a second
// interface), and from then on sends, every 20 ms, a HEARTBEAT firstSN = lastSN = 10⁹ and a GAP
// 1..10⁶ for each of agent 2's writers to the simulator and the coordinator.
// Before the guard bounded HEARTBEATs and the GAPs' walk, the first of them held the readers
// for seconds (Fast DDS 2.9.1 steps a reader's last-notified number up to firstSN − 1 one at a
// time) and the mission stalled. Now they are PADded, and the run is the in-process one to the
// byte.
TEST(Launch, AnAdmittedForgerOfHeartbeatsAndGapsHoldsNoReader) {
  namespace fdds = eprosima::fastdds::dds;
  const std::string mp = TempDir("hb");
  const int domain = Domain(13);
  const std::string duration = "time.duration_s=100";
  const Proc launch =
      Start({kBin + "/vantage-launch", kPaper, "--out", mp, "--domain", std::to_string(domain),
             "--set", duration, "--no-plots", "--mission-id", "hb-test"},
            mp + ".out");
  vantage::testing::GapForger forger;
  ASSERT_TRUE(forger.Capture(domain));
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  auto* listener = vantage::testing::JoinAsListener(domain, "listener", &forger);
  ASSERT_NE(listener, nullptr);
  ASSERT_GE(MissionTickReached(domain, "hb-test", 100), 100) << Slurp(mp + ".out");
  const std::set<std::string> topics = {"vantage/agent_state", "vantage/velocity_cmd",
                                        "vantage/pose"};
  const std::set<std::string> victims = {"vantage-simulator", "vantage-coordinator"};
  int announced = 0, forged = 0;
  const int rc = ForgeUntilItEnds(launch, [&] {
    announced += forger.Announce("vantage-agent-2", victims);
    forged += forger.ForgeHeartbeat("vantage-agent-2", topics, victims, 1000000000);
    forged += forger.Forge("vantage-agent-2", topics, victims, 1000000);
  });
  factory->delete_participant(listener);
  EXPECT_GT(announced, 20);  // every 20 ms over ~2–5 s of flight
  EXPECT_GT(forged, 20);
  ASSERT_EQ(rc, 0) << Slurp(mp + ".out");
  ExpectTheSimulatorAndCoordinatorLog(mp, "dropped a GAP or HEARTBEAT that claimed beyond");
  ExpectTheInProcessRun(mp, duration);
  KeepIfFailed(mp);
}

// A discovery flood from one socket, as an unprivileged user can send it: the forger hears a
// vantage process's announcement on an initial peer's port nobody uses and announces 10⁴
// invented participants (copies of it under fresh GUID prefixes, well-formed and of this
// mission) to every vantage process, three rounds a second apart. Fast DDS 2.9.1 takes each for
// a participant (a proxy, endpoint exchange, a lease): 2,000 of them stopped a plain mission,
// 500 slowed one 2.7×. The guard binds four live participants to a socket at most and refuses
// the rest whole, and the run is the in-process one to the byte.
TEST(Launch, AFloodOfInventedParticipantsFromOneSocketLeavesTheRunAsItWas) {
  // Plain, and --secure: announcements are heard before any handshake, and under --secure the
  // same flood had every agent declared lost at tick 0 (docs/faults.md).
  const std::string pki = TempDir("pki_flood");
  const std::string make = std::string(VANTAGE_SOURCE_DIR) + "/deploy/pki/make_pki.sh";
  ASSERT_EQ(std::system((make + " " + pki + " 3 > /dev/null").c_str()), 0);
  for (const bool secure : {false, true}) {
    SCOPED_TRACE(secure ? "--secure" : "plain");
    const std::string mp = TempDir(secure ? "flood_secure" : "flood");
    const int domain = Domain(13);
    const std::string duration = "time.duration_s=300";
    // The flood first: it hears the mission's first announcements and floods from the start.
    const Proc flood = Start({kBin + "/vantage-intruder", "--domain", std::to_string(domain),
                              "--as", "participant-flood", "--participants", "10000", "--rounds",
                              "3", "--seconds", "120", "--out", mp + ".flood.json"},
                             mp + ".flood.out");
    std::vector<std::string> args = {kBin + "/vantage-launch",
                                     kPaper,
                                     "--out",
                                     mp,
                                     "--domain",
                                     std::to_string(domain),
                                     "--set",
                                     duration,
                                     "--no-plots",
                                     "--mission-id",
                                     "flood-test"};
    if (secure) args.insert(args.end(), {"--secure", pki});
    const Proc launch = Start(args, mp + ".out");
    const int rc = Wait(launch, std::chrono::seconds(120));
    kill(flood.pid, SIGTERM);
    ASSERT_EQ(Wait(flood, std::chrono::seconds(30)), 0) << Slurp(mp + ".flood.out");
    const auto report = nlohmann::json::parse(Slurp(mp + ".flood.json"));
    EXPECT_GE(report["rounds"].get<int>(), 1) << report;
    // Each round to every process discovered by then (the first may find only a few).
    EXPECT_GE(report["flood_datagrams"].get<int>(), 10000 * report["rounds"].get<int>());
    ASSERT_EQ(rc, 0) << Slurp(mp + ".out");
    EXPECT_TRUE(nlohmann::json::parse(Slurp(mp + "/summary.json")).at("faults").empty())
        << Slurp(mp + "/summary.json");
    ExpectTheSimulatorAndCoordinatorLog(
        mp, "dropped a datagram from a socket that already speaks for other live participants");
    ExpectTheInProcessRun(mp, duration);
    KeepIfFailed(mp);
  }
}

// The same forger against a mission under RTPS protection (make_pki.sh --protect full): its
// discovery is encrypted, so the forger guesses agent 2's writers (user entity ids 1..24); every
// real message is wrapped (SRTPS), so the guard refuses each clear HEARTBEAT and GAP of those
// entities whole, before Fast DDS 2.9.1 would have read it (Fast DDS 2.10.3+ ignores them
// itself). The protected mission runs on, the in-process one to the byte.
TEST(Launch, UnderRtpsProtectionEveryClearForgeryIsRefused) {
  namespace fdds = eprosima::fastdds::dds;
  const std::string mp = TempDir("full"), pki = TempDir("pki_full");
  const std::string make = std::string(VANTAGE_SOURCE_DIR) + "/deploy/pki/make_pki.sh";
  ASSERT_EQ(std::system((make + " " + pki + " 3 --protect full > /dev/null").c_str()), 0);
  const int domain = Domain(14);
  const std::string duration = "time.duration_s=40";
  const Proc launch =
      Start({kBin + "/vantage-launch", kPaper, "--out", mp, "--domain", std::to_string(domain),
             "--set", duration, "--no-plots", "--secure", pki, "--mission-id", "full-test"},
            mp + ".out");
  vantage::testing::GapForger forger;
  ASSERT_TRUE(forger.Capture(domain));
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  auto* listener = vantage::testing::JoinAsListener(domain, "listener", &forger);
  ASSERT_NE(listener, nullptr);
  const std::set<std::string> victims = {"vantage-simulator", "vantage-coordinator"};
  int forged = 0;
  bool guessed = false;
  const int rc = ForgeUntilItEnds(launch, [&] {
    if (!guessed) guessed = forger.Guess("vantage-agent-2", 24, "guessed") > 0;
    forger.Announce("vantage-agent-2", victims);
    forged += forger.ForgeHeartbeat("vantage-agent-2", {"guessed"}, victims, 1000000000);
    forged += forger.Forge("vantage-agent-2", {"guessed"}, victims, 1000000);
  });
  factory->delete_participant(listener);
  EXPECT_GT(forged, 100);
  ASSERT_EQ(rc, 0) << Slurp(mp + ".out");
  ExpectTheSimulatorAndCoordinatorLog(mp,
                                      "with a clear submessage of an entity RTPS protection wraps");
  ExpectTheInProcessRun(mp, duration);
  for (const auto& d : {mp, pki}) KeepIfFailed(d);
}

// --version on every executable: the project's version (CMakeLists.txt), exit 0.
TEST(Launch, EveryExecutableSaysItsVersion) {
  const std::string dir = TempDir("version");
  fs::create_directories(dir);
  for (const char* exe : {"vantage-launch", "vantage-coordinator", "vantage-simulator",
                          "vantage-agent", "vantage-intruder"}) {
    const std::string out = dir + "/" + exe + ".out";
    EXPECT_EQ(Wait(Start({kBin + "/" + exe, "--version"}, out), std::chrono::seconds(10)), 0)
        << exe;
    EXPECT_EQ(Slurp(out), std::string("vantage ") + VANTAGE_VERSION + "\n") << exe;
  }
  KeepIfFailed(dir);
}

// Reusing --out: what the earlier run wrote is removed first (said so), so no psi snapshot,
// log or plot of it is left beside the new run's; a file of the user's stays.
TEST(Launch, ReusingOutLeavesNoFileOfTheEarlierRun) {
  const std::string dir = TempDir("reuse");
  ASSERT_EQ(
      Wait(Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--in-process", "--no-plots"},
                 dir + ".out1"),
           std::chrono::seconds(60)),
      0);
  std::set<std::string> first;
  for (const auto& e : fs::directory_iterator(dir)) first.insert(e.path().filename().string());
  ASSERT_TRUE(first.count("psi_00004000.npy")) << "the 200 s run snapshots tick 4000";
  { std::ofstream(dir + "/my_notes.txt") << "keep me\n"; }
  ASSERT_EQ(Wait(Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--in-process",
                        "--no-plots", "--set", "time.duration_s=5"},
                       dir + ".out2"),
                 std::chrono::seconds(60)),
            0);
  EXPECT_NE(Slurp(dir + ".out2").find("held an earlier run: removed its"), std::string::npos)
      << Slurp(dir + ".out2");
  EXPECT_FALSE(fs::exists(dir + "/psi_00004000.npy"));  // tick 4000 is past the 5 s run's end
  EXPECT_TRUE(fs::exists(dir + "/psi_00000000.npy"));
  EXPECT_EQ(Slurp(dir + "/my_notes.txt"), "keep me\n");
  EXPECT_EQ(Column(Slurp(dir + "/metrics.csv"), "tick").size(),
            100u);  // ticks 0..99: 5 s of 0.05 s ticks
  KeepIfFailed(dir);
}

TEST(Launch, BadScenarioIsRefusedBeforeAnythingStarts) {
  const std::string dir = TempDir("bad");
  const Proc p =
      Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--set", "coverage.sigma_m=-0.1"},
            dir + ".out");
  EXPECT_EQ(Wait(p, std::chrono::seconds(30)), 2);
  const std::string out = Slurp(dir + ".out");
  EXPECT_NE(out.find("angle_aware_paper.yaml: coverage.sigma_m: -0.1: must be > 0"),
            std::string::npos)
      << out;
  EXPECT_FALSE(fs::exists(dir + "/logs/coordinator.log"));  // no process was started
  const Proc q = Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--set", "drones.count=2",
                        "--set", "drones.start=[[0,0],[0.2,0]]"},
                       dir + ".out2");
  EXPECT_EQ(Wait(q, std::chrono::seconds(30)), 2);
  EXPECT_NE(Slurp(dir + ".out2").find("closer than safety.d_ca_m"), std::string::npos);
  const Proc r = Start({kBin + "/vantage-launch", kPaper, "--bogus-flag"}, dir + ".out3");
  EXPECT_EQ(Wait(r, std::chrono::seconds(30)), 2);
  // Faults that cannot be injected: a drone the mission lacks (in either mission), a bad T.
  const std::string cao = std::string(VANTAGE_SOURCE_DIR) + "/deploy/scenarios/cao_iv1_1.yaml";
  // XML profiles Fast DDS refuses: refused at once, also in one process (which would not read
  // them otherwise) and by a process started by hand.
  const std::string xml = dir + ".broken.xml";
  { std::ofstream(xml) << "<dds><profiles><data_writer"; }
  const std::string xml_why = "--dds-profiles: " + xml + ": Fast DDS cannot read it";
  // A profile vantage would not apply (named without the topic's prefix, or a participant's).
  const std::string unprefixed = dir + ".unprefixed.xml";
  {
    std::ofstream(unprefixed)
        << R"(<dds><profiles><data_writer profile_name="pose"/></profiles></dds>)";
  }
  const std::string participant_xml = dir + ".participant.xml";
  {
    std::ofstream(participant_xml)
        << R"(<dds><profiles><participant profile_name="p"/></profiles></dds>)";
  }
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad = {
      {{kPaper, "--dds-profiles", xml}, xml_why},
      {{kPaper, "--in-process", "--dds-profiles", xml}, xml_why},
      {{kPaper, "--dds-profiles", unprefixed},
       unprefixed + ": <data_writer profile_name=\"pose\">: names no vantage topic (did you mean "
                    "vantage/pose?)"},
      {{kPaper, "--in-process", "--dds-profiles", participant_xml},
       "<participant profile_name=\"p\">: vantage does not apply participant profiles"},
      {{kPaper, "--kill-agent", "7@10"}, "agent 7: the mission has drones 1..3"},
      {{kPaper, "--kill-agent", "2"}, "--kill-agent 2: expected N@T"},
      {{kPaper, "--kill-coordinator", "soon"}, "--kill-coordinator soon: expected T"},
      {{kPaper, "--hosts", "nohost"}, "--hosts nohost: expected NETNS=IP"},
      {{kPaper, "--in-process", "--kill-agent", "1@5"}, "fault injection needs separate processes"},
      {{cao, "--restart-agent", "5@5"}, "agent 5: the mission has drones 1..4"},
      {{kPaper, "--lease", "0.01"}, "--lease"},
  };
  int i = 0;
  for (const auto& [args, expect] : bad) {
    std::vector<std::string> argv = {kBin + "/vantage-launch"};
    argv.insert(argv.end(), args.begin(), args.end());
    argv.insert(argv.end(), {"--out", dir, "--no-plots"});
    const std::string log = dir + ".bad" + std::to_string(i++);
    EXPECT_EQ(Wait(Start(argv, log), std::chrono::seconds(30)), 2) << Slurp(log);
    EXPECT_NE(Slurp(log).find(expect), std::string::npos) << Slurp(log);
  }
  EXPECT_FALSE(fs::exists(dir + "/logs/coordinator.log"));
  const std::string agent_log = dir + ".agent";
  EXPECT_EQ(Wait(Start({kBin + "/vantage-agent", "--id", "1", "--dds-profiles", xml}, agent_log),
                 std::chrono::seconds(30)),
            2);
  EXPECT_NE(Slurp(agent_log).find(xml_why), std::string::npos) << Slurp(agent_log);
  KeepIfFailed(dir);
}

// Starts the paper scenario (150 s) as processes; once it is ticking (`rows` rows in
// metrics.csv) sends `sig` to agent 2 and returns its pid (−1 if it was not found).
pid_t SignalAgent2WhenTicking(const std::string& dir, int domain, std::size_t rows, int sig,
                              Proc* launch) {
  *launch = Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--domain",
                   std::to_string(domain), "--set", "time.duration_s=150", "--no-plots"},
                  dir + ".out");
  WaitForRows(dir, rows);
  const pid_t agent = ChildWith(launch->pid, "vantage-agent --id 2");
  if (agent > 0) kill(agent, sig);
  return agent;
}

TEST(Launch, AKilledAgentIsDroppedAndTheMissionCompletes) {
  const std::string dir = TempDir("kill");
  Proc launch;
  const pid_t agent = SignalAgent2WhenTicking(dir, Domain(1), 1000, SIGKILL, &launch);
  ASSERT_GT(agent, 0);
  EXPECT_EQ(Wait(launch, std::chrono::seconds(120)), 0) << Slurp(dir + ".out");
  const std::string out = Slurp(dir + ".out");
  EXPECT_NE(out.find("agent 2 (pid " + std::to_string(agent) + ") was killed by signal 9"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("the mission goes on without it"), std::string::npos) << out;
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  ASSERT_EQ(summary["faults"].size(), 1u);
  EXPECT_EQ(summary["faults"][0]["drone"], 2);
  const std::int64_t lost_at = summary["faults"][0]["detected_at_tick"].get<std::int64_t>();
  // From the fault on, drone 2 hovers (its position never changes) and is marked not live,
  // while the others still keep their distance from it.
  const std::string csv = Slurp(dir + "/metrics.csv");
  const auto x2 = Column(csv, "x_2"), y2 = Column(csv, "y_2"), live2 = Column(csv, "live_2");
  ASSERT_EQ(x2.size(), 3000u);
  for (std::size_t k = static_cast<std::size_t>(lost_at) + 1; k < x2.size(); ++k) {
    ASSERT_EQ(x2[k], x2[lost_at]) << k;
    ASSERT_EQ(y2[k], y2[lost_at]) << k;
    ASSERT_EQ(live2[k], 0.0) << k;
  }
  EXPECT_GE(summary["min_separation_m"].get<double>(), 0.5 - 0.005);
  EXPECT_EQ(ChildWith(launch.pid, "vantage-"), -1);  // nothing left behind
  KeepIfFailed(dir);
}

// True while `pid` exists and is not a zombie.
bool Alive(pid_t pid) {
  const std::string stat = Slurp("/proc/" + std::to_string(pid) + "/stat");
  const auto close = stat.rfind(')');
  return close != std::string::npos && close + 2 < stat.size() && stat[close + 2] != 'Z';
}

// A drone that fails to boot does not ground the team (common/boot_barrier.hpp): agent 2 killed
// at t = 0, before it announced itself, is left behind after run.boot_wait_s; the others fly
// from tick 0, drone 2 hovers at its start, out of the partition, and the restart fault (which
// never fired when the clock never started) brings its agent in.
TEST(Launch, AnAgentKilledBeforeTheFirstTickIsLeftBehindAndJoinsWhenRestarted) {
  const std::string dir = TempDir("boot");
  const Proc launch =
      Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--domain", std::to_string(Domain(9)),
             "--set", "time.duration_s=200", "--set", "run.boot_wait_s=2", "--kill-agent", "2@0",
             "--restart-agent", "2@0.05", "--no-plots"},
            dir + ".out");
  EXPECT_EQ(Wait(launch, std::chrono::seconds(120)), 0) << Slurp(dir + ".out");
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  ASSERT_EQ(summary["faults"].size(), 2u) << summary.dump(2);
  EXPECT_EQ(summary["faults"][0]["kind"], "agent_lost");
  EXPECT_EQ(summary["faults"][0]["drone"], 2);
  EXPECT_EQ(summary["faults"][0]["detected_at_tick"], 0);
  EXPECT_EQ(summary["faults"][1]["kind"], "agent_rejoined");
  EXPECT_EQ(summary["faults"][1]["drone"], 2);
  EXPECT_EQ(summary["injected_faults"][1]["mission_saw"], "agent_rejoined") << summary.dump(2);
  const auto back = summary["faults"][1]["at_tick"].get<std::size_t>();
  const std::string csv = Slurp(dir + "/metrics.csv");
  const auto x2 = Column(csv, "x_2"), y2 = Column(csv, "y_2"), live2 = Column(csv, "live_2");
  const auto x1 = Column(csv, "x_1");
  ASSERT_EQ(x2.size(), 4000u);
  ASSERT_GT(back, 0u);
  for (std::size_t k = 0; k < back; ++k) {  // at its start (angle_aware_paper.yaml's), not counted
    ASSERT_EQ(x2[k], -1.0) << k;
    ASSERT_EQ(y2[k], -0.2) << k;
    ASSERT_EQ(live2[k], 0.0) << k;
  }
  EXPECT_NE(x1[back - 1], x1[0]);  // the others flew meanwhile
  for (std::size_t k = back; k < x2.size(); ++k) ASSERT_EQ(live2[k], 1.0) << k;
  EXPECT_NE(x2.back(), x2[0]);  // and drone 2 flies once its agent joined
  EXPECT_GE(summary["min_separation_m"].get<double>(), 0.5 - 0.005);
  EXPECT_NE(Slurp(dir + "/logs/simulator.log").find("agents 2 not ready"), std::string::npos);
  KeepIfFailed(dir);
}

// The terrain mission starts without a robot whose agent died before the first iteration: CAO
// keeps it where it stands (member = false in every observation) and the others spread.
TEST(Launch, CaoMissionStartsWithoutAnAgentKilledBeforeTheFirstIteration) {
  const std::string dir = TempDir("cao_boot");
  const Proc launch =
      Start({kBin + "/vantage-launch",
             std::string(VANTAGE_SOURCE_DIR) + "/deploy/scenarios/cao_iv1_1.yaml", "--out", dir,
             "--domain", std::to_string(Domain(10)), "--set", "run.iterations=40", "--set",
             "run.boot_wait_s=2", "--kill-agent", "2@0", "--no-plots"},
            dir + ".out");
  EXPECT_EQ(Wait(launch, std::chrono::seconds(120)), 0) << Slurp(dir + ".out");
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  ASSERT_EQ(summary["faults"].size(), 1u) << summary.dump(2);
  EXPECT_EQ(summary["faults"][0]["kind"], "agent_lost");
  EXPECT_EQ(summary["faults"][0]["drone"], 2);
  EXPECT_EQ(summary["faults"][0]["detected_at_iteration"], 0);
  EXPECT_EQ(summary["constraint_violations"], 0);
  EXPECT_GT(summary["final_coverage_percent"].get<double>(),
            summary["initial_coverage_percent"].get<double>());
  KeepIfFailed(dir);
}

// The mission's result is its exit status: an agent paused (SIGSTOP) mid-mission is dropped,
// the others complete, and the launcher that then has to stop the paused agent still exits 0.
TEST(Launch, AnAgentPausedUntilTheEndDoesNotFailTheCompletedMission) {
  const std::string dir = TempDir("paused");
  Proc launch;
  const pid_t agent = SignalAgent2WhenTicking(dir, Domain(11), 500, SIGSTOP, &launch);
  ASSERT_GT(agent, 0);
  EXPECT_EQ(Wait(launch, std::chrono::seconds(120)), 0) << Slurp(dir + ".out");
  const std::string out = Slurp(dir + ".out");
  EXPECT_NE(out.find("agent 2 (pid " + std::to_string(agent) + ") had not finished"),
            std::string::npos)
      << out;
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  ASSERT_GE(summary["faults"].size(), 1u);
  EXPECT_EQ(summary["faults"][0]["kind"], "agent_lost");
  EXPECT_EQ(summary["faults"][0]["drone"], 2);
  EXPECT_FALSE(Alive(agent));
  EXPECT_EQ(ChildWith(launch.pid, "vantage-"), -1);
  KeepIfFailed(dir);
}

// A paused laptop, a VM migration (issue 28): the coordinator, then the simulator, stopped for
// 12 s each (longer than the old 10 s stall limit, shorter than run.stall_timeout_s = 60 s):
// the lockstep waits and goes on, and the run is the crash-free one to the byte (no agent was
// dropped: a paused simulator does not take the agents for deaf on waking).
TEST(Launch, APausedCoordinatorAndSimulatorAreOutlivedToTheSameRun) {
  const std::string dir = TempDir("paused_roles"), ip = TempDir("paused_roles_ip");
  const Proc launch =
      Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--domain", std::to_string(Domain(14)),
             "--set", "time.duration_s=200", "--no-plots"},
            dir + ".out");
  for (const auto& [rows, role] :
       {std::pair<std::size_t, const char*>{500, "vantage-coordinator"},
        std::pair<std::size_t, const char*>{1500, "vantage-simulator"}}) {
    WaitForRows(dir, rows);
    const pid_t pid = ChildWith(launch.pid, role);
    ASSERT_GT(pid, 0) << role;
    kill(pid, SIGSTOP);
    std::this_thread::sleep_for(std::chrono::seconds(12));
    kill(pid, SIGCONT);
  }
  EXPECT_EQ(Wait(launch, std::chrono::seconds(120)), 0) << Slurp(dir + ".out");
  const Proc ref = Start({kBin + "/vantage-launch", kPaper, "--out", ip, "--in-process",
                          "--no-plots", "--set", "time.duration_s=200"},
                         ip + ".out");
  ASSERT_EQ(Wait(ref, std::chrono::seconds(120)), 0) << Slurp(ip + ".out");
  EXPECT_EQ(Slurp(dir + "/metrics.csv"), Slurp(ip + "/metrics.csv"));
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  EXPECT_TRUE(summary["faults"].empty()) << summary.dump(2);
  KeepIfFailed(dir);
  KeepIfFailed(ip);
}

// The simulator killed after its last tick (its clock said done, the coordinator folds the
// last rows): the mission completed, and the launch says so (exit 0).
TEST(Launch, TheSimulatorKilledAfterTheLastTickDoesNotFailTheMission) {
  // The window between the last row and the simulator's own exit is short (it leaves once the
  // coordinator and agent 1 have gone): a run where it had gone already is tried again.
  bool landed = false;
  for (int attempt = 0; attempt < 4 && !landed; ++attempt) {
    const std::string dir = TempDir("sim_end" + std::to_string(attempt));
    const Proc launch =
        Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--domain",
               std::to_string(Domain(12)), "--set", "time.duration_s=30", "--no-plots"},
              dir + ".out");
    WaitForRows(dir, 600);  // every tick folded: the simulator says the final pose again meanwhile
    const pid_t sim = ChildWith(launch.pid, "vantage-simulator");
    if (sim > 0) kill(sim, SIGKILL);
    EXPECT_EQ(Wait(launch, std::chrono::seconds(60)), 0) << Slurp(dir + ".out");
    const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
    EXPECT_TRUE(summary["completed"].get<bool>());
    EXPECT_EQ(summary["final_tick"], 600);
    // Whether the kill landed before it ended.
    landed = sim > 0 && Slurp(dir + "/processes.json")
                                .find("simulator (pid " + std::to_string(sim) +
                                      ") was killed by signal 9") != std::string::npos;
    KeepIfFailed(dir);
  }
  EXPECT_TRUE(landed) << "the simulator had always ended before the kill";
}

// An assertion or a crash in a process of ours is a failure of vantage, named by the launcher,
// never "an agent lost" with exit 0 (as SIGABRT from Fast DDS's data-sharing once was).
TEST(Launch, AnAgentThatCrashesFailsTheMissionAndIsNamed) {
  const std::string dir = TempDir("crash");
  Proc launch;
  const pid_t agent = SignalAgent2WhenTicking(dir, Domain(17), 300, SIGABRT, &launch);
  ASSERT_GT(agent, 0);
  EXPECT_EQ(Wait(launch, std::chrono::seconds(60)), 1) << Slurp(dir + ".out");
  const std::string out = Slurp(dir + ".out");
  EXPECT_NE(
      out.find("agent 2 (pid " + std::to_string(agent) + ") was killed by signal 6 (Aborted)"),
      std::string::npos)
      << out;
  EXPECT_NE(out.find("it crashed (log: " + dir + "/logs/agent_2.log)"), std::string::npos) << out;
  EXPECT_EQ(out.find("the mission goes on without it"), std::string::npos) << out;
  EXPECT_EQ(ChildWith(launch.pid, "vantage-"), -1);
  KeepIfFailed(dir);
}

// One sample in ten lost on receipt in every process (network.loss, seeded): a lost pose,
// state, command or patch is repaired by its writer saying it again (common/repair.hpp), so the
// run completes and is the in-process run to the byte — no fault detected, nothing hovering.
// The same with every sample held 3–9 ms on receipt (network.latency_ms, jitter_ms: reordered)
// on top of 2 % loss, and the cao mission with latency and jitter, and with one sample in ten lost
// (its poses, states, commands, observations and waypoints repaired the same way).
TEST(Launch, LostSamplesAreRepairedAndTheRunIsByteIdentical) {
  const std::string completion =
      std::string(VANTAGE_SOURCE_DIR) + "/deploy/scenarios/angle_aware_completion.yaml";
  const std::string cao = std::string(VANTAGE_SOURCE_DIR) + "/deploy/scenarios/cao_iv1_1.yaml";
  struct Case {
    std::string scenario;
    std::vector<std::string> impair, length;
    std::string metrics;
    bool lossy;
  };
  const std::vector<Case> cases = {
      {kPaper, {"network.loss=0.1", "network.seed=7"}, {"time.duration_s=15"}, "metrics.csv", true},
      {completion,
       {"network.loss=0.1", "network.seed=7"},
       {"time.duration_s=15"},
       "metrics.csv",
       true},
      {kPaper,
       {"network.latency_ms=3", "network.jitter_ms=6", "network.loss=0.02"},
       {"time.duration_s=5"},
       "metrics.csv",
       true},
      {cao,
       {"network.latency_ms=1", "network.jitter_ms=2"},
       {"run.iterations=8"},
       "cao_metrics.csv",
       false},
      {cao, {"network.loss=0.1", "network.seed=7"}, {"run.iterations=8"}, "cao_metrics.csv", true},
  };
  for (const Case& c : cases) {
    const std::string mp = TempDir("lossy_mp"), ip = TempDir("lossy_ip");
    std::vector<std::string> a = {kBin + "/vantage-launch",   c.scenario,  "--out", mp, "--domain",
                                  std::to_string(Domain(14)), "--no-plots"};
    std::vector<std::string> b = {kBin + "/vantage-launch", c.scenario,  "--out", ip,
                                  "--in-process",           "--no-plots"};
    for (const auto& o : c.length) {
      a.insert(a.end(), {"--set", o});
      b.insert(b.end(), {"--set", o});
    }
    for (const auto& o : c.impair) a.insert(a.end(), {"--set", o});
    const Proc launch = Start(a, mp + ".out");
    const Proc ref = Start(b, ip + ".out");
    ASSERT_EQ(Wait(launch, std::chrono::seconds(180)), 0) << Slurp(mp + ".out");
    ASSERT_EQ(Wait(ref, std::chrono::seconds(60)), 0) << Slurp(ip + ".out");
    EXPECT_FALSE(Slurp(mp + "/" + c.metrics).empty());
    EXPECT_EQ(Slurp(mp + "/" + c.metrics), Slurp(ip + "/" + c.metrics))
        << c.scenario << " " << c.impair[0];
    const auto summary = nlohmann::json::parse(Slurp(mp + "/summary.json"));
    EXPECT_TRUE(summary["faults"].empty()) << summary["faults"].dump();
    if (c.lossy) {
      std::string logs;
      for (const char* f : {"simulator", "agent_1", "agent_2", "agent_3", "coordinator"})
        logs += Slurp(mp + "/logs/" + f + ".log");
      EXPECT_NE(logs.find("re-sent"), std::string::npos);  // losses happened and were repaired
    }
    KeepIfFailed(mp);
    KeepIfFailed(ip);
  }
}

// A full disk (a tmpfs of 300 KiB, mounted by the test; skipped where mounting is not allowed):
// the run fails with exit 1, the launcher names the coordinator and the file it could not
// write, and nothing claims the mission completed.
TEST(Launch, AFullDiskFailsTheRunNamingTheFile) {
  const std::string mnt = TempDir("full_disk");
  fs::create_directories(mnt);
  if (std::system(("mount -t tmpfs -o size=300k tmpfs '" + mnt + "' 2> /dev/null").c_str()) != 0) {
    fs::remove_all(mnt);
    GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  }
  const std::string dir = mnt + "/run";
  const Proc launch = Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--domain",
                             std::to_string(Domain(19)), "--no-plots"},
                            mnt + ".out");
  const int rc = Wait(launch, std::chrono::seconds(120));
  const std::string out = Slurp(mnt + ".out");
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("coordinator (pid"), std::string::npos) << out;
  EXPECT_NE(out.find("cannot write " + dir + "/"), std::string::npos) << out;
  EXPECT_NE(out.find("No space left on device"), std::string::npos) << out;
  EXPECT_EQ(out.find("mission complete"), std::string::npos) << out;
  if (fs::exists(dir + "/summary.json")) {  // written before the disk filled, or not at all
    EXPECT_FALSE(nlohmann::json::parse(Slurp(dir + "/summary.json")).value("completed", true));
  }
  EXPECT_EQ(std::system(("umount '" + mnt + "'").c_str()), 0);
  fs::remove_all(mnt);
  fs::remove(mnt + ".out");
}

// A write-ahead log damaged before its last record (one byte flipped in the middle while the
// mission runs) is not resumed from as if torn: the restarted coordinator refuses it, naming the
// file and the offset, and the launcher fails the run instead of continuing a corrupt one.
TEST(Launch, ADamagedWriteAheadLogStopsTheRunNamingFileAndOffset) {
  const std::string dir = TempDir("damaged_wal");
  const Proc launch =
      Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--domain", std::to_string(Domain(3)),
             "--set", "time.duration_s=200", "--kill-coordinator", "150", "--no-plots"},
            dir + ".out");
  WaitForRows(dir, 1000);  // t = 50 s: the kill at 150 s is to come
  const std::string wal = dir + "/state/coordinator.wal";
  {
    std::fstream f(wal, std::ios::binary | std::ios::in | std::ios::out);
    ASSERT_TRUE(f.good());
    f.seekg(0, std::ios::end);
    const auto size = static_cast<std::streamoff>(f.tellg());
    f.seekg(size / 2);
    const char was = static_cast<char>(f.get());
    f.seekp(size / 2);
    f.put(static_cast<char>(was ^ 0x5a));  // a byte that surely changes
  }
  EXPECT_EQ(Wait(launch, std::chrono::seconds(120)), 1) << Slurp(dir + ".out");
  const std::string out = Slurp(dir + ".out");
  EXPECT_NE(out.find("coordinator (pid"), std::string::npos) << out;
  EXPECT_NE(out.find(wal + ": damaged record at byte "), std::string::npos) << out;
  EXPECT_EQ(out.find("mission complete"), std::string::npos) << out;
  KeepIfFailed(dir);
}

// Two launchers on one DDS domain at once: each run owns its traffic (a fresh mission id in
// every partition), so both complete with the in-process run's results, to the byte.
TEST(Launch, TwoMissionsOnOneDomainAreIsolatedAndBothCorrect) {
  const std::string a = TempDir("twin_a"), b = TempDir("twin_b"), ip = TempDir("twin_ip");
  const std::string domain = std::to_string(Domain(16));
  const std::vector<std::string> common = {kPaper,  "--domain",           domain,
                                           "--set", "time.duration_s=30", "--no-plots"};
  auto argv = [&](const std::string& dir) {
    std::vector<std::string> v = {kBin + "/vantage-launch", "--out", dir};
    v.insert(v.end(), common.begin(), common.end());
    return v;
  };
  const Proc pa = Start(argv(a), a + ".out"), pb = Start(argv(b), b + ".out");
  const Proc ref = Start({kBin + "/vantage-launch", kPaper, "--out", ip, "--in-process", "--set",
                          "time.duration_s=30", "--no-plots"},
                         ip + ".out");
  EXPECT_EQ(Wait(pa, std::chrono::seconds(120)), 0) << Slurp(a + ".out");
  EXPECT_EQ(Wait(pb, std::chrono::seconds(120)), 0) << Slurp(b + ".out");
  ASSERT_EQ(Wait(ref, std::chrono::seconds(60)), 0) << Slurp(ip + ".out");
  const std::string expect = Slurp(ip + "/metrics.csv");
  EXPECT_EQ(Slurp(a + "/metrics.csv"), expect);
  EXPECT_EQ(Slurp(b + "/metrics.csv"), expect);
  const auto sa = nlohmann::json::parse(Slurp(a + "/summary.json")),
             sb = nlohmann::json::parse(Slurp(b + "/summary.json"));
  EXPECT_NE(sa["mission_id"], sb["mission_id"]);
  EXPECT_EQ(sa["final_J_ratio"], sb["final_J_ratio"]);
  // Nor do their processes discover each other: each heard the other's announcements and
  // ignored them (common/dds/rtps_guard.hpp).
  for (const auto& d : {a, b}) {
    for (const char* role : {"coordinator", "simulator", "agent_1"}) {
      EXPECT_NE(Slurp(d + "/logs/" + role + ".log")
                    .find("participants of another mission announce themselves on this domain"),
                std::string::npos)
          << d << " " << role;
    }
  }
  for (const auto& d : {a, b, ip}) KeepIfFailed(d);
}

// SIGKILL gives the launcher no chance to stop anything: its children must go by themselves.
TEST(Launch, EveryProcessDiesWithItsLauncherEvenASigkilledOne) {
  const std::string dir = TempDir("orphans");
  const Proc launch =
      Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--domain", std::to_string(Domain(18)),
             "--set", "time.duration_s=150", "--no-plots"},
            dir + ".out");
  WaitForRows(dir, 300);
  const std::vector<pid_t> children = PaperChildren(launch.pid);
  for (std::size_t i = 0; i < children.size(); ++i) ASSERT_GT(children[i], 0) << "process " << i;
  kill(launch.pid, SIGKILL);
  waitpid(launch.pid, nullptr, 0);
  const auto end = Clock::now() + std::chrono::seconds(10);
  auto any_alive = [&] { return std::any_of(children.begin(), children.end(), Alive); };
  while (any_alive() && Clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  for (const pid_t c : children) {
    EXPECT_FALSE(Alive(c)) << "pid " << c << " outlived its launcher";
    if (Alive(c)) kill(c, SIGKILL);  // ours: the test started its parent
  }
  KeepIfFailed(dir);
}

TEST(Launch, FaultInjectionKillsTheAgentAndTheSummaryRecordsIt) {
  const std::string dir = TempDir("inject");
  const Proc launch =
      Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--domain", std::to_string(Domain(8)),
             "--set", "time.duration_s=120", "--kill-agent", "1@40", "--lease", "1", "--no-plots"},
            dir + ".out");
  EXPECT_EQ(Wait(launch, std::chrono::seconds(120)), 0) << Slurp(dir + ".out");
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  ASSERT_EQ(summary["injected_faults"].size(), 1u);
  EXPECT_EQ(summary["injected_faults"][0]["target"], "agent 1");
  EXPECT_GE(summary["injected_faults"][0]["at_s"].get<double>(), 40.0);
  ASSERT_EQ(summary["faults"].size(), 1u);
  EXPECT_EQ(summary["faults"][0]["drone"], 1);
  EXPECT_GE(summary["faults"][0]["detected_at_s"].get<double>(),
            summary["injected_faults"][0]["at_s"].get<double>() - 1e-9);
  EXPECT_TRUE(summary["completed"].get<bool>());
  KeepIfFailed(dir);
}

TEST(Launch, ASecondAgentWithAnIdInUseRefusesToStart) {
  const std::string dir = TempDir("dup");
  const int domain = Domain(6);
  const Proc launch =
      Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--domain", std::to_string(domain),
             "--set", "time.duration_s=2000", "--no-plots", "--mission-id", "dup-test"},
            dir + ".out");
  WaitForRows(dir, 1000);
  const Proc intruder = Start({kBin + "/vantage-agent", "--id", "2", "--domain",
                               std::to_string(domain), "--mission-id", "dup-test"},
                              dir + ".dup");
  EXPECT_EQ(Wait(intruder, std::chrono::seconds(60)), 2);
  const std::string out = Slurp(dir + ".dup");
  EXPECT_NE(out.find("drone 2 is already flown by another agent"), std::string::npos) << out;
  // The mission went on unharmed: still ticking, then stopped by us.
  const std::size_t rows = Column(Slurp(dir + "/metrics.csv"), "J").size();
  WaitForRows(dir, rows + 100);
  EXPECT_GE(Column(Slurp(dir + "/metrics.csv"), "J").size(), rows + 100);
  kill(launch.pid, SIGTERM);
  EXPECT_EQ(Wait(launch, std::chrono::seconds(60)), 4);
  KeepIfFailed(dir);
}

// Cameras as processes (DESIGN.md, "Cameras and the 3-D map"): the simulator renders each due
// image and publishes it on vantage/image, the coordinator writes the image set. Across a
// killed coordinator and a killed simulator the set is the in-process run's, file for file and
// bit for bit (images, the known-pose model, the truth), and so is metrics.csv.
TEST(Launch, TheImageSetAsProcessesIsTheInProcessOneAcrossKills) {
  const std::string mp = TempDir("images_mp"), ip = TempDir("images_ip");
  const std::vector<std::string> sets = {
      "--set", "camera.enabled=true", "--set",     "time.duration_s=20",
      "--set", "camera.width_px=320", "--set",     "camera.height_px=240",
      "--set", "camera.rate_hz=2",    "--no-plots"};
  std::vector<std::string> a = {kBin + "/vantage-launch",
                                kPaper,
                                "--out",
                                mp,
                                "--domain",
                                std::to_string(Domain(5)),
                                "--kill-coordinator",
                                "6",
                                "--kill-simulator",
                                "12"};
  std::vector<std::string> b = {kBin + "/vantage-launch", kPaper, "--out", ip, "--in-process"};
  a.insert(a.end(), sets.begin(), sets.end());
  b.insert(b.end(), sets.begin(), sets.end());
  const Proc pa = Start(a, mp + ".out");
  ASSERT_EQ(Wait(pa, std::chrono::seconds(180)), 0) << Slurp(mp + ".out");
  const Proc pb = Start(b, ip + ".out");
  ASSERT_EQ(Wait(pb, std::chrono::seconds(180)), 0) << Slurp(ip + ".out");
  int images = 0;
  for (const auto& e : fs::directory_iterator(ip + "/images")) {
    const std::string name = e.path().filename().string();
    ASSERT_TRUE(fs::exists(mp + "/images/" + name))
        << name << " is missing from the run as processes";
    EXPECT_EQ(Slurp(mp + "/images/" + name), Slurp(e.path().string())) << name;
    ++images;
  }
  EXPECT_GT(images, 50);
  EXPECT_EQ(std::distance(fs::directory_iterator(mp + "/images"), fs::directory_iterator{}),
            images);
  for (const char* f : {"sparse_known/cameras.txt", "sparse_known/images.txt", "truth.ply",
                        "reconstructability.csv", "metrics.csv"}) {
    EXPECT_FALSE(Slurp(ip + "/" + f).empty()) << f;
    EXPECT_EQ(Slurp(mp + "/" + f), Slurp(ip + "/" + f)) << f;
  }
  const auto summary = nlohmann::json::parse(Slurp(mp + "/summary.json"));
  EXPECT_EQ(summary["images"].get<int>(), images);
  EXPECT_EQ(summary["images_missing"].get<int>(), 0);
  KeepIfFailed(mp);
  KeepIfFailed(ip);
}

// Two launchers with one --out: the second refuses before touching the directory, naming the
// first (whose WALs and scenario.yaml it truncated before); once the first has gone — however it
// ended — the directory is free again.
TEST(Launch, ASecondLauncherOnTheSameRunDirectoryRefusesNamingTheFirst) {
  const std::string dir = TempDir("shared_out");
  const Proc first =
      Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--domain", std::to_string(Domain(2)),
             "--set", "time.duration_s=2000", "--no-plots"},
            dir + ".out");
  WaitForRows(dir, 200);
  const std::string scenario_before = Slurp(dir + "/scenario.yaml");
  const Proc second = Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--domain",
                             std::to_string(Domain(3)), "--set", "time.duration_s=5", "--no-plots"},
                            dir + ".second.out");
  EXPECT_EQ(Wait(second, std::chrono::seconds(60)), 2);
  const std::string said = Slurp(dir + ".second.out");
  EXPECT_NE(said.find("is the run directory of another vantage-launch (pid " +
                      std::to_string(first.pid) + ","),
            std::string::npos)
      << said;
  EXPECT_EQ(Slurp(dir + "/scenario.yaml"), scenario_before);  // untouched
  const std::vector<pid_t> children = PaperChildren(first.pid);
  kill(first.pid, SIGKILL);  // the lock goes with it (the kernel's)
  EXPECT_NE(Wait(first, std::chrono::seconds(60)), 0);
  const auto end = Clock::now() + std::chrono::seconds(10);
  while (std::any_of(children.begin(), children.end(), Alive) && Clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (const pid_t c : children)
    if (c > 0 && Alive(c)) kill(c, SIGKILL);  // ours: the test started their parent
  const Proc third = Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--in-process", "--set",
                            "time.duration_s=2", "--no-plots"},
                           dir + ".third.out");
  EXPECT_EQ(Wait(third, std::chrono::seconds(60)), 0) << Slurp(dir + ".third.out");
  KeepIfFailed(dir);
}

// A stopped agent is, to DDS, a lost one (its liveliness lapses) and the team goes on without
// it; a hung simulator stops the clock for everyone, and that must end the run.
TEST(Launch, AHungSimulatorEndsTheRunAfterTheStallTimeout) {
  const std::string dir = TempDir("hang");
  const Proc launch =
      Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--domain", std::to_string(Domain(2)),
             "--set", "time.duration_s=2000", "--set", "run.stall_timeout_s=2", "--no-plots"},
            dir + ".out");
  WaitForRows(dir, 1000);
  const pid_t sim = ChildWith(launch.pid, "vantage-simulator");
  ASSERT_GT(sim, 0);
  kill(sim, SIGSTOP);  // alive but silent: a hang, not a death
  const int rc = Wait(launch, std::chrono::seconds(60));
  kill(sim, SIGKILL);  // in case the launcher failed to
  EXPECT_NE(rc, 0);
  const std::string out = Slurp(dir + ".out");
  EXPECT_TRUE(out.find("hung") != std::string::npos ||
              out.find("exited with code 3") != std::string::npos)
      << out;
  KeepIfFailed(dir);
}

// DESIGN.md, Faults: the agent killed at 30 s and started again at 35 s (from the scenario's
// faults: list) is dropped, then taken back into the lockstep where its drone hovers, and
// flies and counts again from there.
TEST(Launch, ARestartedAgentRejoinsFromItsPoseAndIsCountedAgain) {
  const std::string dir = TempDir("rejoin");
  const Proc launch =
      Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--domain", std::to_string(Domain(9)),
             "--set", "time.duration_s=300", "--set",
             "faults=[{at_s: 30, kill: agent 2}, {at_s: 35, restart: agent 2}]", "--no-plots"},
            dir + ".out");
  EXPECT_EQ(Wait(launch, std::chrono::seconds(180)), 0) << Slurp(dir + ".out");
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  ASSERT_EQ(summary["faults"].size(), 2u) << summary.dump(2);
  EXPECT_EQ(summary["faults"][0]["kind"], "agent_lost");
  EXPECT_EQ(summary["faults"][1]["kind"], "agent_rejoined");
  EXPECT_EQ(summary["faults"][1]["drone"], 2);
  const auto lost = summary["faults"][0]["detected_at_tick"].get<std::size_t>();
  const auto back = summary["faults"][1]["at_tick"].get<std::size_t>();
  ASSERT_GT(back, lost);
  ASSERT_EQ(summary["injected_faults"].size(), 2u);
  EXPECT_EQ(summary["injected_faults"][0]["mission_saw"], "agent_lost");
  EXPECT_EQ(summary["injected_faults"][1]["mission_saw"], "agent_rejoined");
  EXPECT_GT(summary["injected_faults"][0]["seen_after_s"].get<double>(), 0.0);
  const std::string csv = Slurp(dir + "/metrics.csv");
  const auto x2 = Column(csv, "x_2"), y2 = Column(csv, "y_2"), live2 = Column(csv, "live_2");
  ASSERT_EQ(x2.size(), 6000u);
  for (std::size_t k = lost + 1; k < back; ++k) {  // hovering, not counted
    ASSERT_EQ(x2[k], x2[lost]) << k;
    ASSERT_EQ(y2[k], y2[lost]) << k;
    ASSERT_EQ(live2[k], 0.0) << k;
  }
  EXPECT_EQ(x2[back], x2[lost]);  // rejoined from where it hovered ...
  EXPECT_EQ(live2[back], 1.0);
  bool moved = false;  // ... and flies again
  for (std::size_t k = back; k < x2.size(); ++k)
    moved = moved || x2[k] != x2[back] || y2[k] != y2[back];
  EXPECT_TRUE(moved);
  for (std::size_t k = back; k < x2.size(); ++k) ASSERT_EQ(live2[k], 1.0) << k;
  EXPECT_GE(summary["min_separation_m"].get<double>(), 0.5 - 0.005);
  EXPECT_TRUE(fs::exists(dir + "/logs/agent_2.restart1.log"));
  KeepIfFailed(dir);
}

// The coordinator killed at 15 s and the simulator at 35 s are restarted by the launcher from
// their write-ahead logs; the run record is byte for byte that of a run without crashes.
// Two coordinator crashes (one right after the start) and a simulator crash; the second
// coordinator restart starts from a snapshot and replays only the ticks after it.
TEST(Launch, KilledCoordinatorAndSimulatorResumeToTheSameRun) {
  const auto [mp, ip] =
      ProcessesAgainstInProcess("resume", Domain(10),
                                {"time.duration_s=60", "run.checkpoint_period_s=0.05",
                                 "faults=[{at_s: 0.5, kill: coordinator}, {at_s: 30, kill: "
                                 "simulator}, {at_s: 45, kill: coordinator}]"});
  EXPECT_TRUE(mp["completed"].get<bool>());
  EXPECT_EQ(mp["final_J_ratio"], ip["final_J_ratio"]);
  ASSERT_EQ(mp["injected_faults"].size(), 3u) << mp.dump(2);
  EXPECT_EQ(mp["injected_faults"][0]["target"], "coordinator");
  EXPECT_EQ(mp["injected_faults"][0]["mission_saw"], "coordinator_restored");
  EXPECT_GT(mp["injected_faults"][0]["restarted_pid"].get<int>(), 0);
  EXPECT_EQ(mp["injected_faults"][1]["target"], "simulator");
  EXPECT_EQ(mp["injected_faults"][1]["mission_saw"], "simulator_resumed");
  ASSERT_EQ(mp["faults"].size(), 2u) << mp.dump(2);
  for (const auto& f : mp["faults"]) EXPECT_EQ(f["kind"], "coordinator_restored");
  const auto& second = mp["faults"][1];
  ASSERT_FALSE(second["snapshot_tick"].is_null()) << second.dump();
  const auto at = second["at_tick"].get<int>(), snap = second["snapshot_tick"].get<int>();
  // The coordinator folds tick k once the simulator's clock says k: it is a tick behind at most.
  EXPECT_GE(at, mp["injected_faults"][2]["at_tick"].get<int>() - 1);
  EXPECT_EQ(second["replayed_ticks"].get<int>(), at - snap);
  EXPECT_LT(second["replayed_ticks"].get<int>(), at);
}

// The cao mission's coordinator killed at iteration 29 with its last 9 records lost (campaign
// seed 108): the agents head for waypoints the resumed optimiser is 9 iterations short of, whose
// observations are not said again. It stalled until the launcher's no-progress limit; now the
// coordinator fails within seconds, naming the lost iterations.
TEST(Launch, ACaoCoordinatorThatLostItsLogTailFailsAtOnceNamingTheGap) {
  const std::string dir = TempDir("cao_tail");
  const std::string cao = std::string(VANTAGE_SOURCE_DIR) + "/deploy/scenarios/cao_iv1_1.yaml";
  const auto t0 = Clock::now();
  const Proc launch =
      Start({kBin + "/vantage-launch", cao, "--out", dir, "--domain", std::to_string(Domain(13)),
             "--no-plots", "--set", "run.iterations=40", "--set",
             "faults=[{at_iteration: 29, kill: coordinator, lose_records: 9}]"},
            dir + ".out");
  const int rc = Wait(launch, std::chrono::seconds(120));
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const std::string out = Slurp(dir + ".out");
  EXPECT_NE(out.find("lost its last 9 records"), std::string::npos) << out;
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("the run cannot go on"), std::string::npos) << out;
  EXPECT_EQ(out.find("no progress for"), std::string::npos) << out;
  EXPECT_LT(wall_s, 60.0);  // the no-progress limit alone is 65 s
  KeepIfFailed(dir);
}

// A power cut with run.wal_sync: process: the killed coordinator's or simulator's log loses its
// last records, one of them left torn (the fault's lose_records, torn_bytes; wal::LoseTail).
// Each case either resumes to the crash-free run, to the byte, or fails at once naming the
// lost ticks ("the run cannot go on") — never a stall (issue 28: a coordinator that lost one
// record stalled at some cut points, and 9 or 50 records, or a snapshot newer than its log,
// stalled too).
TEST(Launch, ALostLogTailResumesToTheSameRunOrFailsAtOnceNamingTheGap) {
  const std::string ip = TempDir("tail_ip");
  const Proc ref = Start({kBin + "/vantage-launch", kPaper, "--out", ip, "--in-process",
                          "--no-plots", "--set", "time.duration_s=120"},
                         ip + ".out");
  ASSERT_EQ(Wait(ref, std::chrono::seconds(120)), 0) << Slurp(ip + ".out");
  const std::string crash_free = Slurp(ip + "/metrics.csv");
  struct Case {
    const char* target;
    int lose, torn;
  };
  int resumed = 0, named = 0;
  for (const Case c :
       {Case{"coordinator", 1, 0}, Case{"coordinator", 1, 3}, Case{"coordinator", 1, 13},
        Case{"coordinator", 2, 5}, Case{"coordinator", 9, 0}, Case{"coordinator", 50, 7},
        Case{"simulator", 1, 3}, Case{"simulator", 5, 0}, Case{"simulator", 9, 2},
        Case{"simulator", 50, 0}}) {
    const std::string name =
        std::string(c.target) + "_" + std::to_string(c.lose) + "_" + std::to_string(c.torn);
    const std::string dir = TempDir("tail_" + name);
    char faults[160];
    std::snprintf(faults, sizeof faults,
                  "faults=[{at_s: 80, kill: %s, lose_records: %d, torn_bytes: %d}]", c.target,
                  c.lose, c.torn);
    const auto t0 = Clock::now();
    const Proc launch =
        Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--domain",
               std::to_string(Domain(13)), "--no-plots", "--set", "time.duration_s=120", "--set",
               "run.checkpoint_period_s=0.2", "--set", faults},
              dir + ".out");
    const int rc = Wait(launch, std::chrono::seconds(120));
    const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
    const std::string out = Slurp(dir + ".out");
    EXPECT_NE(out.find("lost its last " + std::to_string(c.lose) + " records"), std::string::npos)
        << name << out;
    if (rc == 0) {
      ++resumed;
      EXPECT_EQ(Slurp(dir + "/metrics.csv"), crash_free) << name << ": resumed to another run";
    } else {
      ++named;
      EXPECT_EQ(rc, 1) << name << out;
      EXPECT_NE(out.find("the run cannot go on"), std::string::npos) << name << out;
      EXPECT_EQ(out.find("no progress for"), std::string::npos) << name << out;
      EXPECT_LT(wall_s, 60.0)
          << name;  // the stall limits would have taken 10 s and more per process
    }
    KeepIfFailed(dir);
  }
  EXPECT_GT(resumed,
            0);         // a short loss is said again (the last two ticks, transient-local history)
  EXPECT_GT(named, 0);  // 50 lost records are not
  KeepIfFailed(ip);
}

// The velocity tracker in lockstep, as processes: the in-process run to the byte (both fly
// core::StepTeam), across a killed simulator, whose log holds the drones' velocities (resumed
// from rest instead, the drones would fly another run from the kill on).
TEST(Launch, TheVelocityTrackerInLockstepMatchesTheInProcessRunAcrossAKilledSimulator) {
  const auto [mp, ip] =
      ProcessesAgainstInProcess("tracker", Domain(13),
                                {"dynamics.model=velocity_tracker", "dynamics.tau_s=0.2",
                                 "time.duration_s=30", "faults=[{at_s: 8, kill: simulator}]"});
  EXPECT_TRUE(mp["completed"].get<bool>());
  EXPECT_EQ(mp["final_J_ratio"], ip["final_J_ratio"]);
  ASSERT_EQ(mp["injected_faults"].size(), 1u) << mp.dump(2);
  EXPECT_EQ(mp["injected_faults"][0]["mission_saw"], "simulator_resumed");
  EXPECT_GE(mp["min_separation_m"].get<double>(), 0.5 - 1e-6);
  EXPECT_LT(mp["final_J_ratio"].get<double>(), 0.5);
}

// The exact field's snapshot (60 MB of φ) restores it too.
TEST(Launch, ExactModeCoordinatorResumesFromASnapshot) {
  const auto [mp, ip] =
      ProcessesAgainstInProcess("exact_resume", Domain(17),
                                {"field=exact", "time.duration_s=4", "run.checkpoint_period_s=0.2",
                                 "faults=[{at_s: 3, kill: coordinator}]"});
  EXPECT_TRUE(mp["completed"].get<bool>());
  EXPECT_EQ(mp["share_5d_below_0_1"], ip["share_5d_below_0_1"]);
  ASSERT_EQ(mp["faults"].size(), 1u) << mp.dump(2);
  EXPECT_FALSE(mp["faults"][0]["snapshot_tick"].is_null()) << mp.dump(2);
}

// Agents started first wait for the mission (saying so in their logs); the simulator and then
// the coordinator come later, and no tick is lost: the run equals the in-process one.
TEST(Launch, AgentsStartedFirstWaitForTheOthersAndNoTickIsLost) {
  const std::string dir = TempDir("early"), ip = TempDir("early_ip");
  const std::string domain = std::to_string(Domain(11));
  std::vector<Proc> agents;
  for (int i = 1; i <= 3; ++i) {
    agents.push_back(Start({kBin + "/vantage-agent", "--id", std::to_string(i), "--domain", domain},
                           dir + ".agent" + std::to_string(i)));
  }
  // Each in turn waits for the mission before the next one starts (its log says so).
  for (const Proc& a : agents)
    ASSERT_TRUE(WaitForText(a.out, "waiting for the mission")) << Slurp(a.out);
  const Proc sim = Start({kBin + "/vantage-simulator", "--domain", domain}, dir + ".sim");
  ASSERT_TRUE(WaitForText(dir + ".sim", "waiting for the mission")) << Slurp(dir + ".sim");
  const Proc coord = Start({kBin + "/vantage-coordinator", "--scenario", kPaper, "--out", dir,
                            "--domain", domain, "--set", "time.duration_s=20"},
                           dir + ".coord");
  EXPECT_EQ(Wait(coord, std::chrono::seconds(90)), 0) << Slurp(dir + ".coord");
  EXPECT_EQ(Wait(sim, std::chrono::seconds(30)), 0) << Slurp(dir + ".sim");
  for (std::size_t i = 0; i < agents.size(); ++i) {
    EXPECT_EQ(Wait(agents[i], std::chrono::seconds(30)), 0);
    EXPECT_NE(Slurp(agents[i].out).find("waiting for the mission"), std::string::npos)
        << Slurp(agents[i].out);
  }
  const Proc ref = Start({kBin + "/vantage-launch", kPaper, "--out", ip, "--in-process", "--set",
                          "time.duration_s=20", "--no-plots"},
                         ip + ".out");
  ASSERT_EQ(Wait(ref, std::chrono::seconds(60)), 0) << Slurp(ip + ".out");
  EXPECT_EQ(Slurp(dir + "/metrics.csv"), Slurp(ip + "/metrics.csv"));
  EXPECT_EQ(Column(Slurp(dir + "/metrics.csv"), "J").size(), 400u);
  KeepIfFailed(dir);
  KeepIfFailed(ip);
}

// DDS Security (DESIGN.md): a secure mission completes; a participant without a certificate,
// and one with a certificate from another CA, can neither read poses nor move any drone; a
// holder of agent 2's identity may not write in drone 3's partition, and what it says for
// drone 3 in its own is dropped. The run is, to the byte, the in-process one. The intruders
// are processes of their own (one process holding two PKIs confuses Fast DDS's plugins).
TEST(Launch, SecureMissionCompletesAndIntrudersCanNeitherReadNorSteer) {
  const std::string mp = TempDir("secure_mp"), ip = TempDir("secure_ip");
  const std::string pki = TempDir("pki"), rogue_pki = TempDir("rogue_pki");
  const std::string make = std::string(VANTAGE_SOURCE_DIR) + "/deploy/pki/make_pki.sh";
  ASSERT_EQ(std::system((make + " " + pki + " 3 > /dev/null").c_str()), 0);
  ASSERT_EQ(std::system((make + " " + rogue_pki + " 3 --ca-name 'rogue CA' > /dev/null").c_str()),
            0);
  // Each process is handed its own bundle: its key and no other, never the CA's.
  for (const char* id : {"coordinator", "simulator", "launcher", "agent_1", "agent_2", "agent_3"}) {
    std::vector<std::string> keys;
    for (const auto& e : fs::recursive_directory_iterator(pki + "/bundles/" + id))
      if (e.path().extension() == ".key") keys.push_back(e.path().filename().string());
    EXPECT_EQ(keys, std::vector<std::string>{std::string(id) + ".key"}) << id;
  }
  const std::string domain = std::to_string(Domain(12));
  const std::string duration = "time.duration_s=150";
  const std::string intruder = kBin + "/vantage-intruder";
  // The intruders know the mission id (it is in the clear in every partition name).
  const std::string id = "secure-test";
  const std::vector<Proc> intruders = {
      Start({intruder, "--domain", domain, "--mission-id", id, "--as", "outsider", "--out",
             mp + ".none.json"},
            mp + ".none.log"),
      Start({intruder, "--domain", domain, "--mission-id", id, "--as", "outsider", "--secure",
             rogue_pki, "--identity", "agent_1", "--out", mp + ".rogue.json"},
            mp + ".rogue.log"),
      Start(
          {intruder, "--domain", domain, "--mission-id", id, "--as", "impostor", "--secure", pki,
           "--identity", "agent_2", "--own", "2", "--target", "3", "--out", mp + ".impostor.json"},
          mp + ".impostor.log"),
  };
  const Proc launch = Start({kBin + "/vantage-launch", kPaper, "--out", mp, "--domain", domain,
                             "--set", duration, "--secure", pki, "--no-plots", "--mission-id", id},
                            mp + ".out");
  EXPECT_EQ(Wait(launch, std::chrono::seconds(120)), 0) << Slurp(mp + ".out");
  for (const Proc& p : intruders) {
    kill(p.pid, SIGTERM);
    EXPECT_EQ(Wait(p, std::chrono::seconds(30)), 0) << Slurp(p.out);
  }
  for (const char* who : {"none", "rogue"}) {
    const auto r = nlohmann::json::parse(Slurp(mp + "." + who + ".json"));
    ASSERT_EQ(r["participant"], "created") << who;
    EXPECT_GE(r["writers"].get<int>(), 1) << who;
    EXPECT_GT(r["sent"].get<int>(), 1000) << who;
    EXPECT_EQ(r["poses_read"], 0) << who << ": an intruder read poses";
    EXPECT_EQ(r["pose_reader_matched"], 0) << who;
    EXPECT_EQ(r["command_writers_matched"], 0) << who;
  }
  const auto imp = nlohmann::json::parse(Slurp(mp + ".impostor.json"));
  EXPECT_TRUE(imp["target_partition_refused"].get<bool>()) << imp.dump();
  // Agent 2's bundle reads drone 2's pose, patches, terms and states, and none of drone 3's.
  for (const char* topic : {"pose", "importance_patch", "coverage_terms", "agent_state"}) {
    EXPECT_TRUE(imp["readable"]["own"][topic].get<bool>()) << topic << ": " << imp.dump();
    EXPECT_FALSE(imp["readable"]["target"][topic].get<bool>()) << topic << ": " << imp.dump();
  }
  EXPECT_GT(imp["command_writers_matched"].get<int>(), 0)
      << imp.dump();  // it did reach the simulator ...
  const std::string sim_log = Slurp(mp + "/logs/simulator.log");
  EXPECT_NE(sim_log.find("drone_id 3 from a writer of drone_2"), std::string::npos)
      << sim_log;  // ... in vain

  const Proc ref = Start({kBin + "/vantage-launch", kPaper, "--out", ip, "--in-process", "--set",
                          duration, "--no-plots"},
                         ip + ".out");
  ASSERT_EQ(Wait(ref, std::chrono::seconds(60)), 0);
  EXPECT_EQ(Slurp(mp + "/metrics.csv"), Slurp(ip + "/metrics.csv"));
  const auto summary = nlohmann::json::parse(Slurp(mp + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  for (const auto& d : {mp, ip, pki, rogue_pki}) KeepIfFailed(d);
}

// Revocation (deploy/pki/make_pki.sh --revoke): agent 2's bundle is copied away (stolen), then
// its certificate is revoked and agent 2 re-issued. The mission flies with the new bundles. The
// thief, holding the old certificate and the old CRL, makes a participant but authenticates with
// no process of the mission (nothing matched); the same impostor with the re-issued identity does
// match (so the CRL is what stops the thief); and the old certificate beside the new CRL cannot
// even make a participant. (Domain 12's offset, as the secure test before it: tests run in turn.)
TEST(Launch, ARevokedIdentityAuthenticatesWithNoProcessOfTheMission) {
  const std::string mp = TempDir("revoked_mp"), pki = TempDir("pki_revoke"),
                    stolen = TempDir("stolen_agent_2");
  const std::string make = std::string(VANTAGE_SOURCE_DIR) + "/deploy/pki/make_pki.sh";
  ASSERT_EQ(std::system((make + " " + pki + " 3 > /dev/null").c_str()), 0);
  fs::copy(pki + "/bundles/agent_2", stolen, fs::copy_options::recursive);
  const std::string revoke_out = mp + ".revoke.out";
  ASSERT_EQ(std::system((make + " " + pki + " 3 --revoke agent_2 > " + revoke_out).c_str()), 0);
  EXPECT_NE(Slurp(revoke_out).find("revoked agent_2"), std::string::npos) << Slurp(revoke_out);
  EXPECT_NE(Slurp(pki + "/identities/agent_2.pem"),
            Slurp(stolen + "/identities/agent_2.pem"));  // re-issued
  const std::string domain = std::to_string(Domain(12));
  const std::string id = "revoke-test";
  const std::string intruder = kBin + "/vantage-intruder";
  auto impostor = [&](const std::string& bundle, const std::string& report) {
    return Start({intruder, "--domain", domain, "--mission-id", id, "--as", "impostor", "--secure",
                  bundle, "--identity", "agent_2", "--own", "2", "--target", "3", "--out", report},
                 report + ".log");
  };
  const std::vector<Proc> intruders = {impostor(stolen, mp + ".thief.json"),
                                       impostor(pki + "/bundles/agent_2", mp + ".holder.json")};
  const Proc launch =
      Start({kBin + "/vantage-launch", kPaper, "--out", mp, "--domain", domain, "--set",
             "time.duration_s=40", "--secure", pki, "--no-plots", "--mission-id", id},
            mp + ".out");
  EXPECT_EQ(Wait(launch, std::chrono::seconds(120)), 0) << Slurp(mp + ".out");
  for (const Proc& p : intruders) {
    kill(p.pid, SIGTERM);
    EXPECT_EQ(Wait(p, std::chrono::seconds(30)), 0) << Slurp(p.out);
  }
  const auto thief = nlohmann::json::parse(Slurp(mp + ".thief.json"));
  EXPECT_EQ(thief["participant"], "created") << thief.dump();
  EXPECT_EQ(thief["command_writers_matched"], 0) << thief.dump();
  EXPECT_EQ(thief["pose_reader_matched"], 0) << thief.dump();
  const auto holder = nlohmann::json::parse(Slurp(mp + ".holder.json"));
  EXPECT_GT(holder["command_writers_matched"].get<int>(), 0) << holder.dump();
  // The old certificate with the new CRL: refused by its own check.
  fs::copy_file(pki + "/crl.pem", stolen + "/crl.pem", fs::copy_options::overwrite_existing);
  const std::string self = mp + ".self.json";
  const Proc own = impostor(stolen, self);
  EXPECT_EQ(Wait(own, std::chrono::seconds(30)), 0) << Slurp(own.out);
  const auto refused = nlohmann::json::parse(Slurp(self));
  EXPECT_NE(refused["participant"].get<std::string>().find("refused"), std::string::npos)
      << refused.dump();
  EXPECT_NE(refused["participant"].get<std::string>().find("revoked"), std::string::npos)
      << refused.dump();
  for (const auto& d : {mp, pki, stolen}) KeepIfFailed(d);
}

// A PKI made for two drones cannot fly the three of the paper: the launcher says which identity
// and which file are missing, exits 2, and starts no process (no log is written).
TEST(Launch, APkiWithoutAnAgentsIdentityIsRefusedBeforeAnythingStarts) {
  const std::string dir = TempDir("pki_short"), pki = TempDir("pki_two");
  const std::string make = std::string(VANTAGE_SOURCE_DIR) + "/deploy/pki/make_pki.sh";
  ASSERT_EQ(std::system((make + " " + pki + " 2 > /dev/null").c_str()), 0);
  const Proc launch = Start({kBin + "/vantage-launch", kPaper, "--out", dir, "--domain",
                             std::to_string(Domain(16)), "--secure", pki, "--no-plots"},
                            dir + ".out");
  EXPECT_EQ(Wait(launch, std::chrono::seconds(30)), 2);
  const std::string out = Slurp(dir + ".out");
  EXPECT_NE(out.find("identity 'agent_3' needs " + pki + "/identities/agent_3.pem"),
            std::string::npos)
      << out;
  EXPECT_EQ(out.find("started"), std::string::npos) << out;
  std::size_t logs = 0;
  if (fs::exists(dir + "/logs"))
    logs = std::distance(fs::directory_iterator(dir + "/logs"), fs::directory_iterator());
  EXPECT_EQ(logs, 0u);
  KeepIfFailed(dir);
  KeepIfFailed(pki);
}

// Simulated hosts (deploy/netns): network namespaces this test's script makes and removes.
bool CanMakeNamespaces() {
  if (geteuid() != 0) return false;
  const std::string probe = "vp" + std::to_string(getpid() % 100000);
  if (std::system(("ip netns add " + probe + " 2>/dev/null").c_str()) != 0) return false;
  return std::system(("ip netns del " + probe).c_str()) == 0;
}

// Runs deploy/netns/run_multihost.sh with `args`; returns the summary (checks the exit code).
nlohmann::json RunMultihost(const std::string& dir, const std::vector<std::string>& args) {
  std::vector<std::string> a = {"/bin/bash",
                                std::string(VANTAGE_SOURCE_DIR) + "/deploy/netns/run_multihost.sh",
                                "--out", dir};
  a.insert(a.end(), args.begin(), args.end());
  const Proc p = Start(a, dir + ".out");
  EXPECT_EQ(Wait(p, std::chrono::seconds(180)), 0) << Slurp(dir + ".out");
  return nlohmann::json::parse(Slurp(dir + "/summary.json"));
}

TEST(Multihost, PaperScenarioAcrossThreeHostsWithMulticastAndWithADiscoveryServer) {
  if (!CanMakeNamespaces()) GTEST_SKIP() << "needs root and ip netns (network namespaces)";
  const std::string ip = TempDir("mh_ip");
  const Proc ref = Start({kBin + "/vantage-launch", kPaper, "--out", ip, "--in-process", "--set",
                          "time.duration_s=60", "--no-plots"},
                         ip + ".out");
  ASSERT_EQ(Wait(ref, std::chrono::seconds(60)), 0);
  const std::string expect = Slurp(ip + "/metrics.csv");
  int offset = 13;
  for (const bool server : {false, true}) {
    const std::string dir = TempDir(server ? "mh_ds" : "mh_mc");
    std::vector<std::string> args;
    if (server) args.push_back("--discovery-server");
    args.insert(args.end(), {"--", "--set", "time.duration_s=60", "--no-plots", "--domain",
                             std::to_string(Domain(offset++))});
    const auto summary = RunMultihost(dir, args);
    EXPECT_TRUE(summary["completed"].get<bool>());
    EXPECT_EQ(Slurp(dir + "/metrics.csv"), expect) << (server ? "discovery server" : "multicast");
    const auto procs = nlohmann::json::parse(Slurp(dir + "/processes.json"));
    std::set<std::string> hosts;
    for (const auto& p : procs) hosts.insert(p["host"].get<std::string>());
    EXPECT_EQ(hosts.size(), 3u) << procs.dump(2);  // really spread over three hosts
    if (server) {
      EXPECT_NE(Slurp(dir + ".out").find("discovery server on"), std::string::npos);
    }
    KeepIfFailed(dir);
  }
  KeepIfFailed(ip);
}

// Host 3 (agent 1's) loses its link for 3 s, half a second after the mission starts ticking
// (longer than the liveliness lease): agent 1 is
// dropped, and when the cable is back it rejoins; the mission completes with all three.
TEST(Multihost, ACutLinkDropsTheHostsAgentUntilItIsBack) {
  if (!CanMakeNamespaces()) GTEST_SKIP() << "needs root and ip netns (network namespaces)";
  const std::string dir = TempDir("mh_cut");
  const auto summary =
      RunMultihost(dir, {"--cut-link", "3@0.5:3", "--", "--set", "time.duration_s=500",
                         "--no-plots", "--domain", std::to_string(Domain(15))});
  EXPECT_TRUE(summary["completed"].get<bool>());
  ASSERT_GE(summary["faults"].size(), 2u) << summary.dump(2);
  EXPECT_EQ(summary["faults"][0]["kind"], "agent_lost");
  EXPECT_EQ(summary["faults"][0]["drone"], 1);
  bool rejoined = false;
  for (const auto& f : summary["faults"])
    rejoined = rejoined || (f["kind"] == "agent_rejoined" && f["drone"] == 1);
  EXPECT_TRUE(rejoined) << summary.dump(2);
  const std::string csv = Slurp(dir + "/metrics.csv");
  for (const char* col : {"live_1", "live_2", "live_3"})
    EXPECT_EQ(Column(csv, col).back(), 1.0) << col;
  EXPECT_GE(summary["min_separation_m"].get<double>(), 0.5 - 0.005);
  KeepIfFailed(dir);
}

// A cut longer than the lease, shorter than run.cut_timeout_s: the agent is dropped, waits, and
// is taken back when its cable is plugged in again (the run record shows both).
TEST(Multihost, ALongCutIsOutlivedAndTheAgentRejoinsWhenTheLinkHeals) {
  if (!CanMakeNamespaces()) GTEST_SKIP() << "needs root and ip netns (network namespaces)";
  const std::string dir = TempDir("mh_long_cut");
  const auto summary =
      RunMultihost(dir, {"--cut-link", "3@0.5:15", "--", "--set", "time.duration_s=1500",
                         "--no-plots", "--domain", std::to_string(Domain(15))});
  EXPECT_TRUE(summary["completed"].get<bool>());
  ASSERT_EQ(summary["faults"].size(), 2u) << summary.dump(2);
  EXPECT_EQ(summary["faults"][0]["kind"], "agent_lost");
  EXPECT_EQ(summary["faults"][0]["drone"], 1);
  EXPECT_EQ(summary["faults"][1]["kind"], "agent_rejoined");
  EXPECT_EQ(summary["faults"][1]["drone"], 1);
  const std::string csv = Slurp(dir + "/metrics.csv");
  EXPECT_EQ(Column(csv, "live_1").back(), 1.0);
  EXPECT_GE(summary["min_separation_m"].get<double>(), 0.5 - 0.005);
  KeepIfFailed(dir);
}

// A one-way cut (issue 28): the agent's host still sends but hears nothing for 12 s. Its agent
// keeps speaking, so its liveliness alone never drops it, and it used to hold the lockstep until
// the stall limit. The simulator drops it once its command is missing the deaf limit after
// another drone's (DropDeaf); the team flies on at its pace and completes. It is taken back
// when it hears again and its commands arrive, after a wait that doubles at each drop: after
// such a cut it may hear the poses but not its patches (Fast DDS: left open, docs/faults.md),
// and taken back at once it cost the team 5 s at every tick it rejoined (405 s for this
// mission, 149 fault records).
TEST(Multihost, AOneWayCutNoLongerHoldsTheTeam) {
  if (!CanMakeNamespaces()) GTEST_SKIP() << "needs root and ip netns (network namespaces)";
  const std::string dir = TempDir("mh_one_way");
  const auto summary = RunMultihost(
      dir, {"--cut-link", "3@0.5:12", "--one-way", "--", "--set", "time.duration_s=1500",
            "--no-plots", "--domain", std::to_string(Domain(15))});
  EXPECT_TRUE(summary["completed"].get<bool>());
  ASSERT_GE(summary["faults"].size(), 1u) << summary.dump(2);
  EXPECT_EQ(summary["faults"][0]["kind"], "agent_lost");
  EXPECT_EQ(summary["faults"][0]["drone"], 1);
  int lost = 0;
  for (const auto& f : summary["faults"]) lost += f["kind"] == "agent_lost";
  EXPECT_LE(lost, 4) << summary.dump(2);                  // no drop and take-back at every tick
  EXPECT_LT(summary["wall_time_s"].get<double>(), 90.0);  // ~35 s without the cut; 405 s flapping
  EXPECT_GE(summary["min_separation_m"].get<double>(), 0.5 - 0.005);
  KeepIfFailed(dir);
}

// A cut longer than the agent waits (run.cut_timeout_s, here its floor of stall + start-up =
// 10 s): the agent gives up (exit 3), which is its loss, not the mission's failure.
TEST(Multihost, AnAgentThatGivesUpDuringACutDoesNotStopTheMission) {
  if (!CanMakeNamespaces()) GTEST_SKIP() << "needs root and ip netns (network namespaces)";
  const std::string dir = TempDir("mh_give_up");
  const auto summary = RunMultihost(
      dir, {"--cut-link", "3@0.5:14", "--", "--set", "time.duration_s=1200", "--set",
            "run.stall_timeout_s=6", "--set", "run.startup_timeout_s=4", "--set",
            "run.cut_timeout_s=1", "--no-plots", "--domain", std::to_string(Domain(15))});
  EXPECT_TRUE(summary["completed"].get<bool>());
  ASSERT_EQ(summary["faults"].size(), 1u) << summary.dump(2);
  EXPECT_EQ(summary["faults"][0]["kind"], "agent_lost");
  EXPECT_EQ(summary["faults"][0]["drone"], 1);
  const std::string out = Slurp(dir + ".out");
  EXPECT_NE(out.find("agent 1 (pid"), std::string::npos) << out;
  EXPECT_NE(out.find("exited with code 3 (it heard nothing for its stall limit: cut off)"),
            std::string::npos)
      << out;
  KeepIfFailed(dir);
}

// The terrain mission's coordinator (its optimiser, replayed from the log of observations) and
// simulator (its last logged tick) come back from SIGKILL, and the run is the same run.
TEST(Launch, CaoCoordinatorAndSimulatorResumeToTheSameRun) {
  const std::string scenario = std::string(VANTAGE_SOURCE_DIR) + "/deploy/scenarios/cao_iv1_1.yaml";
  const auto [mp, ip] = ProcessesAgainstInProcess(
      "cao_resume", Domain(18),
      {"run.iterations=40",
       "faults=[{at_iteration: 10, kill: coordinator}, {at_iteration: 25, kill: simulator}]"},
      scenario, "cao_metrics.csv");
  EXPECT_EQ(mp["constraint_violations"], 0);
  EXPECT_EQ(mp["final_coverage_percent"], ip["final_coverage_percent"]);
  ASSERT_EQ(mp["injected_faults"].size(), 2u) << mp.dump(2);
  EXPECT_EQ(mp["injected_faults"][0]["mission_saw"], "coordinator_restored");
  ASSERT_GE(mp["faults"].size(), 1u);
  EXPECT_EQ(mp["faults"][0]["kind"], "coordinator_restored");
  EXPECT_GE(mp["faults"][0]["replayed_iterations"].get<int>(), 10);
}

// The terrain mission survives a lost agent too: its robot hovers where it was, the others fly
// around it, and CAO goes on from the positions the observations report.
TEST(Launch, CaoMissionGoesOnWithoutAKilledAgent) {
  const std::string dir = TempDir("cao_kill");
  const std::string scenario = std::string(VANTAGE_SOURCE_DIR) + "/deploy/scenarios/cao_iv1_1.yaml";
  const Proc launch = Start(
      {kBin + "/vantage-launch", scenario, "--out", dir, "--domain", std::to_string(Domain(16)),
       "--set", "run.iterations=120", "--kill-agent", "2@40", "--no-plots"},
      dir + ".out");
  EXPECT_EQ(Wait(launch, std::chrono::seconds(180)), 0) << Slurp(dir + ".out");
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  ASSERT_EQ(summary["faults"].size(), 1u) << summary.dump(2);
  EXPECT_EQ(summary["faults"][0]["kind"], "agent_lost");
  EXPECT_EQ(summary["faults"][0]["drone"], 2);
  EXPECT_GE(summary["faults"][0]["detected_at_iteration"].get<int>(), 40);
  EXPECT_EQ(summary["injected_faults"][0]["mission_saw"], "agent_lost");
  EXPECT_EQ(summary["constraint_violations"], 0);
  EXPECT_GT(summary["final_coverage_percent"].get<double>(),
            summary["initial_coverage_percent"].get<double>());
  KeepIfFailed(dir);
}

}  // namespace

// A restarted terrain-mission agent is taken back: while its agent is away the robot hovers
// (CAO keeps it exactly where it is), after the rejoin CAO moves it again, and the mission
// completes with no constraint violated.
TEST(Launch, CaoMissionTakesARestartedAgentBack) {
  const std::string dir = TempDir("cao_restart");
  const std::string scenario = std::string(VANTAGE_SOURCE_DIR) + "/deploy/scenarios/cao_iv1_1.yaml";
  const Proc launch = Start({kBin + "/vantage-launch", scenario, "--out", dir, "--domain",
                             std::to_string(Domain(19)), "--set", "run.iterations=300",
                             "--kill-agent", "2@10", "--restart-agent", "2@12", "--no-plots"},
                            dir + ".out");
  EXPECT_EQ(Wait(launch, std::chrono::seconds(180)), 0) << Slurp(dir + ".out");
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  ASSERT_EQ(summary["faults"].size(), 2u) << summary.dump(2);
  EXPECT_EQ(summary["faults"][0]["kind"], "agent_lost");
  EXPECT_EQ(summary["faults"][1]["kind"], "agent_rejoined");
  EXPECT_EQ(summary["faults"][1]["drone"], 2);
  const int lost = summary["faults"][0]["detected_at_iteration"],
            back = summary["faults"][1]["at_iteration"];
  EXPECT_GE(lost, 10);
  EXPECT_GT(back, lost);
  ASSERT_EQ(summary["injected_faults"].size(), 2u);
  EXPECT_EQ(summary["injected_faults"][1]["mission_saw"], "agent_rejoined");
  EXPECT_GT(summary["injected_faults"][1]["seen_after_s"].get<double>(), 0.0);
  EXPECT_EQ(summary["constraint_violations"], 0);
  EXPECT_GT(summary["final_coverage_percent"].get<double>(),
            summary["initial_coverage_percent"].get<double>());
  // Row i of cao_metrics.csv: where the robots stood for observation i.
  const std::string csv = Slurp(dir + "/cao_metrics.csv");
  const auto it = Column(csv, "iteration"), x2 = Column(csv, "x_2"), y2 = Column(csv, "y_2"),
             z2 = Column(csv, "z_2");
  ASSERT_EQ(it.size(), 301u);
  for (int i = lost + 1; i <= back; ++i) {  // away: hovering, to the last digit
    EXPECT_EQ(x2[i], x2[lost + 1]) << "iteration " << i;
    EXPECT_EQ(y2[i], y2[lost + 1]) << "iteration " << i;
    EXPECT_EQ(z2[i], z2[lost + 1]) << "iteration " << i;
  }
  bool moved = false;  // back: CAO moves it again
  for (std::size_t i = back + 1; i < x2.size(); ++i)
    moved = moved || x2[i] != x2[back] || y2[i] != y2[back] || z2[i] != z2[back];
  EXPECT_TRUE(moved);
  EXPECT_NE(Slurp(dir + "/logs/agent_2.restart1.log").find("joining there"), std::string::npos);
  KeepIfFailed(dir);
}

// Real time (time.mode: real_time) at rate 10 over links that lag, jitter (reordering) and lose
// 10 % of the samples on every topic: the mission completes on the clock; separation holds at
// every physics step; J only decreases (the fold's factors are ≤ 1) and does decrease; the
// coordinator folded the poses over their true intervals (the fold intervals are whole pose
// periods: 20 ms, more where a pose was lost), and the rows' times are the pose stamps.
TEST(RealTime, PaperScenarioFliesOnTheWallClockOverImpairedLinks) {
  const std::string dir = TempDir("realtime");
  const Proc launch =
      Start({kBin + "/vantage-launch", kPaper, "--real-time", "--out", dir, "--domain",
             std::to_string(Domain(1)), "--set", "time.rate=10", "--set", "time.duration_s=30",
             "--set", "network.latency_ms=20", "--set", "network.jitter_ms=10", "--set",
             "network.loss=0.1", "--no-plots"},
            dir + ".out");
  EXPECT_EQ(Wait(launch, std::chrono::seconds(120)), 0) << Slurp(dir + ".out");
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  EXPECT_EQ(summary["time_mode"], "real_time");
  EXPECT_GE(summary["min_separation_physics_m"].get<double>(), 0.5 - 1e-9);
  EXPECT_GE(summary["min_separation_m"].get<double>(), 0.5 - 1e-9);
  EXPECT_LT(summary["final_J_ratio"].get<double>(), 0.5);  // lockstep: 0.5 at 11 s, 0.1 at 33 s
  const std::string csv = Slurp(dir + "/metrics.csv");
  const auto t = Column(csv, "t_s"), j = Column(csv, "J");
  ASSERT_GT(t.size(), 30u * 50u / 2u);  // most of the 1,500 poses folded, despite the loss
  for (std::size_t k = 1; k < t.size(); ++k) {
    ASSERT_GT(t[k], t[k - 1]) << k;
    const double periods = (t[k] - t[k - 1]) / 0.02;  // whole pose periods apart
    ASSERT_NEAR(periods, std::round(periods), 1e-6) << k;
    ASSERT_LE(j[k], j[k - 1]) << k;
  }
  EXPECT_NEAR(summary["fold_interval_ms"]["p50"].get<double>(), 20.0, 1e-9);
  // Every process reported; the agents' data ages include the 20 ms (simulated) the link holds.
  for (const char* name : {"simulator", "coordinator", "agent_1", "agent_2", "agent_3"})
    EXPECT_TRUE(summary["real_time"].contains(name))
        << name << " in " << summary["real_time"].dump();
  EXPECT_GE(summary["real_time"]["agent_1"]["pose_age_ms"]["p50"].get<double>(), 20.0);
  EXPECT_GE(summary["real_time"]["simulator"]["command_age_ms"]["p50"].get<double>(),
            40.0);  // out and back
  EXPECT_EQ(ChildWith(launch.pid, "vantage-"), -1);
  KeepIfFailed(dir);
}

// A killed agent stops nobody in real time: the other drones fly on through the outage (their
// positions change while drone 2's stands still), drone 2 brakes to a hover on the command
// time-out, the coordinator never stops folding (no gap between fold stamps beyond a few pose
// periods), and the restarted agent flies drone 2 again.
TEST(RealTime, AKilledAgentStopsNobodyAndItsDroneHoversUntilItsAgentIsBack) {
  const std::string dir = TempDir("realtime_kill");
  const Proc launch = Start(
      {kBin + "/vantage-launch", kPaper, "--real-time", "--out", dir, "--domain",
       std::to_string(Domain(2)), "--set", "time.rate=10", "--set", "time.duration_s=80", "--set",
       "faults=[{at_s: 10, kill: agent 2}, {at_s: 15, restart: agent 2}]", "--no-plots"},
      dir + ".out");
  EXPECT_EQ(Wait(launch, std::chrono::seconds(120)), 0) << Slurp(dir + ".out");
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  ASSERT_EQ(summary["injected_faults"].size(), 2u) << summary.dump(2);
  const double killed = summary["injected_faults"][0]["at_s"].get<double>();
  const double restarted = summary["injected_faults"][1]["at_s"].get<double>();
  EXPECT_GE(summary["commands_timed_out"].get<std::int64_t>(), 1);
  EXPECT_GE(summary["min_separation_physics_m"].get<double>(), 0.5 - 1e-9);
  const std::string csv = Slurp(dir + "/metrics.csv");
  const auto t = Column(csv, "t_s"), x1 = Column(csv, "x_1"), y1 = Column(csv, "y_1"),
             x2 = Column(csv, "x_2"), y2 = Column(csv, "y_2");
  // The coordinator never paused: rows a pose period apart, 0.5 s at most under load (the
  // lockstep stands still for the lease, 2 s of wall time: 20 s of this mission).
  for (std::size_t k = 1; k < t.size(); ++k) ASSERT_LE(t[k] - t[k - 1], 0.5) << "t = " << t[k];
  // The outage: from the time-out after the kill (0.25 s, plus one pose period) to the restart.
  std::vector<std::size_t> outage;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] > killed + 0.3 && t[k] < restarted) outage.push_back(k);
  ASSERT_GT(outage.size(), 100u);
  bool others_moved = false;
  for (std::size_t k : outage) {
    ASSERT_EQ(x2[k], x2[outage.front()]) << "t = " << t[k];
    ASSERT_EQ(y2[k], y2[outage.front()]) << "t = " << t[k];
    others_moved = others_moved || x1[k] != x1[outage.front()] || y1[k] != y1[outage.front()];
  }
  EXPECT_TRUE(others_moved);
  bool moved_again = false;
  for (std::size_t k = outage.back() + 1; k < t.size(); ++k)
    moved_again = moved_again || x2[k] != x2[outage.back()];
  EXPECT_TRUE(moved_again);
  EXPECT_TRUE(fs::exists(dir + "/logs/agent_2.restart1.log"));
  KeepIfFailed(dir);
}

// The simulator's contract (docs/realtime.md, "The simulator's place"): a stand-in written from
// it alone — plain Fast DDS, the IDL's types, yaml-cpp (tests/integration/standin_simulator.cpp)
// — takes vantage-simulator's place, and the coordinator and the agents, unchanged, fly the
// real-time mission with it to its end: J falls, separation holds at every fold, every row is a
// pose period after the last.
TEST(RealTime, AStandInWrittenFromTheContractReplacesTheSimulator) {
  const std::string dir = TempDir("standin");
  const std::string domain = std::to_string(Domain(4)), id = "standin-" + std::to_string(getpid());
  const Proc coordinator =
      Start({kBin + "/vantage-coordinator", "--scenario", kPaper, "--set", "time.mode=real_time",
             "--set", "time.rate=10", "--set", "time.duration_s=20", "--out", dir, "--domain",
             domain, "--mission-id", id},
            dir + ".coordinator.out");
  std::vector<Proc> agents;
  for (int i = 1; i <= 3; ++i)
    agents.push_back(Start({kBin + "/vantage-agent", "--id", std::to_string(i), "--domain", domain,
                            "--mission-id", id},
                           dir + ".agent" + std::to_string(i) + ".out"));
  const Proc standin = Start({kBin + "/vantage-standin", "--domain", domain, "--mission-id", id},
                             dir + ".standin.out");
  EXPECT_EQ(Wait(standin, std::chrono::seconds(90)), 0) << Slurp(dir + ".standin.out");
  EXPECT_EQ(Wait(coordinator, std::chrono::seconds(30)), 0) << Slurp(dir + ".coordinator.out");
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(Wait(agents[i], std::chrono::seconds(30)), 0)
        << Slurp(dir + ".agent" + std::to_string(i + 1) + ".out");
  EXPECT_NE(Slurp(dir + ".standin.out").find("ran to step 4000"), std::string::npos)
      << Slurp(dir + ".standin.out");
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  EXPECT_LT(summary["final_J_ratio"].get<double>(), 0.5);  // lockstep: 0.24 at 20 s
  EXPECT_GE(summary["min_separation_m"].get<double>(), 0.5 - 1e-9);
  const auto t = Column(Slurp(dir + "/metrics.csv"), "t_s");
  ASSERT_GT(t.size(), 500u);
  for (std::size_t k = 1; k < t.size(); ++k) {
    const double periods = (t[k] - t[k - 1]) / 0.02;
    ASSERT_GE(periods, 1.0 - 1e-9) << k;
    ASSERT_NEAR(periods, std::round(periods), 1e-6) << k;
  }
  KeepIfFailed(dir);
}

// The coordinator killed in real time: the agents fly on their last patches, the launcher
// restarts it with --resume, it rebuilds the field and metrics.csv from its write-ahead log
// (every fold replayed: the rows before the crash are the replayed folds, one each) and goes on
// from the next pose; the interval nobody observed is the one gap in the rows, as long as the
// fault record's stale_s; J never rises across it (no decay that was folded is lost).
TEST(RealTime, AKilledCoordinatorResumesFromItsLogAndTheOthersFlyOn) {
  const std::string dir = TempDir("realtime_coordinator");
  const Proc launch =
      Start({kBin + "/vantage-launch", kPaper, "--real-time", "--out", dir, "--domain",
             std::to_string(Domain(5)), "--set", "time.rate=10", "--set", "time.duration_s=120",
             "--kill-coordinator", "20", "--no-plots"},  // 10 s of wall time for the restart
            dir + ".out");
  EXPECT_EQ(Wait(launch, std::chrono::seconds(120)), 0) << Slurp(dir + ".out");
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  ASSERT_EQ(summary["faults"].size(), 1u) << summary.dump(2);
  const auto& f = summary["faults"][0];
  EXPECT_EQ(f["kind"], "coordinator_restored");
  EXPECT_EQ(summary["injected_faults"][0]["mission_saw"], "coordinator_restored");
  const double stale = f["stale_s"].get<double>();
  EXPECT_GT(stale, 0.0);
  const std::string csv = Slurp(dir + "/metrics.csv");
  const auto t = Column(csv, "t_s"), j = Column(csv, "J");
  // Gaps between rows: a pose period, a few where the coordinator's reader overwrote a pose
  // under load (a hold of at most H folds them), and the outage, longer than any hold.
  const double hold = summary["hold_max_s"].get<double>();
  std::vector<std::size_t> gaps;
  for (std::size_t k = 1; k < t.size(); ++k) {
    ASSERT_GT(t[k], t[k - 1]) << k;
    ASSERT_LE(j[k], j[k - 1]) << k;
    if (t[k] - t[k - 1] > hold + 0.02) gaps.push_back(k);
  }
  ASSERT_EQ(gaps.size(), 1u);
  EXPECT_EQ(gaps[0], f["replayed_folds"].get<std::size_t>());
  // The last fold before the crash ran from t[gap − 1] to the next pose's stamp (whole pose
  // periods later), folding resumed at t[gap]: what lies between is stale_s.
  const double last_fold = (t[gaps[0]] - t[gaps[0] - 1] - stale) / 0.02;
  EXPECT_GE(last_fold, 1.0 - 1e-6);
  EXPECT_NEAR(last_fold, std::round(last_fold), 1e-6);
  EXPECT_NEAR(f["at_s"].get<double>(), t[gaps[0]], 1e-9);
  EXPECT_GE(summary["min_separation_physics_m"].get<double>(), 0.5 - 1e-9);
  EXPECT_TRUE(fs::exists(dir + "/logs/coordinator.restart1.log"));
  KeepIfFailed(dir);
}

// The simulator killed in real time: the launcher restarts it with --resume; it goes on from the
// last pose round it logged, with the drones where that round had them (they held their state:
// nothing flew them) and the clock at that round's step; the mission completes. The coordinator
// holds a pose across the outage for at most H = hold_max_s, counting the rest as unobserved,
// so no fold credits time nobody saw; J never rises.
TEST(RealTime, AKilledSimulatorResumesWhereItsDronesStood) {
  const std::string dir = TempDir("realtime_simulator");
  const Proc launch = Start({kBin + "/vantage-launch", kPaper, "--real-time", "--out", dir,
                             "--domain", std::to_string(Domain(6)), "--set", "time.rate=10",
                             "--set", "time.duration_s=60", "--kill-simulator", "20", "--no-plots"},
                            dir + ".out");
  EXPECT_EQ(Wait(launch, std::chrono::seconds(120)), 0) << Slurp(dir + ".out");
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  EXPECT_EQ(summary["injected_faults"][0]["mission_saw"], "simulator_resumed");
  const double hold = summary["hold_max_s"].get<double>();
  EXPECT_NEAR(hold, 0.1 / (2.0 * std::sqrt(2.0) * 0.5), 1e-12);  // σ/(2√2·v) > 1/pose_hz here
  EXPECT_LE(summary["fold_interval_ms"]["max"].get<double>(), 1e3 * hold + 1e-9);
  EXPECT_GE(summary["min_separation_physics_m"].get<double>(), 0.5 - 1e-9);
  // Over the whole run, not the restarted simulator's segment alone: every folded pose is a
  // physics step, so the least separation of all steps is at most the folds' (it was not: 0.87
  // against 0.59 m once a simulator had restarted).
  EXPECT_LE(summary["min_separation_physics_m"].get<double>(),
            summary["min_separation_m"].get<double>() + 1e-12);
  const std::string restarted = Slurp(dir + "/logs/simulator.restart1.log");
  const auto at = restarted.find("resumed at step ");
  ASSERT_NE(at, std::string::npos) << restarted;
  const long step = std::stol(restarted.substr(at + 16));
  EXPECT_GE(step, 20 * 200 - 2 * 4);  // the last round logged before the kill at t = 20 s
  const std::string csv = Slurp(dir + "/metrics.csv");
  const auto t = Column(csv, "t_s"), j = Column(csv, "J");
  for (std::size_t k = 1; k < j.size(); ++k) ASSERT_LE(j[k], j[k - 1]) << k;
  ASSERT_FALSE(t.empty());
  EXPECT_NEAR(t.back(), 60.0 - 0.02, 1e-9);
  // The accounting: each row's gap to the next pose (the last one's to t = 60) is folded up to
  // H and the rest is unobserved. Whether the new simulator's poses of the role change were
  // held back and then taken (no gap) or dropped (a gap) is timing; the sum holds either way.
  double beyond = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k)
    beyond += std::max(0.0, (k + 1 < t.size() ? t[k + 1] : 60.0) - t[k] - hold);
  EXPECT_NEAR(summary["unobserved_s"].get<double>(), beyond, 1e-9);
  KeepIfFailed(dir);
}

// Peers that are not ours, in real time: a forger (vantage-intruder --as forger: poses, a clock
// saying "done", states, patches with a stop tick, 5 MB poses) and a flood of commands for drone
// 1 from its partition, stamped at and ahead of the clock, towards drone 2 and out of the field.
// Every role is pinned to its first speaker, a command counts only from the drone's agent and
// never ahead of the clock: the mission completes on the clock, separation and the field hold at
// every physics step, and coverage goes on.
TEST(RealTime, ForgedSamplesAndARoguesCommandsChangeNothing) {
  const std::string dir = TempDir("realtime_rogue");
  const int domain = Domain(10);
  const Proc launch = Start({kBin + "/vantage-launch", kPaper, "--real-time", "--out", dir,
                             "--domain", std::to_string(domain), "--set", "time.rate=10", "--set",
                             "time.duration_s=40", "--no-plots", "--mission-id", "rt-rogue-test"},
                            dir + ".out");
  const Proc forger = Start({kBin + "/vantage-intruder", "--domain", std::to_string(domain),
                             "--mission-id", "rt-rogue-test", "--as", "forger", "--target", "1",
                             "--seconds", "60", "--out", dir + ".forger.json"},
                            dir + ".forger.out");
  int status = 0;
  bool exited = false;
  const int sent = FloodDrone1WithCommands(domain, "rt-rogue-test", launch, 60, &exited, &status);
  if (!exited) {
    kill(launch.pid, SIGKILL);
    waitpid(launch.pid, nullptr, 0);
  }
  kill(forger.pid, SIGTERM);
  EXPECT_EQ(Wait(forger, std::chrono::seconds(30)), 0);
  ASSERT_TRUE(exited && WIFEXITED(status) && WEXITSTATUS(status) == 0) << Slurp(dir + ".out");
  EXPECT_GT(sent, 1000);
  const auto forged = nlohmann::json::parse(Slurp(dir + ".forger.json"))["forged"];
  EXPECT_GT(forged["poses"].get<int>(), 100) << forged;
  EXPECT_NE(Slurp(dir + "/logs/simulator.log").find("not its agent's"), std::string::npos);
  EXPECT_NE(Slurp(dir + "/logs/coordinator.log").find("not the simulator's"), std::string::npos);
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  EXPECT_GE(summary["min_separation_physics_m"].get<double>(), 0.5 - 1e-9);
  EXPECT_LT(summary["final_J_ratio"].get<double>(), 0.5);  // lockstep: 0.03 at 40 s
  const std::string csv = Slurp(dir + "/metrics.csv");
  for (const char* col : {"x_1", "y_1", "x_2", "y_2", "x_3", "y_3"})
    for (double v : Column(csv, col)) ASSERT_LE(std::abs(v), 1.5 + 1e-9) << col;  // the field 𝒫
  KeepIfFailed(dir);
}

// The velocity tracker (dynamics.model: velocity_tracker, τ = 0.1 s, a = 2 m/s²) in real time
// over a 20 ms link: the drones accelerate as a flight controller lets them — between two rows
// (20 ms) the mean velocity changes by at most a·20 ms per axis, which the paper's integrator
// (instant velocity changes) would break — the barriers, widened by the stopping time, hold
// without the simulator's filter, and coverage goes on.
TEST(RealTime, TheVelocityTrackerAcceleratesWithinItsLimitAndTheBarriersHold) {
  const std::string dir = TempDir("realtime_tracker");
  const Proc launch = Start(
      {kBin + "/vantage-launch", kPaper, "--real-time", "--out", dir, "--domain",
       std::to_string(Domain(11)), "--set", "time.rate=10", "--set", "time.duration_s=40", "--set",
       "dynamics.model=velocity_tracker", "--set", "network.latency_ms=20", "--no-plots"},
      dir + ".out");
  EXPECT_EQ(Wait(launch, std::chrono::seconds(120)), 0) << Slurp(dir + ".out");
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  EXPECT_EQ(summary["refused_steps"].get<std::int64_t>(), 0);
  EXPECT_GE(summary["min_separation_physics_m"].get<double>(), 0.5);
  EXPECT_LT(summary["final_J_ratio"].get<double>(), 0.5);
  const std::string csv = Slurp(dir + "/metrics.csv");
  const auto t = Column(csv, "t_s");
  double fastest = 0.0;
  for (const char* axis : {"x_1", "y_1", "x_2", "y_2", "x_3", "y_3"}) {
    const auto q = Column(csv, axis);
    for (std::size_t k = 2; k < q.size(); ++k) {
      const double v0 = (q[k - 1] - q[k - 2]) / (t[k - 1] - t[k - 2]),
                   v1 = (q[k] - q[k - 1]) / (t[k] - t[k - 1]);
      ASSERT_LE(std::abs(v1 - v0), 2.0 * 0.5 * ((t[k] - t[k - 2])) + 1e-9) << axis << " row " << k;
      fastest = std::max(fastest, std::abs(v1));
    }
  }
  EXPECT_GT(fastest, 0.1);  // they did fly
  KeepIfFailed(dir);
}

// The terrain mission in real time (rate 5) over links that lag 20 ms (simulated), jitter and
// lose 10 % of every topic's samples: the robots fly to their waypoints on the wall clock, the
// sensors report when the team stands on them, and CAO goes on from where they stand. Every
// iteration is observed once (41 rows, 41 observations), no constraint is violated at any
// physics step (the simulator counts them), coverage rises, and every agent flew every
// waypoint: its data ages include the link's 20 ms.
TEST(RealTime, TheCaoMissionFliesToItsWaypointsOnTheWallClockOverImpairedLinks) {
  const std::string dir = TempDir("realtime_cao");
  const std::string scenario = std::string(VANTAGE_SOURCE_DIR) + "/deploy/scenarios/cao_iv1_1.yaml";
  const Proc launch = Start({kBin + "/vantage-launch", scenario, "--real-time", "--out", dir,
                             "--domain", std::to_string(Domain(3)), "--set", "run.iterations=40",
                             "--set", "time.rate=5", "--set", "network.latency_ms=20", "--set",
                             "network.jitter_ms=10", "--set", "network.loss=0.1", "--no-plots"},
                            dir + ".out");
  EXPECT_EQ(Wait(launch, std::chrono::seconds(240)), 0) << Slurp(dir + ".out");
  EXPECT_NE(Slurp(dir + ".out").find("mission complete in real time at rate 5"), std::string::npos);
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  EXPECT_EQ(summary["constraint_violations"], 0);
  EXPECT_GT(summary["final_coverage_percent"].get<double>(),
            summary["initial_coverage_percent"].get<double>());
  const auto& rt = summary["real_time"];
  ASSERT_TRUE(rt.contains("simulator")) << summary.dump(2);
  EXPECT_EQ(rt["simulator"]["observations"], 41);
  EXPECT_EQ(rt["simulator"]["constraint_violations"], 0);
  for (const char* name : {"agent_1", "agent_2", "agent_3", "agent_4"}) {
    ASSERT_TRUE(rt.contains(name)) << name << " in " << rt.dump();
    EXPECT_GE(rt[name]["flights"].get<int>(), 41) << name;  // waypoints 0..40 and the final one
    EXPECT_GE(rt[name]["pose_age_ms"]["p50"].get<double>(), 20.0) << name;
  }
  const std::string csv = Slurp(dir + "/cao_metrics.csv");
  EXPECT_EQ(Column(csv, "iteration").size(), 41u);
  EXPECT_EQ(ChildWith(launch.pid, "vantage-"), -1);
  KeepIfFailed(dir);
}

// Faults together in the terrain mission in real time: agent 2 killed and restarted, agent 3
// killed for good, then the coordinator, then the simulator killed (each restarted by the
// launcher). While agent 2 is away its robot hovers (the observed positions do not move, to the
// last digit); afterwards CAO moves it again; the coordinator's restart replays its log and does
// not wait at the end for agent 3, which it never saw; the mission completes with no constraint
// violated.
TEST(RealTime, TheCaoMissionSurvivesAKilledAgentCoordinatorAndSimulator) {
  const std::string dir = TempDir("realtime_cao_faults");
  const std::string scenario = std::string(VANTAGE_SOURCE_DIR) + "/deploy/scenarios/cao_iv1_1.yaml";
  const Proc launch = Start(
      {kBin + "/vantage-launch", scenario, "--real-time", "--out", dir, "--domain",
       std::to_string(Domain(7)), "--set", "run.iterations=60", "--set", "time.rate=5", "--set",
       "faults=[{at_iteration: 10, kill: agent 2}, {at_iteration: 16, restart: agent 2}, "
       "{at_iteration: 20, kill: agent 3}, {at_iteration: 30, kill: coordinator}, "
       "{at_iteration: 45, kill: simulator}]",
       "--no-plots"},
      dir + ".out");
  EXPECT_EQ(Wait(launch, std::chrono::seconds(240)), 0) << Slurp(dir + ".out");
  const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>());
  EXPECT_EQ(summary["constraint_violations"], 0);
  ASSERT_EQ(summary["injected_faults"].size(), 5u) << summary.dump(2);
  EXPECT_EQ(summary["injected_faults"][0]["mission_saw"], "agent_lost");
  EXPECT_EQ(summary["injected_faults"][1]["mission_saw"], "agent_rejoined");
  EXPECT_EQ(summary["injected_faults"][2]["mission_saw"], "agent_lost");
  EXPECT_EQ(summary["injected_faults"][3]["mission_saw"], "coordinator_restored");
  int lost = -1, back = -1;
  for (const auto& f : summary["faults"]) {
    if (f["kind"] == "agent_lost" && lost < 0) lost = f["detected_at_iteration"];
    if (f["kind"] == "agent_rejoined" && back < 0) back = f["at_iteration"];
  }
  ASSERT_GE(lost, 10) << summary.dump(2);
  ASSERT_GT(back, lost) << summary.dump(2);
  const std::string csv = Slurp(dir + "/cao_metrics.csv");
  const auto x2 = Column(csv, "x_2"), y2 = Column(csv, "y_2"), z2 = Column(csv, "z_2");
  ASSERT_EQ(x2.size(), 61u);
  for (int i = lost + 1; i <= back; ++i) {  // away: hovering, to the last digit
    EXPECT_EQ(x2[i], x2[lost + 1]) << "iteration " << i;
    EXPECT_EQ(y2[i], y2[lost + 1]) << "iteration " << i;
    EXPECT_EQ(z2[i], z2[lost + 1]) << "iteration " << i;
  }
  bool moved = false;
  for (std::size_t i = back + 1; i < x2.size(); ++i)
    moved = moved || x2[i] != x2[back] || y2[i] != y2[back] || z2[i] != z2[back];
  EXPECT_TRUE(moved);
  EXPECT_NE(Slurp(dir + "/logs/simulator.restart1.log").find("resumed at step "),
            std::string::npos);
  EXPECT_GT(summary["final_coverage_percent"].get<double>(),
            summary["initial_coverage_percent"].get<double>());
  KeepIfFailed(dir);
}
