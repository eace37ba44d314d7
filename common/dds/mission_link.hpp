// Receiving the mission: every process but the coordinator learns the scenario from the
// transient-local `mission` topic, validated by the same code as a scenario file.
#pragma once

#include <chrono>
#include <optional>
#include <set>
#include <string>

#include "common/dds/convert.hpp"
#include "common/dds/liveness.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/qos.hpp"
#include "common/scenario.hpp"
#include "common/wal.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::dds {

struct MissionInfo {
  std::string mission_id;
  config::Scenario scenario;
};

/// Waits up to `timeout` for a valid mission sample on `domain_id`, logging progress and, on
/// timeout, the error. Invalid samples are dropped and logged. nullopt on timeout or when a
/// stop was requested.
std::optional<MissionInfo> WaitForMission(Participant& participant,
                                          std::chrono::milliseconds timeout, const std::string& who,
                                          int domain_id);

/// The last line of every process that ends well, which vantage-launch gathers into
/// summary.json (`samples`): what it dropped at the boundary, lost on receipt (network.loss)
/// and how often it repaired the lockstep (common/repair.hpp).
void LogFinalCounts(const DropCounter& drops, std::uint64_t repairs);

/// Drains `reader`: each sample is converted by `convert(msg, &why)` (an optional, empty when the
/// sample is invalid: `drop(why)`); a valid one goes to the reader's gate if it has one (a
/// RolePin: refused → `drop(why)`; held → back into the reader, for up to gate_hold()), and then
/// to fn(data, publication). Only a valid sample can claim a role.
template <typename PubSub, typename Convert, typename Drop, typename Fn>
void DrainGated(Reader<PubSub>& reader, Convert&& convert, Drop&& drop, Fn&& fn) {
  std::vector<typename Reader<PubSub>::Sample> held;
  const auto now = std::chrono::steady_clock::now();
  for (auto& sample : reader.Drain()) {
    std::string why;
    auto d = convert(sample.msg, &why);
    if (!d) {
      drop(why);
      continue;
    }
    if (SampleGate* gate = reader.gate()) {
      const SampleGate::Answer a = gate->Judge(sample.publication, &why);
      if (a == SampleGate::Answer::kHold && now - sample.received < reader.gate_hold()) {
        held.push_back(std::move(sample));
        continue;
      }
      if (a != SampleGate::Answer::kTake) {
        drop(why);
        continue;
      }
    }
    fn(*d, sample);
  }
  reader.Requeue(std::move(held));
}

/// DrainGated with the sanitising FromMsg(msg, limits): valid samples go to fn(data, sample)
/// (the whole sample: its publication, its receipt time), the others are dropped and counted in
/// `drops` under `topic`.
template <typename PubSub, typename Fn>
void DrainValidSamples(Reader<PubSub>& reader, const Limits& limits, DropCounter& drops,
                       const std::string& topic, Fn&& fn) {
  DrainGated(
      reader, [&](const auto& m, std::string* why) { return FromMsg(m, limits, why); },
      [&](const std::string& why) { drops.Drop(topic, why); },
      [&](auto& d, const auto& sample) {
        if constexpr (requires { d.drone_id; }) {
          // A per-drone topic: the writer must be in the partition of the drone it speaks for.
          if (reader.per_drone() && sample.writer_drone != 0 && sample.writer_drone != d.drone_id) {
            drops.Drop(topic,
                       "drone_id " + std::to_string(d.drone_id) + " from a writer " +
                           (sample.writer_drone < 0 ? std::string("in no drone partition")
                                                    : "of " + DronePartition(sample.writer_drone)));
            return;
          }
        }
        fn(d, sample);
      });
}

/// DrainValidSamples when only the publication matters: fn(data, publication).
template <typename PubSub, typename Fn>
void DrainValidFrom(Reader<PubSub>& reader, const Limits& limits, DropCounter& drops,
                    const std::string& topic, Fn&& fn) {
  DrainValidSamples(reader, limits, drops, topic,
                    [&](auto& d, const auto& sample) { fn(d, sample.publication); });
}

/// The same when the publication does not matter: fn(sample).
template <typename PubSub, typename Fn>
void DrainValid(Reader<PubSub>& reader, const Limits& limits, DropCounter& drops,
                const std::string& topic, Fn&& fn) {
  DrainValidFrom(reader, limits, drops, topic, [&](auto& d, const auto&) { fn(d); });
}

