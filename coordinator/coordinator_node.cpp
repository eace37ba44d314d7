#include "coordinator/coordinator_node.hpp"

#include "coordinator/cao_coordinator.hpp"
#include "coordinator/realtime_coordinator.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <future>
#include <map>
#include <optional>

#include "common/core/angle_aware.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/impairment.hpp"
#include "common/repair.hpp"
#include "common/dds/mission_link.hpp"
#include "common/inprocess.hpp"
#include "common/process.hpp"
#include "common/run_record.hpp"
#include "common/wal.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::coordinator {

using Clock = std::chrono::steady_clock;

namespace {
// Write-ahead log record types (coordinator.wal).
constexpr std::uint8_t kWalStart = 2;    // wall-clock time of tick 0
constexpr std::uint8_t kWalTick = 3;     // k, n, per drone: has state, p, diagnostics
constexpr std::uint8_t kWalFault = 4;    // a fault record (JSON)
constexpr std::uint8_t kWalAgent = 5;    // drone N's agent_state writer, first seen (dds::SawAgent)
constexpr std::uint8_t kWalSimulator = 6; // the simulator's pose writer the role was pinned to (RolePin)
constexpr std::uint8_t kWalSnapshot = 9; // coordinator.snap: the whole state (see write_snapshot)
}  // namespace

CoordinatorNode::CoordinatorNode(const CoordinatorOptions& options) : options_(options) {}

