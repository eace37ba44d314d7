#include "simulator/realtime_simulator.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <limits>

#include "common/core/angle_aware.hpp"
#include "common/core/safety_filter.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/impairment.hpp"
#include "common/process.hpp"
#include "common/realtime.hpp"
#include "common/realtime_driver.hpp"
#include "simulator/realtime_parts.hpp"
#include "simulator/startup.hpp"
#include "simulator/state_log.hpp"

namespace vantage::simulator {

using realtime_parts::MinSeparation;

namespace {

// The angle-aware mission's simulator in real time: a role of realtime::Drive. Its tick is
// PhysicsStep (each drone flies its command while it is fresh, through the dynamics and the
// safety filter); Fire runs every step due on the wall clock and a pose round after each pose
// period. Its parts: the command mailbox (freshness and time-outs, realtime_parts.hpp), the
// physics clock, the state log, the last round (said again at the end).
class RealTimeSimulator {
 public:
  explicit RealTimeSimulator(const SimulatorLinks& io)
      : io_(io),
        scenario_(io.mission.scenario),
        rt_(scenario_.real_time),
        drones_(scenario_.drone_count()),
        step_s_(1.0 / rt_.physics_hz),
        last_step_(std::llround(static_cast<double>(scenario_.ticks()) * scenario_.dt_s() *
                                rt_.physics_hz)),
        v_(scenario_.angle_aware.controller.speed_limit_mps),
        z_(scenario_.angle_aware.altitude_m),
        limits_(dds::LimitsFor(scenario_)),
        drops_("simulator"),
        alive_(io.participant, drones_, 2 * io.participant.liveliness_lease()),
        p_(scenario_.angle_aware.starts),
        vel_(static_cast<std::size_t>(drones_), core::Vec2::Zero()),
        commands_(drones_,
                  static_cast<std::int64_t>(std::floor(rt_.command_timeout_s * rt_.physics_hz)),
                  step_s_),
        last_round_(static_cast<std::size_t>(drones_)),
        fence_(core::FenceOf(scenario_.angle_aware)) {
    dds::ApplyNetwork(scenario_.network, "simulator", rt_.rate);
    spdlog::info(
        "mission '{}' ({}) in real time at rate {}: {} drones, {} s of physics at {} Hz, poses at "
        "{} Hz, "
        "commands time out after {} s",
        scenario_.name, io_.mission.mission_id, rt_.rate, drones_, last_step_ * step_s_,
        rt_.physics_hz, rt_.pose_hz, rt_.command_timeout_s);
  }

  int Run() {
    if (const auto code = Start()) return *code;
    min_sep_ =
        std::min(min_sep_, MinSeparation(p_));  // a resumed one: the whole run's, from its log
    // The clock reads step·h now (0 at the start, the logged round's step on --resume).
    clock_.emplace(rt_.rate, step_s_, rt_.steps_per_pose(), step_);
    PublishPoses(step_);
    PublishClock(step_, dds::RunState::kRunning);
    if (step_ >= last_step_) return Ended();  // resumed after the last step: only the end is left
    return realtime::Drive(*this, io_.notifier);
  }

  // --- realtime::Drive's role ---

  std::optional<int> Drain() {
    dds::DrainAgentStates(io_.state_reader, limits_, drops_, alive_,
                          [&](const dds::AgentStateData& st, const auto& publication) {
                            if (Saw(st.drone_id, publication)) {
                              spdlog::info(
                                  "agent {} is back at step {}: its commands are flown again",
                                  st.drone_id, step_);
                            }
                          });
    for (int d : alive_.Apply(io_.state_reader.DrainLiveliness())) {
      spdlog::warn(
          "agent {} lost (liveliness lapsed) at step {}: its drone hovers once its last command "
          "times out",
          d, step_);
    }
    commands_.Drain(io_.cmd_reader, limits_, drops_, alive_, step_,
                    [](const dds::CommandData& c) { return c.u; });
    return std::nullopt;
  }

