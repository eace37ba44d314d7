// The simulator's start-up barrier, in both time modes: every agent has the mission and has
// announced itself (a state that is not kStarting), or the start-up time-out ends the run; and
// the cao mission's watch over a team whose agents are all lost.
#pragma once

#include <spdlog/spdlog.h>

#include <chrono>
#include <optional>
#include <set>
#include <string>

#include "common/dds/mission_link.hpp"
#include "common/process.hpp"

namespace vantage::simulator {

/// Waits for agents 1..n; `saw(state, publication)` sees every valid state (to learn the
/// agents' writers). Returns kExitOk, or kExitStopped / kExitTimeout (the error logged, the
/// clock's abort left to the caller).
template <typename Saw>
int WaitForAgents(dds::Reader<msg::AgentStatePubSubType>& state_reader, dds::Notifier& notifier,
                  const dds::Limits& limits, dds::DropCounter& drops, const dds::LivenessTracker& alive, int n,
                  double startup_timeout_s, Saw&& saw) {
  using Clock = std::chrono::steady_clock;
  std::set<int> ready;
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(startup_timeout_s));
  auto next_note = Clock::now() + std::chrono::seconds(2);
  while (static_cast<int>(ready.size()) < n) {
    if (process::StopRequested()) return process::kExitStopped;
    dds::DrainAgentStates(state_reader, limits, drops, alive,
                          [&](const dds::AgentStateData& st, const auto& publication) {
                            saw(st, publication);
                            if (st.status != dds::AgentStatus::kStarting) ready.insert(st.drone_id);
                          });
    if (static_cast<int>(ready.size()) == n) break;
    state_reader.DrainLiveliness();  // start-up: nothing to lose yet
    const auto now = Clock::now();
    if (now > deadline) {
      std::string missing;
      for (int i = 1; i <= n; ++i)
        if (!ready.count(i)) missing.append(" ").append(std::to_string(i));
      spdlog::error("agents{} did not report ready within {} s", missing, startup_timeout_s);
      return process::kExitTimeout;
    }
    if (now > next_note) {
      spdlog::info("{} of {} agents ready", ready.size(), n);
      next_note = now + std::chrono::seconds(2);
    }
    notifier.WaitFor(std::chrono::milliseconds(50));
  }
  return process::kExitOk;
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
    spdlog::error("every agent was lost at {} (observation {}) and none came back: no robot can fly; stopping the "
                  "mission",
                  where, observation);
    return true;
  }

 private:
  double grace_s_;
  std::optional<std::chrono::steady_clock::time_point> since_;
};

}  // namespace vantage::simulator
