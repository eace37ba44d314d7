#include "agent/realtime_cao_agent.hpp"

#include <spdlog/spdlog.h>

#include <limits>
#include <optional>

#include "agent/mission_end.hpp"
#include "agent/realtime_loop.hpp"
#include "common/core/cao_flight.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/impairment.hpp"
#include "common/process.hpp"
#include "common/realtime.hpp"
#include "common/realtime_driver.hpp"

namespace vantage::agent {

using realtime::Clock;

// A flight that has not come arrive_m closer to its waypoint for this many control periods is
// blocked (the collision barrier holds it behind another robot): it ends where it stands.
constexpr int kBlockedPeriods = 20;

namespace {

// The cao mission's agent in real time: a role of realtime::Drive. Its tick is Fire: at each
// firing of its own timer, from the newest pose, the flight towards the newest waypoint (with
// the delay margin for the pose's age) or the end of that flight (there, late, or blocked), and
// the state and command stamped with the pose's step. Its parts: the newest pose and waypoint,
// the flight's progress, the watch on the simulator, the figures.
class RealTimeCaoAgent {
 public:
  RealTimeCaoAgent(const AgentLinks& io, dds::Reader<msg::WaypointPubSubType>& wp_reader)
      : io_(io),
        wp_reader_(wp_reader),
        scenario_(io.s),
        cao_(scenario_.cao),
        rt_(scenario_.real_time),
        dt_(cao_.flight.dt_s),
        v_(cao_.flight.speed_limit_mps),
        max_flight_s_(cao_.max_ticks_per_iteration * dt_),
        blocked_s_(kBlockedPeriods * dt_),
        timer_(dt_, rt_.rate),
        watch_(scenario_.AgentGiveUp()) {
    state_.drone_id = io.id;
    state_.tick = -1;
    state_.status = dds::AgentStatus::kReady;
    state_.p = cao_.starts[io.id - 1].head<2>();
    state_.z = cao_.starts[io.id - 1].z();
  }

  int Run() {
    io_.state_writer.Write(dds::ToMsg(state_));
    spdlog::info(
        "cao mission '{}' in real time: robot {} of {} ready, control period {} s ({} s of wall "
        "time)",
        scenario_.name, io_.id, cao_.starts.size(), dt_, dt_ / rt_.rate);
    started_ = Clock::now();
    return realtime::Drive(*this, io_.notifier);
  }

  // --- realtime::Drive's role ---

  std::optional<int> Drain() {
    newest_.Drain(io_.pose_reader, io_.limits, io_.drops, io_.id, watch_);
    dds::DrainValid(wp_reader_, io_.limits, io_.drops, dds::topic::kWaypoint,
                    [&](const dds::WaypointData& d) {
                      if (d.drone_id == io_.id && (!wp_ || d.iteration > wp_->iteration)) {
                        wp_ = d;
                        flight_started_ = SimNow(Clock::now());
                        best_gap_ = std::numeric_limits<double>::infinity();
                        progress_at_ = flight_started_;
                        ++flights_;
                      }
                    });
    if (io_.second_flyer.Stop(io_.state_reader, io_.state_writer.handle(), io_.limits))
      return process::kExitBadInput;
    if (const auto e = io_.end.Poll()) {
      nlohmann::json figures = {{"role", "agent"},
                                {"drone", io_.id},
                                {"commands", commands_},
                                {"firings_without_data", without_data_},
                                {"flights", flights_},
                                {"flights_ended_by_deadline", deadlines_},
                                {"flights_ended_blocked", blocks_},
                                {"pose_age_ms", pose_age_.Summary()}};
      timer_.AddFigures(&figures);
      return realtime_loop::Leave(*e, figures, &state_, io_.state_writer, io_.drops);
    }
    return watch_.Check(Clock::now(), io_.state_writer, state_);
  }

