#include "deploy/launcher/launcher.hpp"

#include <fcntl.h>
#include <fmt/core.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <thread>
#include <utility>

#include "common/cao_inprocess.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/liveness.hpp"
#include "common/dds/mission_link.hpp"
#include "common/file_io.hpp"
#include "common/inprocess.hpp"
#include "common/process.hpp"
#include "common/realtime.hpp"
#include "common/run_record.hpp"
#include "common/wal.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::launch {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// The launcher's voice on stderr: "vantage-launch: " and one line, formatted by fmt (the
// format is checked against the arguments at compile time).
template <typename... Args>
void Say(fmt::format_string<Args...> format, Args&&... args) {
  fmt::print(stderr, "vantage-launch: {}\n", fmt::format(format, std::forward<Args>(args)...));
}

struct Child {
  std::string role;  // "coordinator", "simulator", "agent 2"
  pid_t pid = -1;
  bool running = false;
  bool lost = false;      // an agent that died mid-mission (reported; the mission went on)
  bool injected = false;  // started again by fault injection (--restart-agent)
  bool stopped_after_end =
      false;            // still running well after the mission ended: the launcher stopped it
  int status = 0;       // wait status once exited
  long max_rss_kb = 0;  // peak resident memory, from wait4
  std::string host;     // network namespace it runs in (--hosts), empty: this one
  std::string log;      // its stdout and stderr
};

std::string LogName(const Child& c) { return fs::path(c.log).filename().string(); }

// The results file (--results, process::Report) of the process whose log is `log`:
// logs/agent_2.restart1.log → logs/agent_2.restart1.results.json.
std::string ResultsFile(const std::string& log) {
  return fs::path(log).replace_extension(".results.json").string();
}

// The last error or critical line of a child's log (what it said before it failed), or "".
std::string LastError(const Child& c) {
  std::ifstream in(c.log);
  std::string line, last;
  while (std::getline(in, line)) {
    const auto at = line.find("] error ");
    const auto crit = line.find("] critical ");
    if (at != std::string::npos)
      last = line.substr(at + 8);
    else if (crit != std::string::npos)
      last = line.substr(crit + 11);
  }
  return last;
}

std::string Describe(const Child& c) {
  if (WIFEXITED(c.status))
    return c.role + " (pid " + std::to_string(c.pid) + ") exited with code " +
           std::to_string(WEXITSTATUS(c.status));
  if (WIFSIGNALED(c.status))
    return c.role + " (pid " + std::to_string(c.pid) + ") was killed by signal " +
           std::to_string(WTERMSIG(c.status)) + " (" + strsignal(WTERMSIG(c.status)) + ")";
  return c.role + " (pid " + std::to_string(c.pid) + ") ended";
}

bool ExitedOk(const Child& c) { return WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0; }

// An agent stopped from outside (SIGKILL, SIGTERM, SIGINT, SIGHUP: a user or a test injecting a
// fault) is a loss the mission survives. Anything else — a crash signal (SIGABRT from an
// assertion or an uncaught exception, SIGSEGV, ...) or an error exit — is a failure of vantage
// that the launcher names, not a fault to ride out.
bool StoppedFromOutside(const Child& c) {
  if (!WIFSIGNALED(c.status)) return false;
  const int sig = WTERMSIG(c.status);
  return sig == SIGKILL || sig == SIGTERM || sig == SIGINT || sig == SIGHUP;
}

bool IsAgent(const Child& c) { return c.role.rfind("agent", 0) == 0; }

// Fault injection: the killed coordinator's or simulator's log loses its tail, as a power cut
// leaves it with run.wal_sync: process (wal::LoseTail); said and recorded in `entry`.
void LoseLogTail(const std::string& dir, const std::string& role, const config::FaultSpec& f,
                 nlohmann::json* entry) {
  std::error_code ec;
  std::string wal;
  for (const auto& e : fs::directory_iterator(dir + "/state", ec)) {
    const std::string name = e.path().filename().string();
    if (name == role + ".wal" || (role == "coordinator" && name.size() >= 16 &&
                                  name.compare(name.size() - 16, 16, "_coordinator.wal") == 0)) {
      wal = e.path().string();
    }
  }
  if (wal.empty()) {
    Say("fault injection: {} has no log in {}/state yet: no tail to lose", role, dir);
    (*entry)["lost_records"] = 0;
    return;
  }
  try {
    const std::uint64_t lost = wal::LoseTail(wal, static_cast<std::uint64_t>(f.lose_records),
                                             static_cast<std::uint64_t>(f.torn_bytes));
    Say("fault injection: {} lost its last {}", wal,
        std::to_string(lost) + " records" +
            (f.torn_bytes > 0
                 ? " (" + std::to_string(f.torn_bytes) + " bytes of the first left torn)"
                 : ""));
    (*entry)["lost_records"] = lost;
    (*entry)["torn_bytes"] = f.torn_bytes;
  } catch (const std::exception& e) {
    Say("fault injection: {}", e.what());
    (*entry)["lost_records"] = 0;
  }
}

// An agent that gave up (exit 3: nothing arrived for its stall limit, or no mission came):
// cut off from the others. The mission has dropped it already (its liveliness lapsed long
// before), so its own exit is its loss, not the mission's failure. A mission that stalls as a
// whole is caught by the simulator's and the coordinator's stall limits and the launcher's own.
bool GaveUp(const Child& c) {
  return IsAgent(c) && WIFEXITED(c.status) && WEXITSTATUS(c.status) == process::kExitTimeout;
}

// An agent's end that the mission survives: stopped from outside, or gave up.
bool LostAgent(const Child& c) { return IsAgent(c) && (StoppedFromOutside(c) || GaveUp(c)); }

// After the mission completed (the coordinator wrote its summary): an end that does not fail
// the launch, whose exit status is the mission's result. A lost agent, one cut off or paused
// that the launcher stopped after the end, and a simulator stopped from outside after its
// clock said the mission is over. A crash or an error exit of anyone still fails it.
bool EndedWell(const Child& c, bool sim_done) {
  return c.lost || (IsAgent(c) && (c.stopped_after_end || LostAgent(c))) ||
         (c.role == "simulator" && StoppedFromOutside(c) && sim_done);
}

Child Spawn(const std::string& role, const std::vector<std::string>& argv, const std::string& log,
            bool append = false) {
  Child c;
  c.role = role;
  c.log = log;
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t launcher = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed for " + role);
  if (pid == 0) {
    // A mission never outlives its launcher, however the launcher dies (SIGKILL included).
    process::DieWithParent(launcher);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | (append ? O_APPEND : O_TRUNC), 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    execvp(args[0], args.data());  // a path, or a name looked up in PATH
    std::fprintf(stderr, "cannot execute %s: %s\n", args[0], strerror(errno));
    _exit(127);
  }
  c.pid = pid;
  c.running = true;
  return c;
}

