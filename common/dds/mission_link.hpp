// Receiving the mission: every process but the coordinator learns the scenario from the
// transient-local `mission` topic, validated by the same code as a scenario file.
#pragma once

#include <chrono>
#include <optional>
#include <string>

#include "common/dds/convert.hpp"
#include "common/dds/liveness.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/qos.hpp"
#include "common/scenario.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::dds {

struct MissionInfo {
  std::string mission_id;
  config::Scenario scenario;
};

/// Waits up to `timeout` for a valid mission sample on `domain_id`, logging progress and, on
/// timeout, the error. Invalid samples are dropped and logged. nullopt on timeout or when a
/// stop was requested.
std::optional<MissionInfo> WaitForMission(Participant& participant, std::chrono::milliseconds timeout,
                                          const std::string& who, int domain_id);

/// The last line of every process that ends well, which vantage-launch gathers into
/// summary.json (`samples`): what it dropped at the boundary, lost on receipt (network.loss)
/// and how often it repaired the lockstep (common/repair.hpp).
void LogFinalCounts(const DropCounter& drops, std::uint64_t repairs);

/// Drains `reader`, sanitising every sample against `limits`: valid ones go to
/// fn(sample, publication it came from), the others are dropped and counted.
template <typename PubSub, typename Fn>
void DrainValidFrom(Reader<PubSub>& reader, const Limits& limits, DropCounter& drops, const std::string& topic,
                    Fn&& fn) {
  for (auto& sample : reader.Drain()) {
    std::string why;
    auto d = FromMsg(sample.msg, limits, &why);
    if (!d) {
      drops.Drop(topic, why);
      continue;
    }
    if constexpr (requires { d->drone_id; }) {
      // A per-drone topic: the writer must be in the partition of the drone it speaks for.
      if (reader.per_drone() && sample.writer_drone != 0 && sample.writer_drone != d->drone_id) {
        drops.Drop(topic, "drone_id " + std::to_string(d->drone_id) + " from a writer " +
                              (sample.writer_drone < 0 ? std::string("in no drone partition")
                                                       : "of " + DronePartition(sample.writer_drone)));
        continue;
      }
    }
    fn(*d, sample.publication);
  }
}

/// The same when the publication does not matter: fn(sample).
template <typename PubSub, typename Fn>
void DrainValid(Reader<PubSub>& reader, const Limits& limits, DropCounter& drops, const std::string& topic,
                Fn&& fn) {
  DrainValidFrom(reader, limits, drops, topic, [&](auto& d, const auto&) { fn(d); });
}

/// Before an agent announces itself: listens on `agent_state` for `listen` and returns the tick
/// of a state another agent published for drone `id` (transient-local, so a running agent's
/// recent states arrive on match), or nullopt when none came. It consumes what it reads, which
/// before the agent's start is only the others' start-up announcements (tick −1, ignored by
/// the node anyway). Best effort: discovery usually takes well under the 1 s the agents allow.
std::optional<std::int64_t> IdAlreadyFlown(Reader<msg::AgentStatePubSubType>& reader, Notifier& notifier,
                                           const Limits& limits, int id, std::chrono::milliseconds listen);

/// The end of the mission as the simulator's clock says it (done or aborted), for an agent that
/// waits for a pose that will not come: restarted after the end, or out of the lockstep when it
/// ended. The clock is transient-local, so a late agent learns the end on match.
class MissionEndWatch {
 public:
  MissionEndWatch(Participant& participant, Notifier* notifier)
      : reader_(participant, topic::kClock, qos::Clock(), notifier) {}
  /// Drains the clock; the final sample once one has arrived.
  std::optional<ClockData> Poll();

 private:
  Reader<msg::ClockPubSubType> reader_;
  std::optional<ClockData> end_;
};

/// Grid and id bounds for sanitising samples of this mission.
Limits LimitsFor(const config::Scenario& s);

}  // namespace vantage::dds
