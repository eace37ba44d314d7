#include "common/dds/mission_link.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <limits>

#include "common/dds/impairment.hpp"
#include "common/process.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::dds {

std::optional<MissionInfo> WaitForMission(Participant& participant,
                                          std::chrono::milliseconds timeout, const std::string& who,
                                          int domain_id) {
  spdlog::info("domain {}: waiting for the mission", domain_id);
  Notifier notifier;
  participant.BoundSamples(msg::MissionPubSubType().getName(), MissionSampleBound());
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
      if (participant.unreachable_note().empty()) {
        spdlog::error(
            "no mission received within {} s: is vantage-coordinator running on domain {}?",
            timeout.count() / 1000.0, domain_id);
      } else {
        spdlog::error("no mission received within {} s on domain {}: {}", timeout.count() / 1000.0,
                      domain_id, participant.unreachable_note());
      }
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
  DrainGated(
      reader_, [](const msg::Clock& m, std::string* why) { return FromMsg(m, why); },
      [](const std::string&) {},
      [&](const ClockData& c, const auto&) {
        if (c.state == RunState::kDone || c.state == RunState::kAborted) end_ = c;
      });
  return end_;
}

std::optional<std::int64_t> IdAlreadyFlown(Reader<msg::AgentStatePubSubType>& reader,
                                           Notifier& notifier, const Limits& limits, int id,
                                           std::chrono::milliseconds listen) {
  const auto end = std::chrono::steady_clock::now() + listen;
  std::optional<std::int64_t> seen;
  while (std::chrono::steady_clock::now() < end && !seen) {
    for (auto& sample : reader.Drain()) {
      std::string why;
      const auto st = FromMsg(sample.msg, limits, &why);
      // Only a writer in drone `id`'s partition speaks for it (see DrainValidFrom).
      const bool own_partition = !reader.per_drone() || sample.writer_drone == id;
      if (st && st->drone_id == id && own_partition && st->status != AgentStatus::kDone)
        seen = st->tick;
    }
    notifier.WaitFor(std::chrono::milliseconds(20));
  }
  return seen;
}

Limits LimitsFor(const config::Scenario& s) {
  Limits lim;
  if (s.mission == config::Mission::kCao) {
    lim.drones = static_cast<int>(s.cao.starts.size());
    lim.max_tick = std::int64_t{1}
                   << 50;  // ticks and iterations: bounded by the run, not known ahead
    lim.reach_m = 2.1e7;   // a georeferenced terrain's coordinates: UTM northings reach 10^7 m
    const bool generated = s.cao.terrain_file.empty();
    lim.grid_nx =
        generated ? core::WholeCells(s.cao.terrain.x.length(), s.cao.terrain.cell_m, "x") : 100000;
    lim.grid_ny =
        generated ? core::WholeCells(s.cao.terrain.y.length(), s.cao.terrain.cell_m, "y") : 100000;
    return lim;
  }
  const core::Grid2D grid = core::MakeFieldGrid(s.angle_aware);
  lim.drones = s.drone_count();
  lim.max_tick = s.ticks();
  if (s.time_mode == config::TimeMode::kRealTime) {  // physics steps
    lim.real_time = true;
    lim.max_tick = std::llround(static_cast<double>(s.ticks()) * s.dt_s() * s.real_time.physics_hz);
  }
  lim.reach_m = 1e6;
  lim.grid_nx = grid.nx();
  lim.grid_ny = grid.ny();
  return lim;
}

