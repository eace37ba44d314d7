// The whole lockstep loop over DDS: vantage-launch runs the paper scenario as separate
// processes (simulator, coordinator, three agents) on this host, and the benchmark reports
// the mission's ticks per second from summary.json and each process's peak memory from
// processes.json. One iteration = one 200 s mission (4,000 ticks). Not asserted anywhere.
#include <benchmark/benchmark.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

namespace {

void BM_LockstepOverDds(benchmark::State& state) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("vantage_bench_" + std::to_string(getpid()))).string();
  const std::string domain = std::to_string(200 + getpid() % 30);
  double tps = 0, rss_coord = 0, rss_agent = 0, rss_sim = 0;
  for (auto _ : state) {
    const pid_t pid = fork();
    if (pid == 0) {
      freopen("/dev/null", "w", stdout);
      const std::string exe = std::string(VANTAGE_BIN_DIR) + "/vantage-launch";
      const std::string scenario = std::string(VANTAGE_SOURCE_DIR) + "/deploy/scenarios/angle_aware_paper.yaml";
      execl(exe.c_str(), exe.c_str(), scenario.c_str(), "--out", dir.c_str(), "--domain", domain.c_str(),
            "--no-plots", static_cast<char*>(nullptr));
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
  state.counters["coordinator_MB"] = rss_coord;
  state.counters["simulator_MB"] = rss_sim;
  state.counters["agent_MB"] = rss_agent;
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_LockstepOverDds)->Iterations(3)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
