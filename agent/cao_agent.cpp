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
  CaoLockstepAgent(const AgentLinks& io, dds::Reader<msg::WaypointPubSubType>& wp_reader)
      : io_(io),
        wp_reader_(wp_reader),
        scenario_(io.s),
        cao_(scenario_.cao),
        p_(cao_.starts[io.id - 1]),
        repair_(std::chrono::milliseconds(20), std::chrono::milliseconds(250),
                io.participant.liveliness_lease()) {
    state_.drone_id = io.id;
    state_.tick = -1;
    state_.status = dds::AgentStatus::kReady;
    state_.p = cao_.starts[io.id - 1].head<2>();
    state_.z = cao_.starts[io.id - 1].z();
  }

  int Run() {
    io_.state_writer.Write(dds::ToMsg(state_));
    spdlog::info("cao mission '{}': drone {} of {} ready", scenario_.name, io_.id,
                 cao_.starts.size());
    return lockstep::Drive(*this, io_.notifier, repair_);
  }

  // --- lockstep::Drive's role ---

  std::optional<int> Drain() {
    dds::DrainValid(io_.pose_reader, io_.limits, io_.drops, dds::topic::kPose,
                    [&](const dds::PoseData& d) {
                      if (d.drone_id == io_.id && d.tick >= tick_) poses_[d.tick] = d;
                    });
    dds::DrainValid(wp_reader_, io_.limits, io_.drops, dds::topic::kWaypoint,
                    [&](const dds::WaypointData& d) {
                      if (d.drone_id == io_.id && (!wp_ || d.iteration > wp_->iteration)) wp_ = d;
                    });
    if (io_.second_flyer.Stop(io_.state_reader, io_.state_writer.handle(), io_.limits))
      return process::kExitBadInput;  // agent_node.cpp
    return std::nullopt;
  }

  lockstep::Turn TryTick() {
    Rejoin();
    const auto pit = poses_.find(tick_);
    if (pit == poses_.end() || !pit->second.member) return lockstep::Turn::kWaiting;
    return Step(pit->second) ? lockstep::Turn::kTicked : lockstep::Turn::kEnded;
  }

  // Our last state or command may be lost: say them again.
  void Repair(const lockstep::RepairTimer& repair) {
    if (repair.count() % 20 == 1) {
      spdlog::info(
          "tick {}: waiting for the simulator's pose: re-sent the last state and command ({} "
          "repairs so far)",
          tick_, repair.count());
    }
    Resend(repair);
  }

  // The simulator's clock may say the mission is over while this agent waits (mission_end.hpp).
  std::optional<int> Idle(std::chrono::duration<double> idle) {
    if (const auto e = io_.end.Poll(); e && idle > kEndGrace) return EndedWithout(*e, tick_);
    const auto now = Clock::now();
    if (now > next_note_ && idle > std::chrono::seconds(2)) {
      spdlog::info("tick {}: waiting for the simulator's pose", tick_);
      next_note_ = now + std::chrono::seconds(2);
    }
    return std::nullopt;
  }

  std::chrono::duration<double> StallLimit() const {
    return std::chrono::duration<double>(
        scenario_.AgentGiveUp());  // run.cut_timeout_s: a cut is outlived
  }

  int Stalled(std::chrono::duration<double>) {
    spdlog::error("tick {}: nothing arrived for a long time: stopping", tick_);
    return process::kExitTimeout;
  }

  int Stopped() { return process::kExitStopped; }

  // The final state is said again until the mission is over (the simulator's final clock), or
  // for at most the participant lease and a second once nothing else arrives.
  int Ended() {
    repair_.Progress(Clock::now());
    const auto end_by = Clock::now() + io_.participant.liveliness_lease() + std::chrono::seconds(1);
    while (!io_.end.Poll() && Clock::now() < end_by && !process::StopRequested()) {
      if (repair_.Due(Clock::now())) Resend(repair_);
      io_.notifier.WaitFor(std::chrono::milliseconds(20));
    }
    io_.state_writer.WaitForAcks(std::chrono::milliseconds(3000));
    dds::LogFinalCounts(io_.drops, repair_.count());
    return process::kExitOk;
  }

 private:
  // Rejoining (a restarted agent, or one the simulator stepped without): start at the newest
  // tick whose pose takes this drone into the lockstep. In a run without faults no such pose
  // exists, since the simulator waits for our command at k.
  void Rejoin() {
    const auto last =
        std::find_if(poses_.rbegin(), poses_.rend(), [](const auto& e) { return e.second.member; });
    if (last == poses_.rend() || last->first <= tick_) return;
    spdlog::info(
        "tick {}: the simulator takes this drone into the lockstep at tick {}: joining there",
        tick_, last->first);
    tick_ = last->first;
    heading_before_ = -1;  // we reported nothing for the tick before: hover this one
    poses_.erase(poses_.begin(), poses_.lower_bound(tick_));
  }

  // Tick k from our pose: the state (where we are, what we head for, what we reached), then the
  // command. False when the final waypoint is reached (the state says done).
  bool Step(const dds::PoseData& pose) {
    p_ = core::Vec3(pose.p.x(), pose.p.y(), pose.z);
    if (wp_ && wp_->iteration > state_.heading_to) flight_ticks_ = 0;  // a new waypoint
    const bool arrived =
        wp_ && (core::Arrived(p_, wp_->p) || flight_ticks_ >= cao_.max_ticks_per_iteration);
    if (arrived) reached_ = wp_->iteration;
    state_.tick = tick_;
    state_.p = p_.head<2>();
    state_.z = p_.z();
    state_.heading_to = wp_ ? wp_->iteration : -1;
    state_.at_iteration = reached_;
    state_.status = arrived && wp_->final ? dds::AgentStatus::kDone : dds::AgentStatus::kRunning;
    io_.state_writer.Write(dds::ToMsg(state_));
    if (state_.status == dds::AgentStatus::kDone) {
      spdlog::info("final waypoint reached at tick {}", tick_);
      return false;
    }
    // Every drone is avoided; the flight starts when the whole lockstep headed here at k-1.
    bool together = wp_.has_value() && heading_before_ == state_.heading_to;
    positions_.clear();
    for (const dds::PoseData::Other& o : pose.others) {
      positions_.emplace_back(o.p.x(), o.p.y(), o.z);
      if (o.member) together = together && o.heading_to == state_.heading_to;
      if (auto [it, fresh] = in_lockstep_.try_emplace(o.id, o.member);
          !fresh && it->second != o.member) {
        spdlog::info("tick {}: drone {} {} the lockstep", tick_, o.id,
                     o.member ? "is back in" : "has left");
        it->second = o.member;
      }
    }
    core::Vec3 u = core::Vec3::Zero();
    if (together && reached_ < wp_->iteration) {
      u = core::FlightCommand(p_, wp_->p, positions_, cao_.flight);
      ++flight_ticks_;
    }
    last_cmd_ = dds::ToMsg(dds::CommandData{io_.id, tick_, u.head<2>(), u.z()});
    io_.cmd_writer.Write(*last_cmd_);
    heading_before_ = state_.heading_to;
    poses_.erase(poses_.begin(), poses_.upper_bound(tick_));
    ++tick_;
    return true;
  }

  // Lost-sample repair (common/repair.hpp): the last state and command (the ready state before
  // the first tick); renewed writers first when a forged GAP may have silenced them.
  void Resend(const lockstep::RepairTimer& repair) {
    if (repair.RenewDue() && io_.state_writer.Renew() && io_.cmd_writer.Renew()) {
      spdlog::warn(
          "tick {}: {} repairs without progress: renewed this agent's writers (common/repair.hpp)",
          tick_, repair.count());
    }
    io_.state_writer.Write(dds::ToMsg(state_));
    if (last_cmd_) io_.cmd_writer.Write(*last_cmd_);
  }

  const AgentLinks io_;
  dds::Reader<msg::WaypointPubSubType>& wp_reader_;
  const config::Scenario& scenario_;
  const config::CaoSetup& cao_;
  // The tick: k, our state and position, the flight towards the waypoint.
  dds::AgentStateData state_;
  std::int64_t tick_ = 0, reached_ = -1, flight_ticks_ = 0;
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

int RunCaoAgent(const AgentLinks& io, dds::Reader<msg::WaypointPubSubType>& wp_reader) {
  CaoLockstepAgent agent(io, wp_reader);
  return agent.Run();
}

}  // namespace vantage::agent
