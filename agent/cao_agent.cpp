#include "agent/cao_agent.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <map>
#include <optional>

#include "agent/mission_end.hpp"
#include "common/core/cao_flight.hpp"
#include "common/lockstep_driver.hpp"
#include "common/process.hpp"
#include "common/repair.hpp"

namespace vantage::agent {

using Clock = std::chrono::steady_clock;

namespace {

// The cao mission's agent in lockstep: a role of lockstep::Drive. Its tick (Step): its pose of
// tick k is here → its state (heading, arrival) and its command go out. Its parts: the mailbox
// of poses by tick and the newest waypoint, what a repair says again (the last state and
// command), the watch on the simulator's clock, and the end (the final state said again until
// the mission is over).
class CaoLockstepAgent {
 public:
  CaoLockstepAgent(int id, dds::Participant& participant, dds::Notifier& notifier,
                   dds::Reader<msg::PosePubSubType>& pose_reader, dds::Reader<msg::AgentStatePubSubType>& state_reader,
                   dds::Writer<msg::AgentStatePubSubType>& state_writer,
                   dds::Writer<msg::VelocityCmdPubSubType>& cmd_writer, const config::Scenario& s,
                   dds::Reader<msg::WaypointPubSubType>& wp_reader, dds::MissionEndWatch& end, const dds::Limits& limits,
                   dds::DropCounter& drops)
      : id_(id),
        participant_(participant),
        notifier_(notifier),
        pose_reader_(pose_reader),
        state_reader_(state_reader),
        state_writer_(state_writer),
        cmd_writer_(cmd_writer),
        wp_reader_(wp_reader),
        end_(end),
        s_(s),
        c_(s.cao),
        limits_(limits),
        drops_(drops),
        p_(c_.starts[id - 1]),
        repair_(std::chrono::milliseconds(20), std::chrono::milliseconds(250), participant.liveliness_lease()) {
    state_.drone_id = id;
    state_.tick = -1;
    state_.status = dds::AgentStatus::kReady;
    state_.p = c_.starts[id - 1].head<2>();
    state_.z = c_.starts[id - 1].z();
  }

  int Run() {
    state_writer_.Write(dds::ToMsg(state_));
    spdlog::info("cao mission '{}': drone {} of {} ready", s_.name, id_, c_.starts.size());
    return lockstep::Drive(*this, notifier_, repair_);
  }

  // --- lockstep::Drive's role ---

  std::optional<int> Drain() {
    dds::DrainValid(pose_reader_, limits_, drops_, dds::topic::kPose, [&](const dds::PoseData& d) {
      if (d.drone_id == id_ && d.tick >= k_) poses_[d.tick] = d;
    });
    dds::DrainValid(wp_reader_, limits_, drops_, dds::topic::kWaypoint, [&](const dds::WaypointData& d) {
      if (d.drone_id == id_ && (!wp_ || d.iteration > wp_->iteration)) wp_ = d;
    });
    if (dds::SecondFlyer(state_reader_, state_writer_.handle(), limits_, id_)) return process::kExitBadInput;  // agent_node.cpp
    return std::nullopt;
  }

  lockstep::Turn TryTick() {
    Rejoin();
    const auto pit = poses_.find(k_);
    if (pit == poses_.end() || !pit->second.member) return lockstep::Turn::kWaiting;
    return Step(pit->second) ? lockstep::Turn::kTicked : lockstep::Turn::kEnded;
  }

  // Our last state or command may be lost: say them again.
  void Repair(const lockstep::RepairTimer& repair) {
    if (repair.count() % 20 == 1) {
      spdlog::info("tick {}: waiting for the simulator's pose: re-sent the last state and command ({} repairs so far)",
                   k_, repair.count());
    }
    Resend(repair);
  }

  // The simulator's clock may say the mission is over while this agent waits (mission_end.hpp).
  std::optional<int> Idle(std::chrono::duration<double> idle) {
    if (const auto e = end_.Poll(); e && idle > kEndGrace) return EndedWithout(*e, k_);
    const auto now = Clock::now();
    if (now > next_note_ && idle > std::chrono::seconds(2)) {
      spdlog::info("tick {}: waiting for the simulator's pose", k_);
      next_note_ = now + std::chrono::seconds(2);
    }
    return std::nullopt;
  }

