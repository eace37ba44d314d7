#include "coordinator/realtime_coordinator.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>

#include "common/core/angle_aware.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/impairment.hpp"
#include "common/dds/mission_link.hpp"
#include "common/inprocess.hpp"
#include "common/process.hpp"
#include "common/realtime.hpp"
#include "common/realtime_driver.hpp"
#include "common/run_record.hpp"
#include "common/wal.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::coordinator {

using realtime::Clock;

namespace {
// Write-ahead log records (state/realtime_coordinator.wal), after the mission record.
constexpr std::uint8_t kWalFold = 20;   // at, to, n, per drone: member, p, u, I, w, active, relaxed
constexpr std::uint8_t kWalFault = 21;  // a fault record (JSON)
constexpr std::uint8_t kWalSimulator = 22;  // the simulator's writer the role was pinned to

// The angle-aware mission's coordinator in real time: a role of realtime::Drive. Its tick is
// FoldTo: the held drones' cameras over the interval from the held pose to the newest one (the
// decay integrated exactly over it, at most hold_max_s of it; the rest was not observed and is
// counted). Fire publishes patches at time.patch_hz and metrics at 10 Hz, and ends the mission
// at the last pose. Its parts: the held pose (every drone's position and liveness), the agents'
// diagnostics, the write-ahead log and its replay (Resume), the run record.
class RealTimeCoordinator {
 public:
  RealTimeCoordinator(const CoordinatorOptions& options, const config::Scenario& s)
      : options_(options),
        scenario_(s),
        rt_(s.real_time),
        domain_(options.domain_id >= 0 ? options.domain_id : s.domain_id),
        drones_(s.drone_count()),
        step_s_(1.0 / rt_.physics_hz),
        v_(s.angle_aware.controller.speed_limit_mps),
        last_step_(std::llround(static_cast<double>(s.ticks()) * s.dt_s() * rt_.physics_hz)),
        core_(s.angle_aware, s.angle_points),
        // A patch is used up to its age later, by a drone that may have flown √2·v per second
        // since: cut it that much wider (for ages up to the command time-out or two patch periods).
        extra_m_(std::sqrt(2.0) * v_ * std::max(rt_.command_timeout_s, 2.0 / rt_.patch_hz)),
        // The zero-order hold is trusted while the held camera stays within σ/2 of where the pose
        // saw it (√2·v·H ≤ σ/2), and for one pose period at least: a longer gap between two poses
        // (lost poses, a restarted simulator) folds only H; the rest was not observed and is
        // counted.
        hold_max_s_(std::max(1.0 / rt_.pose_hz, s.angle_aware.controller.coverage.sigma_m /
                                                    (2.0 * std::sqrt(2.0) * v_))),
        p_(s.angle_aware.starts),
        member_(static_cast<std::size_t>(drones_), true),
        diag_(static_cast<std::size_t>(drones_)),
        snapshot_at_(Sorted(s.snapshot_times_s)),
        angle_at_(Sorted(s.angle_times_s)),
        patch_period_(std::chrono::duration_cast<Clock::duration>(
            std::chrono::duration<double>(1.0 / rt_.patch_hz / rt_.rate))) {}

