// What the two real-time agents share (realtime_agent.hpp: the angle-aware mission,
// realtime_cao_agent.hpp: the cao mission): the control timer, the wait for the simulator's
// first pose, and leaving by the clock's word. The missions differ only in what a firing
// computes from the newest data.
#pragma once

#include <spdlog/spdlog.h>

#include <chrono>
#include <optional>

#include "common/dds/convert.hpp"
#include "common/dds/mission_link.hpp"
#include "common/process.hpp"
#include "common/realtime.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::agent::realtime_loop {

using realtime::Clock;

/// The agent's own timer: a firing every dt / rate of wall time. A firing more than one period
/// late counts as a deadline miss, and the timer then restarts from now.
class ControlTimer {
 public:
  ControlTimer(double dt_s, double rate)
      : wall_(rate),
        period_(std::chrono::duration_cast<Clock::duration>(
            std::chrono::duration<double>(dt_s / rate))),
        next_(Clock::now()) {}

  /// Whether a firing is due at `now` (and counts it).
  bool Due(Clock::time_point now) {
    if (now < next_) return false;
    ++firings_;
    if (last_) periods_.Add(wall_.Sim(now - *last_));
    last_ = now;
    next_ += period_;
    if (now - next_ > period_) {
      ++misses_;
      next_ = now + period_;
    }
    return true;
  }
  /// Waits for the next firing, or for a sample, 20 ms at most.
  void Wait(dds::Notifier& notifier) const {
    notifier.WaitFor(
        std::chrono::duration_cast<std::chrono::microseconds>(std::clamp<Clock::duration>(
            next_ - Clock::now(), Clock::duration::zero(), std::chrono::milliseconds(20))));
  }
  /// Simulated seconds in a wall duration, at the mission's rate.
  double Sim(Clock::duration d) const { return wall_.Sim(d); }

  /// firings, deadline_misses and control_period_ms, into `figures`.
  void AddFigures(nlohmann::json* figures) {
    (*figures)["firings"] = firings_;
    (*figures)["deadline_misses"] = misses_;
    (*figures)["control_period_ms"] = periods_.Summary();
  }

 private:
  realtime::SimClock wall_;
  Clock::duration period_;
  Clock::time_point next_;
  std::optional<Clock::time_point> last_;
  std::int64_t firings_ = 0, misses_ = 0;
  realtime::Quantiles periods_;
};

/// Before the first pose: the agent's ready state, said every 250 ms (the simulator's start-up
/// barrier waits for it). After it: the stall time-out without a pose (wall time) means the
/// simulator is gone. Returns an exit code when the agent must stop.
class SimulatorWatch {
 public:
  explicit SimulatorWatch(double stall_s)
      : stall_(
            std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(stall_s))) {}

  void Heard(Clock::time_point received) { heard_ = received; }

  std::optional<int> Check(Clock::time_point now,
                           dds::Writer<msg::AgentStatePubSubType>& state_writer,
                           const dds::AgentStateData& state) {
    if (now - heard_.value_or(started_) > stall_) {
      spdlog::error("no pose from the simulator for {} s: stopping",
                    std::chrono::duration<double>(now - heard_.value_or(started_)).count());
      return process::kExitTimeout;
    }
    if (!heard_ && now > next_ready_) {
      state_writer.Write(dds::ToMsg(state));
      next_ready_ = now + std::chrono::milliseconds(250);
    }
    return std::nullopt;
  }

 private:
  Clock::duration stall_;
  Clock::time_point started_ = Clock::now(),
                    next_ready_ = Clock::now() + std::chrono::milliseconds(250);
  std::optional<Clock::time_point> heard_;
};

/// The newest pose of drone `id`, with when Fast DDS delivered it (its age is measured from
/// there); every pose heard tells the watch the simulator is there.
struct NewestPose {
  std::optional<dds::PoseData> pose;
  Clock::time_point received{};

  void Drain(dds::Reader<msg::PosePubSubType>& reader, const dds::Limits& limits,
             dds::DropCounter& drops, int id, SimulatorWatch& watch) {
    dds::DrainValidSamples(reader, limits, drops, dds::topic::kPose,
                           [&](const dds::PoseData& d, const auto& sm) {
                             if (d.drone_id == id && (!pose || d.tick > pose->tick)) {
                               pose = d;
                               received = sm.received;
                               watch.Heard(sm.received);
                             }
                           });
  }
};

/// The simulator's clock says the mission is over (`end`): logs the agent's figures, says the
/// agent is done (leaving by the clock's word: not lost) and returns the exit code.
inline int Leave(const dds::ClockData& end, const nlohmann::json& figures,
                 dds::AgentStateData* state, dds::Writer<msg::AgentStatePubSubType>& state_writer,
                 dds::DropCounter& drops) {
  const bool ok = end.state == dds::RunState::kDone;
  spdlog::info("the simulator's clock says the mission {} at step {} (t = {} s): leaving",
               ok ? "is complete" : "was aborted", end.tick, end.t_s);
  realtime::LogFigures(figures);
  state->status = dds::AgentStatus::kDone;
  state_writer.Write(dds::ToMsg(*state));
  state_writer.WaitForAcks(std::chrono::milliseconds(1000));
  dds::LogFinalCounts(drops, 0);
  return ok ? process::kExitOk : process::kExitTimeout;
}

}  // namespace vantage::agent::realtime_loop
