#include "coordinator/realtime_coordinator.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "common/core/angle_aware.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/impairment.hpp"
#include "common/dds/mission_link.hpp"
#include "common/inprocess.hpp"
#include "common/process.hpp"
#include "common/realtime.hpp"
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
}  // namespace

int RunRealTimeCoordinator(const CoordinatorOptions& options, const config::Scenario& s) {
  const auto started = Clock::now();
  const config::RealTimeSpec& rt = s.real_time;
  const int domain = options.domain_id >= 0 ? options.domain_id : s.domain_id;
  const int n = s.drone_count();
  const double h = 1.0 / rt.physics_hz, v = s.angle_aware.controller.speed_limit_mps;
  const std::int64_t last_step = std::llround(static_cast<double>(s.ticks()) * s.dt_s() * rt.physics_hz);
  core::AngleAwareCoordinatorCore core(s.angle_aware, s.angle_points);
  // A patch is used up to its age later, by a drone that may have flown √2·v per second since:
  // cut it that much wider (for ages up to the command time-out or two patch periods).
  const double extra_m = std::sqrt(2.0) * v * std::max(rt.command_timeout_s, 2.0 / rt.patch_hz);
  // The write-ahead log: before each fold, what it uses (the interval, every drone's position,
  // liveness and diagnostics), and every fault. The fold and the run record are deterministic
  // in these, so --resume replays them (publishing nothing) into the same field and the same
  // metrics.csv rows, and goes on from the next pose that arrives. What the drones saw while
  // the coordinator was down was observed by nobody: that interval is not folded (the fault
  // record says how long the field was stale); nothing folded before the crash is lost.
  const std::string wal_path = options.out_dir + "/state/realtime_coordinator.wal";
  std::string mission_id = options.transport.mission_id;
  wal::ReadResult replay;
  std::optional<wal::Writer> log;
  std::optional<record::RunRecorder> recorder;
  try {
    std::filesystem::create_directories(options.out_dir + "/state");
    replay = wal::OpenMissionLog(wal_path, options.resume, s.yaml, &mission_id, &log, s.wal_sync);
    recorder.emplace(options.out_dir, n, core.J0(), false);
  } catch (const wal::MissionMismatch& e) {
    spdlog::error("--resume: {} (scenario {})", e.what(), options.scenario_path);
    return process::kExitBadInput;
  } catch (const std::exception& e) {
    spdlog::error("real-time coordinator: {}", e.what());
    return process::kExitFailure;
  }
  const bool resume = !replay.records.empty();
  if (options.resume && !resume) spdlog::warn("--resume: no write-ahead log {} yet: starting afresh", wal_path);

  dds::Participant participant(domain, "vantage-coordinator", options.transport);
  dds::BoundMissionSamples(participant, s);
  dds::RolePin simulator(participant, "simulator");
  dds::LogRoleHolder(simulator, log, kWalSimulator);  // a resumed coordinator expects it
  dds::Notifier notifier;
  dds::Writer<msg::MissionPubSubType> mission_writer(participant, dds::topic::kMission, dds::qos::Mission());
  dds::PerDroneWriter<msg::ImportancePatchPubSubType> patch_writer(participant, dds::topic::kImportancePatch,
                                                                   dds::qos::Lockstep(), n);
  dds::Writer<msg::ImportanceMapPubSubType> map_writer(participant, dds::topic::kImportanceMap,
                                                       dds::qos::ImportanceMap());
  dds::Writer<msg::MetricsPubSubType> metrics_writer(participant, dds::topic::kMetrics, dds::qos::Metrics());
  dds::Reader<msg::AgentStatePubSubType> state_reader(participant, dds::topic::kAgentState,
                                                       dds::qos::AgentState(), &notifier, dds::kAllDrones);
  dds::Reader<msg::PosePubSubType> pose_reader(participant, dds::topic::kPose, dds::qos::Lockstep(), &notifier,
                                               dds::DronePartition(1));
  pose_reader.PinTo(&simulator);
  const dds::Limits limits = dds::LimitsFor(s);
  dds::DropCounter drops("coordinator");
  dds::ApplyNetwork(s.network, "coordinator", rt.rate);

  msg::Mission m;
  m.mission_id(mission_id);
  m.scenario_yaml(s.yaml);
  m.scenario_name(s.name);
  mission_writer.Write(m);
  spdlog::info("domain {}: mission '{}' published, in real time at rate {}: {} drones, {} s, J0 = {:.6g}", domain,
               s.name, rt.rate, n, last_step * h, core.J0());

  // The newest pose folded up to (drone 1's: every drone's position and liveness).
  std::optional<dds::PoseData> held;
  std::vector<core::Vec2> p = s.angle_aware.starts;
  std::vector<bool> member(static_cast<std::size_t>(n), true);
  std::vector<dds::AgentStateData> diag(static_cast<std::size_t>(n));
  dds::LivenessTracker alive(participant, n, 2 * participant.liveliness_lease());
  nlohmann::json faults = nlohmann::json::array();
  core::CoordinatorTick out;
  std::vector<core::Peer> live;
  realtime::Quantiles fold_interval;  // simulated seconds folded at a time
  // The zero-order hold is trusted while the held camera stays within σ/2 of where the pose saw
  // it (√2·v·H ≤ σ/2), and for one pose period at least: a longer gap between two poses (lost
  // poses, a restarted simulator) folds only H; the rest was not observed and is counted.
  const double hold_max_s = std::max(1.0 / rt.pose_hz, s.angle_aware.controller.coverage.sigma_m /
                                                           (2.0 * std::sqrt(2.0) * v));
  double unobserved_s = 0.0;
  std::int64_t folds = 0, late_poses = 0, patch_rounds = 0;
  auto snapshot_at = s.snapshot_times_s;
  std::sort(snapshot_at.begin(), snapshot_at.end());
  auto angle_at = s.angle_times_s;
  std::sort(angle_at.begin(), angle_at.end());
  std::size_t next_snapshot = 0, next_angle = 0;
  double next_map_t = 0.0;

  auto publish_patches = [&]() {
    const std::int64_t stamp = held ? held->tick : 0;
    for (int i = 0; i < n; ++i) {
      const dds::PatchData d{i + 1, stamp, core.PatchAround(p[i], extra_m), std::nullopt, -1};
      patch_writer.Write(i + 1, dds::ToMsg(d));
    }
    ++patch_rounds;
  };
  auto publish_map = [&](std::int64_t step) {
    msg::ImportanceMap mm;
    mm.tick(step);
    mm.t_s(step * h);
    mm.nx(core.grid().nx());
    mm.ny(core.grid().ny());
    mm.psi(core.PsiSnapshot());
    map_writer.Write(mm);
  };
  std::optional<std::int64_t> resumed_after;  // the `to` of the last fold replayed
  dds::MetricsData metrics;
  metrics.ticks_total = last_step;
  auto publish_metrics = [&](dds::RunState state) {
    metrics.tick = held ? held->tick : resumed_after.value_or(0);  // a restart: where the field is
    metrics.t_s = metrics.tick * h;
    metrics.live_agents = alive.live_count();
    metrics.j = core.J();
    metrics.j_ratio = core.J() / core.J0();
    metrics.state = state;
    metrics_writer.Write(dds::ToMsg(metrics));
  };
  auto take_positions = [&](const dds::PoseData& d) {
    p[0] = d.p;
    member[0] = d.member;
    for (const dds::PoseData::Other& o : d.others) {
      if (o.id < 1 || o.id > n) continue;
      p[o.id - 1] = o.p;
      member[o.id - 1] = o.member;
    }
  };
  bool replaying = false;
  auto record_fault = [&](nlohmann::json f) {
    f["wall_time_s"] = process::WallSeconds();
    log->Append(kWalFault, wal::Encoder().PutString(f.dump()));
    faults.push_back(std::move(f));
  };
  // The held drones' cameras over [held, to]: one row (at the held pose's time), then the fold.
  auto fold_to = [&](std::int64_t to) {
    const std::int64_t at = held->tick;
    if (!replaying) {  // write-ahead: the log has the fold before anything depends on it
      wal::Encoder e;
      e.Put(at).Put(to).Put(static_cast<std::int32_t>(n));
      for (int i = 0; i < n; ++i) {
        const dds::AgentStateData& d = diag[i];
        e.Put(static_cast<std::uint8_t>(member[i])).Put(p[i].x()).Put(p[i].y()).Put(d.u.x()).Put(d.u.y());
        e.Put(d.importance).Put(d.slack).Put(d.active).Put(static_cast<std::uint8_t>(d.relaxed));
      }
      log->Append(kWalFold, e);
    }
    const double t = at * h, gap = (to - at) * h, interval = std::min(gap, hold_max_s);
    unobserved_s += gap - interval;
    for (; next_snapshot < snapshot_at.size() && snapshot_at[next_snapshot] < to * h; ++next_snapshot)
      recorder->Snapshot(at, t, core.grid(), core.PsiSnapshot(), p);
    for (; next_angle < angle_at.size() && angle_at[next_angle] < to * h; ++next_angle)
      recorder->AngleRecord(t, core.probe());
    record::TickRow row;
    row.tick = at;
    row.t_s = t;
    row.j = core.J();
    row.share_5d = core.Share5dBelow();
    row.drones.resize(n);
    live.clear();
    for (int i = 0; i < n; ++i)
      if (member[i]) live.push_back({i + 1, p[i]});
    core.Tick(live, &out, interval);
    for (int i = 0, l = 0; i < n; ++i) {
      record::DroneRow& d = row.drones[i];
      d.p = p[i];
      d.live = member[i];
      if (member[i]) d.j_near = out.j_near[l++];
      d.u = diag[i].u;
      d.importance = diag[i].importance;
      d.slack = diag[i].slack;
      d.active = diag[i].active;
      d.relaxed = diag[i].relaxed;
    }
    recorder->Append(row);
    fold_interval.Add(interval);
    ++folds;
    if (t >= next_map_t) {
      if (!replaying) publish_map(to);
      next_map_t += s.map_period_s;
    }
  };
  auto finish = [&](bool completed, const std::string& reason) {
    const double wall_s = std::chrono::duration<double>(Clock::now() - started).count();
    const std::int64_t at = held ? held->tick : 0;
    recorder->Finish(at, at * h, core.J(), p);
    recorder->WriteSummary({{"mode", "multi_process"},
                            {"time_mode", "real_time"},
                            {"rate", rt.rate},
                            {"scenario", s.name},
                            {"field", "compressed"},
                            {"controller", s.angle_aware.angle_blind ? "angle_blind" : "angle_aware"},
                            {"mission_id", m.mission_id()},
                            {"drones", n},
                            {"ticks", folds},
                            {"dt_s", s.dt_s()},
                            {"physics_hz", rt.physics_hz},
                            {"pose_hz", rt.pose_hz},
                            {"patch_hz", rt.patch_hz},
                            {"command_timeout_s", rt.command_timeout_s},
                            {"completed", completed},
                            {"stop_reason", reason},
                            {"wall_time_s", wall_s},
                            {"poses_folded", folds},
                            {"late_poses", late_poses},
                            {"patch_rounds", patch_rounds},
                            {"fold_interval_ms", fold_interval.Summary()},
                            {"hold_max_s", hold_max_s},
                            {"unobserved_s", unobserved_s},
                            {"dropped_samples", drops.total()},
                            {"faults", faults}});
    publish_metrics(completed ? dds::RunState::kDone : dds::RunState::kAborted);
    if (completed) process::MarkResultsSafe();
  };

  // --resume: the folds and faults of the log, replayed; the newest pose to arrive is then held
  // without folding the gap since the last fold logged.
  if (resume) {
    const auto t0 = Clock::now();
    replaying = true;
    try {
      for (std::size_t r = 1; r < replay.records.size(); ++r) {
        wal::Decoder d(replay.records[r].payload);
        if (replay.records[r].type == kWalFault) {
          faults.push_back(nlohmann::json::parse(d.GetString()));
          continue;
        }
        if (replay.records[r].type == kWalSimulator) {
          dds::ExpectHolder(d, simulator);
          continue;
        }
        if (replay.records[r].type != kWalFold) continue;
        dds::PoseData at_pose;
        at_pose.tick = d.Get<std::int64_t>();
        const auto to = d.Get<std::int64_t>();
        if (d.Get<std::int32_t>() != n || to <= at_pose.tick || (resumed_after && at_pose.tick < *resumed_after)) {
          throw std::runtime_error("record " + std::to_string(r) + " does not follow the one before it");
        }
        for (int i = 0; i < n; ++i) {
          member[i] = d.Get<std::uint8_t>() != 0;
          p[i].x() = d.Get<double>();
          p[i].y() = d.Get<double>();
          diag[i].u.x() = d.Get<double>();
          diag[i].u.y() = d.Get<double>();
          diag[i].importance = d.Get<double>();
          diag[i].slack = d.Get<double>();
          diag[i].active = d.Get<std::uint32_t>();
          diag[i].relaxed = d.Get<std::uint8_t>() != 0;
        }
        held = at_pose;
        fold_to(to);
        resumed_after = to;
      }
    } catch (const std::exception& e) {
      spdlog::error("--resume: {}: {}", wal_path, e.what());
      return process::kExitFailure;
    }
    replaying = false;
    held.reset();
    for (auto& d : diag) d = dds::AgentStateData{};
    spdlog::info("resumed from {}: {} folds replayed in {:.3f} s; the field is at t = {} s", wal_path, folds,
                 std::chrono::duration<double>(Clock::now() - t0).count(), resumed_after.value_or(0) * h);
  }

  publish_patches();  // around the starts (or the last positions logged), stamped 0
  publish_map(resumed_after.value_or(0));
  publish_metrics(dds::RunState::kWaiting);
  const realtime::SimClock wall(rt.rate);
  const auto patch_period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rt.patch_hz / rt.rate));
  auto next_patch = Clock::now() + patch_period;
  auto next_metrics = Clock::now();
  auto last_pose = Clock::now();
  const auto startup = std::chrono::duration<double>(s.startup_timeout_s);
  const auto stall = std::chrono::duration<double>(s.stall_timeout_s);
  try {
    while (true) {
      if (process::StopRequested()) {
        finish(false, "stopped by signal");
        return process::kExitStopped;
      }
      dds::DrainAgentStates(state_reader, limits, drops, alive,
                            [&](const dds::AgentStateData& st, const auto& publication) {
                              if (alive.Saw(st.drone_id, publication, false) && held) {
                                spdlog::info("agent {} is back at step {}", st.drone_id, held->tick);
                                record_fault({{"kind", "agent_rejoined"},
                                              {"drone", st.drone_id},
                                              {"at_s", held->tick * h},
                                              {"action", "its camera counts again from its pose"}});
                              }
                              if (st.diag_tick >= diag[st.drone_id - 1].diag_tick) diag[st.drone_id - 1] = st;
                            });
      for (int d : alive.Apply(state_reader.DrainLiveliness())) {
        const double at = held ? held->tick * h : 0.0;
        spdlog::warn("agent {} lost (liveliness lapsed) at t = {} s: its drone hovers, its camera stops counting",
                     d, at);
        record_fault({{"kind", "agent_lost"},
                      {"drone", d},
                      {"detected_at_s", at},
                      {"action", "drone hovers on the command time-out; the others fly on"}});
      }
      bool ended = false;
      dds::DrainValid(pose_reader, limits, drops, dds::topic::kPose, [&](const dds::PoseData& d) {
        if (d.drone_id != 1 || ended) return;
        last_pose = Clock::now();
        if (held && d.tick <= held->tick) {
          if (d.tick < held->tick) ++late_poses;  // (== : a repeat of the final round)
          return;
        }
        if (held) {
          fold_to(d.tick);
        } else if (resumed_after) {
          if (d.tick <= *resumed_after) return;  // folded before the crash already
          const double stale = (d.tick - *resumed_after) * h;
          spdlog::warn("resumed: the first pose is stamped t = {} s; the field was stale for {} s (not folded: "
                       "nobody observed it)",
                       d.tick * h, stale);
          record_fault({{"kind", "coordinator_restored"},
                        {"drone", 0},
                        {"at_s", d.tick * h},
                        {"stale_s", stale},
                        {"replayed_folds", folds},
                        {"action", "field and run record rebuilt from the write-ahead log; folding goes on from "
                                   "this pose"}});
        }
        held = d;
        take_positions(d);
        ended = d.tick >= last_step;
      });
      if (ended) {
        finish(true, "mission complete");
        publish_patches();
        spdlog::info("mission complete at t = {} s: J/J0 = {:.4g}, min separation {:.4f} m, {} poses folded ({} late); "
                     "run record in {}",
                     held->tick * h, core.J() / core.J0(), recorder->min_separation(), folds, late_poses,
                     options.out_dir);
        realtime::LogFigures({{"role", "coordinator"},
                              {"poses_folded", folds},
                              {"late_poses", late_poses},
                              {"fold_interval_ms", fold_interval.Summary()},
                              {"unobserved_s", unobserved_s}});
        metrics_writer.WaitForAcks(std::chrono::milliseconds(200));
        dds::LogFinalCounts(drops, 0);
        return process::kExitOk;
      }
      const auto now = Clock::now();
      if (now >= next_patch) {
        publish_patches();
        next_patch += patch_period;
        if (next_patch < now) next_patch = now + patch_period;
      }
      if (now >= next_metrics) {
        publish_metrics(held ? dds::RunState::kRunning : dds::RunState::kWaiting);
        next_metrics = now + std::chrono::milliseconds(100);
      }
      if (now - last_pose > (held ? stall : startup + stall)) {
        spdlog::error("no pose from the simulator for {} s: stopping",
                      std::chrono::duration<double>(now - last_pose).count());
        finish(false, held ? "no pose after t = " + std::to_string(held->tick * h) + " s" : "no pose at all");
        return process::kExitTimeout;
      }
      notifier.WaitFor(std::chrono::duration_cast<std::chrono::microseconds>(
          std::clamp<Clock::duration>(next_patch - now, Clock::duration::zero(), std::chrono::milliseconds(20))));
    }
  } catch (const std::exception& e) {  // the run record cannot be written
    spdlog::error("{}", e.what());
    return process::kExitFailure;
  }
}

}  // namespace vantage::coordinator
