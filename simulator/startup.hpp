// The simulator's start-up barrier, in both time modes: the agents that have the mission and
// have announced themselves (a state that is not kStarting), by common/boot_barrier.hpp's rule; and
// the cao mission's watch over a team whose agents are all lost.
#pragma once

#include <spdlog/spdlog.h>

#include <chrono>
#include <optional>
#include <set>
#include <string>

#include "common/boot_barrier.hpp"
#include "common/dds/mission_link.hpp"
#include "common/process.hpp"

namespace vantage::simulator {

/// What the start-up barrier ended with: kExitOk and the agents left behind (lost from tick 0,
/// common/boot_barrier.hpp), or kExitStopped / kExitTimeout (the error logged, the clock's
/// abort left to the caller).
struct StartUp {
  int code = process::kExitOk;
  std::set<int> missing;
};

/// Waits for agents 1..n by BootBarrier's rule; `saw(state, publication)` sees every valid
/// state (to learn the agents' writers). Liveliness is applied meanwhile, so an agent that
/// announced itself and died before the first tick is lost once its quiet has run out.
template <typename Saw>
StartUp WaitForAgents(dds::Reader<msg::AgentStatePubSubType>& state_reader, dds::Notifier& notifier,
                      const dds::Limits& limits, dds::DropCounter& drops,
                      dds::LivenessTracker& alive, int n, double startup_timeout_s,
                      double boot_wait_s, Saw&& saw) {
  using Clock = std::chrono::steady_clock;
  BootBarrier barrier(n, std::chrono::duration<double>(startup_timeout_s),
                      std::chrono::duration<double>(boot_wait_s), Clock::now());
  auto next_note = Clock::now() + std::chrono::seconds(2);
  while (true) {
    if (process::StopRequested()) return {process::kExitStopped, {}};
    dds::DrainAgentStates(state_reader, limits, drops, alive,
                          [&](const dds::AgentStateData& st, const auto& publication) {
                            saw(st, publication);
                            if (st.status != dds::AgentStatus::kStarting)
                              barrier.Ready(st.drone_id, Clock::now());
                          });
    alive.Apply(state_reader.DrainLiveliness());
    const auto now = Clock::now();
    switch (barrier.Decide(now)) {
      case BootBarrier::Decision::kEveryone:
        return {process::kExitOk, {}};
      case BootBarrier::Decision::kWithoutMissing:
        spdlog::warn(
            "agents{} not ready ({} of {} are, none more within run.boot_wait_s = {} s or by "
            "run.startup_timeout_s = {} s): starting without them; their drones hover at their "
            "starts "
            "until their agents join",
            barrier.missing_list(), barrier.ready().size(), n, boot_wait_s, startup_timeout_s);
        return {process::kExitOk, barrier.missing()};
      case BootBarrier::Decision::kTimedOut:
        spdlog::error("no agent reported ready within {} s (agents{} missing)", startup_timeout_s,
                      barrier.missing_list());
        return {process::kExitTimeout, {}};
      case BootBarrier::Decision::kWait:
        break;
    }
    if (now > next_note) {
      spdlog::info("{} of {} agents ready", barrier.ready().size(), n);
      next_note = now + std::chrono::seconds(2);
    }
    notifier.WaitFor(std::chrono::milliseconds(50));
  }
}

/// Every simulator's fresh start: the barrier (WaitForAgents, by run.startup_timeout_s and
/// run.boot_wait_s), `abort()` on its time-out (the clock says aborted), and the agents left
/// behind marked lost in `alive`, so that each comes back when it is heard. The caller takes
/// `missing` out of its lockstep set.
template <typename Saw, typename Abort>
StartUp StartTeam(dds::Reader<msg::AgentStatePubSubType>& state_reader, dds::Notifier& notifier,
                  const dds::Limits& limits, dds::DropCounter& drops, dds::LivenessTracker& alive,
                  int n, const config::Scenario& s, Saw&& saw, Abort&& abort) {
  StartUp up = WaitForAgents(state_reader, notifier, limits, drops, alive, n, s.startup_timeout_s,
                             s.boot_wait_s, saw);
  if (up.code == process::kExitTimeout) abort();
  if (up.code != process::kExitOk) return up;
  if (up.missing.empty()) {
    spdlog::info("all {} agents ready: the team starts", n);
  } else {
    alive.MarkUnseenLost();  // left behind: lost from the first tick
  }
  return up;
}

}  // namespace vantage::simulator

namespace vantage::simulator {

/// The cao mission with every agent lost and none done: no robot can fly. A restarted agent may
/// still come back; after half the stall time-out the mission fails, saying why (both time
/// modes' simulators: cao_simulator.cpp, realtime_cao_simulator.cpp).
class AllLostWatch {
 public:
  explicit AllLostWatch(double stall_timeout_s) : grace_s_(stall_timeout_s / 2) {}

  /// Called each round with whether every agent is lost now; true once they have been for the
  /// grace (the error logged), when the mission must stop. `where`: "tick 12", "step 4000".
  bool Expired(bool every_agent_lost, const std::string& where, std::int64_t observation) {
    using Clock = std::chrono::steady_clock;
    if (!every_agent_lost) {
      since_.reset();
      return false;
    }
    const auto now = Clock::now();
    if (!since_) {
      since_ = now;
      spdlog::warn("{}: every agent is lost: waiting {} s for one to come back", where, grace_s_);
    }
    if (now - *since_ <= std::chrono::duration<double>(grace_s_)) return false;
    spdlog::error(
        "every agent was lost at {} (observation {}) and none came back: no robot can fly; "
        "stopping the "
        "mission",
        where, observation);
    return true;
  }

 private:
  double grace_s_;
  std::optional<std::chrono::steady_clock::time_point> since_;
};

}  // namespace vantage::simulator
