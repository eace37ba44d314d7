// Receiving the mission: every process but the coordinator learns the scenario from the
// transient-local `mission` topic, validated by the same code as a scenario file.
#pragma once

#include <chrono>
#include <optional>
#include <string>

#include "common/dds/convert.hpp"
#include "common/dds/participant.hpp"
#include "common/scenario.hpp"

namespace vantage::dds {

struct MissionInfo {
  std::string mission_id;
  config::Scenario scenario;
};

/// Waits up to `timeout` for a valid mission sample. Invalid samples are dropped and logged.
/// nullopt on timeout or when a stop was requested.
std::optional<MissionInfo> WaitForMission(Participant& participant, std::chrono::milliseconds timeout,
                                          const std::string& who);

/// Grid and id bounds for sanitising samples of this mission.
Limits LimitsFor(const config::Scenario& s);

}  // namespace vantage::dds