/// DrainValidFrom for `agent_state`: a state of drone N speaks for it only from the participant
/// of a live state writer of N that `alive` knows (LivenessTracker::SpeaksFor), so a peer that
/// also writes drone N's state is not taken for N's agent once the agent was seen; a restarted
/// agent is taken once the old one's writer has lapsed. A 'done' from a participant never heard
/// for drone N is dropped (an agent says ready first): otherwise a peer's 'done' written before
/// the agent started would be taken for the agent's.
template <typename Fn>
void DrainAgentStates(Reader<msg::AgentStatePubSubType>& reader, const Limits& limits,
                      DropCounter& drops, const LivenessTracker& alive, Fn&& fn) {
  DrainValidFrom(
      reader, limits, drops, topic::kAgentState,
      [&](const AgentStateData& st, const auto& publication) {
        // An agent's first state is ready (or running, heard late); never done, which
        // is its last: a 'done' written before the agent (an insider's) pins no one.
        if (st.status == AgentStatus::kDone &&
            !alive.HeardFrom(st.drone_id, publication, SameParticipant)) {
          drops.Drop(topic::kAgentState,
                     "drone " + std::to_string(st.drone_id) + "'s state 'done' from participant " +
                         ParticipantOf(publication) +
                         ", which never said it flies the drone: an agent's first "
                         "state is never 'done'");
          return;
        }
        if (!alive.SpeaksFor(st.drone_id, publication, SameParticipant)) {
          drops.Drop(topic::kAgentState, "drone " + std::to_string(st.drone_id) +
                                             "'s state from participant " +
                                             ParticipantOf(publication) + ", not its agent's");
          return;
        }
        fn(st, publication);
      });
}

/// Takes a state of drone `id` from `publication` into `alive` (LivenessTracker::Saw, whose
/// result it returns); a writer not seen before is first logged as a record of type `type`
/// (int32 drone, then the 16-byte handle), so that a resumed process can ExpectAgent it.
inline bool SawAgent(std::optional<wal::Writer>& log, std::uint8_t type, LivenessTracker& alive,
                     int id, const eprosima::fastdds::dds::InstanceHandle_t& publication,
                     bool done) {
  if (log && !alive.Knows(publication)) {
    const auto [a, b] = HandleWords(publication);
    log->Append(type, wal::Encoder().Put(static_cast<std::int32_t>(id)).Put(a).Put(b));
  }
  return alive.Saw(id, publication, done);
}

/// Replays a record written by SawAgent: `alive` expects that writer (LivenessTracker::Expect).
inline void ExpectAgent(wal::Decoder& d, LivenessTracker& alive) {
  const int drone = d.Get<std::int32_t>();
  const auto a = d.Get<std::uint64_t>();
  const auto b = d.Get<std::uint64_t>();
  alive.Expect(drone, HandleFrom(a, b));
}

/// A coordinator's log records the simulator's writer whenever `pin` is pinned or handed on
/// (a record of type `type`: the 16-byte handle), so that a resumed coordinator can ExpectHolder
/// it instead of taking whoever speaks poses first after its restart (a forger present then).
inline void LogRoleHolder(RolePin& pin, std::optional<wal::Writer>& log, std::uint8_t type) {
  pin.OnPin([&log, type](const eprosima::fastdds::dds::InstanceHandle_t& h) {
    if (!log) return;
    const auto [a, b] = HandleWords(h);
    log->Append(type, wal::Encoder().Put(a).Put(b));
  });
}

/// Replays a record written by LogRoleHolder: `pin` expects that holder (RolePin::Expect); the
/// last record names the newest holder.
inline void ExpectHolder(wal::Decoder& d, RolePin& pin) {
  const auto a = d.Get<std::uint64_t>();
  const auto holder = HandleFrom(a, d.Get<std::uint64_t>());
  pin.Expect(holder);
  spdlog::info("resumed: the {} is participant {}, as the log says, until it is gone", pin.role(),
               ParticipantOf(holder));
}

/// DrainValidFrom for a simulator's `velocity_cmd` at lockstep tick `k`: a drone's command counts
/// only from its agent's participant (LivenessTracker::SpeaksFor: in plain mode anyone may write
/// in drone N's partition) and only for tick k, whose poses are out (an agent computes it from
/// them; older: a repeat of a stepped tick, ignored; newer: a peer pre-filling ticks, dropped).
/// fn(command) for each that counts.
/// `heard(drone)` sees every command of a drone's agent, of any tick (its command path works).
template <typename Fn, typename Heard>
void DrainCommands(Reader<msg::VelocityCmdPubSubType>& reader, const Limits& limits,
                   DropCounter& drops, const LivenessTracker& alive, std::int64_t k, Fn&& fn,
                   Heard&& heard) {
  DrainValidFrom(reader, limits, drops, topic::kVelocityCmd,
                 [&](const CommandData& c, const auto& publication) {
                   if (!alive.SpeaksFor(c.drone_id, publication, SameParticipant)) {
                     drops.Drop(topic::kVelocityCmd,
                                "command for drone " + std::to_string(c.drone_id) +
                                    " from a participant that is not its agent's");
                     return;
                   }
                   heard(c.drone_id);
                   if (c.tick == k) {
                     fn(c);
                   } else if (c.tick > k) {
                     drops.Drop(topic::kVelocityCmd, "command for tick " + std::to_string(c.tick) +
                                                         " of drone " + std::to_string(c.drone_id) +
                                                         " while the lockstep is at tick " +
                                                         std::to_string(k));
                   }
                 });
}

