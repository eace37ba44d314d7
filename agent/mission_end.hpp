// Both agents: leaving when the mission ended without this drone; the step's diagnostics.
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

#include "common/core/controller.hpp"
#include "common/dds/convert.hpp"
#include "common/process.hpp"

namespace vantage::agent {

inline constexpr std::chrono::seconds kEndGrace{2};

/// The diagnostics of the step a state reports: the command, the QP's terms, slack, active
/// constraints and status (both time modes).
inline void SetDiagnostics(dds::AgentStateData* state, std::int64_t step,
                           const core::ControlResult& r) {
  state->diag_tick = step;
  state->u = r.u;
  state->importance = r.terms.I;
  state->slack = r.w;
  state->xi2 = r.terms.xi2;
  state->active = r.active;
  state->qp_status = r.status;
  state->relaxed = r.relaxed;
  state->patch_missing = r.patch_missing;
}

inline int EndedWithout(const dds::ClockData& end, std::int64_t k) {
  const bool done = end.state == dds::RunState::kDone;
  spdlog::warn("tick {}: the mission {} at tick {} without this drone: leaving", k,
               done ? "ended" : "was aborted", end.tick);
  return done ? process::kExitOk : process::kExitTimeout;
}

}  // namespace vantage::agent