  // Every physics step due by now, a pose round after each pose period.
  realtime::Turn Fire(realtime::Clock::time_point) {
    clock_->CatchUp(
        &step_, last_step_, [&] { PhysicsStep(); },
        [&] {
          PublishPoses(step_);
          PublishClock(step_, step_ == last_step_ ? dds::RunState::kDone : dds::RunState::kRunning);
        });
    return step_ >= last_step_ ? realtime::Turn::kEnded : realtime::Turn::kGoingOn;
  }

  void Wait(dds::Notifier& notifier) { clock_->WaitForNext(notifier, step_); }

  int Stopped() {
    PublishClock(step_, dds::RunState::kAborted);
    return process::kExitStopped;
  }

  // The last round is said again until its readers have it (realtime_parts.hpp); the figures.
  int Ended() {
    realtime_parts::RepeatLastRound(io_.participant, io_.notifier, io_.pose_writer, last_round_,
                                    [&] { PublishClock(step_, dds::RunState::kDone); });
    io_.clock_writer.WaitForAcks(std::chrono::milliseconds(1000));
    spdlog::info(
        "mission complete at step {} (t = {} s): {} commands timed out, {} too old on arrival, {} "
        "pose rounds "
        "late, {} steps unsafe ({} at the fence; {}), min separation {:.4f} m",
        step_, step_ * step_s_, commands_.timed_out(), commands_.expired(),
        clock_->deadline_misses(), unsafe_, unsafe_at_fence_,
        fence_.enforce ? "refused" : "flown: safety.filter is off", min_sep_);
    nlohmann::json figures = {{"role", "simulator"},
                              {"physics_steps", step_},
                              {"unsafe_steps", unsafe_},
                              {"refused_steps", fence_.enforce ? unsafe_ : 0},
                              {"refused_at_fence", fence_.enforce ? unsafe_at_fence_ : 0},
                              {"min_separation_m", min_sep_}};
    commands_.AddFigures(&figures);
    clock_->AddFigures(&figures);
    realtime::LogFigures(figures);
    dds::LogFinalCounts(drops_, 0);
    return process::kExitOk;
  }

 private:
  // One physics step: each drone flies its command while it is fresh, the filter, the step.
  void PhysicsStep() {
    std::vector<core::Vec2> next(p_.size());
    for (int i = 0; i < drones_; ++i) {
      const core::Vec2 u = commands_.Flown(i, step_);
      if (scenario_.tracker) {
        next[i] = p_[i];
        core::StepTracker(*scenario_.tracker, u, v_, step_s_, &next[i], &vel_[i]);
      } else {
        next[i] = core::StepKinematics(p_[i], u, v_, step_s_);
      }
    }
    int at_fence = 0;
    unsafe_ += core::RefuseUnsafe(p_, &next, fence_, &at_fence);
    unsafe_at_fence_ += at_fence;
    if (fence_.enforce) {
      for (int i = 0; i < drones_; ++i)
        if (next[i] == p_[i]) vel_[i] = core::Vec2::Zero();  // held by the filter: a hard stop
    }
    p_ = std::move(next);
    ++step_;
    min_sep_ = std::min(min_sep_, MinSeparation(p_));
  }

  void PublishClock(std::int64_t step, dds::RunState state) {
    io_.clock_writer.Write(dds::ToMsg(
        dds::ClockData{step, static_cast<double>(step) * step_s_, state, alive_.live_count()}));
  }
  void PublishPoses(std::int64_t at) {
    Checkpoint(at);
    dds::PoseData d;
    d.tick = at;
    d.z = z_;
    d.unsafe_steps = unsafe_;
    for (int i = 0; i < drones_; ++i) {
      d.drone_id = i + 1;
      d.p = p_[i];
      d.member = alive_.live(i + 1);
      d.others.clear();
      for (int j = 0; j < drones_; ++j)
        if (j != i) d.others.push_back({j + 1, p_[j], alive_.live(j + 1), z_});
      last_round_[i] = dds::ToMsg(d);
      io_.pose_writer.Write(i + 1, last_round_[i]);
    }
  }