  int Run() {
    if (const auto failed = OpenLog()) return *failed;
    participant_.emplace(domain_, "vantage-coordinator", options_.transport);
    dds::Participant& participant = *participant_;
    dds::BoundMissionSamples(participant, scenario_);
    simulator_.emplace(participant, "simulator");
    dds::LogRoleHolder(*simulator_, log_, kWalSimulator);  // a resumed coordinator expects it
    mission_writer_.emplace(participant, dds::topic::kMission, dds::qos::Mission());
    patch_writer_.emplace(participant, dds::topic::kImportancePatch, dds::qos::Lockstep(), drones_);
    map_writer_.emplace(participant, dds::topic::kImportanceMap, dds::qos::ImportanceMap());
    metrics_writer_.emplace(participant, dds::topic::kMetrics, dds::qos::Metrics());
    state_reader_.emplace(participant, dds::topic::kAgentState, dds::qos::AgentState(), &notifier_,
                          dds::kAllDrones);
    pose_reader_.emplace(participant, dds::topic::kPose, dds::qos::Lockstep(), &notifier_,
                         dds::DronePartition(1));
    pose_reader_->PinTo(&*simulator_);
    dds::ApplyNetwork(scenario_.network, "coordinator", rt_.rate);
    alive_.emplace(participant, drones_, 2 * participant.liveliness_lease());
    msg::Mission m;
    m.mission_id(mission_id_);
    m.scenario_yaml(scenario_.yaml);
    m.scenario_name(scenario_.name);
    mission_writer_->Write(m);
    spdlog::info(
        "domain {}: mission '{}' published, in real time at rate {}: {} drones, {} s, J0 = {:.6g}",
        domain_, scenario_.name, rt_.rate, drones_, last_step_ * step_s_, core_.J0());
    if (resume_) {
      if (const auto failed = Resume()) return *failed;
    }
    PublishPatches();  // around the starts (or the last positions logged), stamped 0
    PublishMap(resumed_after_.value_or(0));
    PublishMetrics(dds::RunState::kWaiting);
    next_patch_ = Clock::now() + patch_period_;
    next_metrics_ = Clock::now();
    last_pose_ = Clock::now();
    try {
      return realtime::Drive(*this, notifier_);
    } catch (const std::exception& e) {  // the run record cannot be written
      spdlog::error("{}", e.what());
      return process::kExitFailure;
    }
  }

  // --- realtime::Drive's role ---

  std::optional<int> Drain() {
    dds::DrainAgentStates(*state_reader_, limits_, drops_, *alive_,
                          [&](const dds::AgentStateData& st, const auto& publication) {
                            if (alive_->Saw(st.drone_id, publication, false) && held_) {
                              spdlog::info("agent {} is back at step {}", st.drone_id, held_->tick);
                              RecordFault({{"kind", "agent_rejoined"},
                                           {"drone", st.drone_id},
                                           {"at_s", held_->tick * step_s_},
                                           {"action", "its camera counts again from its pose"}});
                            }
                            if (st.diag_tick >= diag_[st.drone_id - 1].diag_tick)
                              diag_[st.drone_id - 1] = st;
                          });
    for (int d : alive_->Apply(state_reader_->DrainLiveliness())) {
      const double at = held_ ? held_->tick * step_s_ : 0.0;
      spdlog::warn(
          "agent {} lost (liveliness lapsed) at t = {} s: its drone hovers, its camera stops "
          "counting",
          d, at);
      RecordFault({{"kind", "agent_lost"},
                   {"drone", d},
                   {"detected_at_s", at},
                   {"action", "drone hovers on the command time-out; the others fly on"}});
    }
    dds::DrainValid(*pose_reader_, limits_, drops_, dds::topic::kPose, [&](const dds::PoseData& d) {
      if (d.drone_id != 1 || ended_) return;
      last_pose_ = Clock::now();
      TakePose(d);
    });
    return std::nullopt;
  }

  realtime::Turn Fire(Clock::time_point now) {
    if (ended_) return realtime::Turn::kEnded;
    if (now >= next_patch_) {
      PublishPatches();
      next_patch_ += patch_period_;
      if (next_patch_ < now) next_patch_ = now + patch_period_;
    }
    if (now >= next_metrics_) {
      PublishMetrics(held_ ? dds::RunState::kRunning : dds::RunState::kWaiting);
      next_metrics_ = now + std::chrono::milliseconds(100);
    }
    const auto limit = std::chrono::duration<double>(held_ ? scenario_.stall_timeout_s
                                                           : scenario_.startup_timeout_s +
                                                                 scenario_.stall_timeout_s);
    if (now - last_pose_ > limit) {
      spdlog::error("no pose from the simulator for {} s: stopping",
                    std::chrono::duration<double>(now - last_pose_).count());
      Finish(false, held_ ? "no pose after t = " + std::to_string(held_->tick * step_s_) + " s"
                          : "no pose at all");
      exit_code_ = process::kExitTimeout;
      return realtime::Turn::kEnded;
    }
    return realtime::Turn::kGoingOn;
  }

