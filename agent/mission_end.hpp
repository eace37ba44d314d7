// Both agents: leaving when the mission ended without this drone.
//
// An agent restarted after the mission's end, or out of the lockstep when it ended, waits for a
// pose that will never come. The simulator's final clock sample (transient-local) says the
// mission is over; once nothing has arrived for kEndGrace after it (an agent still in the
// lockstep gets its last pose within milliseconds, so the grace only separates the race of two
// topics), the agent leaves: exit 0 after a finished mission, 3 after an aborted one.
#pragma once

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdint>

#include "common/dds/convert.hpp"
#include "common/process.hpp"

namespace vantage::agent {

inline constexpr std::chrono::seconds kEndGrace{2};

inline int EndedWithout(const dds::ClockData& end, std::int64_t k) {
  const bool done = end.state == dds::RunState::kDone;
  spdlog::warn("tick {}: the mission {} at tick {} without this drone: leaving", k, done ? "ended" : "was aborted",
               end.tick);
  return done ? process::kExitOk : process::kExitTimeout;
}

}  // namespace vantage::agent