  bool Saw(int id, const eprosima::fastdds::dds::InstanceHandle_t& publication) {
    return dds::SawAgent(log_, kAgentRecord, alive_, id, publication, false);
  }
  // The checkpoint (state_log.hpp): each pose round's step, positions and count of unsafe
  // steps, logged before the round goes out, and each agent's writer when first seen. --resume
  // goes on from the last round: the drones held their state while nothing flew them (a flight
  // controller's hover), and the clock goes on from that round's step, so no pose stamp repeats
  // a different place.
  void Checkpoint(std::int64_t at) {
    if (!log_) return;
    wal::Encoder e;
    e.Put(at).Put(static_cast<std::int32_t>(drones_));
    for (int i = 0; i < drones_; ++i) e.Put(p_[i].x()).Put(p_[i].y());
    e.Put(unsafe_).Put(unsafe_at_fence_).Put(min_sep_);
    log_->Append(kTickRecord, e);
  }

  // Opens (or resumes) the state log; on a fresh start, waits for every agent.
  std::optional<int> Start() {
    bool resumed = false;
    if (!io_.state_dir.empty()) {
      const int opened = OpenStateLog(
          io_.state_dir, io_.resume, io_.mission, &log_, &resumed,
          [&](wal::Decoder& d) {
            step_ = d.Get<std::int64_t>();
            if (d.Get<std::int32_t>() != drones_)
              throw std::runtime_error("a round record has the wrong number of drones");
            for (int i = 0; i < drones_; ++i) {
              p_[i].x() = d.Get<double>();
              p_[i].y() = d.Get<double>();
            }
            unsafe_ = d.Get<std::int64_t>();
            unsafe_at_fence_ = d.Get<std::int64_t>();
            min_sep_ = d.Get<double>();
          },
          &alive_);
      if (opened != process::kExitOk) return opened;
    } else if (io_.resume) {
      spdlog::error("--resume needs --state-dir (where the simulator's log is)");
      return process::kExitBadInput;
    }
    if (resumed) {
      spdlog::info("resumed at step {} (t = {} s): the drones held their positions meanwhile",
                   step_, step_ * step_s_);
      return std::nullopt;
    }
    PublishClock(0, dds::RunState::kWaiting);
    const StartUp up = StartTeam(
        io_.state_reader, io_.notifier, limits_, drops_, alive_, drones_, scenario_,
        [&](const dds::AgentStateData& st, const auto& publication) {
          Saw(st.drone_id, publication);
        },
        [&] { PublishClock(0, dds::RunState::kAborted); });
    if (up.code != process::kExitOk) return up.code;
    return std::nullopt;
  }

  const SimulatorLinks io_;
  const config::Scenario& scenario_;
  const config::RealTimeSpec& rt_;
  const int drones_;
  const double step_s_;
  const std::int64_t last_step_;
  const double v_, z_;
  const dds::Limits limits_;
  dds::DropCounter drops_;
  dds::LivenessTracker alive_;
  std::optional<wal::Writer> log_;
  // The state: positions, the tracker's velocities, the step.
  std::vector<core::Vec2> p_;
  std::vector<core::Vec2> vel_;
  std::int64_t step_ = 0;
  realtime_parts::CommandMailbox<core::Vec2> commands_;
  std::optional<realtime_parts::PhysicsClock> clock_;
  std::vector<msg::Pose> last_round_;
  const core::Geofence fence_;
  // Physics steps the safety filter found unsafe (refused, or flown with safety.filter off).
  std::int64_t unsafe_ = 0, unsafe_at_fence_ = 0;
  // The least separation at any physics step of the whole run (a restarted simulator takes
  // its predecessor's from the log, so the figure is not only its own segment's).
  double min_sep_ = std::numeric_limits<double>::infinity();
};

}  // namespace

int RunRealTimeSimulator(const SimulatorLinks& io) {
  RealTimeSimulator simulator(io);
  return simulator.Run();
}

}  // namespace vantage::simulator