  void Wait(dds::Notifier& notifier) {
    notifier.WaitFor(
        std::chrono::duration_cast<std::chrono::microseconds>(std::clamp<Clock::duration>(
            next_patch_ - Clock::now(), Clock::duration::zero(), std::chrono::milliseconds(20))));
  }

  int Stopped() {
    Finish(false, "stopped by signal");
    return process::kExitStopped;
  }

  int Ended() {
    if (exit_code_ != process::kExitOk) return exit_code_;
    Finish(true, "mission complete");
    PublishPatches();
    spdlog::info(
        "mission complete at t = {} s: J/J0 = {:.4g}, min separation {:.4f} m, {} poses folded ({} "
        "late); "
        "run record in {}",
        held_->tick * step_s_, core_.J() / core_.J0(), recorder_->min_separation(), folds_,
        late_poses_, options_.out_dir);
    realtime::LogFigures({{"role", "coordinator"},
                          {"poses_folded", folds_},
                          {"late_poses", late_poses_},
                          {"fold_interval_ms", fold_interval_.Summary()},
                          {"unobserved_s", unobserved_s_}});
    metrics_writer_->WaitForAcks(std::chrono::milliseconds(200));
    dds::LogFinalCounts(drops_, 0);
    return process::kExitOk;
  }

 private:
  static std::vector<double> Sorted(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v;
  }

  // --- the tick ---

  // A pose of drone 1 (every drone's position and liveness): the held one is folded up to it,
  // then it is held. The last pose (step ≥ last step) ends the mission.
  void TakePose(const dds::PoseData& d) {
    if (held_ && d.tick <= held_->tick) {
      if (d.tick < held_->tick) ++late_poses_;  // (== : a repeat of the final round)
      return;
    }
    if (held_) {
      FoldTo(d.tick);
    } else if (resumed_after_) {
      if (d.tick <= *resumed_after_) return;  // folded before the crash already
      const double stale = (d.tick - *resumed_after_) * step_s_;
      spdlog::warn(
          "resumed: the first pose is stamped t = {} s; the field was stale for {} s (not folded: "
          "nobody "
          "observed it)",
          d.tick * step_s_, stale);
      RecordFault({{"kind", "coordinator_restored"},
                   {"drone", 0},
                   {"at_s", d.tick * step_s_},
                   {"stale_s", stale},
                   {"replayed_folds", folds_},
                   {"action",
                    "field and run record rebuilt from the write-ahead log; folding goes on from "
                    "this pose"}});
    }
    held_ = d;
    p_[0] = d.p;
    member_[0] = d.member;
    for (const dds::PoseData::Other& o : d.others) {
      if (o.id < 1 || o.id > drones_) continue;
      p_[o.id - 1] = o.p;
      member_[o.id - 1] = o.member;
    }
    for (auto it = left_behind_.begin();
         it != left_behind_.end();) {  // joined since (its liveliness knew nothing)
      if (!member_[*it - 1]) {
        ++it;
        continue;
      }
      spdlog::info("agent {} joined at step {}", *it, d.tick);
      RecordFault({{"kind", "agent_rejoined"},
                   {"drone", *it},
                   {"at_s", d.tick * step_s_},
                   {"action", "its camera counts from its pose"}});
      it = left_behind_.erase(it);
    }
    if (d.tick == 0 && !resumed_after_ &&
        !replaying_) {  // the simulator started without them (startup.hpp)
      for (int i = 0; i < drones_; ++i) {
        if (member_[i]) continue;
        left_behind_.insert(i + 1);
        spdlog::warn(
            "agent {} was not ready at the start: its drone hovers at its start until it joins",
            i + 1);
        RecordFault(
            {{"kind", "agent_lost"},
             {"drone", i + 1},
             {"detected_at_s", 0.0},
             {"action",
              "not ready at the start (run.boot_wait_s): the team started without it; its drone "
              "hovers at its start until its agent joins"}});
      }
    }
    ended_ = d.tick >= last_step_;
  }

