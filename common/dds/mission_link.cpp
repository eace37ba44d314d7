#include "common/dds/mission_link.hpp"

#include "common/dds/impairment.hpp"

#include <spdlog/spdlog.h>

#include "common/process.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::dds {

std::optional<MissionInfo> WaitForMission(Participant& participant, std::chrono::milliseconds timeout,
                                          const std::string& who, int domain_id) {
  spdlog::info("domain {}: waiting for the mission", domain_id);
  Notifier notifier;
  Reader<msg::MissionPubSubType> reader(participant, topic::kMission, qos::Mission(), &notifier);
  DropCounter drops(who);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  auto next_note = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!process::StopRequested()) {
    for (auto& s : reader.Drain()) {
      try {
        config::Scenario sc = config::LoadScenarioText(s.msg.scenario_yaml(), "mission topic");
        return MissionInfo{s.msg.mission_id(), std::move(sc)};
      } catch (const config::ScenarioError& e) {
        drops.Drop(topic::kMission, e.what());
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) {
      spdlog::error("no mission received within {} s: is vantage-coordinator running on domain {}?",
                    timeout.count() / 1000.0, domain_id);
      return std::nullopt;
    }
    if (now >= next_note) {
      spdlog::info("waiting for the mission from the coordinator ({} publisher(s) matched)",
                   reader.matched());
      next_note = now + std::chrono::seconds(2);
    }
    notifier.WaitFor(std::chrono::milliseconds(100));
  }
  return std::nullopt;
}

std::optional<ClockData> MissionEndWatch::Poll() {
  for (auto& sample : reader_.Drain()) {
    std::string why;
    const auto c = FromMsg(sample.msg, &why);
    if (c && (c->state == RunState::kDone || c->state == RunState::kAborted)) end_ = c;
  }
  return end_;
}

std::optional<std::int64_t> IdAlreadyFlown(Reader<msg::AgentStatePubSubType>& reader, Notifier& notifier,
                                           const Limits& limits, int id, std::chrono::milliseconds listen) {
  const auto end = std::chrono::steady_clock::now() + listen;
  std::optional<std::int64_t> seen;
  while (std::chrono::steady_clock::now() < end && !seen) {
    for (auto& sample : reader.Drain()) {
      std::string why;
      const auto st = FromMsg(sample.msg, limits, &why);
      // Only a writer in drone `id`'s partition speaks for it (see DrainValidFrom).
      const bool own_partition = !reader.per_drone() || sample.writer_drone == id;
      if (st && st->drone_id == id && own_partition && st->status != AgentStatus::kDone) seen = st->tick;
    }
    notifier.WaitFor(std::chrono::milliseconds(20));
  }
  return seen;
}

Limits LimitsFor(const config::Scenario& s) {
  Limits lim;
  if (s.mission == "cao") {
    lim.drones = static_cast<int>(s.cao.starts.size());
    lim.max_tick = std::int64_t{1} << 50;  // ticks and iterations: bounded by the run, not known ahead
    lim.reach_m = 1e6;
    const bool generated = s.cao.terrain_file.empty();
    lim.grid_nx = generated ? core::WholeCells(s.cao.terrain.x.length(), s.cao.terrain.cell_m, "x") : 100000;
    lim.grid_ny = generated ? core::WholeCells(s.cao.terrain.y.length(), s.cao.terrain.cell_m, "y") : 100000;
    return lim;
  }
  const core::Grid2D grid = core::MakeFieldGrid(s.angle_aware);
  lim.drones = s.drone_count();
  lim.max_tick = s.ticks();
  lim.reach_m = 1e6;
  lim.grid_nx = grid.nx();
  lim.grid_ny = grid.ny();
  return lim;
}

void LogFinalCounts(const DropCounter& drops, std::uint64_t repairs) {
  spdlog::info("final counts: {} samples dropped, {} lost on receipt, {} repairs", drops.total(), ImpairedDrops(),
               repairs);
}

}  // namespace vantage::dds
