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
#include <mutex>

#include "common/file_io.hpp"

namespace vantage::process {
namespace {
std::atomic<bool> g_stop{false};
std::atomic<bool> g_no_goodbye{false};
extern "C" void OnSignal(int) { g_stop.store(true); }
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

namespace {
std::mutex g_results_mu;
std::string g_results_file;
nlohmann::json g_results = nlohmann::json::object();
}  // namespace

void SetResultsFile(const std::string& path) {
  std::lock_guard<std::mutex> lock(g_results_mu);
  g_results_file = path;
}

void Report(const std::string& key, nlohmann::json value) {
  std::lock_guard<std::mutex> lock(g_results_mu);
  if (g_results_file.empty()) return;
  g_results[key] = std::move(value);
  try {
    io::WriteFileAtomic(g_results_file, g_results.dump() + "\n");
  } catch (const std::exception& e) {
    spdlog::warn("results not written: {}", e.what());
  }
}

}  // namespace vantage::process
