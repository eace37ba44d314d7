// The loop every real-time role runs (DESIGN.md, Time: real time), written once, as
// lockstep_driver.hpp is for lockstep: nobody waits for another process. A turn:
//
//   take what arrived (Drain) → run what the role's own clock says is due by now (Fire: a
//   control firing, the physics steps and pose rounds caught up, a round of patches) → wait
//   for the next thing due, or for a sample (Wait, 20 ms at most).
//
// A signal to stop is checked at the top of every turn (Stopped). A role leaves by an exit code
// from Drain (the simulator's clock says the mission is over, a second process flies the drone,
// a watchdog) or when Fire says the mission has ended, with what Ended() returns.
//
// A role is a class with these members:
//   std::optional<int> Drain();            read every reader; an exit code leaves
//   Turn Fire(Clock::time_point now);      what is due by now; kEnded when the mission is over
//   void Wait(dds::Notifier& notifier);    until the next thing due or a sample
//   int Stopped();                         a signal asked to stop; the exit code
//   int Ended();                           after kEnded; the exit code
#pragma once

#include <optional>

#include "common/dds/participant.hpp"
#include "common/process.hpp"
#include "common/realtime.hpp"

namespace vantage::realtime {

enum class Turn {
  kGoingOn,  ///< the mission goes on
  kEnded,    ///< the mission is over
};

template <typename Role>
int Drive(Role& role, dds::Notifier& notifier) {
  while (true) {
    if (process::StopRequested()) return role.Stopped();
    if (const std::optional<int> code = role.Drain()) return *code;
    if (role.Fire(Clock::now()) == Turn::kEnded) return role.Ended();
    role.Wait(notifier);
  }
}

}  // namespace vantage::realtime