// Runs a helper program (plots, gdb, fastdds) to its end, its output into `log`. No shell: each
// argument is passed as it is, so a run directory with a quote or a space in its name is one
// argument (a shell command line broke the plot step on `--out "it's"`). True if it exited 0.
bool RunTool(const std::vector<std::string>& argv, const std::string& log) {
  try {
    const Child c = Spawn(argv.front(), argv, log, /*append=*/true);
    int st = 0;
    while (waitpid(c.pid, &st, 0) < 0) {
      if (errno != EINTR) return false;
    }
    return WIFEXITED(st) && WEXITSTATUS(st) == 0;
  } catch (const std::exception&) {  // fork failed
    return false;
  }
}

void Reap(std::vector<Child>& children) {
  for (Child& c : children) {
    if (!c.running) continue;
    int st = 0;
    struct rusage ru {};
    if (wait4(c.pid, &st, WNOHANG, &ru) == c.pid) {
      c.running = false;
      c.status = st;
      c.max_rss_kb = ru.ru_maxrss;
    }
  }
}

bool AnyRunning(const std::vector<Child>& children) {
  for (const Child& c : children)
    if (c.running) return true;
  return false;
}

// SIGTERM every child still running, then SIGKILL after `grace`. Only our own pids.
void StopAll(std::vector<Child>& children, std::chrono::milliseconds grace) {
  for (Child& c : children)
    if (c.running) kill(c.pid, SIGTERM);
  const auto deadline = Clock::now() + grace;
  while (AnyRunning(children) && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    Reap(children);
  }
  bool killed = false;
  for (Child& c : children) {
    if (!c.running) continue;
    // A process that does not heed SIGTERM is stuck somewhere: where, is worth more than the
    // kill. With gdb installed, every thread's stack goes beside its log (NAME.stacks.txt).
    if (access("/usr/bin/gdb", X_OK) == 0 && !c.log.empty()) {
      const std::string stacks = c.log.substr(0, c.log.rfind('.')) + ".stacks.txt";
      if (RunTool({"timeout", "30", "/usr/bin/gdb", "-p", std::to_string(c.pid), "-batch", "-nx",
                   "-ex", "thread apply all bt"},
                  stacks))
        Say("{} ignored SIGTERM; its threads' stacks: {}",
            c.role + " (pid " + std::to_string(c.pid) + ")", stacks);
    }
    kill(c.pid, SIGKILL);
    int st = 0;
    struct rusage ru {};
    wait4(c.pid, &st, 0, &ru);
    c.running = false;
    c.status = st;
    c.max_rss_kb = ru.ru_maxrss;
    killed = true;
  }
  if (killed && access("/usr/bin/fastdds", X_OK) == 0) {
    // Killed processes leave Fast DDS shared-memory files; remove the ones no one holds.
    if (!RunTool({"/usr/bin/fastdds", "shm", "clean"}, "/dev/null")) {
      Say("could not clean Fast DDS shared-memory files");
    }
  }
}

// processes.json: how each process ended and its peak memory.
void WriteProcesses(const std::string& dir, const std::vector<Child>& children) {
  nlohmann::json all = nlohmann::json::array();
  for (const Child& c : children) {
    all.push_back({{"role", c.role},
                   {"host", c.host.empty() ? "local" : c.host},
                   {"pid", c.pid},
                   {"exit", Describe(c)},
                   {"ok", ExitedOk(c)},
                   {"max_rss_kb", c.max_rss_kb}});
  }
  io::WriteFileAtomic(dir + "/processes.json", all.dump(2) + "\n");
}

int ClearEarlierRun(const std::string& dir) {
  std::error_code ec;
  // Only a directory that a run wrote (its summary or its process list) is cleared.
  if (!fs::exists(dir + "/processes.json", ec) && !fs::exists(dir + "/summary.json", ec)) return 0;
  int removed = 0;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    const std::string ext = e.path().extension().string();
    const bool ours = name == "logs" || name == "state" || name == "scenario.yaml" ||
                      ext == ".csv" || ext == ".json" || ext == ".npy" || ext == ".png" ||
                      ext == ".pdf" || ext == ".svg";
    if (!ours) continue;
    const auto n = fs::remove_all(e.path(), ec);
    if (ec) return -1;
    removed += static_cast<int>(n);
  }
  return ec ? -1 : removed;
}

