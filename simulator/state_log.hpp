// Both simulators' checkpoint: STATE_DIR/simulator.wal, a write-ahead log holding the whole
// state of every tick (one tick record each), written before the tick's poses go out. What a
// tick record holds is each simulator's own (simulator_node.cpp, cao_simulator.cpp); opening,
// checking and replaying the log is the same for both, here.
#pragma once

#include <spdlog/spdlog.h>

#include <cstdint>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>

#include "common/dds/mission_link.hpp"
#include "common/process.hpp"
#include "common/wal.hpp"

namespace vantage::simulator {

inline constexpr std::uint8_t kTickRecord = 2;
/// Drone N's agent_state writer, logged when first seen (dds::SawAgent): a resumed simulator
/// expects it (dds::ExpectAgent), so a peer present at the restart is not taken for the agent.
inline constexpr std::uint8_t kAgentRecord = 3;

/// Opens STATE_DIR/simulator.wal for `mission` — with `resume`, the log a killed simulator
/// left — and passes every tick record to apply(decoder), oldest first, so that the last one
/// sets the state; *resumed says whether any did. Agent records go to `agents`, when given. Returns
/// process::kExitOk, or the exit code after logging why the log cannot be used (another mission's:
/// bad input; unreadable, or a record apply() rejects by throwing: failure).
template <typename Apply>
int OpenStateLog(const std::string& state_dir, bool resume, const dds::MissionInfo& mission,
                 std::optional<wal::Writer>* log, bool* resumed, Apply&& apply,
                 dds::LivenessTracker* agents = nullptr) {
  const std::string path = state_dir + "/simulator.wal";
  try {
    std::filesystem::create_directories(state_dir);
    std::string logged = mission.mission_id;
    const wal::ReadResult r = wal::OpenMissionLog(path, resume, mission.scenario.yaml, &logged, log,
                                                  mission.scenario.wal_sync);
    if (logged != mission.mission_id) {
      spdlog::error("--resume: {} belongs to another mission than '{}'", path, mission.mission_id);
      return process::kExitBadInput;
    }
    for (const wal::Record& rec : r.records) {
      if (rec.type == kAgentRecord && agents != nullptr) {
        wal::Decoder d(rec.payload);
        dds::ExpectAgent(d, *agents);
        continue;
      }
      if (rec.type != kTickRecord) continue;
      wal::Decoder d(rec.payload);
      apply(d);
      *resumed = true;
    }
    if (*resumed) {
      spdlog::info("resumed from {} ({} records, {} torn bytes dropped)", path, r.records.size(),
                   r.ignored_bytes);
    }
  } catch (const wal::MissionMismatch& e) {
    spdlog::error("--resume: {}", e.what());
    return process::kExitBadInput;
  } catch (const std::exception& e) {
    spdlog::error("simulator checkpoint: {}", e.what());
    return process::kExitFailure;
  }
  return process::kExitOk;
}

}  // namespace vantage::simulator