  // The held drones' cameras over [held, to]: one row (at the held pose's time), then the fold.
  void FoldTo(std::int64_t to) {
    const std::int64_t at = held_->tick;
    if (!replaying_)
      log_->Append(kWalFold, EncodeFold(at, to));  // write-ahead: before anything depends on it
    const double t = at * step_s_, gap = (to - at) * step_s_, interval = std::min(gap, hold_max_s_);
    unobserved_s_ += gap - interval;
    for (; next_snapshot_ < snapshot_at_.size() && snapshot_at_[next_snapshot_] < to * step_s_;
         ++next_snapshot_)
      recorder_->Snapshot(at, t, core_.grid(), core_.PsiSnapshot(), p_);
    for (; next_angle_ < angle_at_.size() && angle_at_[next_angle_] < to * step_s_; ++next_angle_)
      recorder_->AngleRecord(t, core_.probe());
    record::TickRow row;
    row.tick = at;
    row.t_s = t;
    row.j = core_.J();
    row.share_5d = core_.Share5dBelow();
    row.unsafe_steps = held_->unsafe_steps;
    row.drones.resize(drones_);
    live_.clear();
    for (int i = 0; i < drones_; ++i)
      if (member_[i]) live_.push_back({i + 1, p_[i]});
    core_.Tick(live_, &out_, interval);
    for (int i = 0, l = 0; i < drones_; ++i) {
      record::DroneRow& d = row.drones[i];
      d.p = p_[i];
      d.live = member_[i];
      if (member_[i]) d.j_near = out_.j_near[l++];
      d.u = diag_[i].u;
      d.importance = diag_[i].importance;
      d.slack = diag_[i].slack;
      d.active = diag_[i].active;
      d.relaxed = diag_[i].relaxed;
    }
    recorder_->Append(row);
    fold_interval_.Add(interval);
    ++folds_;
    if (t >= next_map_t_) {
      if (!replaying_) PublishMap(to);
      next_map_t_ += scenario_.map_period_s;
    }
  }

  // --- the outbox ---

  void PublishPatches() {
    const std::int64_t stamp = held_ ? held_->tick : 0;
    for (int i = 0; i < drones_; ++i) {
      const dds::PatchData d{i + 1, stamp, core_.PatchAround(p_[i], extra_m_), std::nullopt, -1};
      patch_writer_->Write(i + 1, dds::ToMsg(d));
    }
    ++patch_rounds_;
  }
  void PublishMap(std::int64_t step) {
    msg::ImportanceMap mm;
    mm.tick(step);
    mm.t_s(step * step_s_);
    mm.nx(core_.grid().nx());
    mm.ny(core_.grid().ny());
    mm.psi(core_.PsiSnapshot());
    map_writer_->Write(mm);
  }
  void PublishMetrics(dds::RunState state) {
    metrics_.ticks_total = last_step_;
    metrics_.tick =
        held_ ? held_->tick : resumed_after_.value_or(0);  // a restart: where the field is
    metrics_.t_s = metrics_.tick * step_s_;
    metrics_.live_agents = alive_->live_count();
    metrics_.j = core_.J();
    metrics_.j_ratio = core_.J() / core_.J0();
    metrics_.state = state;
    metrics_writer_->Write(dds::ToMsg(metrics_));
  }

  // --- the run record, the faults ---

  void RecordFault(nlohmann::json f) {
    f["wall_time_s"] = process::WallSeconds();
    log_->Append(kWalFault, wal::Encoder().PutString(f.dump()));
    faults_.push_back(std::move(f));
  }
  void Finish(bool completed, const std::string& reason) {
    const double wall_s = std::chrono::duration<double>(Clock::now() - started_).count();
    const std::int64_t at = held_ ? held_->tick : 0;
    recorder_->Finish(at, at * step_s_, core_.J(), p_, held_ ? held_->unsafe_steps : 0);
    recorder_->WriteSummary(
        {{"mode", "multi_process"},
         {"time_mode", "real_time"},
         {"rate", rt_.rate},
         {"scenario", scenario_.name},
         {"field", "compressed"},
         {"controller", scenario_.angle_aware.angle_blind ? "angle_blind" : "angle_aware"},
         {"mission_id", mission_id_},
         {"drones", drones_},
         {"ticks", folds_},
         {"dt_s", scenario_.dt_s()},
         {"physics_hz", rt_.physics_hz},
         {"pose_hz", rt_.pose_hz},
         {"patch_hz", rt_.patch_hz},
         {"command_timeout_s", rt_.command_timeout_s},
         {"completed", completed},
         {"stop_reason", reason},
         {"wall_time_s", wall_s},
         {"poses_folded", folds_},
         {"late_poses", late_poses_},
         {"patch_rounds", patch_rounds_},
         {"fold_interval_ms", fold_interval_.Summary()},
         {"hold_max_s", hold_max_s_},
         {"unobserved_s", unobserved_s_},
         {"dropped_samples", drops_.total()},
         {"faults", faults_}});
    PublishMetrics(completed ? dds::RunState::kDone : dds::RunState::kAborted);
  }

