// The start-up barrier's rule, in both missions and both time modes: who the team starts with.
//
// A fresh start waits for every agent to announce itself (its first state). One drone that
// fails to boot (killed before the first tick, a host that never came up) must not ground the
// team, and a slow start of many agents on a busy host must not leave any behind. So the wait
// ends
//   - with everyone, as soon as the last agent is ready;
//   - without the missing ones, once `boot_wait` has passed since the last agent became ready
//     (agents still arriving keep the wait open: a start that scales with the team), or at the
//     start-up time-out, if at least one agent is ready;
//   - in failure, at the start-up time-out with no agent ready (no drone can fly).
// An agent left behind is lost from tick 0: its drone hovers at its start and is in nobody's
// partition, and it joins the lockstep (or the real-time team) when it comes, as a restarted
// agent does (docs/faults.md).
#pragma once

#include <chrono>
#include <set>
#include <string>

namespace vantage {

class BootBarrier {
 public:
  using Clock = std::chrono::steady_clock;
  enum class Decision { kWait, kEveryone, kWithoutMissing, kTimedOut };

  /// n agents (1..n); the time-out counts from `start`.
  BootBarrier(int n, std::chrono::duration<double> startup_timeout,
              std::chrono::duration<double> boot_wait, Clock::time_point start)
      : drones_(n),
        deadline_(start + std::chrono::duration_cast<Clock::duration>(startup_timeout)),
        boot_wait_(std::chrono::duration_cast<Clock::duration>(boot_wait)) {}

  /// Agent `id` announced itself at `now`; false for an id out of 1..n (ignored).
  bool Ready(int id, Clock::time_point now) {
    if (id < 1 || id > drones_) return false;
    if (ready_.insert(id).second) last_new_ = now;
    return true;
  }

  Decision Decide(Clock::time_point now) const {
    if (static_cast<int>(ready_.size()) == drones_) return Decision::kEveryone;
    if (!ready_.empty() && now - last_new_ > boot_wait_) return Decision::kWithoutMissing;
    if (now > deadline_) return ready_.empty() ? Decision::kTimedOut : Decision::kWithoutMissing;
    return Decision::kWait;
  }

  const std::set<int>& ready() const { return ready_; }
  /// The agents not ready, in order.
  std::set<int> missing() const {
    std::set<int> m;
    for (int i = 1; i <= drones_; ++i)
      if (!ready_.count(i)) m.insert(i);
    return m;
  }
  /// " 2 5": the missing agents, for a message.
  std::string missing_list() const {
    std::string s;
    for (int i : missing()) s.append(" ").append(std::to_string(i));
    return s;
  }

 private:
  int drones_;
  Clock::time_point deadline_;
  Clock::duration boot_wait_;
  Clock::time_point last_new_{};
  std::set<int> ready_;
};

}  // namespace vantage