int CoordinatorNode::Run() {
  const auto started = Clock::now();
  config::Scenario s;
  try {
    s = config::LoadScenarioFile(options_.scenario_path, options_.overrides);
  } catch (const config::ScenarioError& e) {
    spdlog::error("{}", e.what());
    return process::kExitBadInput;
  }
  if (s.mission == "cao") return RunCaoCoordinator(options_, s);
  if (s.time_mode == config::TimeMode::kRealTime) return RunRealTimeCoordinator(options_, s);
  const int domain = options_.domain_id >= 0 ? options_.domain_id : s.domain_id;
  const int n = s.drone_count();
  const std::int64_t K = s.ticks();
  const double dt = s.dt_s();
  if (s.angle_aware.exact_field) {
    const std::int64_t cells = core::VirtualField(s.angle_aware.target, s.angle_aware.altitude_m).size();
    spdlog::info("exact mode: building φ over {} cells ({} MB)", cells, cells * 4 / 1000000);
  }
  core::AngleAwareCoordinatorCore core(s.angle_aware, s.angle_points);
  std::optional<record::RunRecorder> recorder;  // made below: fresh, or resumed from a snapshot
  const auto snapshots = mission::SnapshotTicks(s);
  const auto angle_ticks = mission::AngleTicks(s);
  const std::int64_t map_every = std::max<std::int64_t>(1, std::llround(s.map_period_s / dt));

  dds::Participant participant(domain, "vantage-coordinator", options_.transport);
  dds::BoundMissionSamples(participant, s);
  dds::RolePin simulator(participant, "simulator");
  dds::Notifier notifier;
  dds::Writer<msg::MissionPubSubType> mission_writer(participant, dds::topic::kMission, dds::qos::Mission());
  // Drone i's patch (or terms) goes out in partition drone_i: to agent i only.
  dds::PerDroneWriter<msg::ImportancePatchPubSubType> patch_writer(participant, dds::topic::kImportancePatch,
                                                                   dds::qos::Lockstep(), n);
  dds::PerDroneWriter<msg::CoverageTermsPubSubType> terms_writer(participant, dds::topic::kCoverageTerms,
                                                                 dds::qos::Lockstep(), n);
  dds::Writer<msg::ImportanceMapPubSubType> map_writer(participant, dds::topic::kImportanceMap,
                                                       dds::qos::ImportanceMap());
  dds::Writer<msg::MetricsPubSubType> metrics_writer(participant, dds::topic::kMetrics, dds::qos::Metrics());
  dds::Reader<msg::AgentStatePubSubType> state_reader(participant, dds::topic::kAgentState,
                                                       dds::qos::AgentState(), &notifier, dds::kAllDrones);
  // Poses tell whose camera to wait for at a tick (Pose::member) and where a lost drone hovers.
  // Drone 1's pose is enough: it carries every other drone's position and membership, and the
  // simulator publishes it whether or not drone 1's agent is alive (one sample a tick instead
  // of N: at 32 drones that is 31 fewer deliveries per tick).
  dds::Reader<msg::PosePubSubType> pose_reader(participant, dds::topic::kPose, dds::qos::Lockstep(), &notifier,
                                               dds::DronePartition(1));
  pose_reader.PinTo(&simulator);
  const dds::Limits limits = dds::LimitsFor(s);
  dds::DropCounter drops("coordinator");
  dds::ApplyNetwork(s.network, "coordinator");

  // The write-ahead log (DESIGN.md, Faults): the mission id, then, before each tick is folded,
  // what the fold used (every drone's state or hover pose), and every fault seen. The fold is a
  // deterministic function of these, so --resume replays them (publishing nothing) into the
  // same field, the same run record and the same patches, and goes on from the next tick.
  const std::string state_dir = options_.out_dir + "/state";
  const std::string wal_path = state_dir + "/coordinator.wal";
  // Every run.checkpoint_period_s of wall time the whole state goes to coordinator.snap (written
  // aside, then renamed over the old one), so a restart replays only the ticks after it.
  const std::string snap_path = state_dir + "/coordinator.snap";
  // The launcher's mission id (it prefixes every partition): a log of another mission is refused.
  std::string mission_id = options_.transport.mission_id;
  wal::ReadResult replay;
  double first_tick_wall = 0.0;  // wall-clock time of tick 0 (kept across restarts)
  std::optional<wal::Writer> log;
  bool resume = false;  // --resume and a log to resume from (without one it starts afresh)
  try {
    std::filesystem::create_directories(state_dir);
    replay = wal::OpenMissionLog(wal_path, options_.resume, s.yaml, &mission_id, &log, s.wal_sync);
    resume = !replay.records.empty();
    if (options_.resume && !resume) spdlog::warn("--resume: no write-ahead log {} yet: starting afresh", wal_path);
    if (!resume) {
      std::filesystem::remove(snap_path);
      recorder.emplace(options_.out_dir, n, core.J0(), s.angle_aware.exact_field);
    }
  } catch (const wal::MissionMismatch& e) {
    spdlog::error("--resume: {} (scenario {})", e.what(), options_.scenario_path);
    return process::kExitBadInput;
  } catch (const std::exception& e) {
    spdlog::error("coordinator write-ahead log: {}", e.what());
    return process::kExitFailure;
  }
  // The simulator's writer goes into the log when the role is pinned to it; a resumed
  // coordinator expects it again, so a peer speaking poses at the restart is not taken for it.
  dds::LogRoleHolder(simulator, log, kWalSimulator);

  msg::Mission m;
  m.mission_id(mission_id);
  m.scenario_yaml(s.yaml);
  m.scenario_name(s.name);
  mission_writer.Write(m);
  spdlog::info("domain {}: mission '{}' published: {} drones, {} ticks, J0 = {:.6g}", domain, s.name, n,
               K, core.J0());

  bool replaying = false;
  std::int64_t stop_tick = K;  // completion mode may end the mission earlier
  // The patches (or terms) of the last two folds, as sent: an agent may still wait for the older
  // round when the newer one went out (the fold of tick k runs while the agents of tick k wait for
  // the patches of the fold of k − 1), so a repair says both again.
  lockstep::LastRounds<msg::ImportancePatch> sent_patches;
  lockstep::LastRounds<msg::CoverageTerms> sent_terms;
  auto resend_rounds = [&]() {
    sent_patches.Resend([&](int drone, const msg::ImportancePatch& sample) { patch_writer.Write(drone, sample); });
    sent_terms.Resend([&](int drone, const msg::CoverageTerms& sample) { terms_writer.Write(drone, sample); });
  };
  // `final`: the mission ends at `tick` (stop_tick = tick): what tells each agent its last state
  // arrived, so that it may leave (until then it repeats that state, common/repair.hpp).
  auto publish_patches = [&](std::int64_t tick, const std::vector<core::Vec2>& centres, bool final = false) {
    std::vector<core::Peer> known(n);
    for (int i = 0; i < n; ++i) known[i] = {i + 1, centres[i]};
    if (final) sent_patches.Clear(tick);  // the final word replaces the tick's patches
    for (int i = 0; i < n; ++i) {
      // The final patch carries no importance (an agent at the last tick computes nothing):
      // empty, so it is the same in exact mode, where there is no ψ to cut.
      dds::PatchData d{i + 1, tick, final ? core::PsiPatch{} : core.PatchAround(centres[i]),
                       final ? std::nullopt : core.CompletionTarget(i + 1, known),
                       final ? tick : (stop_tick < K ? stop_tick : -1)};
      msg::ImportancePatch out = dds::ToMsg(d);
      sent_patches.Add(tick, i + 1, out);
      if (!patch_writer.Write(i + 1, out)) {
        spdlog::warn("patch of drone {} for tick {} was refused by Fast DDS", i + 1, tick);
      }
    }
  };
  auto publish_map = [&](std::int64_t tick) {
    msg::ImportanceMap mm;
    mm.tick(tick);
    mm.t_s(tick * dt);
    mm.nx(core.grid().nx());
    mm.ny(core.grid().ny());
    mm.psi(core.PsiSnapshot());
    map_writer.Write(mm);
  };
  dds::MetricsData metrics;
  int live_agents = n;
  metrics.ticks_total = K;
  metrics.live_agents = n;
  auto publish_metrics = [&](std::int64_t tick, dds::RunState state, double tps) {
    metrics.tick = tick;
    metrics.live_agents = live_agents;
    metrics.t_s = tick * dt;
    metrics.j = core.J();
    metrics.j_ratio = core.J() / core.J0();
    metrics.ticks_per_second = tps;
    metrics.state = state;
    metrics_writer.Write(dds::ToMsg(metrics));
  };
  // Exact φ takes 30 ms to compress into a map: then only at the snapshot times.
  const bool maps = !s.angle_aware.exact_field;
  if (!resume) {
    if (!core.sends_terms()) publish_patches(0, s.angle_aware.starts);  // p_{−1} := p_0
    if (maps) publish_map(0);
    publish_metrics(0, dds::RunState::kWaiting, 0.0);
  }

  std::map<std::int64_t, std::map<int, dds::AgentStateData>> states;  // tick → drone → state
  std::map<std::int64_t, dds::PoseData> poses;                       // tick → drone 1's pose
  std::vector<bool> counted(static_cast<std::size_t>(n), true);        // camera counted at the last tick
  record::TickRow pending;  // row k−1, waiting for the diagnostics of step k−1
  pending.drones.resize(n);
  std::int64_t next = 0;
  std::vector<core::Peer> live;
  core::CoordinatorTick tick_out;
  dds::LivenessTracker alive(participant, n, 2 * participant.liveliness_lease());  // quiet: the lease
  std::vector<core::Vec2> last_p = s.angle_aware.starts;
  nlohmann::json faults = nlohmann::json::array();
  auto last_progress = Clock::now();
  auto last_metrics = Clock::now();
  double fold_s = 0.0, fold_max_s = 0.0;  // the coordinator's own work per tick (live ticks)
  std::int64_t folds = 0;
  auto record_fault = [&](nlohmann::json f) {
    f["wall_time_s"] = process::WallSeconds();
    log->Append(kWalFault, wal::Encoder().PutString(f.dump()));
    faults.push_back(std::move(f));
  };
  auto finish = [&](bool completed, const std::string& reason) {
    const double now = process::WallSeconds();
    const double loop_s = first_tick_wall > 0 ? now - first_tick_wall : 0.0;
    const double startup_s = std::chrono::duration<double>(Clock::now() - started).count() - loop_s;
    recorder->WriteSummary({{"mode", "multi_process"},
                           {"scenario", s.name},
                           {"field", s.angle_aware.exact_field ? "exact" : "compressed"},
                           {"controller", s.angle_aware.angle_blind ? "angle_blind" : "angle_aware"},
                           {"mission_id", m.mission_id()},
                           {"drones", n},
                           {"ticks", next},
                           {"completion", s.angle_aware.completion.enabled},
                           {"dt_s", dt},
                           {"completed", completed},
                           {"stop_reason", reason},
                           {"wall_time_s", loop_s},
                           {"startup_s", std::max(0.0, startup_s)},
                           {"ticks_per_second", loop_s > 0 ? next / loop_s : 0.0},
                           {"dropped_samples", drops.total()},
                           {"coordinator_tick_ms_mean", folds > 0 ? 1e3 * fold_s / static_cast<double>(folds) : 0.0},
                           {"coordinator_tick_ms_max", 1e3 * fold_max_s},
                           {"faults", faults}});
    publish_metrics(next, completed ? dds::RunState::kDone : dds::RunState::kAborted,
                    loop_s > 0 ? next / loop_s : 0.0);
    if (completed) process::MarkResultsSafe();  // the run record is complete on disk
  };

  // What the agents wait for after the fold of tick k (drones at p): the terms of (5) for their
  // step k, or their patches for step k + 1.
  auto publish_fold = [&](std::int64_t k, const std::vector<core::Vec2>& p) {
    if (core.sends_terms()) {
      for (std::size_t l = 0; l < live.size(); ++l) {
        msg::CoverageTerms out = dds::ToMsg(dds::TermsData{live[l].id, k, tick_out.terms[l]});
        sent_terms.Add(k, live[l].id, out);
        terms_writer.Write(live[l].id, out);
      }
    } else {
      publish_patches(k + 1, p);
    }
  };

  // Folds tick `next`: `at` holds the states that arrived, `hover` the pose of every drone
  // without one. Returns true when the mission has ended (summary written).
  auto fold = [&](std::map<int, dds::AgentStateData>& at, const std::map<int, core::Vec2>& hover) {
    const std::int64_t k = next;
    if (!replaying) {  // write-ahead: the log has the tick before anything depends on it
      if (k == 0) {
        first_tick_wall = process::WallSeconds();
        log->Append(kWalStart, wal::Encoder().Put(first_tick_wall));
      }
      wal::Encoder e;
      e.Put(k).Put(static_cast<std::int32_t>(n));
      for (int i = 1; i <= n; ++i) {
        const auto st = at.find(i);
        const bool has = st != at.end();
        const dds::AgentStateData d = has ? st->second : dds::AgentStateData{};
        const core::Vec2 q = has ? d.p : hover.at(i);
        e.Put(static_cast<std::uint8_t>(has)).Put(q.x()).Put(q.y()).Put(d.diag_tick).Put(d.u.x()).Put(d.u.y());
        e.Put(d.importance).Put(d.slack).Put(d.active).Put(static_cast<std::uint8_t>(d.relaxed));
      }
      log->Append(kWalTick, e);
    }
    std::vector<core::Vec2> p(n);
    std::vector<bool> has(n);
    for (int i = 0; i < n; ++i) {
      has[i] = at.count(i + 1) > 0;
      last_p[i] = has[i] ? at[i + 1].p : hover.at(i + 1);  // a lost agent's drone hovers where the simulator holds it
      p[i] = last_p[i];
      if (has[i] && !counted[i] && !replaying) {
        spdlog::info("agent {} rejoined at tick {}: its camera counts again", i + 1, k);
        record_fault({{"kind", "agent_rejoined"}, {"drone", i + 1}, {"at_tick", k}, {"at_s", k * dt},
                      {"action", "back in the Voronoi partition and counted from its current pose"}});
      }
      counted[i] = has[i];
    }
    if (k >= 1) {  // the diagnostics of step k−1 complete row k−1
      for (int i = 0; i < n; ++i) {
        if (!has[i]) {
          pending.drones[i].live = false;
          continue;
        }
        const dds::AgentStateData& st = at[i + 1];
        record::DroneRow& d = pending.drones[i];
        if (st.diag_tick == k - 1) {
          d.u = st.u;
          d.importance = st.importance;
          d.slack = st.slack;
          d.active = st.active;
          d.relaxed = st.relaxed;
        } else if (!replaying) {
          spdlog::warn("tick {}: drone {} sent no diagnostics for step {}", k, i + 1, k - 1);
        }
      }
      recorder->Append(pending);
    }
    if (snapshots.count(k)) recorder->Snapshot(k, k * dt, core.grid(), core.PsiSnapshot(), p);
    if (angle_ticks.count(k)) recorder->AngleRecord(k * dt, core.probe());
    if (k == stop_tick) {
      recorder->Finish(k, k * dt, core.J(), p);
      if (s.angle_aware.exact_field) recorder->FinalShare(core.Share5dBelow());
      if (maps) publish_map(K);
      finish(true, k < K ? "completion target reached" : "mission complete");
      publish_patches(k, p, true);
      metrics_writer.WaitForAcks(std::chrono::milliseconds(200));
      patch_writer.WaitForAcks(std::chrono::milliseconds(1000));
      spdlog::info("mission complete: J/J0 = {:.4g}, min separation {:.4f} m; run record in {}",
                   core.J() / core.J0(), recorder->min_separation(), options_.out_dir);
      return true;
    }
    pending.tick = k;
    pending.t_s = k * dt;
    pending.j = core.J();
    pending.share_5d = core.Share5dBelow();
    live.clear();  // only live agents' cameras count
    for (int i = 0; i < n; ++i)
      if (has[i]) live.push_back({i + 1, p[i]});
    core.Tick(live, &tick_out);
    for (int i = 0, l = 0; i < n; ++i) {
      pending.drones[i] = record::DroneRow{};
      pending.drones[i].p = p[i];
      pending.drones[i].live = has[i];
      if (has[i]) pending.drones[i].j_near = tick_out.j_near[l++];
    }
    if (core.Complete() && stop_tick == K) stop_tick = k + 1;
    next = k + 1;
    if (replaying) return false;
    publish_fold(k, p);
    if (maps && (k + 1) % map_every == 0) publish_map(k + 1);
    return false;
  };

  // The snapshot: everything fold() reads and writes, after tick next − 1.
  // The snapshot is encoded here (a copy of the state after tick next − 1, so it matches the log)
  // and written by a thread of its own, off the tick path: 60 MB of exact field took long enough
  // under load to stall the lockstep. A snapshot still being written when the next is due makes
  // that one skip; a write error surfaces at the next snapshot (or the end) as any other.
  std::future<void> snapshot_io;
  auto write_snapshot = [&]() {
    if (snapshot_io.valid()) {
      if (snapshot_io.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
      snapshot_io.get();  // rethrows what the last write met
    }
    wal::Encoder e;
    e.PutString(mission_id).Put(next).Put(stop_tick).Put(first_tick_wall);
    core::AngleAwareCoordinatorCore::State st = core.SaveState();
    e.PutVector(st.psi).PutVector(st.ground).PutVector(st.phi).Put(st.phi_j).Put(st.phi_below).PutVector(st.probe);
    e.PutString(recorder->SaveState().dump());
    e.Put(pending.tick).Put(pending.t_s).Put(pending.j).Put(pending.share_5d);
    for (const record::DroneRow& d : pending.drones) {
      e.Put(d.p.x()).Put(d.p.y()).Put(d.u.x()).Put(d.u.y()).Put(d.importance).Put(d.slack).Put(d.j_near);
      e.Put(d.active).Put(static_cast<std::uint8_t>(d.relaxed)).Put(static_cast<std::uint8_t>(d.live));
    }
    for (int i = 0; i < n; ++i) e.Put(last_p[i].x()).Put(last_p[i].y()).Put(static_cast<std::uint8_t>(counted[i]));
    e.Put(static_cast<std::uint64_t>(live.size()));
    for (const core::Peer& q : live) e.Put(static_cast<std::int32_t>(q.id)).Put(q.p.x()).Put(q.p.y());
    e.Put(static_cast<std::uint64_t>(tick_out.terms.size()));
    for (const core::CoverageTerms& t : tick_out.terms) {
      e.Put(t.xi1.x()).Put(t.xi1.y()).Put(t.xi2).Put(t.I).Put(static_cast<std::int32_t>(t.cells));
    }
    snapshot_io = std::async(std::launch::async, [e = std::move(e), path = snap_path]() {
      {
        wal::Writer w(path + ".tmp", true, UINT64_MAX, true);  // synced before it replaces the old one
        w.Append(kWalSnapshot, e);
      }
      std::filesystem::rename(path + ".tmp", path);
    });
  };
  // Loads the snapshot into the state above; false (and a warning) when there is none fit to use.
  auto read_snapshot = [&]() -> bool {
    if (!std::filesystem::exists(snap_path)) return false;
    try {
      const wal::ReadResult r = wal::ReadWal(snap_path);
      if (r.records.size() != 1 || r.records[0].type != kWalSnapshot) throw std::runtime_error("damaged");
      wal::Decoder d(r.records[0].payload);
      if (d.GetString() != mission_id) throw std::runtime_error("from another mission");
      const auto at = d.Get<std::int64_t>();
      const auto stop = d.Get<std::int64_t>();
      const auto first = d.Get<double>();
      core::AngleAwareCoordinatorCore::State st;
      st.psi = d.GetVector<double>();
      st.ground = d.GetVector<double>();
      st.phi = d.GetVector<float>();
      st.phi_j = d.Get<double>();
      st.phi_below = d.Get<std::int64_t>();
      st.probe = d.GetVector<double>();
      const nlohmann::json rec = nlohmann::json::parse(d.GetString());
      record::TickRow row;
      row.tick = d.Get<std::int64_t>();
      row.t_s = d.Get<double>();
      row.j = d.Get<double>();
      row.share_5d = d.Get<double>();
      row.drones.resize(n);
      for (record::DroneRow& q : row.drones) {
        q.p.x() = d.Get<double>();
        q.p.y() = d.Get<double>();
        q.u.x() = d.Get<double>();
        q.u.y() = d.Get<double>();
        q.importance = d.Get<double>();
        q.slack = d.Get<double>();
        q.j_near = d.Get<double>();
        q.active = d.Get<std::uint32_t>();
        q.relaxed = d.Get<std::uint8_t>() != 0;
        q.live = d.Get<std::uint8_t>() != 0;
      }
      std::vector<core::Vec2> lp(n);
      std::vector<bool> cnt(n);
      for (int i = 0; i < n; ++i) {
        lp[i].x() = d.Get<double>();
        lp[i].y() = d.Get<double>();
        cnt[i] = d.Get<std::uint8_t>() != 0;
      }
      std::vector<core::Peer> lv(d.Get<std::uint64_t>());
      for (core::Peer& q : lv) {
        q.id = d.Get<std::int32_t>();
        q.p.x() = d.Get<double>();
        q.p.y() = d.Get<double>();
      }
      std::vector<core::CoverageTerms> terms(d.Get<std::uint64_t>());
      for (core::CoverageTerms& t : terms) {
        t.xi1.x() = d.Get<double>();
        t.xi1.y() = d.Get<double>();
        t.xi2 = d.Get<double>();
        t.I = d.Get<double>();
        t.cells = d.Get<std::int32_t>();
      }
      if (!d.done()) throw std::runtime_error("longer than its contents");
      core.RestoreState(std::move(st));  // last: nothing is changed by a snapshot that fails above
      recorder.emplace(options_.out_dir, n, core.J0(), s.angle_aware.exact_field, rec);
      next = at;
      stop_tick = stop;
      first_tick_wall = first;
      pending = std::move(row);
      last_p = std::move(lp);
      counted = std::move(cnt);
      live = std::move(lv);
      tick_out.terms = std::move(terms);
      return true;
    } catch (const std::exception& e) {
      spdlog::warn("--resume: not using the snapshot {} ({}): replaying the whole log", snap_path, e.what());
      core = core::AngleAwareCoordinatorCore(s.angle_aware, s.angle_points);
      return false;
    }
  };

  bool in_grace = false;
  auto grace_end = Clock::now();
  if (resume) {
    const auto t0 = Clock::now();
    const bool from_snapshot = read_snapshot();
    if (!from_snapshot) recorder.emplace(options_.out_dir, n, core.J0(), s.angle_aware.exact_field);
    const std::int64_t from = next;
    replaying = true;
    std::int64_t ticks = 0;
    for (std::size_t r = 1; r < replay.records.size(); ++r) {
      const wal::Record& rec = replay.records[r];
      wal::Decoder d(rec.payload);
      if (rec.type == kWalStart) {
        first_tick_wall = d.Get<double>();
      } else if (rec.type == kWalFault) {
        faults.push_back(nlohmann::json::parse(d.GetString()));
      } else if (rec.type == kWalAgent) {  // expected again, so a peer present now is not taken for it
        dds::ExpectAgent(d, alive);
      } else if (rec.type == kWalSimulator) {  // the last one is the simulator's now
        dds::ExpectHolder(d, simulator);
      } else if (rec.type == kWalTick) {
        const auto k = d.Get<std::int64_t>();
        if (k < from) continue;  // in the snapshot already
        if (k != next || d.Get<std::int32_t>() != n) {
          spdlog::error("--resume: {} record {} is for tick {}, expected {}", wal_path, r, k, next);
          return process::kExitFailure;
        }
        std::map<int, dds::AgentStateData> at;
        std::map<int, core::Vec2> hover;
        for (int i = 1; i <= n; ++i) {
          dds::AgentStateData st;
          st.drone_id = i;
          st.tick = k;
          const bool has = d.Get<std::uint8_t>() != 0;
          st.p.x() = d.Get<double>();
          st.p.y() = d.Get<double>();
          st.diag_tick = d.Get<std::int64_t>();
          st.u.x() = d.Get<double>();
          st.u.y() = d.Get<double>();
          st.importance = d.Get<double>();
          st.slack = d.Get<double>();
          st.active = d.Get<std::uint32_t>();
          st.relaxed = d.Get<std::uint8_t>() != 0;
          if (has) {
            at[i] = st;
          } else {
            hover[i] = st.p;
          }
        }
        ++ticks;
        if (fold(at, hover)) return process::kExitOk;  // it had ended: the summary is written again
      }
    }
    replaying = false;
    const double replay_s = std::chrono::duration<double>(Clock::now() - t0).count();
    spdlog::info("resumed from {}{}: {} ticks replayed, {:.3f} s in all ({} torn bytes dropped); going on at tick {}",
                 from_snapshot ? "the snapshot at tick " + std::to_string(from) + " and " : "", wal_path, ticks,
                 replay_s, replay.ignored_bytes, next);
    record_fault({{"kind", "coordinator_restored"}, {"drone", 0}, {"at_tick", next}, {"at_s", next * dt},
                  {"snapshot_tick", from_snapshot ? nlohmann::json(from) : nlohmann::json()},
                  {"replayed_ticks", ticks}, {"replay_s", replay_s},
                  {"action", "field and run record rebuilt from the write-ahead log; the lockstep goes on"}});
    replay = {};
    // What the agents may not have received before the crash: the outputs of the last fold.
    if (next == 0) {
      if (!core.sends_terms()) publish_patches(0, s.angle_aware.starts);
    } else {
      publish_fold(next - 1, last_p);
    }
    if (maps) publish_map(next);
    publish_metrics(next, dds::RunState::kRunning, 0.0);
    in_grace = true;  // who is alive is learnt afresh (see the simulator)
    grace_end = Clock::now() + std::chrono::seconds(5);
  }

  const auto startup = std::chrono::duration<double>(s.startup_timeout_s);
  const auto stall = std::chrono::duration<double>(s.stall_timeout_s);
  const auto checkpoint_period = std::chrono::duration<double>(s.checkpoint_period_s);
  auto last_snapshot = Clock::now();
  lockstep::RepairTimer repair(std::chrono::milliseconds(20), std::chrono::milliseconds(250),
                              participant.liveliness_lease());  // heard within the quiet (repair.hpp)
  auto renew_if_stuck = [&] {  // after Due(): a forged GAP may have silenced a writer (repair.hpp)
    if (repair.RenewDue() && patch_writer.Renew() && terms_writer.Renew()) {
      spdlog::warn("tick {}: {} repairs without progress: renewed the coordinator's writers", next, repair.count());
    }
  };
  while (true) {
    if (process::StopRequested()) {
      finish(false, "stopped by signal");
      return process::kExitStopped;
    }
    dds::DrainAgentStates(state_reader, limits, drops, alive,
                        [&](const dds::AgentStateData& st, const auto& publication) {
                          // A writer not seen before goes into the log (kWalAgent) first.
                          if (dds::SawAgent(log, kWalAgent, alive, st.drone_id, publication,
                                            st.status == dds::AgentStatus::kDone)) {
                            spdlog::info("agent {} is back (tick {}): waiting for the simulator to take it", st.drone_id,
                                         next);
                            live_agents = alive.live_count();
                          }
                          if (st.tick >= next) states[st.tick][st.drone_id] = st;  // older: readiness, repeats
                        });
    dds::DrainValid(pose_reader, limits, drops, dds::topic::kPose, [&](const dds::PoseData& d) {
      if (d.drone_id == 1 && d.tick >= next) poses[d.tick] = d;
    });
    std::vector<int> lost = alive.Apply(state_reader.DrainLiveliness());
    live_agents = alive.live_count();  // also when a writer's liveliness came back
    if (in_grace && Clock::now() > grace_end) {
      in_grace = false;
      for (int d : alive.MarkUnseenLost()) lost.push_back(d);
    }
    for (int d : lost) {
      spdlog::warn("agent {} lost (liveliness lapsed) at tick {}: its camera no longer counts", d, next);
      live_agents = alive.live_count();
      record_fault({{"kind", "agent_lost"}, {"drone", d}, {"detected_at_tick", next}, {"detected_at_s", next * dt},
                    {"action", "drone hovers; dropped from the Voronoi partition, kept in collision avoidance"}});
    }
    // Tick `next` is complete when every drone's state is here, or its pose says that it hovers
    // outside the lockstep (or it is in but its agent was lost before sending the state).
    auto it = states.find(next);
    const auto pit = poses.find(next);
    auto hovering = [&](int i) -> std::optional<core::Vec2> {
      if (pit == poses.end()) return std::nullopt;
      const dds::PoseData& pose = pit->second;
      if (i == 1) {
        if (pose.member && alive.live(1)) return std::nullopt;
        return pose.p;
      }
      const auto o = std::find_if(pose.others.begin(), pose.others.end(), [&](const auto& e) { return e.id == i; });
      if (o == pose.others.end() || (o->member && alive.live(i))) return std::nullopt;
      return o->p;
    };
    bool complete = true;
    for (int i = 1; i <= n && complete; ++i)
      complete = (it != states.end() && it->second.count(i)) || hovering(i).has_value();
    if (complete) {
      if (it == states.end()) it = states.emplace(next, std::map<int, dds::AgentStateData>{}).first;
      std::map<int, core::Vec2> hover;
      for (int i = 1; i <= n; ++i)
        if (!it->second.count(i)) hover[i] = *hovering(i);
      const std::int64_t k = next;
      try {
        const auto t0 = Clock::now();
        const bool ended = fold(it->second, hover);
        const double took = std::chrono::duration<double>(Clock::now() - t0).count();
        fold_s += took;
        fold_max_s = std::max(fold_max_s, took);
        ++folds;
        if (ended) {
          // The final patches may be lost like any other: say them again until the agents have
          // left (each leaves once it has one), bounded by the lease (a killed agent's writer
          // lingers that long) plus a second.
          const auto end_by = Clock::now() + std::chrono::milliseconds(
                                                 static_cast<long>(1000 * options_.transport.lease_s) + 1000);
          repair.Progress(Clock::now());
          while (state_reader.matched() > 0 && Clock::now() < end_by && !process::StopRequested()) {
            if (repair.Due(Clock::now())) {
              renew_if_stuck();
              resend_rounds();
            }
            notifier.WaitFor(std::chrono::milliseconds(20));
          }
          dds::LogFinalCounts(drops, repair.count());
          return process::kExitOk;
        }
        if (Clock::now() - last_snapshot > checkpoint_period) {
          write_snapshot();
          last_snapshot = Clock::now();
        }
      } catch (const std::exception& e) {  // the log or the run record cannot be written
        spdlog::error("tick {}: {}", k, e.what());
        finish(false, std::string("cannot write the run record: ") + e.what());
        return process::kExitFailure;
      }
      states.erase(states.begin(), std::next(it));
      poses.erase(poses.begin(), poses.upper_bound(k));
      last_progress = Clock::now();
      repair.Progress(last_progress);
      if (last_progress - last_metrics > std::chrono::milliseconds(100)) {
        const double loop_s = process::WallSeconds() - first_tick_wall;
        publish_metrics(next, dds::RunState::kRunning, loop_s > 0 ? next / loop_s : 0.0);
        last_metrics = last_progress;
      }
      continue;
    }
    const auto now = Clock::now();
    auto missing = [&]() {  // " 1 3": the drones tick `next` still waits for
      std::string ids;
      for (int i = 1; i <= n; ++i)
        if (!(it != states.end() && it->second.count(i)) && !hovering(i).has_value()) ids.append(" ").append(std::to_string(i));
      return ids;
    };
    if (repair.Due(now)) {  // an agent may wait for a patch that was lost
      renew_if_stuck();
      if (repair.count() % 20 == 1) {
        spdlog::info("tick {}: no state from drone(s){} yet: re-sent the last patches ({} repairs so far)", next,
                     missing(), repair.count());
      }
      resend_rounds();
    }
    if (now - last_progress > (first_tick_wall > 0 ? stall : startup + stall)) {
      spdlog::error("no state from drone(s){} for tick {} within {} s: stopping", missing(), next,
                    std::chrono::duration<double>(now - last_progress).count());
      finish(false, "stalled at tick " + std::to_string(next));
      return process::kExitTimeout;
    }
    notifier.WaitFor(std::chrono::milliseconds(20));
  }
}

}  // namespace vantage::coordinator
