// The loop every lockstep role runs (DESIGN.md, Time: lockstep), written once. A role is its
// tick and the small parts around it; the driver is when things happen:
//
//   take what arrived (Drain) → if the inputs of the role's next tick are complete, run the tick
//   (TryTick) and start again → else, if a repair is due (repair.hpp), say again what may have
//   been lost (Repair) → if nothing has moved on for the role's stall limit, stop (Stalled) →
//   wait for a sample, 20 ms at most.
//
// A signal to stop is checked at the top of every turn (Stopped). A role's tick that ends the
// mission returns kEnded, and the driver returns what Ended() returns (the role's last words:
// final samples said again until the peers have them, figures logged).
//
// A role is a class with these members:
//   void Drain();                                   read every reader, note liveness and faults
//                                                   (or std::optional<int>: an exit code leaves)
//   Turn TryTick();                                  kWaiting, kTicked or kEnded
//   void Repair(const RepairTimer& repair);          after RepairTimer::Due (count(), RenewDue())
//   std::chrono::duration<double> StallLimit() const how long without progress before Stalled
//   int Stalled(std::chrono::duration<double> idle)  logs, records; the exit code
//   int Stopped();                                   a signal asked to stop; the exit code
//   int Ended();                                     after kEnded; the exit code
// and optionally:
//   bool Lagging();   whether a peer may still wait for something of ours (without it: always).
//                     While it is false, a repair is not due and the timer starts afresh.
//   std::optional<int> Idle(std::chrono::duration<double> idle);
//                     a waiting turn, before the stall check (notes, the mission's end seen
//                     elsewhere); an exit code leaves.
#pragma once

#include <chrono>
#include <concepts>
#include <optional>

#include "common/dds/participant.hpp"
#include "common/process.hpp"
#include "common/repair.hpp"

namespace vantage::lockstep {

enum class Turn {
  kWaiting,  ///< the tick's inputs are not all here
  kTicked,   ///< the tick ran: progress
  kEnded,    ///< the tick ran and ended the mission
};

template <typename Role>
int Drive(Role& role, dds::Notifier& notifier, RepairTimer& repair) {
  using Clock = RepairTimer::Clock;
  auto last_progress = Clock::now();
  while (true) {
    if (process::StopRequested()) return role.Stopped();
    if constexpr (requires {
                    { role.Drain() } -> std::same_as<std::optional<int>>;
                  }) {
      if (const std::optional<int> code = role.Drain()) return *code;
    } else {
      role.Drain();
    }
    const Turn turn = role.TryTick();
    if (turn == Turn::kEnded) return role.Ended();
    const auto now = Clock::now();
    if (turn == Turn::kTicked) {
      last_progress = now;
      repair.Progress(now);
      continue;
    }
    bool lagging = true;
    if constexpr (requires { role.Lagging(); }) lagging = role.Lagging();
    if (!lagging) {
      repair.Progress(now);
    } else if (repair.Due(now)) {
      role.Repair(repair);
    }
    const std::chrono::duration<double> idle = now - last_progress;
    if constexpr (requires { role.Idle(idle); }) {
      if (const std::optional<int> code = role.Idle(idle)) return *code;
    }
    if (idle > role.StallLimit()) return role.Stalled(idle);
    notifier.WaitFor(std::chrono::milliseconds(20));
  }
}

}  // namespace vantage::lockstep
