#include "common/process.hpp"

#include <spdlog/cfg/env.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>

namespace vantage::process {
namespace {
std::atomic<bool> g_stop{false};
std::atomic<int> g_safe_exit{-1};  // >= 0 once MarkResultsSafe was called
std::atomic<bool> g_no_goodbye{false};
extern "C" void OnSignal(int) { g_stop.store(true); }
extern "C" void OnAbort(int) {
  const int code = g_safe_exit.load();
  if (code >= 0) {
    static const char kMsg[] =
        "vantage: aborted while shutting down (inside Fast DDS), after the results were safe on "
        "disk: exiting normally\n";
    (void)!write(STDERR_FILENO, kMsg, sizeof kMsg - 1);
    _exit(code);
  }
  signal(SIGABRT, SIG_DFL);  // a real failure: die of SIGABRT as before
  raise(SIGABRT);
}
}  // namespace

void SetupLogging(const std::string& name) {
  auto logger = spdlog::stderr_logger_mt(name);
  logger->set_pattern("%H:%M:%S.%e [%n] %^%l%$ %v");
  spdlog::set_default_logger(logger);
  spdlog::cfg::load_env_levels();
  spdlog::flush_on(spdlog::level::info);
}

void InstallStopHandler() {
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
  struct sigaction ab {};
  ab.sa_handler = OnAbort;
  sigemptyset(&ab.sa_mask);
  sigaction(SIGABRT, &ab, nullptr);
}

void MarkResultsSafe(int exit_code) {
  spdlog::default_logger()->flush();
  g_safe_exit.store(exit_code);
}

void LeaveWithoutGoodbye() { g_no_goodbye.store(true); }
bool LeavingWithoutGoodbye() { return g_no_goodbye.load(); }

void ExitNow(int code) {
  if (auto logger = spdlog::default_logger()) logger->flush();
  std::fflush(nullptr);
  _exit(code);
}

void DieWithParent(int parent) {
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() != parent) _exit(kExitStopped);  // the parent died before prctl took effect
}

bool StopRequested() { return g_stop.load(); }

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace vantage::process
