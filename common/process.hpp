// Process plumbing shared by the executables: logging set-up and a SIGINT/SIGTERM stop flag.
#pragma once

#include <string>

namespace vantage::process {

/// spdlog to stderr with the process name in every line; levels from SPDLOG_LEVEL.
void SetupLogging(const std::string& name);

/// Installs SIGINT/SIGTERM handlers that set the stop flag (and SIGPIPE ignored).
void InstallStopHandler();
bool StopRequested();

/// Wall-clock time in seconds since the Unix epoch: comparable across processes on a host
/// (fault records: when a fault was injected, detected, recovered).
double WallSeconds();

/// Exit codes shared by every vantage process.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;  ///< bad scenario or command line
inline constexpr int kExitTimeout = 3;   ///< a peer never came, or the mission stalled
inline constexpr int kExitStopped = 4;   ///< stopped by a signal before the mission ended

}  // namespace vantage::process
