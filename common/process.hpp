// Process plumbing shared by the executables: logging set-up and a SIGINT/SIGTERM stop flag.
#pragma once

#include <string>

namespace vantage::process {

/// Exit codes shared by every vantage process.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;  ///< bad scenario or command line
inline constexpr int kExitTimeout = 3;   ///< a peer never came, or the mission stalled
inline constexpr int kExitStopped = 4;   ///< stopped by a signal before the mission ended

/// spdlog to stderr with the process name in every line; levels from SPDLOG_LEVEL.
void SetupLogging(const std::string& name);

/// Installs SIGINT/SIGTERM handlers that set the stop flag (and SIGPIPE ignored), and a SIGABRT
/// handler that lets an abort after MarkResultsSafe end the process with the code given there.
void InstallStopHandler();
bool StopRequested();

/// Says that this process's results are on disk (or, for a process without results, that the
/// mission it served has ended): an abort from here on is Fast DDS tearing down (Debian builds
/// it with assertions on, and 2.9 can assert in PDP while peers leave), not a lost result, so
/// the process exits with `exit_code` and says why on stderr instead of dying of SIGABRT.
void MarkResultsSafe(int exit_code = kExitOk);

/// Builds the node, runs it and, when the run succeeded, marks the results safe before the node
/// (and with it the DDS participant) is torn down. Returns Run()'s exit code.
template <typename Node, typename Options>
int RunNode(const Options& options) {
  Node node(options);
  const int rc = node.Run();
  if (rc == kExitOk) MarkResultsSafe(rc);
  return rc;
}

/// The process dies with its parent: SIGKILL when the parent (the launcher) exits, whichever
/// way it dies. Call in a child right after fork(); `parent` is the parent's pid before the
/// fork (if it is already gone, the child exits at once).
void DieWithParent(int parent);

/// Wall-clock time in seconds since the Unix epoch: comparable across processes on a host
/// (fault records: when a fault was injected, detected, recovered).
double WallSeconds();

}  // namespace vantage::process
