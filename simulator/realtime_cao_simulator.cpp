#include "simulator/realtime_cao_simulator.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <limits>
#include <set>

#include "common/cao_inprocess.hpp"
#include "common/core/cao_flight.hpp"
#include "common/core/visibility.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/impairment.hpp"
#include "common/process.hpp"
#include "common/realtime.hpp"
#include "common/realtime_driver.hpp"
#include "common/repair.hpp"
#include "simulator/cao_observation.hpp"
#include "simulator/realtime_parts.hpp"
#include "simulator/startup.hpp"
#include "simulator/state_log.hpp"

namespace vantage::simulator {
namespace {

using realtime::Clock;
using realtime_parts::MinSeparation;

// What each robot's newest state says (its agent's word).
struct Said {
  std::int64_t at_iteration = -1;
  std::int64_t heading_to = -1;
};

// The cao mission's simulator in real time: a role of realtime::Drive. Its tick is PhysicsStep
// (each robot flies its command while it is fresh; a robot done hovers for good; the flight
// stack refuses what would break a constraint); Fire runs the sensors once the whole team says
// it stands on the waypoint (Observe), says the observations again while a robot has not headed
// past them, and runs every physics step due on the wall clock with a pose round after each
// pose period. Its parts: the command mailbox, the physics clock, what each agent said, the
// state log, the watch over a team whose agents are all lost.
class RealTimeCaoSimulator {
 public:
  explicit RealTimeCaoSimulator(const SimulatorLinks& io)
      : io_(io),
        scenario_(io.mission.scenario),
        cao_(scenario_.cao),
        rt_(scenario_.real_time),
        truth_(mission::CaoTerrain(scenario_)),
        visibility_(mission::VisibilityFor(cao_, truth_.grid().size())),
        cons_(mission::CaoConstraintsFor(cao_, truth_.grid())),
        drones_(static_cast<int>(cao_.starts.size())),
        step_s_(1.0 / rt_.physics_hz),
        limits_(dds::LimitsFor(scenario_)),
        drops_("simulator"),
        obs_writer_(io.participant, dds::topic::kObservation, dds::qos::Lockstep()),
        alive_(io.participant, drones_, 2 * io.participant.liveliness_lease()),
        p_(cao_.starts),
        said_(static_cast<std::size_t>(drones_) + 1),
        commands_(drones_,
                  static_cast<std::int64_t>(std::floor(rt_.command_timeout_s * rt_.physics_hz)),
                  step_s_),
        last_round_(static_cast<std::size_t>(drones_)),
        obs_repair_(std::chrono::milliseconds(20), std::chrono::milliseconds(250),
                    io.participant.liveliness_lease()),
        all_lost_(scenario_.stall_timeout_s) {
    dds::ApplyNetwork(scenario_.network, "simulator", rt_.rate);
    spdlog::info(
        "cao mission '{}' ({}) in real time at rate {}: {} robots over a {}x{} terrain, physics at "
        "{} Hz, "
        "poses at {} Hz, commands time out after {} s",
        scenario_.name, io_.mission.mission_id, rt_.rate, drones_, truth_.grid().nx(),
        truth_.grid().ny(), rt_.physics_hz, rt_.pose_hz, rt_.command_timeout_s);
  }

  int Run() {
    bool resumed = false;
    if (const auto code = Start(&resumed)) return *code;
    min_sep_ =
        std::min(min_sep_, MinSeparation(p_));  // a resumed one: the whole run's, from its log
    last_obs_t_ = step_ * step_s_;
    clock_.emplace(rt_.rate, step_s_, rt_.steps_per_pose(), step_);
    PublishPoses(step_);
    PublishClock(step_, dds::RunState::kRunning);
    if (resumed && obs_pending_ >= 0)
      SendObservations(obs_pending_);  // the coordinator may not have them
    // A resumed simulator learns who is alive afresh, as the lockstep one does (cao_simulator.cpp).
    in_grace_ = resumed;
    grace_end_ = Clock::now() + std::chrono::seconds(5);
    return realtime::Drive(*this, io_.notifier);
  }

  // --- realtime::Drive's role ---

