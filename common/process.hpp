// Process plumbing shared by the executables: logging set-up and a SIGINT/SIGTERM stop flag.
#pragma once

#include <nlohmann/json.hpp>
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

/// Installs SIGINT/SIGTERM handlers that set the stop flag (and SIGPIPE ignored). SIGABRT keeps
/// its default: an abort is a crash whenever it comes, also after the run record is complete, so
/// the launcher names it and the mission's exit status is a failure. (An abort after the results
/// were on disk used to exit 0; what it hid, Fast DDS 2.9 asserting in PDP while a peer leaves
/// cleanly, vantage's processes no longer cause: see LeaveWithoutGoodbye.)
void InstallStopHandler();
bool StopRequested();

/// Leaving the DDS domain without a goodbye. Fast DDS 2.9 can abort another process on the
/// domain when a participant leaves cleanly: the peer's removal of it races the lease timer of
/// the same proxy (`PDP.cpp:1140 check_remote_participant_liveliness: Assertion ... failed`;
/// Debian builds with assertions on). It aborted coordinators at the end of 32-drone runs and,
/// in the fault campaign, the coordinator of a second mission on the domain mid-run when the
/// first mission ended. A participant that is dropped by lease expiry instead is removed by
/// that very timer, on the timer's thread: no race. So vantage's processes, once enabled, keep
/// their DDS participants until they exit with ExitNow (no "participant removed" announcement;
/// peers drop them within the lease; their writers and readers are still deleted cleanly, so
/// matching ends at once). Participant's destructor asks LeavingWithoutGoodbye().
void LeaveWithoutGoodbye();
bool LeavingWithoutGoodbye();
/// Flushes the logs and stdio and ends the process with `code`, skipping static destructors
/// (Fast DDS's factory would delete the kept participants, announcing their removal).
[[noreturn]] void ExitNow(int code);

/// Builds the node and runs it; then ends the process with Run()'s exit code, leaving the domain
/// without a goodbye (see above).
template <typename Node, typename Options>
[[noreturn]] void RunNode(const Options& options) {
  LeaveWithoutGoodbye();
  int rc = kExitFailure;
  {
    Node node(options);
    rc = node.Run();
  }
  ExitNow(rc);
}

/// The process dies with its parent: SIGKILL when the parent (the launcher) exits, whichever
/// way it dies. Call in a child right after fork(); `parent` is the parent's pid before the
/// fork (if it is already gone, the child exits at once).
void DieWithParent(int parent);

/// Wall-clock time in seconds since the Unix epoch: comparable across processes on a host
/// (fault records: when a fault was injected, detected, recovered).
double WallSeconds();

/// The file this process writes its results to (--results FILE; vantage-launch passes
/// logs/NAME.results.json and reads it back for summary.json), instead of a log line that a
/// reader would have to scrape. Empty (the default): none is written.
void SetResultsFile(const std::string& path);
/// Sets `key` of the results (a JSON object) to `value` and writes the whole
/// object to the results file at once (atomically: a reader sees the previous or the new one);
/// nothing when no file is set. A write that fails is logged, not thrown: the results are a
/// report, the run's own record is elsewhere.
void Report(const std::string& key, nlohmann::json value);

}  // namespace vantage::process