bool SecondFlyerWatch::Stop(Reader<msg::AgentStatePubSubType>& reader,
                            const eprosima::fastdds::dds::InstanceHandle_t& own,
                            const Limits& limits, Clock::time_point now) {
  for (auto& sample : reader.Drain()) {
    std::string why;
    const auto st = FromMsg(sample.msg, limits, &why);
    if (!st || st->drone_id != id_ || st->status == AgentStatus::kDone ||
        SameParticipant(sample.publication, own)) {
      continue;
    }
    const std::string who = ParticipantOf(sample.publication);
    if (now < until_) {
      spdlog::error(
          "drone {} is also flown by participant {} (its state for tick {} arrived): a second "
          "process holds this drone; stopping",
          id_, who, st->tick);
      return true;
    }
    if (ignored_.insert(who).second) {
      spdlog::warn(
          "a state for drone {} (tick {}) from participant {}, not this agent: ignored; this "
          "agent flies the drone, and the simulator and the coordinator take its role from the "
          "participant they heard first in it",
          id_, st->tick, who);
    }
  }
  return false;
}

std::uint32_t MissionSampleBound() {
  // Three strings (4-byte length, text, NUL, alignment): the id (≤ 64), the name and the YAML.
  return static_cast<std::uint32_t>(config::kMaxScenarioBytes + config::kMaxNameLength + 64 + 64);
}

SampleSizes MissionSampleSizes(const config::Scenario& s, std::int64_t terrain_cells) {
  // Fixed fields of any of these types take under 128 bytes; each sequence adds its 4-byte
  // length and up to 7 bytes of alignment.
  constexpr std::int64_t kFixed = 128 + 4 + 6 * 11;
  auto fit = [](std::int64_t bytes) {
    return static_cast<std::uint32_t>(
        std::min<std::int64_t>(bytes, std::numeric_limits<std::uint32_t>::max()));
  };
  SampleSizes out;
  const std::int64_t drones = s.mission == config::Mission::kCao
                                  ? static_cast<std::int64_t>(s.cao.starts.size())
                                  : s.drone_count();
  // Pose: own fields, then per other drone an id (2), x, y, z (8 each), member (1), heading (8).
  out.pose = fit(kFixed + drones * (2 + 8 + 8 + 8 + 1 + 8));
  if (s.mission == config::Mission::kCao) {
    std::int64_t cells = terrain_cells;
    if (cells <= 0) {
      cells = s.cao.terrain_file.empty()
                  ? static_cast<std::int64_t>(
                        core::WholeCells(s.cao.terrain.x.length(), s.cao.terrain.cell_m, "x")) *
                        core::WholeCells(s.cao.terrain.y.length(), s.cao.terrain.cell_m, "y")
                  : config::kMaxTerrainCells;
    }
    out.observation = fit(kFixed + cells * (4 + 8));  // a cell index and its height each
    return out;
  }
  const core::Grid2D grid = core::MakeFieldGrid(s.angle_aware);
  const std::int64_t cells = static_cast<std::int64_t>(grid.nx()) * grid.ny();
  out.patch = fit(kFixed + cells * 8);
  out.map = out.patch;
  return out;
}

void BoundMissionSamples(Participant& participant, const config::Scenario& s,
                         std::int64_t terrain_cells) {
  const SampleSizes b = MissionSampleSizes(s, terrain_cells);
  participant.BoundSamples(msg::PosePubSubType().getName(), b.pose);
  if (b.patch > 0) participant.BoundSamples(msg::ImportancePatchPubSubType().getName(), b.patch);
  if (b.map > 0) participant.BoundSamples(msg::ImportanceMapPubSubType().getName(), b.map);
  if (b.observation > 0)
    participant.BoundSamples(msg::ObservationPubSubType().getName(), b.observation);
  if (s.camera.enabled) {  // an image: its fixed fields, then width·height bytes
    participant.BoundSamples(
        msg::ImagePubSubType().getName(),
        static_cast<std::uint32_t>(256 + static_cast<std::int64_t>(s.camera.width_px) *
                                             s.camera.height_px));
  }
}

void LogFinalCounts(const DropCounter& drops, std::uint64_t repairs) {
  spdlog::info("final counts: {} samples dropped, {} lost on receipt, {} repairs", drops.total(),
               ImpairedDrops(), repairs);
  process::Report(
      "counts",
      {{"dropped", drops.total()}, {"lost_on_receipt", ImpairedDrops()}, {"repairs", repairs}});
}

}  // namespace vantage::dds