  std::optional<int> Drain() {
    dds::DrainAgentStates(
        io_.state_reader, limits_, drops_, alive_,
        [&](const dds::AgentStateData& st, const auto& publication) {
          if (Saw(st.drone_id, publication, st.status == dds::AgentStatus::kDone)) {
            spdlog::info("agent {} is back at step {}: its commands are flown again", st.drone_id,
                         step_);
          }
          TakeState(st);
        });
    std::vector<int> gone = alive_.Apply(io_.state_reader.DrainLiveliness());
    if (in_grace_ &&
        Clock::now() > grace_end_) {  // an agent that died while we were down never speaks
      in_grace_ = false;
      for (int d : alive_.MarkUnseenLost()) gone.push_back(d);
    }
    for (int d : gone) {
      if (done_.count(d)) continue;
      spdlog::warn(
          "agent {} lost (liveliness lapsed) at step {}: its robot hovers once its last command "
          "times out",
          d, step_);
    }
    commands_.Drain(io_.cmd_reader, limits_, drops_, alive_, step_, [](const dds::CommandData& cd) {
      return core::Vec3(cd.u.x(), cd.u.y(), cd.uz);
    });
    // Every one lost and none done for half the stall time-out: nobody can fly, the mission fails.
    if (!Settled(true) &&
        all_lost_.Expired(Settled(false), "step " + std::to_string(step_), next_obs_)) {
      PublishClock(step_, dds::RunState::kAborted);
      return process::kExitFailure;
    }
    return std::nullopt;
  }

  realtime::Turn Fire(realtime::Clock::time_point) {
    // The end: every robot done, or lost with one done at least.
    if (Settled(true)) return realtime::Turn::kEnded;
    if (TeamArrived() &&
        done_.empty()) {  // the team stands on waypoint next_obs: the sensors report
      obs_p_ = p_;
      obs_member_.assign(static_cast<std::size_t>(drones_), 0);
      for (int i = 0; i < drones_; ++i) obs_member_[i] = alive_.live(i + 1) && !done_.count(i + 1);
      obs_pending_ = next_obs_;
      arrival_s_.Add(step_ * step_s_ - last_obs_t_);
      last_obs_t_ = step_ * step_s_;
      ++next_obs_;
      SendObservations(obs_pending_);
      obs_repair_.Progress(Clock::now());
    }
    RepairObservations();
    clock_->CatchUp(
        &step_, std::numeric_limits<std::int64_t>::max(), [&] { PhysicsStep(); },
        [&] {
          PublishPoses(step_);
          PublishClock(step_, dds::RunState::kRunning);
        });
    return realtime::Turn::kGoingOn;
  }

  void Wait(dds::Notifier& notifier) { clock_->WaitForNext(notifier, step_); }

  int Stopped() {
    PublishClock(step_, dds::RunState::kAborted);
    return process::kExitStopped;
  }

  int Ended() {
    PublishPoses(step_);
    PublishClock(step_, dds::RunState::kDone);
    realtime_parts::RepeatLastRound(io_.participant, io_.notifier, io_.pose_writer, last_round_,
                                    [&] { PublishClock(step_, dds::RunState::kDone); });
    obs_writer_.WaitForAcks(std::chrono::milliseconds(1000));
    io_.clock_writer.WaitForAcks(std::chrono::milliseconds(1000));
    spdlog::info(
        "cao mission complete at step {} (t = {} s): {} observations, {} constraint violations, {} "
        "commands "
        "timed out, {} steps refused as unsafe, min separation {:.4f} m",
        step_, step_ * step_s_, next_obs_, violations_, commands_.timed_out(), refused_, min_sep_);
    nlohmann::json figures = {{"role", "simulator"},
                              {"physics_steps", step_},
                              {"observations", next_obs_},
                              {"constraint_violations", violations_},
                              {"refused_steps", refused_},
                              {"min_separation_m", min_sep_},
                              {"iteration_s", arrival_s_.Summary(1.0)}};
    commands_.AddFigures(&figures);
    clock_->AddFigures(&figures);
    realtime::LogFigures(figures);
    dds::LogFinalCounts(drops_, obs_repair_.count());
    return process::kExitOk;
  }

 private:
  // --- the tick ---