// The run directory belongs to one launcher at a time: an exclusive flock on RUN_DIR/.launch.lock,
// which the kernel releases however the launcher ends (SIGKILL included), so a stale lock never
// blocks a new run. The file holds the holder's pid for the refusal. Two launchers with one --out
// truncated each other's logs and scenario.yaml before; the second now refuses before touching
// anything.
class RunDirLock {
 public:
  /// Takes the lock of `dir` (created if need be); nullopt and *why when another launcher has it.
  static std::optional<RunDirLock> Take(const std::string& dir, std::string* why) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    const std::string path = dir + "/.launch.lock";
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      *why = "cannot create " + path + ": " + std::strerror(errno);
      return std::nullopt;
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      char buf[32] = {};
      const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
      ::close(fd);
      const std::string holder =
          n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("?");
      *why = dir + " is the run directory of another vantage-launch (pid " +
             holder.substr(0, holder.find('\n')) + ", still running): give this run another --out";
      return std::nullopt;
    }
    const std::string me = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd, 0) != 0 ||
        ::pwrite(fd, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size())) {
      // The lock holds without the pid; the refusal then says "pid ?".
    }
    return RunDirLock(fd);
  }
  RunDirLock(RunDirLock&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
  RunDirLock& operator=(RunDirLock&&) = delete;
  ~RunDirLock() {
    if (fd_ >= 0) ::close(fd_);
  }

 private:
  explicit RunDirLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

std::string DefaultOutDir(const std::string& name) {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  return "runs/" + name + "-" + stamp;
}

// NAME-XXXXXXXX: the scenario's name (as far as a mission id allows) and 32 random bits.
std::string NewMissionId(const std::string& name) {
  std::string id;
  for (const char c : name.substr(0, 40))
    id.push_back(std::isalnum(static_cast<unsigned char>(c)) || c == '-' ? c : '_');
  std::random_device rd;
  char hex[16];
  std::snprintf(hex, sizeof hex, "%08x", static_cast<unsigned>(rd()));
  return (id.empty() ? "mission" : id) + "-" + hex;
}

std::string BinDir() { return fs::canonical("/proc/self/exe").parent_path().string(); }

// A plot tool: the installed copy beside this binary (PREFIX/bin/../share/vantage/tools), else
// the source tree's (a build tree's binary).
std::string ToolPath(const std::string& tool) {
  const fs::path installed =
      fs::path(BinDir()).parent_path() / "share" / "vantage" / "tools" / tool;
  if (fs::exists(installed)) return installed.string();
  return std::string(VANTAGE_SOURCE_DIR) + "/deploy/tools/" + tool;
}

// `formats` was checked by the command line (png, pdf, svg and commas only).
void MakePlots(const std::string& dir, const std::string& formats,
               const std::string& tool = "plot_run.py") {
  if (formats.empty()) return;
  const std::string script = ToolPath(tool);
  const std::string python = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
  std::ofstream(dir + "/logs/plots.log") << "vantage-launch: " << python << " " << script << "\n";
  if (!RunTool({python, script, dir, "--formats", formats}, dir + "/logs/plots.log")) {
    Say("plots failed (see {}/logs/plots.log); the run record is complete", dir);
  }
}

class Progress {
 public:
  explicit Progress(double duration_s, bool iterations = false)
      : duration_s_(duration_s), iterations_(iterations), tty_(isatty(STDOUT_FILENO)) {}
  void Show(const dds::MetricsData& m, bool force = false) {
    const auto now = Clock::now();
    const auto period = tty_ ? std::chrono::milliseconds(250) : std::chrono::milliseconds(5000);
    if (!force && now - last_ < period) return;
    last_ = now;
    if (iterations_) {
      std::printf("%siteration %5lld / %.0f   J = %10.3f   coverage %6.2f %%   %d agents%s",
                  tty_ ? "\r" : "", static_cast<long long>(m.tick), duration_s_, m.j,
                  100.0 * m.j_ratio, m.live_agents, tty_ ? "   " : "\n");
    } else {
      std::printf("%st = %7.2f / %.2f s   J/J0 = %.3e   %6.0f ticks/s   %d agents%s",
                  tty_ ? "\r" : "", m.t_s, duration_s_, m.j_ratio, m.ticks_per_second,
                  m.live_agents, tty_ ? "   " : "\n");
    }
    std::fflush(stdout);
    shown_ = true;
  }
  void End() {
    if (tty_ && shown_) std::printf("\n");
    std::fflush(stdout);
  }

 private:
  double duration_s_;
  bool iterations_;
  bool tty_;
  bool shown_ = false;
  Clock::time_point last_{};
};

int RunCao(const config::Scenario& s, const std::string& dir, const std::string& plots) {
  const bool tty = isatty(STDOUT_FILENO);
  auto last = Clock::now() - std::chrono::seconds(10);
  mission::CaoRunResult r;
  try {
    r = mission::RunCaoInProcess(s, dir, [&](int k, double J, double coverage) {
      if (process::StopRequested()) return false;  // SIGINT/SIGTERM: stop here
      const auto now = Clock::now();
      if (k != s.cao.iterations &&
          now - last < (tty ? std::chrono::milliseconds(250) : std::chrono::seconds(5)))
        return true;
      last = now;
      std::printf("%siteration %5d / %d   J = %10.3f   coverage %6.2f %%%s", tty ? "\r" : "", k,
                  s.cao.iterations, J, coverage, tty ? "   " : "\n");
      std::fflush(stdout);
      return true;
    });
  } catch (const std::invalid_argument& e) {
    Say("{}", e.what());
    return process::kExitBadInput;
  }
  if (r.stopped) {
    if (tty) std::printf("\n");
    Say("interrupted at the user's request; the run record so far is in {}", dir);
    return process::kExitStopped;
  }
  if (tty) std::printf("\n");
  MakePlots(dir, plots, "plot_cao.py");
  std::printf(
      "mission complete (in process): coverage %.2f %% -> %.2f %% (ceiling %.2f %%), %d constraint "
      "violations, %.2f s wall; run record: %s\n",
      r.initial_coverage_percent, r.final_coverage_percent, r.ceiling_percent,
      r.constraint_violations, r.wall_time_s, dir.c_str());
  return r.constraint_violations == 0 ? process::kExitOk : process::kExitFailure;
}

int RunInProcess(const config::Scenario& s, const std::string& dir, const std::string& plots) {
  Progress progress(s.ticks() * s.dt_s());
  dds::MetricsData m;
  const auto start = Clock::now();
  const mission::InProcessResult result =
      mission::RunAngleAwareInProcess(s, dir, [&](std::int64_t k, double t, double ratio) {
        if (process::StopRequested()) return false;  // SIGINT/SIGTERM: stop here
        m.tick = k;
        m.t_s = t;
        m.j_ratio = ratio;
        m.live_agents = s.drone_count();
        const double wall = std::chrono::duration<double>(Clock::now() - start).count();
        m.ticks_per_second = wall > 0 ? k / wall : 0.0;
        progress.Show(m, k == s.ticks());
        return true;
      });
  progress.End();
  if (result.stopped) {
    Say("interrupted at the user's request; the run record so far is in {}", dir);
    return process::kExitStopped;
  }
  MakePlots(dir, plots);
  std::printf(
      "mission complete (in process): J/J0 = %.4g after %.2f s simulated, %.2f s wall; run record: "
      "%s\n",
      result.final_j_ratio, result.ticks * s.dt_s(), result.wall_time_s, dir.c_str());
  return process::kExitOk;
}

}  // namespace

config::FaultSpec ParseAgentFault(const std::string& option, const std::string& text,
                                  config::FaultSpec::Action action) {
  const auto at = text.find('@');
  config::FaultSpec f;
  f.action = action;
  f.process = "agent";
  try {
    if (at == std::string::npos) throw std::invalid_argument(text);
    std::size_t used = 0;
    f.drone = std::stoi(text.substr(0, at), &used);
    if (used != at) throw std::invalid_argument(text);
    const std::string t = text.substr(at + 1);
    f.at_s = std::stod(t, &used);
    if (used != t.size()) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    throw std::invalid_argument(option + " " + text +
                                ": expected N@T, e.g. 2@30 (agent 2 at 30 s)");
  }
  if (f.drone < 1 || !(f.at_s >= 0.0) || !std::isfinite(f.at_s)) {
    throw std::invalid_argument(option + " " + text + ": N >= 1 and T >= 0, finite");
  }
  return f;
}

config::FaultSpec ParseProcessKill(const std::string& option, const std::string& process,
                                   const std::string& text) {
  config::FaultSpec f;
  f.process = process;
  std::size_t used = 0;
  try {
    f.at_s = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !(f.at_s >= 0.0) || !std::isfinite(f.at_s)) {
    throw std::invalid_argument(option + " " + text + ": expected T, seconds of mission time >= 0");
  }
  return f;
}

