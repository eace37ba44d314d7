// What the two real-time simulators share (realtime_simulator.hpp: the angle-aware mission,
// realtime_cao_simulator.hpp: the cao mission): each drone's command mailbox, the physics clock
// that catches up with the wall clock, and the repeat of the last pose round at the end. The
// missions differ only in what a physics step does and in what a pose round carries.
#pragma once

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "common/dds/convert.hpp"
#include "common/dds/mission_link.hpp"
#include "common/realtime.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::simulator::realtime_parts {

using realtime::Clock;

/// Each drone's newest command (by its stamp: the physics step of the pose it was computed
/// from), and whether it is flown: a command no older than the time-out is, else the drone hovers
/// — what a flight controller does when its setpoints stop — and the timing out is counted.
template <typename Vec>
class CommandMailbox {
 public:
  CommandMailbox(int drones, std::int64_t timeout_steps, double h)
      : held_(static_cast<std::size_t>(drones)), timeout_steps_(timeout_steps), step_s_(h) {}

  /// Takes every valid command: only from the drone's agent (`alive`), never stamped ahead of the
  /// clock (`step`), the newest stamp wins (a link that reorders may bring an older one after
  /// it). `to_vec(command)` makes the velocity.
  template <typename ToVec>
  void Drain(dds::Reader<msg::VelocityCmdPubSubType>& reader, const dds::Limits& limits,
             dds::DropCounter& drops, const dds::LivenessTracker& alive, std::int64_t step,
             ToVec&& to_vec) {
    dds::DrainValidFrom(reader, limits, drops, dds::topic::kVelocityCmd,
                        [&](const dds::CommandData& c, const auto& publication) {
                          if (!alive.SpeaksFor(c.drone_id, publication, dds::SameParticipant)) {
                            drops.Drop(dds::topic::kVelocityCmd,
                                       "command for drone " + std::to_string(c.drone_id) +
                                           " from a participant that is not its agent's");
                            return;
                          }
                          if (c.tick > step) {
                            drops.Drop(dds::topic::kVelocityCmd,
                                       "command stamped at step " + std::to_string(c.tick) +
                                           ", ahead of the clock (" + std::to_string(step) + ")");
                            return;
                          }
                          Held& hd = held_[c.drone_id - 1];
                          if (c.tick < hd.stamp) {
                            ++stale_;
                            return;
                          }
                          hd.u = to_vec(c);
                          hd.stamp = c.tick;
                          age_.Add((step - c.tick) * step_s_);
                          if (step - c.tick > timeout_steps_) ++expired_;  // too old to fly already
                        });
  }

  /// The velocity drone i (0-based) flies over physics step `step`: its command while fresh and
  /// `may_fly`, else zero (a hover), counted.
  Vec Flown(int i, std::int64_t step, bool may_fly = true) {
    Held& c = held_[i];
    const bool fresh = may_fly && c.stamp >= 0 && step - c.stamp <= timeout_steps_;
    if (!fresh && c.flown) {
      ++timed_out_;
      spdlog::warn("drone {}: its command of step {} is {} s old at step {}: braking to a hover",
                   i + 1, c.stamp, (step - c.stamp) * step_s_, step);
    }
    c.flown = fresh;
    if (!fresh) ++steps_hovered_;
    return fresh ? c.u : Vec::Zero();
  }

  std::int64_t timed_out() const { return timed_out_; }
  std::int64_t expired() const { return expired_; }

  /// commands_timed_out, commands_expired_on_arrival, drone_steps_hovered, stale_commands and
  /// command_age_ms, into `figures`.
  void AddFigures(nlohmann::json* figures) {
    (*figures)["commands_timed_out"] = timed_out_;
    (*figures)["commands_expired_on_arrival"] = expired_;
    (*figures)["drone_steps_hovered"] = steps_hovered_;
    (*figures)["stale_commands"] = stale_;
    (*figures)["command_age_ms"] = age_.Summary();
  }

 private:
  struct Held {
    Vec u = Vec::Zero();
    std::int64_t stamp = -1;  // −1: none yet
    bool flown = false;       // false: timed out (or none yet), the drone hovers
  };
  std::vector<Held> held_;
  std::int64_t timeout_steps_;
  double step_s_;
  std::int64_t timed_out_ = 0, expired_ = 0, stale_ = 0, steps_hovered_ = 0;
  realtime::Quantiles age_;  // at arrival, simulated seconds
};