  void PhysicsStep() {
    core::Configuration next(p_.size());
    for (int i = 0; i < drones_; ++i) {  // a robot done hovers for good
      next[i] = core::StepKinematics3(p_[i], commands_.Flown(i, step_, !done_.count(i + 1)),
                                      cao_.flight.speed_limit_mps, step_s_);
    }
    refused_ += core::RefuseUnsafe(truth_, cons_, p_, &next);
    violations_ += core::CountViolations(truth_, cons_, p_, next);
    p_ = std::move(next);
    ++step_;
    min_sep_ = std::min(min_sep_, MinSeparation(p_));
  }

  // Every robot done or lost (`with_done`: and one done at least).
  bool Settled(bool with_done) const {
    int settled = 0;
    for (int i = 1; i <= drones_; ++i) settled += done_.count(i) || !alive_.live(i);
    return settled == drones_ && (!with_done || !done_.empty());
  }
  // Every robot whose agent is live and not done says it stands on waypoint next_obs.
  bool TeamArrived() const {
    int flying = 0;
    for (int i = 1; i <= drones_; ++i) {
      if (done_.count(i) || !alive_.live(i)) continue;
      ++flying;
      if (said_[i].at_iteration < next_obs_) return false;
    }
    return flying > 0;
  }
  void TakeState(const dds::AgentStateData& st) {
    Said& w = said_[st.drone_id];
    w.at_iteration = std::max(w.at_iteration, st.at_iteration);
    w.heading_to = std::max(w.heading_to, st.heading_to);
    if (st.status == dds::AgentStatus::kDone && done_.insert(st.drone_id).second) {
      spdlog::info("robot {} is done (on its final waypoint) at step {}: it hovers there",
                   st.drone_id, step_);
    }
  }

  // --- the outbox ---

  void PublishClock(std::int64_t step, dds::RunState state) {
    io_.clock_writer.Write(dds::ToMsg(
        dds::ClockData{step, static_cast<double>(step) * step_s_, state, alive_.live_count()}));
  }
  void PublishPoses(std::int64_t at) {
    Checkpoint(at);
    dds::PoseData d;
    d.tick = at;
    for (int i = 0; i < drones_; ++i) {
      d.drone_id = i + 1;
      d.p = p_[i].head<2>();
      d.z = p_[i].z();
      d.member = alive_.live(i + 1);
      d.others.clear();
      for (int j = 0; j < drones_; ++j)
        if (j != i)
          d.others.push_back(
              {j + 1, p_[j].head<2>(), alive_.live(j + 1), p_[j].z(), said_[j + 1].heading_to});
      last_round_[i] = dds::ToMsg(d);
      io_.pose_writer.Write(i + 1, last_round_[i]);
    }
  }
  void SendObservations(std::int64_t iteration) {
    for (int i = 0; i < drones_; ++i) {
      obs_writer_.Write(
          dds::ToMsg(Observe(truth_, obs_p_[i], i + 1, cao_.range_m, visibility_, iteration, step_,
                             violations_, obs_member_[i] != 0, &cells_)));
    }
  }
  // The last observations, said again while a live robot has not headed past them.
  void RepairObservations() {
    if (obs_pending_ < 0) return;
    bool all_headed = true;
    for (int i = 1; i <= drones_ && all_headed; ++i)
      all_headed = done_.count(i) || !alive_.live(i) || said_[i].heading_to > obs_pending_;
    if (all_headed) {
      obs_pending_ = -1;
    } else if (obs_repair_.Due(Clock::now())) {
      if (obs_repair_.count() % 20 == 1) {
        spdlog::info(
            "observation {}: a robot has not headed for the next waypoint yet: said again ({} "
            "repairs so far)",
            obs_pending_, obs_repair_.count());
      }
      SendObservations(obs_pending_);
    }
  }

  // --- the state log and the start ---