  std::chrono::duration<double> StallLimit() const {
    return std::chrono::duration<double>(3 * (s_.stall_timeout_s + s_.startup_timeout_s));
  }

  int Stalled(std::chrono::duration<double>) {
    spdlog::error("tick {}: nothing arrived for a long time: stopping", k_);
    return process::kExitTimeout;
  }

  int Stopped() { return process::kExitStopped; }

  // The final state is said again until the mission is over (the simulator's final clock), or
  // for at most the participant lease and a second once nothing else arrives.
  int Ended() {
    repair_.Progress(Clock::now());
    const auto end_by = Clock::now() + participant_.liveliness_lease() + std::chrono::seconds(1);
    while (!end_.Poll() && Clock::now() < end_by && !process::StopRequested()) {
      if (repair_.Due(Clock::now())) Resend(repair_);
      notifier_.WaitFor(std::chrono::milliseconds(20));
    }
    state_writer_.WaitForAcks(std::chrono::milliseconds(3000));
    dds::LogFinalCounts(drops_, repair_.count());
    return process::kExitOk;
  }

 private:
  // Rejoining (a restarted agent, or one the simulator stepped without): start at the newest
  // tick whose pose takes this drone into the lockstep. In a run without faults no such pose
  // exists, since the simulator waits for our command at k.
  void Rejoin() {
    const auto last = std::find_if(poses_.rbegin(), poses_.rend(), [](const auto& e) { return e.second.member; });
    if (last == poses_.rend() || last->first <= k_) return;
    spdlog::info("tick {}: the simulator takes this drone into the lockstep at tick {}: joining there", k_, last->first);
    k_ = last->first;
    heading_before_ = -1;  // we reported nothing for the tick before: hover this one
    poses_.erase(poses_.begin(), poses_.lower_bound(k_));
  }

  // Tick k from our pose: the state (where we are, what we head for, what we reached), then the
  // command. False when the final waypoint is reached (the state says done).
  bool Step(const dds::PoseData& pose) {
    p_ = core::Vec3(pose.p.x(), pose.p.y(), pose.z);
    if (wp_ && wp_->iteration > state_.heading_to) flight_ticks_ = 0;  // a new waypoint
    const bool arrived = wp_ && (core::Arrived(p_, wp_->p) || flight_ticks_ >= c_.max_ticks_per_iteration);
    if (arrived) reached_ = wp_->iteration;
    state_.tick = k_;
    state_.p = p_.head<2>();
    state_.z = p_.z();
    state_.heading_to = wp_ ? wp_->iteration : -1;
    state_.at_iteration = reached_;
    state_.status = arrived && wp_->final ? dds::AgentStatus::kDone : dds::AgentStatus::kRunning;
    state_writer_.Write(dds::ToMsg(state_));
    if (state_.status == dds::AgentStatus::kDone) {
      spdlog::info("final waypoint reached at tick {}", k_);
      return false;
    }
    // Every drone is avoided; the flight starts when the whole lockstep headed here at k-1.
    bool together = wp_.has_value() && heading_before_ == state_.heading_to;
    positions_.clear();
    for (const dds::PoseData::Other& o : pose.others) {
      positions_.emplace_back(o.p.x(), o.p.y(), o.z);
      if (o.member) together = together && o.heading_to == state_.heading_to;
      if (auto [it, fresh] = in_lockstep_.try_emplace(o.id, o.member); !fresh && it->second != o.member) {
        spdlog::info("tick {}: drone {} {} the lockstep", k_, o.id, o.member ? "is back in" : "has left");
        it->second = o.member;
      }
    }
    core::Vec3 u = core::Vec3::Zero();
    if (together && reached_ < wp_->iteration) {
      u = core::FlightCommand(p_, wp_->p, positions_, c_.flight);
      ++flight_ticks_;
    }
    last_cmd_ = dds::ToMsg(dds::CommandData{id_, k_, u.head<2>(), u.z()});
    cmd_writer_.Write(*last_cmd_);
    heading_before_ = state_.heading_to;
    poses_.erase(poses_.begin(), poses_.upper_bound(k_));
    ++k_;
    return true;
  }