namespace {

// The scenario's terrain file, read and checked against the starts, with a line saying what was
// read (the launcher's, before anything starts).
core::HeightMap CheckedTerrainFile(const config::Scenario& s) {
  terrain_io::TerrainFile f = mission::CaoTerrainFile(s);
  mission::CheckStarts(s, f.map);
  const core::Grid2D& g = f.map.grid();
  const auto [lo, hi] = std::minmax_element(f.map.heights().begin(), f.map.heights().end());
  using record::Exact;
  auto Metres = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3f", v);
    return std::string(b);
  };
  Say("{}", "terrain " + s.cao.terrain_file + " (" + f.format + "): " + std::to_string(g.nx()) +
                " x " + std::to_string(g.ny()) + " cells of " + Exact(g.cell_x()) + " m over x [" +
                Exact(g.x().lo) + ", " + Exact(g.x().hi) + "], y [" + Exact(g.y().lo) + ", " +
                Exact(g.y().hi) + "] m, heights " + Metres(*lo) + " to " + Metres(*hi) + " m" +
                (f.nodata_filled ? ", " + std::to_string(f.nodata_filled) + " NODATA cells filled"
                                 : std::string()) +
                (f.notes.empty() ? std::string() : " (" + f.notes + ")"));
  return std::move(f.map);
}

}  // namespace