  bool Saw(int id, const eprosima::fastdds::dds::InstanceHandle_t& publication, bool said_done) {
    return dds::SawAgent(log_, kAgentRecord, alive_, id, publication, said_done);
  }
  void Checkpoint(std::int64_t at) {
    if (!log_) return;
    const std::vector<std::int32_t> d(done_.begin(), done_.end());
    wal::Encoder e;
    e.Put(at).Put(next_obs_).Put(violations_).PutVector(Flatten(p_)).PutVector(d).Put(obs_pending_);
    if (obs_pending_ >= 0) e.PutVector(Flatten(obs_p_));
    e.PutVector(obs_member_);
    e.Put(min_sep_).Put(refused_);  // the whole run's figures survive a restart
    log_->Append(kTickRecord, e);
  }
  // Opens (or resumes) the state log; on a fresh start, waits for every agent.
  std::optional<int> Start(bool* resumed) {
    if (!io_.state_dir.empty()) {
      const int opened = OpenStateLog(
          io_.state_dir, io_.resume, io_.mission, &log_, resumed,
          [&](wal::Decoder& d) {
            step_ = d.Get<std::int64_t>();
            next_obs_ = d.Get<std::int64_t>();
            violations_ = d.Get<std::int64_t>();
            p_ = Unflatten(d.GetVector<double>(), drones_);
            done_.clear();
            for (int id : d.GetVector<std::int32_t>()) done_.insert(id);
            obs_pending_ = d.Get<std::int64_t>();
            obs_p_ = obs_pending_ >= 0 ? Unflatten(d.GetVector<double>(), drones_) : obs_p_;
            obs_member_ = d.GetVector<std::uint8_t>();
            min_sep_ = d.Get<double>();
            refused_ = d.Get<std::int64_t>();
          },
          &alive_);
      if (opened != process::kExitOk) return opened;
    } else if (io_.resume) {
      spdlog::error("--resume needs --state-dir (where the simulator's log is)");
      return process::kExitBadInput;
    }
    if (*resumed) {
      spdlog::info(
          "resumed at step {} (t = {} s), {} observations sent: the robots held their positions "
          "meanwhile",
          step_, step_ * step_s_, next_obs_);
      return std::nullopt;
    }
    PublishClock(0, dds::RunState::kWaiting);
    const StartUp up = StartTeam(
        io_.state_reader, io_.notifier, limits_, drops_, alive_, drones_, scenario_,
        [&](const dds::AgentStateData& st, const auto& publication) {
          Saw(st.drone_id, publication, false);
        },
        [&] { PublishClock(0, dds::RunState::kAborted); });
    if (up.code != process::kExitOk) return up.code;
    return std::nullopt;
  }

  const SimulatorLinks io_;
  const config::Scenario& scenario_;
  const config::CaoSetup& cao_;
  const config::RealTimeSpec& rt_;
  const core::HeightMap truth_;
  const core::VisibilityMethod visibility_;
  const core::CaoConstraints cons_;
  const int drones_;
  const double step_s_;
  const dds::Limits limits_;
  dds::DropCounter drops_;
  dds::Writer<msg::ObservationPubSubType> obs_writer_;
  dds::LivenessTracker alive_;
  std::optional<wal::Writer> log_;
  bool in_grace_ = false;
  Clock::time_point grace_end_ = Clock::now();
  // The state: positions, step, observations sent, violations, who is done, what each said.
  core::Configuration p_;
  std::int64_t step_ = 0, next_obs_ = 0, violations_ = 0;
  std::set<int> done_;  // its agent said done: hovers for good
  std::vector<Said> said_;
  // The last observations sent, while a live robot has not headed past them (said again).
  std::int64_t obs_pending_ = -1;
  core::Configuration obs_p_;
  std::vector<std::uint8_t> obs_member_;
  std::vector<int> cells_;
  realtime_parts::CommandMailbox<core::Vec3> commands_;
  std::optional<realtime_parts::PhysicsClock> clock_;
  std::vector<msg::Pose> last_round_;
  std::int64_t refused_ = 0;
  double min_sep_ = std::numeric_limits<double>::infinity(), last_obs_t_ = 0.0;
  realtime::Quantiles arrival_s_;
  lockstep::RepairTimer obs_repair_;
  AllLostWatch all_lost_;
};

}  // namespace

int RunRealTimeCaoSimulator(const SimulatorLinks& io) {
  RealTimeCaoSimulator simulator(io);
  return simulator.Run();
}

}  // namespace vantage::simulator