  // A firing: the flight's command from the newest pose.
  realtime::Turn Fire(Clock::time_point now) {
    if (!timer_.Due(now)) return realtime::Turn::kGoingOn;
    if (!newest_.pose) {
      ++without_data_;
      return realtime::Turn::kGoingOn;
    }
    const double age = timer_.Sim(now - newest_.received);
    pose_age_.Add(age);
    const core::Vec3 p(newest_.pose->p.x(), newest_.pose->p.y(), newest_.pose->z);
    const core::Vec3 u =
        wp_ && reached_ < wp_->iteration ? Fly(p, age, SimNow(now)) : core::Vec3::Zero();
    state_.tick = newest_.pose->tick;
    state_.p = p.head<2>();
    state_.z = p.z();
    state_.heading_to = wp_ ? wp_->iteration : -1;
    state_.at_iteration = reached_;
    const bool final = wp_ && wp_->final && reached_ >= wp_->iteration;
    if (final && state_.status != dds::AgentStatus::kDone)
      spdlog::info("final waypoint reached at step {}", newest_.pose->tick);
    state_.status = final ? dds::AgentStatus::kDone : dds::AgentStatus::kRunning;
    io_.state_writer.Write(dds::ToMsg(state_));
    io_.cmd_writer.Write(
        dds::ToMsg(dds::CommandData{io_.id, newest_.pose->tick, u.head<2>(), u.z()}));
    ++commands_;
    return realtime::Turn::kGoingOn;
  }

  void Wait(dds::Notifier& notifier) { timer_.Wait(notifier); }
  int Stopped() { return process::kExitStopped; }
  int Ended() { return process::kExitOk; }  // an agent leaves by the simulator's clock (Drain)

 private:
  double SimNow(Clock::time_point t) const {
    return timer_.Sim(t - started_);
  }  // this agent's clock

  // The flight towards the waypoint from p (the pose `age` old) at this agent's time t: the
  // command, or zero once the flight ends (there; not within max_ticks_per_iteration; or no
  // progress of arrive_m for kBlockedPeriods, the collision barrier holding the robot).
  core::Vec3 Fly(const core::Vec3& p, double age, double t) {
    const double gap = (p - wp_->p).norm();
    if (gap < best_gap_ - cao_.arrive_m) {
      best_gap_ = gap;
      progress_at_ = t;
    }
    const bool there = gap <= cao_.arrive_m;
    const bool late = t - flight_started_ >= max_flight_s_;
    const bool blocked = t - progress_at_ >= blocked_s_;
    if (there || late || blocked) {
      reached_ = wp_->iteration;
      if (!there) {
        ++(late ? deadlines_ : blocks_);
        spdlog::warn(
            "waypoint {}: {} ({:.3f} m short): taken as reached", wp_->iteration,
            late ? fmt::format("not reached within {} s", max_flight_s_)
                 : fmt::format("no progress for {} s (the collision barrier holds the robot)",
                               blocked_s_),
            gap);
      }
      return core::Vec3::Zero();
    }
    others_.clear();
    for (const dds::PoseData::Other& o : newest_.pose->others)
      others_.emplace_back(o.p.x(), o.p.y(), o.z);
    core::FlightParams f = cao_.flight;
    f.d_r += realtime::CollisionMargin3D(v_, age, dt_, rt_.command_timeout_s);
    return core::FlightCommand(p, wp_->p, others_, f);
  }

  const AgentLinks io_;
  dds::Reader<msg::WaypointPubSubType>& wp_reader_;
  const config::Scenario& scenario_;
  const config::CaoSetup& cao_;
  const config::RealTimeSpec& rt_;
  const double dt_, v_, max_flight_s_, blocked_s_;
  realtime_loop::ControlTimer timer_;
  realtime_loop::SimulatorWatch watch_;
  Clock::time_point started_ = Clock::now();
  dds::AgentStateData state_;
  // The newest pose (with when Fast DDS delivered it) and waypoint.
  realtime_loop::NewestPose newest_;
  std::optional<dds::WaypointData> wp_;
  std::int64_t reached_ = -1;
  // The current flight: when it began, its closest approach so far and when that last improved.
  double flight_started_ = 0.0;
  double best_gap_ = std::numeric_limits<double>::infinity(), progress_at_ = 0.0;
  realtime::Quantiles pose_age_;
  std::int64_t commands_ = 0, without_data_ = 0, flights_ = 0, deadlines_ = 0, blocks_ = 0;
  std::vector<core::Vec3> others_;
};

}  // namespace

int RunRealTimeCaoAgent(const AgentLinks& io, dds::Reader<msg::WaypointPubSubType>& wp_reader) {
  RealTimeCaoAgent agent(io, wp_reader);
  return agent.Run();
}

}  // namespace vantage::agent