  // --- the write-ahead log and the replay ---

  // The write-ahead log: before each fold, what it uses (the interval, every drone's position,
  // liveness and diagnostics), and every fault. The fold and the run record are deterministic
  // in these, so --resume replays them (publishing nothing) into the same field and the same
  // metrics.csv rows, and goes on from the next pose that arrives. What the drones saw while
  // the coordinator was down was observed by nobody: that interval is not folded (the fault
  // record says how long the field was stale); nothing folded before the crash is lost.
  std::optional<int> OpenLog() {
    wal_path_ = options_.out_dir + "/state/realtime_coordinator.wal";
    mission_id_ = options_.transport.mission_id;
    try {
      std::filesystem::create_directories(options_.out_dir + "/state");
      replay_ = wal::OpenMissionLog(wal_path_, options_.resume, scenario_.yaml, &mission_id_, &log_,
                                    scenario_.wal_sync);
      recorder_.emplace(options_.out_dir, drones_, core_.J0(), false);
      recorder_->SetSafetyFilter(scenario_.angle_aware.safety_filter);
    } catch (const wal::MissionMismatch& e) {
      spdlog::error("--resume: {} (scenario {})", e.what(), options_.scenario_path);
      return process::kExitBadInput;
    } catch (const std::exception& e) {
      spdlog::error("real-time coordinator: {}", e.what());
      return process::kExitFailure;
    }
    resume_ = !replay_.records.empty();
    if (options_.resume && !resume_)
      spdlog::warn("--resume: no write-ahead log {} yet: starting afresh", wal_path_);
    return std::nullopt;
  }

  wal::Encoder EncodeFold(std::int64_t at, std::int64_t to) const {
    wal::Encoder e;
    e.Put(at).Put(to).Put(static_cast<std::int32_t>(drones_));
    for (int i = 0; i < drones_; ++i) {
      const dds::AgentStateData& d = diag_[i];
      e.Put(static_cast<std::uint8_t>(member_[i]))
          .Put(p_[i].x())
          .Put(p_[i].y())
          .Put(d.u.x())
          .Put(d.u.y());
      e.Put(d.importance).Put(d.slack).Put(d.active).Put(static_cast<std::uint8_t>(d.relaxed));
    }
    e.Put(held_->unsafe_steps);
    return e;
  }

  // --resume: the folds and faults of the log, replayed; the newest pose to arrive is then held
  // without folding the gap since the last fold logged.
  std::optional<int> Resume() {
    const auto t0 = Clock::now();
    replaying_ = true;
    try {
      for (std::size_t r = 1; r < replay_.records.size(); ++r) {
        wal::Decoder d(replay_.records[r].payload);
        if (replay_.records[r].type == kWalFault) {
          faults_.push_back(nlohmann::json::parse(d.GetString()));
          continue;
        }
        if (replay_.records[r].type == kWalSimulator) {
          dds::ExpectHolder(d, *simulator_);
          continue;
        }
        if (replay_.records[r].type != kWalFold) continue;
        dds::PoseData at_pose;
        at_pose.tick = d.Get<std::int64_t>();
        const auto to = d.Get<std::int64_t>();
        if (d.Get<std::int32_t>() != drones_ || to <= at_pose.tick ||
            (resumed_after_ && at_pose.tick < *resumed_after_)) {
          throw std::runtime_error("record " + std::to_string(r) +
                                   " does not follow the one before it");
        }
        for (int i = 0; i < drones_; ++i) {
          member_[i] = d.Get<std::uint8_t>() != 0;
          p_[i].x() = d.Get<double>();
          p_[i].y() = d.Get<double>();
          diag_[i].u.x() = d.Get<double>();
          diag_[i].u.y() = d.Get<double>();
          diag_[i].importance = d.Get<double>();
          diag_[i].slack = d.Get<double>();
          diag_[i].active = d.Get<std::uint32_t>();
          diag_[i].relaxed = d.Get<std::uint8_t>() != 0;
        }
        at_pose.unsafe_steps = d.Get<std::int64_t>();
        held_ = at_pose;
        FoldTo(to);
        resumed_after_ = to;
      }
    } catch (const std::exception& e) {
      spdlog::error("--resume: {}: {}", wal_path_, e.what());
      return process::kExitFailure;
    }
    replaying_ = false;
    held_.reset();
    for (auto& d : diag_) d = dds::AgentStateData{};
    spdlog::info("resumed from {}: {} folds replayed in {:.3f} s; the field is at t = {} s",
                 wal_path_, folds_, std::chrono::duration<double>(Clock::now() - t0).count(),
                 resumed_after_.value_or(0) * step_s_);
    return std::nullopt;
  }