int Launch(const LaunchOptions& options) {
  config::Scenario s;
  try {
    // The effective scenario names the domain actually used.
    std::vector<std::string> overrides = options.overrides;
    if (options.domain_id >= 0)
      overrides.push_back("dds.domain=" + std::to_string(options.domain_id));
    s = config::LoadScenarioFile(options.scenario_path, overrides);
    if (s.mission == config::Mission::kCao) {
      // Loaded once, before any process starts: a bad terrain file is bad input, not a run that
      // fails after its processes came up; and a key set far from what the terrain suggests
      // is said now.
      const core::HeightMap truth =
          s.cao.terrain_file.empty() ? mission::CaoTerrain(s) : CheckedTerrainFile(s);
      for (const std::string& w : mission::DeriveCao(s, truth).warnings) Say("warning: {}", w);
    }
  } catch (const std::invalid_argument& e) {  // ScenarioError, or the terrain file's reason
    Say("{}", e.what());
    return process::kExitBadInput;
  }
  const std::string dir = options.out_dir.empty() ? DefaultOutDir(s.name) : options.out_dir;
  std::string locked_by;
  const std::optional<RunDirLock> lock = RunDirLock::Take(dir, &locked_by);
  if (!lock) {
    Say("{}", locked_by);
    return process::kExitBadInput;
  }
  std::error_code ec;
  // An --out of an earlier run: what vantage wrote there goes first, so no file of that run
  // (a psi snapshot, an agent's log, a plot) is left beside this one's.
  if (const int removed = ClearEarlierRun(dir); removed > 0) {
    Say("{} held an earlier run: removed its {} files first", dir, std::to_string(removed));
  } else if (removed < 0) {
    Say("cannot clear the earlier run in {}", dir);
    return process::kExitBadInput;
  }
  fs::create_directories(dir + "/logs", ec);
  if (ec) {
    Say("cannot create the run directory {}: {}", dir, ec.message());
    return process::kExitBadInput;
  }
  const std::string effective = dir + "/scenario.yaml";
  try {
    io::WriteFileAtomic(
        effective,
        config::DescribeScenario(s, "effective scenario of this run: " + options.scenario_path +
                                        " with its overrides, on the domain it used"));
  } catch (const std::runtime_error& e) {
    Say("{}", e.what());
    return process::kExitFailure;
  }
  const bool cao = s.mission == config::Mission::kCao;
  const int drones = cao ? static_cast<int>(s.cao.starts.size()) : s.drone_count();
  std::vector<config::FaultSpec> faults = s.faults;
  for (const config::FaultSpec& f : options.faults) {
    if (f.process == "agent" && f.drone > drones) {
      Say("fault injection: {}: the mission has drones 1..{}", f.target(), std::to_string(drones));
      return process::kExitBadInput;
    }
    faults.push_back(f);
  }
  std::stable_sort(
      faults.begin(), faults.end(),
      [](const config::FaultSpec& a, const config::FaultSpec& b) { return a.at_s < b.at_s; });
  if (options.in_process && !options.faults.empty()) {
    Say("fault injection needs separate processes: drop --in-process");
    return process::kExitBadInput;
  }
  if (options.in_process && !faults.empty())
    Say("the scenario's faults are not injected in an --in-process run");
  const bool real_time = s.time_mode == config::TimeMode::kRealTime;
  if (real_time && options.in_process) {
    Say("--in-process is the lockstep reference run: drop --in-process (or --real-time / "
        "time.mode: real_time)");
    return process::kExitBadInput;
  }
  if (cao && options.in_process) return RunCao(s, dir, options.plots);
  if (options.in_process) return RunInProcess(s, dir, options.plots);

  const int domain = options.domain_id >= 0 ? options.domain_id : s.domain_id;
  dds::TransportOptions transport = options.transport;
  if (!options.mission_id_given) transport.mission_id = NewMissionId(s.name);
  const std::string bin = BinDir();
  for (const char* exe : {"vantage-coordinator", "vantage-simulator", "vantage-agent"}) {
    if (access((bin + "/" + exe).c_str(), X_OK) != 0) {
      Say("cannot find {} next to vantage-launch in {}", exe, bin);
      return process::kExitFailure;
    }
  }
  // --hosts: where each process runs (simulated hosts, deploy/netns/hosts.sh): the simulator on
  // the first, the coordinator on the second, agent i on host (i + 1) mod H + 1, each bound to
  // its host's address. Without it, everything runs here with the launcher's interfaces.
  std::string ip_tool;
  if (!options.hosts.empty()) {
    for (const char* c : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
      if (access(c, X_OK) == 0) {
        ip_tool = c;
        break;
      }
    }
    if (ip_tool.empty()) {
      Say("--hosts needs the ip tool (apt-get install iproute2)");
      return process::kExitFailure;
    }
  }
  auto host_of = [&](const std::string& role) -> const LaunchOptions::Host* {
    const int h = static_cast<int>(options.hosts.size());
    if (h == 0) return nullptr;
    if (role == "simulator") return &options.hosts[0];
    if (role == "coordinator") return &options.hosts[std::min(1, h - 1)];
    const int i = std::stoi(role.substr(6));
    return &options.hosts[static_cast<std::size_t>((i + 1) % h)];
  };
  std::vector<std::string> net;
  if (options.hosts.empty()) {
    for (const auto& ip : transport.interfaces) net.insert(net.end(), {"--dds-interface", ip});
  }
  for (const auto& ip : transport.peers) net.insert(net.end(), {"--dds-peer", ip});
  if (transport.shared_memory) net.emplace_back("--dds-shm");
  if (transport.ros2_names) net.emplace_back("--ros2-names");
  if (!transport.dds_profiles.empty()) {  // every process of the mission reads the same profiles
    net.insert(net.end(), {"--dds-profiles", fs::absolute(transport.dds_profiles).string()});
  }
  if (transport.lease_s != dds::TransportOptions{}.lease_s) {
    char lease[32];
    std::snprintf(lease, sizeof lease, "%.17g", transport.lease_s);
    net.insert(net.end(), {"--lease", lease});
  }
  net.insert(net.end(), {"--mission-id", transport.mission_id});
  // --secure: each process gets its own bundle of the PKI (its key and no other) when the PKI
  // has them (deploy/pki/make_pki.sh makes them), else the whole directory.
  // A role's name in files: its identity in the PKI and its log ("agent N" -> "agent_N").
  auto identity_of = [](const std::string& role) {
    return role.rfind("agent ", 0) == 0 ? "agent_" + role.substr(6) : role;
  };
  auto secure_dir = [&](const std::string& identity) {
    const std::string bundle = transport.pki_dir + "/bundles/" + identity;
    return fs::is_directory(bundle) ? bundle : transport.pki_dir;
  };
  const std::string dom = std::to_string(domain);
  const std::string timeout = std::to_string(s.startup_timeout_s);
  // Every identity the mission needs is in the PKI, checked before anything starts (a missing
  // one would otherwise stop the mission only once that process starts).
  if (!transport.pki_dir.empty()) {
    std::vector<std::string> identities = {"launcher", "coordinator", "simulator"};
    if (options.view_port >= 0) identities.push_back("viewer");
    for (int i = 1; i <= drones; ++i)
      identities.push_back(identity_of("agent " + std::to_string(i)));
    for (const std::string& id : identities) {
      if (const std::string why = dds::MissingSecurityFile(secure_dir(id), id); !why.empty()) {
        Say("{}: not starting the mission", why);
        return process::kExitBadInput;
      }
    }
  }

  // Monitor first, so no early metrics are missed.
  dds::TransportOptions own = transport;
  if (!own.pki_dir.empty()) own.pki_dir = secure_dir("launcher");
  dds::Participant participant(domain, "vantage-launch", own);
  dds::Notifier notifier;
  dds::Reader<msg::MetricsPubSubType> metrics_reader(participant, dds::topic::kMetrics,
                                                     dds::qos::Metrics(), &notifier);
  // The simulator's clock, for fault times to the tick (metrics come every 100 ms).
  dds::Reader<msg::ClockPubSubType> clock_reader(participant, dds::topic::kClock, dds::qos::Clock(),
                                                 &notifier);
  // Metrics speak for the coordinator and the clock for the simulator: a peer that is not ours
  // can neither fire a fault injection nor end the mission (liveness.hpp, RolePin).
  dds::RolePin coordinator_pin(participant, "coordinator");
  dds::RolePin simulator_pin(participant, "simulator");
  metrics_reader.PinTo(&coordinator_pin);
  clock_reader.PinTo(&simulator_pin);
  std::uint64_t refused_samples = 0;
  std::vector<Child> children;
  std::map<std::string, int> starts;  // role → times started (for log names)
  // role: "coordinator", "simulator" or "agent N"; resume: restart from the checkpoint.
  auto spawn = [&](const std::string& role, bool resume) {
    std::vector<std::string> a;
    const LaunchOptions::Host* host = host_of(role);
    if (host != nullptr) a = {ip_tool, "netns", "exec", host->netns};
    std::string log = identity_of(role);
    if (const int before = starts[role]++; before > 0) log += ".restart" + std::to_string(before);
    std::vector<std::string> cmd;
    if (role == "coordinator") {
      cmd = {bin + "/vantage-coordinator", "--scenario", effective, "--out", dir, "--domain", dom};
    } else if (role == "simulator") {
      cmd = {bin + "/vantage-simulator",
             "--domain",
             dom,
             "--mission-timeout",
             timeout,
             "--state-dir",
             dir + "/state"};
    } else {
      cmd = {bin + "/vantage-agent", "--id", role.substr(6), "--domain", dom,
             "--mission-timeout",    timeout};
    }
    a.insert(a.end(), cmd.begin(), cmd.end());
    if (resume) a.push_back("--resume");
    a.insert(a.end(), net.begin(), net.end());
    if (!transport.pki_dir.empty()) {
      a.insert(a.end(), {"--secure", secure_dir(identity_of(role))});
    }
    if (host != nullptr) a.insert(a.end(), {"--dds-interface", host->ip});
    const std::string log_path = dir + "/logs/" + log + ".log";
    a.insert(a.end(), {"--results", ResultsFile(log_path)});
    children.push_back(Spawn(role, a, log_path));
    if (host != nullptr) children.back().host = host->netns;
    return children.back().pid;
  };
  try {
    spawn("coordinator", false);
    spawn("simulator", false);
    for (int i = 1; i <= drones; ++i) {
      // With DDS Security every pair of participants runs a PKI-DH handshake; 35 processes
      // starting at once on 2 cores made Fast DDS 2.9 give up on some pairs (an agent never
      // matched). Started 150 ms apart, they all authenticate.
      if (!transport.pki_dir.empty() && i > 1)
        std::this_thread::sleep_for(std::chrono::milliseconds(150));
      spawn("agent " + std::to_string(i), false);
    }
  } catch (const std::exception& e) {
    Say("{}", e.what());
    StopAll(children, std::chrono::milliseconds(2000));
    return process::kExitFailure;
  }
  std::printf(
      "vantage-launch: mission '%s' (id %s) on DDS domain %d: coordinator, simulator and %d agents "
      "started; "
      "run directory %s\n",
      s.name.c_str(), transport.mission_id.c_str(), domain,
      cao ? static_cast<int>(s.cao.starts.size()) : s.drone_count(), dir.c_str());
  std::fflush(stdout);
  // The viewer (--view) is an onlooker: its exit is not the mission's business, and it stops
  // with the launcher, whichever way the launch ends.
  struct Onlookers {
    std::vector<Child> children;
    ~Onlookers() { StopAll(children, std::chrono::milliseconds(1000)); }
  } onlookers;
  if (options.view_port >= 0) {
    std::vector<std::string> a = {
        bin + "/vantage-view", "--domain", dom, "--port", std::to_string(options.view_port),
        "--run-dir",           dir};
    a.insert(a.end(), net.begin(), net.end());  // the transport, the lease and the mission id
    if (!transport.pki_dir.empty()) a.insert(a.end(), {"--secure", secure_dir("viewer")});
    const std::string log = dir + "/logs/viewer.log";
    try {
      onlookers.children.push_back(Spawn("viewer", a, log));
      // Niced: on a machine the mission keeps busy, the viewer takes what the mission leaves.
      setpriority(PRIO_PROCESS, static_cast<id_t>(onlookers.children.back().pid), 10);
    } catch (const std::exception& e) {
      Say("{}; the mission goes on without a viewer", e.what());
    }
    // Its first line names the URL (the port may have been chosen by the system). Niced on a
    // machine the mission and its builds keep busy, the viewer may take seconds to say it: 10 s.
    std::string url;
    for (int i = 0; i < 500 && url.empty() && !onlookers.children.empty(); ++i) {
      std::ifstream in(log);
      for (std::string line; std::getline(in, line);) {
        if (const auto at = line.find("http://"); at != std::string::npos) url = line.substr(at);
      }
      Reap(onlookers.children);
      if (!onlookers.children[0].running) break;
      if (url.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!url.empty()) {
      std::printf(
          "vantage-launch: watch it live at %s (the viewer stops with the mission; replay: "
          "vantage-view %s)\n",
          url.c_str(), dir.c_str());
    } else {
      Say("the viewer did not start (see {}); the mission goes on without it", log);
    }
    std::fflush(stdout);
  }

  Progress progress(cao ? s.cao.iterations : s.ticks() * s.dt_s(), cao);
  std::size_t next_fault = 0;
  nlohmann::json injected_log = nlohmann::json::array();
  // How long the lockstep stood still after each injection: the longest gap between two clock
  // ticks from the injection until the next one (or the end).
  std::optional<std::size_t> watched;
  Clock::time_point last_advance = Clock::now();
  double longest_pause_s = 0.0;
  auto close_watch = [&]() {
    if (watched) injected_log[*watched]["lockstep_paused_s"] = longest_pause_s;
    watched.reset();
  };
  std::int64_t clock_tick = 0;
  double clock_t = 0.0;
  auto newest = [&](const std::string& role) -> Child* {
    for (auto it = children.rbegin(); it != children.rend(); ++it)
      if (it->role == role) return &*it;
    return nullptr;
  };
  dds::MetricsData latest;
  std::int64_t last_tick = -1;
  bool started_ticking = false;
  bool sim_done = false;  // the simulator's clock said the mission is over
  const auto started = Clock::now();
  auto last_change = started;
  const auto startup = std::chrono::duration<double>(s.startup_timeout_s + 10.0);
  const auto stall = std::chrono::duration<double>(s.stall_timeout_s + 5.0);
  int code = process::kExitOk;
  std::string failure;
  bool complete = false;
  while (true) {
    bool heard = false;
    auto refused = [&](const std::string& why) {
      if (why.rfind("from participant", 0) == 0 && refused_samples++ == 0)
        Say("refused a sample {}", why);
    };
    dds::DrainGated(
        metrics_reader,
        [](const msg::Metrics& m, std::string* why) { return dds::FromMsg(m, why); }, refused,
        [&](const dds::MetricsData& m, const auto&) {
          latest = m;
          heard = true;
        });
    dds::DrainGated(
        clock_reader, [](const msg::Clock& m, std::string* why) { return dds::FromMsg(m, why); },
        refused,
        [&](const dds::ClockData& c, const auto&) {
          sim_done = sim_done || c.state == dds::RunState::kDone;
          if (cao || c.tick <= clock_tick) return;
          clock_tick = c.tick;
          clock_t = c.t_s;
          const auto now = Clock::now();
          longest_pause_s =
              std::max(longest_pause_s, std::chrono::duration<double>(now - last_advance).count());
          last_advance = now;
        });
    if (heard && latest.tick != last_tick) {
      last_tick = latest.tick;
      last_change = Clock::now();
      progress.Show(latest);
    }
    const double now_t =
        std::max(latest.t_s, cao ? 0.0 : clock_t);  // cao: CAO iterations, from metrics
    auto when = [&](double t) {
      char b[64];
      std::snprintf(b, sizeof b, cao ? "iteration %.0f" : "t = %.2f s", t);
      return std::string(b);
    };
    while (next_fault < faults.size() && now_t >= faults[next_fault].at_s) {  // fault injection
      const config::FaultSpec& f = faults[next_fault++];
      const bool kill = f.action == config::FaultSpec::Action::kKill;
      const std::string role = f.target();
      // The cao mission's clock counts iterations: its keys say so (at_s would hold no seconds).
      nlohmann::json entry = {{"action", kill ? "kill" : "restart"},
                              {"target", role},
                              {cao ? "at_iteration" : "at_s", now_t},
                              {"at_tick", clock_tick},
                              {cao ? "requested_at_iteration" : "requested_at_s", f.at_s},
                              {"wall_time_s", process::WallSeconds()}};
      Child* c = newest(role);
      std::fprintf(stderr, "\n");
      if (kill && (c == nullptr || !c->running)) {
        Say("fault injection: {} is not running at {}: nothing to kill", role, when(now_t));
        entry["result"] = "not running";
      } else if (kill) {
        Say("fault injection: SIGKILL {} at {}", role + " (pid " + std::to_string(c->pid) + ")",
            when(now_t));
        ::kill(c->pid, SIGKILL);
        int st = 0;
        struct rusage ru {};
        wait4(c->pid, &st, 0, &ru);
        c->running = false;
        c->status = st;
        c->max_rss_kb = ru.ru_maxrss;
        c->lost = true;
        entry["pid"] = c->pid;
        if (f.lose_records > 0) LoseLogTail(dir, role, f, &entry);
        if (f.process != "agent") {  // the supervisor brings it back at once, from its checkpoint
          const pid_t pid = spawn(role, true);
          children.back().injected = true;  // a restart at the very end may find the mission over
          Say("{} restarted (pid {}) with --resume", role, std::to_string(pid));
          entry["restarted_pid"] = pid;
        }
      } else if (c != nullptr && c->running) {
        Say("fault injection: {} is still running at {}: not starting a second one", role,
            when(now_t));
        entry["result"] = "already running";
      } else {
        const pid_t pid = spawn(role, false);
        children.back().injected = true;
        Say("fault injection: {} started again (pid {}): it rejoins from its drone's pose", role,
            std::to_string(pid));
        entry["pid"] = pid;
      }
      close_watch();
      injected_log.push_back(entry);
      if (kill && !cao) {  // the cao mission's clock is not published per tick
        watched = injected_log.size() - 1;
        last_advance = Clock::now();
        longest_pause_s = 0.0;
      }
    }
    Reap(children);
    const Child& coordinator = *newest("coordinator");
    if (!coordinator.running && ExitedOk(coordinator)) {
      complete = true;
      break;
    }
    bool died = false;
    for (Child& c : children) {
      if (!c.running && !ExitedOk(c) && !c.lost && LostAgent(c)) {
        // The team goes on without it: its drone hovers, the others drop it from the partition.
        c.lost = true;
        std::fprintf(stderr, "\n");
        Say("{} at t = {} s; the mission goes on without it",
            Describe(c) + (GaveUp(c) ? " (it heard nothing for its stall limit: cut off)" : ""),
            std::to_string(latest.t_s));
        continue;
      }
      if (!c.running && !ExitedOk(c) && !c.lost && c.role == "simulator" && StoppedFromOutside(c) &&
          sim_done) {
        // Its clock said the mission is over: the coordinator finishes the record without it.
        c.lost = true;
        std::fprintf(stderr, "\n");
        Say("{} after its clock said the mission is over; the coordinator finishes the record",
            Describe(c));
        continue;
      }
      if (!c.running && !ExitedOk(c) && !c.lost) {
        const std::string said = LastError(c);
        failure = Describe(c) + " at t = " + std::to_string(latest.t_s) + " s" +
                  (WIFSIGNALED(c.status) ? ": it crashed" : "") +
                  (said.empty() ? "" : ": " + said) + " (log: " + dir + "/logs/" + LogName(c) + ")";
        code = WIFEXITED(c.status) && WEXITSTATUS(c.status) == process::kExitBadInput
                   ? process::kExitBadInput
                   : process::kExitFailure;
        died = true;
        break;
      }
    }
    if (died) break;
    if (process::StopRequested()) {
      failure = "interrupted";
      code = process::kExitStopped;
      break;
    }
    const auto now = Clock::now();
    // Once ticking, always: a restarted coordinator says "waiting" until its first pose.
    started_ticking = started_ticking || latest.state == dds::RunState::kRunning || last_tick > 0;
    if (!started_ticking && now - started > startup) {
      failure = "the mission did not start within " + std::to_string(s.startup_timeout_s + 10.0) +
                " s (see " + dir + "/logs/)";
      code = process::kExitTimeout;
      break;
    }
    if (started_ticking && now - last_change > stall) {
      const Child* sim = newest("simulator");
      failure = sim != nullptr && !sim->running && ExitedOk(*sim)
                    ? "the simulator ended the mission while the coordinator was away (it was "
                      "restarted and has "
                      "heard nothing since): the run record stops at " +
                          when(latest.t_s) + " (see " + dir + "/logs/)"
                    : "no progress for " + std::to_string(s.stall_timeout_s + 5.0) +
                          " s at t = " + std::to_string(latest.t_s) + " s: the mission hung (see " +
                          dir + "/logs/)";
      code = process::kExitTimeout;
      break;
    }
    notifier.WaitFor(std::chrono::milliseconds(50));
  }

  if (!complete) {
    progress.End();
    Say("{}; stopping the mission", failure);
    StopAll(children, std::chrono::milliseconds(3000));
    WriteProcesses(dir, children);
    for (const Child& c : children)
      if (!ExitedOk(c)) Say("  {}", Describe(c));
    return code;
  }
  // The coordinator has written the summary; the others finish on their own within seconds.
  const auto end_seen = Clock::now();
  const auto grace_end = end_seen + std::chrono::seconds(10);
  auto only_injected = [&] {
    return std::none_of(children.begin(), children.end(),
                        [](const Child& c) { return c.running && !c.injected; });
  };
  while (AnyRunning(children) && Clock::now() < grace_end &&
         !(only_injected() && Clock::now() - end_seen > std::chrono::seconds(3))) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    Reap(children);
  }
  if (AnyRunning(children)) {
    // An agent restarted so late that the mission ended before it could rejoin waits for a
    // mission no one publishes any more: that is the injection's outcome, not a failure.
    for (Child& c : children) {
      if (!c.running || !c.injected) continue;
      c.lost = true;
      for (auto& e : injected_log) {
        if (e.value("pid", -1) == c.pid) e["result"] = "the mission ended before it rejoined";
        if (e.value("restarted_pid", -1) == c.pid)
          e["result"] = "the mission ended before it resumed";
      }
      Say("{} (pid {}), restarted by fault injection, had not rejoined when the mission ended: "
          "stopping it",
          c.role, std::to_string(c.pid));
    }
    if (!only_injected())
      Say("some processes did not finish 10 s after the mission ended; stopping them");
    for (Child& c : children) {
      if (!c.running || c.lost) continue;
      c.stopped_after_end = true;
      // An agent cut off or paused at the end is what the fault left; the record stands. It is
      // killed at once (a paused one heeds no SIGTERM, and its stack would say nothing).
      if (IsAgent(c)) {
        Say("{} (pid {}) had not finished: it was cut off or paused; the mission's result stands",
            c.role, std::to_string(c.pid));
        ::kill(c.pid, SIGKILL);
      }
    }
    StopAll(children, std::chrono::milliseconds(2000));
  }
  WriteProcesses(dir, children);
  nlohmann::json summary;
  try {
    std::ifstream in(dir + "/summary.json");
    summary = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    progress.End();
    Say("the coordinator ended without a readable summary.json: {}", e.what());
    return process::kExitFailure;
  }
  close_watch();
  if (!injected_log.empty()) {  // the faults we injected, beside what the mission detected
    // Link each injection to what the mission saw after it (the coordinator's `faults`).
    const nlohmann::json seen = summary.value("faults", nlohmann::json::array());
    auto first_after = [&](const nlohmann::json& e, const std::string& kind,
                           int drone) -> const nlohmann::json* {
      for (const auto& f : seen) {
        if (f.value("kind", "") == kind && f.value("drone", 0) == drone &&
            f.value("wall_time_s", 0.0) >= e["wall_time_s"].get<double>()) {
          return &f;
        }
      }
      return nullptr;
    };
    for (auto& e : injected_log) {
      if (e.contains("result")) continue;  // nothing was done, or it came to nothing
      const std::string target = e["target"];
      const int drone = target.rfind("agent ", 0) == 0 ? std::stoi(target.substr(6)) : 0;
      const std::string kind = e["action"] == "restart" ? "agent_rejoined"
                               : drone > 0              ? "agent_lost"
                                                        : target + "_restored";
      if (target ==
          "simulator") {  // the simulator tells no one it is back: the clock ticking again says so
        // (the cao mission publishes no per-tick clock: there, completing the mission says so)
        e["mission_saw"] = e.contains("lockstep_paused_s") || cao ? "simulator_resumed" : "nothing";
        continue;
      }
      if (const nlohmann::json* f = first_after(e, kind, drone)) {
        e["mission_saw"] = kind;
        e["seen_after_s"] = f->value("wall_time_s", 0.0) - e["wall_time_s"].get<double>();
      } else {
        e["mission_saw"] = "nothing";
      }
    }
    summary["injected_faults"] = injected_log;
  }
  // Every process's results file (process::Report, written at its end: a process killed or
  // restarted too late to end well has none): dropped_samples is the sum of their counts, and in
  // real time their figures.
  std::map<std::string, nlohmann::json> results;  // "agent_2", "coordinator.restart1"
  for (const Child& c : children) {
    const std::string name = LogName(c).substr(0, LogName(c).size() - 4);
    const std::string path = ResultsFile(c.log);
    if (!fs::exists(path)) continue;
    try {
      std::ifstream in(path);
      const nlohmann::json r = nlohmann::json::parse(in);
      if (r.is_object()) results[name] = r;
    } catch (const std::exception& e) {
      Say("{}: {}; its counts are left out", path, e.what());
    }
  }
  {
    nlohmann::json samples = nlohmann::json::object();
    std::uint64_t dropped = 0;
    for (const auto& [name, r] : results) {
      const nlohmann::json counts = r.value("counts", nlohmann::json());
      if (!counts.is_object()) continue;
      samples[name] = counts;
      dropped += counts.value("dropped", std::uint64_t{0});
    }
    if (!samples.empty()) {
      summary["samples"] = samples;
      summary["dropped_samples"] = dropped;
    }
  }
  // Real time: every process's figures, and the headline ones at the top: the worst agent's
  // p99s, the simulator's time-outs, and every process's deadline misses.
  if (s.time_mode == config::TimeMode::kRealTime) {
    nlohmann::json figures = nlohmann::json::object();
    double period_p99 = 0.0, age_p99 = 0.0, patch_age_p99 = 0.0;
    std::int64_t misses = 0, blocked = 0;
    for (const auto& [name, r] : results) {
      const nlohmann::json f = r.value("real_time", nlohmann::json());
      if (!f.is_object()) continue;
      auto p99 = [&](const char* key) {
        const nlohmann::json& q = f.contains(key) ? f[key] : nlohmann::json();
        return q.is_object() && q.value("p99", nlohmann::json()).is_number()
                   ? q["p99"].get<double>()
                   : 0.0;
      };
      period_p99 = std::max(period_p99, p99("control_period_ms"));
      age_p99 = std::max(age_p99, p99("pose_age_ms"));
      patch_age_p99 = std::max(patch_age_p99, p99("patch_age_ms"));
      misses += f.value("deadline_misses", std::int64_t{0});
      blocked += f.value("flights_ended_blocked", std::int64_t{0});
      if (f.value("role", "") == "simulator") {
        summary["commands_timed_out"] = f.value("commands_timed_out", std::int64_t{0});
        summary["refused_steps"] = f.value("refused_steps", std::int64_t{0});
        if (f.contains("unsafe_steps"))
          summary["unsafe_steps"] = f["unsafe_steps"];  // the whole run's (its log)
        summary["min_separation_physics_m"] = f.value("min_separation_m", 0.0);
      }
      figures[name] = f;
    }
    summary["control_period_p99_ms"] = period_p99;
    summary["pose_age_p99_ms"] = age_p99;
    if (cao) {
      summary["flights_ended_blocked"] = blocked;  // the cao mission has no patches
    } else {
      summary["patch_age_p99_ms"] = patch_age_p99;
    }
    summary["deadline_misses"] = misses;
    summary["real_time"] = figures;
  }
  io::WriteFileAtomic(dir + "/summary.json", summary.dump(2) + "\n");
  if (cao) {
    progress.End();
    for (const Child& c : children) {
      if (!ExitedOk(c) && !EndedWell(c, sim_done)) {
        Say("{} after the mission ended", Describe(c));
        code = process::kExitFailure;
      }
    }
    MakePlots(dir, options.plots, "plot_cao.py");
    const int violations = summary.value("constraint_violations", -1);
    if (s.time_mode == config::TimeMode::kRealTime) {
      std::printf(
          "mission complete in real time at rate %g: coverage %.2f %% -> %.2f %% (ceiling %.2f "
          "%%), %d "
          "constraint violations, %lld steps refused, %lld commands timed out, %lld flights ended "
          "blocked, "
          "%.1f ms per iteration; run record: %s\n",
          s.real_time.rate, summary.value("initial_coverage_percent", 0.0),
          summary.value("final_coverage_percent", 0.0), summary.value("ceiling_percent", 0.0),
          violations, static_cast<long long>(summary.value("refused_steps", std::int64_t{0})),
          static_cast<long long>(summary.value("commands_timed_out", std::int64_t{0})),
          static_cast<long long>(summary.value("flights_ended_blocked", std::int64_t{0})),
          summary.value("iteration_ms", 0.0), dir.c_str());
      return violations == 0 ? code : process::kExitFailure;
    }
    std::printf(
        "mission complete: coverage %.2f %% -> %.2f %% (ceiling %.2f %%), %d constraint "
        "violations, "
        "%.1f ms per iteration; run record: %s\n",
        summary.value("initial_coverage_percent", 0.0),
        summary.value("final_coverage_percent", 0.0), summary.value("ceiling_percent", 0.0),
        violations, summary.value("iteration_ms", 0.0), dir.c_str());
    return violations == 0 ? code : process::kExitFailure;
  }
  latest.t_s = s.ticks() * s.dt_s();
  latest.j_ratio = summary.value("final_J_ratio", 0.0);
  latest.ticks_per_second = summary.value("ticks_per_second", 0.0);
  progress.Show(latest, true);
  progress.End();
  for (const Child& c : children) {
    if (!ExitedOk(c) && !EndedWell(c, sim_done)) {
      Say("{} after the mission ended", Describe(c));
      code = process::kExitFailure;
    }
  }
  if (!summary.value("completed", false)) {
    Say("the mission did not complete: {}", summary.value("stop_reason", std::string("unknown")));
    return process::kExitFailure;
  }
  MakePlots(dir, options.plots);
  if (s.time_mode == config::TimeMode::kRealTime) {
    std::printf(
        "mission complete in real time at rate %g: J/J0 = %.4g, min separation %.4f m (every "
        "physics step), "
        "%lld commands timed out, control period p99 %.1f ms, pose age p99 %.1f ms (%.2f s wall); "
        "run record: "
        "%s\n",
        s.real_time.rate, summary.value("final_J_ratio", 0.0),
        summary.value("min_separation_physics_m", 0.0),
        static_cast<long long>(summary.value("commands_timed_out", std::int64_t{0})),
        summary.value("control_period_p99_ms", 0.0), summary.value("pose_age_p99_ms", 0.0),
        summary.value("wall_time_s", 0.0), dir.c_str());
    return code;
  }
  std::printf(
      "mission complete: J/J0 = %.4g, min separation %.4f m, %.0f ticks/s (%.2f s wall); run "
      "record: %s\n",
      summary.value("final_J_ratio", 0.0), summary.value("min_separation_m", 0.0),
      summary.value("ticks_per_second", 0.0), summary.value("wall_time_s", 0.0), dir.c_str());
  return code;
}

}  // namespace vantage::launch