  // Lost-sample repair (common/repair.hpp): the last state and command (the ready state before
  // the first tick); renewed writers first when a forged GAP may have silenced them.
  void Resend(const lockstep::RepairTimer& repair) {
    if (repair.RenewDue() && state_writer_.Renew() && cmd_writer_.Renew()) {
      spdlog::warn("tick {}: {} repairs without progress: renewed this agent's writers (common/repair.hpp)", k_,
                   repair.count());
    }
    state_writer_.Write(dds::ToMsg(state_));
    if (last_cmd_) cmd_writer_.Write(*last_cmd_);
  }

  const int id_;
  dds::Participant& participant_;
  dds::Notifier& notifier_;
  dds::Reader<msg::PosePubSubType>& pose_reader_;
  dds::Reader<msg::AgentStatePubSubType>& state_reader_;
  dds::Writer<msg::AgentStatePubSubType>& state_writer_;
  dds::Writer<msg::VelocityCmdPubSubType>& cmd_writer_;
  dds::Reader<msg::WaypointPubSubType>& wp_reader_;
  dds::MissionEndWatch& end_;
  const config::Scenario& s_;
  const config::CaoSetup& c_;
  const dds::Limits& limits_;
  dds::DropCounter& drops_;
  // The tick: k, our state and position, the flight towards the waypoint.
  dds::AgentStateData state_;
  std::int64_t k_ = 0, reached_ = -1, flight_ticks_ = 0;
  std::int64_t heading_before_ = -1;  // the iteration this drone headed for at tick k-1 (-1: none)
  std::map<int, bool> in_lockstep_;   // the others' membership at the last tick, for the log
  core::Vec3 p_;
  std::vector<core::Vec3> positions_;
  // The mailbox: tick → own pose (and the others'); the newest waypoint.
  std::map<std::int64_t, dds::PoseData> poses_;
  std::optional<dds::WaypointData> wp_;
  std::optional<msg::VelocityCmd> last_cmd_;
  lockstep::RepairTimer repair_;
  Clock::time_point next_note_ = Clock::now() + std::chrono::seconds(2);
};

}  // namespace

int RunCaoAgent(int id, dds::Participant& participant, dds::Notifier& notifier,
                dds::Reader<msg::PosePubSubType>& pose_reader, dds::Reader<msg::AgentStatePubSubType>& state_reader,
                dds::Writer<msg::AgentStatePubSubType>& state_writer,
                dds::Writer<msg::VelocityCmdPubSubType>& cmd_writer, const dds::MissionInfo& mission,
                dds::RolePin& simulator, dds::RolePin& coordinator) {
  const config::Scenario& s = mission.scenario;
  const int n = static_cast<int>(s.cao.starts.size());
  if (id < 1 || id > n) {
    spdlog::error("--id {}: mission '{}' has drones 1..{}", id, s.name, n);
    return process::kExitBadInput;
  }
  const dds::Limits limits = dds::LimitsFor(s);
  dds::DropCounter drops("agent " + std::to_string(id));
  dds::ApplyNetwork(s.network, "agent-" + std::to_string(id));  // network.latency_ms, jitter_ms
  dds::Reader<msg::WaypointPubSubType> wp_reader(participant, dds::topic::kWaypoint, dds::qos::Waypoint(), &notifier);
  wp_reader.PinTo(&coordinator);
  dds::MissionEndWatch end(participant, &notifier, &simulator);
  if (const auto tick = dds::IdAlreadyFlown(state_reader, notifier, limits, id, std::chrono::milliseconds(1000))) {
    spdlog::error("drone {} is already flown by another agent (its state for tick {} arrived): not starting a second one",
                  id, *tick);
    return process::kExitBadInput;
  }
  CaoLockstepAgent agent(id, participant, notifier, pose_reader, state_reader, state_writer, cmd_writer, s, wp_reader,
                         end, limits, drops);
  return agent.Run();
}

}  // namespace vantage::agent