  const Clock::time_point started_ = Clock::now();
  const CoordinatorOptions& options_;
  const config::Scenario& scenario_;
  const config::RealTimeSpec& rt_;
  const int domain_;
  const int drones_;
  const double step_s_, v_;
  const std::int64_t last_step_;
  core::AngleAwareCoordinatorCore core_;
  const double extra_m_, hold_max_s_;
  // DDS (made once the log is open: a log that cannot be opened ends the run first).
  std::optional<dds::Participant> participant_;
  std::optional<dds::RolePin> simulator_;
  dds::Notifier notifier_;
  std::optional<dds::Writer<msg::MissionPubSubType>> mission_writer_;
  std::optional<dds::PerDroneWriter<msg::ImportancePatchPubSubType>> patch_writer_;
  std::optional<dds::Writer<msg::ImportanceMapPubSubType>> map_writer_;
  std::optional<dds::Writer<msg::MetricsPubSubType>> metrics_writer_;
  std::optional<dds::Reader<msg::AgentStatePubSubType>> state_reader_;
  std::optional<dds::Reader<msg::PosePubSubType>> pose_reader_;
  const dds::Limits limits_ = dds::LimitsFor(scenario_);
  dds::DropCounter drops_{"coordinator"};
  std::optional<dds::LivenessTracker> alive_;
  // The fold: the newest pose folded up to (drone 1's: every drone's position and liveness).
  std::optional<dds::PoseData> held_;
  bool ended_ = false;
  std::vector<core::Vec2> p_;
  std::vector<bool> member_;
  std::set<int> left_behind_;  // not ready at the start and not joined yet
  std::vector<dds::AgentStateData> diag_;
  core::CoordinatorTick out_;
  std::vector<core::Peer> live_;
  realtime::Quantiles fold_interval_;  // simulated seconds folded at a time
  double unobserved_s_ = 0.0;
  std::int64_t folds_ = 0, late_poses_ = 0, patch_rounds_ = 0;
  const std::vector<double> snapshot_at_, angle_at_;
  std::size_t next_snapshot_ = 0, next_angle_ = 0;
  double next_map_t_ = 0.0;
  // The outbox's clocks.
  const Clock::duration patch_period_;
  Clock::time_point next_patch_, next_metrics_, last_pose_;
  dds::MetricsData metrics_;
  // The log, the replay, the run record.
  std::string wal_path_, mission_id_;
  std::optional<wal::Writer> log_;
  wal::ReadResult replay_;
  bool resume_ = false, replaying_ = false;
  std::optional<std::int64_t> resumed_after_;  // the `to` of the last fold replayed
  std::optional<record::RunRecorder> recorder_;
  nlohmann::json faults_ = nlohmann::json::array();
  int exit_code_ = process::kExitOk;
};

}  // namespace

int RunRealTimeCoordinator(const CoordinatorOptions& options, const config::Scenario& s) {
  RealTimeCoordinator coordinator(options, s);
  return coordinator.Run();
}

}  // namespace vantage::coordinator