/// The mission's clock on the wall clock: physics step s is due at wall time s·h / rate from the
/// start (or from the logged step a resumed simulator goes on from).
class PhysicsClock {
 public:
  PhysicsClock(double rate, double h, int steps_per_pose, std::int64_t start_step)
      : clock_(rate, Clock::now() - std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(start_step * h / rate))),
        step_s_(h),
        per_pose_(steps_per_pose) {}

  /// Runs every physics step due by now (up to `last_step`), `physics()` each advancing *step by
  /// one; after each that ends a pose period, `round()`. Steps behind the wall clock are caught
  /// up, not skipped; a round out more than one pose period after its stamp is a deadline miss.
  template <typename Physics, typename Round>
  void CatchUp(std::int64_t* step, std::int64_t last_step, Physics&& physics, Round&& round) {
    const auto now = Clock::now();
    const std::int64_t due =
        std::min(last_step, static_cast<std::int64_t>(std::floor(clock_.Now(now) / step_s_)));
    while (*step < due) {
      lateness_.Add(clock_.Now(now) - (*step + 1) * step_s_);  // ≥ 0
      physics();
      if (*step % per_pose_ == 0 || *step == last_step) {
        if (clock_.Now(Clock::now()) - *step * step_s_ > per_pose_ * step_s_) ++deadline_misses_;
        round();
      }
    }
  }

  /// Waits for the next step's wall time, or for a sample, 20 ms at most.
  void WaitForNext(dds::Notifier& notifier, std::int64_t step) const {
    const auto wake = clock_.WallAt((step + 1) * step_s_);
    notifier.WaitFor(
        std::chrono::duration_cast<std::chrono::microseconds>(std::clamp<Clock::duration>(
            wake - Clock::now(), Clock::duration::zero(), std::chrono::milliseconds(20))));
  }

  std::int64_t deadline_misses() const { return deadline_misses_; }
  void AddFigures(nlohmann::json* figures) {
    (*figures)["deadline_misses"] = deadline_misses_;
    (*figures)["step_lateness_ms"] = lateness_.Summary();
  }

 private:
  realtime::SimClock clock_;
  double step_s_;
  int per_pose_;
  std::int64_t deadline_misses_ = 0;
  realtime::Quantiles lateness_;  // wall lateness of each physics step, simulated seconds
};

/// The final pose round and the clock's end may be lost like any other: said again every 100 ms
/// until no pose has a reader left (every agent and the coordinator have gone), bounded by twice
/// the lease and a second. `say_done()` publishes the clock's end.
template <typename SayDone>
void RepeatLastRound(dds::Participant& participant, dds::Notifier& notifier,
                     dds::PerDroneWriter<msg::PosePubSubType>& pose_writer,
                     const std::vector<msg::Pose>& last_round, SayDone&& say_done) {
  const int n = static_cast<int>(last_round.size());
  const auto end_by = Clock::now() + 2 * participant.liveliness_lease() + std::chrono::seconds(1);
  auto next_repeat = Clock::now() + std::chrono::milliseconds(100);
  auto anyone_left = [&] {
    for (int i = 1; i <= n; ++i)
      if (pose_writer.matched(i) > 0) return true;
    return false;
  };
  while (anyone_left() && Clock::now() < end_by && !process::StopRequested()) {
    if (Clock::now() > next_repeat) {
      for (int i = 0; i < n; ++i) pose_writer.Write(i + 1, last_round[i]);
      say_done();
      next_repeat = Clock::now() + std::chrono::milliseconds(100);
    }
    notifier.WaitFor(std::chrono::milliseconds(20));
  }
  pose_writer.WaitForAcks(std::chrono::milliseconds(1000));
}

/// The smallest distance between two of `p` (infinity for fewer than two).
template <typename Vec>
double MinSeparation(const std::vector<Vec>& p) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) d = std::min(d, (p[i] - p[j]).norm());
  return d;
}

}  // namespace vantage::simulator::realtime_parts