template <typename Fn>
void DrainCommands(Reader<msg::VelocityCmdPubSubType>& reader, const Limits& limits,
                   DropCounter& drops, const LivenessTracker& alive, std::int64_t k, Fn&& fn) {
  DrainCommands(reader, limits, drops, alive, k, fn, [](int) {});
}

/// Before an agent announces itself: listens on `agent_state` for `listen` and returns the tick
/// of a state another agent published for drone `id` (transient-local, so a running agent's
/// recent states arrive on match), or nullopt when none came. It consumes what it reads, which
/// before the agent's start is only the others' start-up announcements (tick −1, ignored by
/// the node anyway). Best effort: discovery usually takes well under the 1 s the agents allow.
std::optional<std::int64_t> IdAlreadyFlown(Reader<msg::AgentStatePubSubType>& reader,
                                           Notifier& notifier, const Limits& limits, int id,
                                           std::chrono::milliseconds listen);

/// Watches an agent's own-partition `agent_state` reader for another process flying drone `id`.
/// In the first `window` after the watch is made (the agent's start, after IdAlreadyFlown), a
/// state of drone `id` that is not done from a participant other than the agent's is a second
/// agent started at the same moment (IdAlreadyFlown missed it): Stop logs it and says stop.
/// After the window this agent has flown, and the simulator and the coordinator took the first
/// participant heard in the drone's role, so a state from another one is taken by no one (a
/// forgery, in plain mode anyone may write the drone's partition, or a late twin): it is logged
/// once per participant and ignored. Before, one forged "running" state for drone 2 made agent 2
/// quit and the mission fail (issue 26).
class SecondFlyerWatch {
 public:
  using Clock = std::chrono::steady_clock;
  explicit SecondFlyerWatch(int id, std::chrono::milliseconds window = std::chrono::seconds(1),
                            Clock::time_point start = Clock::now())
      : id_(id), until_(start + window) {}
  /// Drains `reader`; true (the error logged) when this agent must stop. `own`: the agent's
  /// state writer.
  bool Stop(Reader<msg::AgentStatePubSubType>& reader,
            const eprosima::fastdds::dds::InstanceHandle_t& own, const Limits& limits,
            Clock::time_point now = Clock::now());
  /// Participants whose states for the drone were ignored after the window.
  const std::set<std::string>& ignored() const { return ignored_; }

 private:
  int id_;
  Clock::time_point until_;
  std::set<std::string> ignored_;
};

/// The end of the mission as the simulator's clock says it (done or aborted), for an agent that
/// waits for a pose that will not come: restarted after the end, or out of the lockstep when it
/// ended. The clock is transient-local, so a late agent learns the end on match.
class MissionEndWatch {
 public:
  /// `simulator`: the pin of the simulator's role (a clock from anyone else is refused).
  MissionEndWatch(Participant& participant, Notifier* notifier, RolePin* simulator)
      : reader_(participant, topic::kClock, qos::Clock(), notifier) {
    reader_.PinTo(simulator);
  }
  /// Drains the clock; the final sample once one has arrived.
  std::optional<ClockData> Poll();

 private:
  Reader<msg::ClockPubSubType> reader_;
  std::optional<ClockData> end_;
};

/// The largest serialized sample of each variable-size type in mission `s` (CDR, with the
/// encapsulation header): a pose lists every drone, a patch or map at most the whole drone-field
/// grid, an observation at most the whole terrain (`terrain_cells`; 0: the generated terrain's
/// grid, or the scenario limit for a terrain file). Derived from the IDL's layout with a
/// margin; a unit test serializes the largest real samples and checks they fit.
struct SampleSizes {
  std::uint32_t pose = 0, patch = 0, map = 0, observation = 0;
};
SampleSizes MissionSampleSizes(const config::Scenario& s, std::int64_t terrain_cells = 0);
/// Participant::BoundSamples for every variable-size type of mission `s`; before any reader.
void BoundMissionSamples(Participant& participant, const config::Scenario& s,
                         std::int64_t terrain_cells = 0);
/// The bound of the mission sample (a scenario is at most config::kMaxScenarioBytes).
std::uint32_t MissionSampleBound();

/// Grid and id bounds for sanitising samples of this mission.
Limits LimitsFor(const config::Scenario& s);

}  // namespace vantage::dds
