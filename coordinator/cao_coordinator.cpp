#include "coordinator/cao_coordinator.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <optional>
#include <set>

#include "common/cao_inprocess.hpp"
#include "common/core/visibility.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/liveness.hpp"
#include "common/dds/mission_link.hpp"
#include "common/process.hpp"
#include "common/repair.hpp"
#include "common/wal.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::coordinator {

using Clock = std::chrono::steady_clock;

int RunCaoCoordinator(const CoordinatorOptions& options, const config::Scenario& s) {
  const auto started = Clock::now();
  const config::CaoSetup& c = s.cao;
  core::HeightMap truth = [&] {
    try {
      core::HeightMap t = mission::CaoTerrain(s);
      mission::CheckStarts(s, t);
      return t;
    } catch (const std::invalid_argument& e) {
      spdlog::error("{}", e.what());
      std::exit(process::kExitBadInput);
    }
  }();
  const core::Grid2D grid = truth.grid();
  const int n = static_cast<int>(c.starts.size());
  const int domain = options.domain_id >= 0 ? options.domain_id : s.domain_id;
  const double ceiling = core::VisibilityCeiling(truth, c.constraints.z_max, c.constraints.d, c.range_m, c.ceiling_stride,
                                                 c.constraints.agl_max);
  mission::CaoCoordinator core(s, truth, options.out_dir, ceiling);
  mission::WriteTerrainNpy(options.out_dir + "/terrain.npy", truth);

  dds::Participant participant(domain, "vantage-coordinator", options.transport);
  dds::BoundMissionSamples(participant, s, static_cast<std::int64_t>(grid.nx()) * grid.ny());
  dds::RolePin simulator(participant, "simulator");
  dds::Notifier notifier;
  dds::Writer<msg::MissionPubSubType> mission_writer(participant, dds::topic::kMission, dds::qos::Mission());
  dds::Writer<msg::WaypointPubSubType> wp_writer(participant, dds::topic::kWaypoint, dds::qos::Waypoint());
  dds::Writer<msg::MetricsPubSubType> metrics_writer(participant, dds::topic::kMetrics, dds::qos::Metrics());
  dds::Reader<msg::ObservationPubSubType> obs_reader(participant, dds::topic::kObservation, dds::qos::Lockstep(),
                                                      &notifier);
  obs_reader.PinTo(&simulator);
  // Only to notice a lost agent for the run record, when it happens: its robot hovers (the
  // simulator sees to it), and each observation says whether the robot is in the lockstep.
  dds::Reader<msg::AgentStatePubSubType> state_reader(participant, dds::topic::kAgentState, dds::qos::AgentState(),
                                                       &notifier, dds::kAllDrones);
  dds::LivenessTracker alive(participant, n, 2 * participant.liveliness_lease());  // quiet: the lease
  nlohmann::json faults = nlohmann::json::array();
  dds::Limits limits = dds::LimitsFor(s);
  limits.grid_nx = grid.nx();
  limits.grid_ny = grid.ny();
  dds::DropCounter drops("coordinator");
  // network.loss, latency_ms, jitter_ms (real time: simulated ms, held latency / rate of wall time)
  dds::ApplyNetwork(s.network, "coordinator", s.time_mode == config::TimeMode::kRealTime ? s.real_time.rate : 1.0);
  // The write-ahead log: the mission, then before each iteration what it uses (every robot's
  // position and sensor report), and each freeze and fault. Iterate is deterministic in these,
  // so --resume replays them (publishing nothing) and goes on with the next waypoints.
  const std::string wal_path = options.out_dir + "/state/cao_coordinator.wal";
  std::string mission_id = options.transport.mission_id;  // as in the angle-aware coordinator
  wal::ReadResult replay;
  std::optional<wal::Writer> log;
  try {
    std::filesystem::create_directories(options.out_dir + "/state");
    replay = wal::OpenMissionLog(wal_path, options.resume, s.yaml, &mission_id, &log, s.wal_sync);
  } catch (const std::exception& e) {
    spdlog::error("cao coordinator write-ahead log: {}", e.what());
    return options.resume ? process::kExitBadInput : process::kExitFailure;
  }
  // Record 5: the simulator's writer, when the role is pinned (a resumed coordinator expects it).
  dds::LogRoleHolder(simulator, log, 5);
  const bool resume = !replay.records.empty();  // --resume and a log to resume from
  if (options.resume && !resume) spdlog::warn("--resume: no write-ahead log {} yet: starting afresh", wal_path);
  msg::Mission m;
  m.mission_id(mission_id);
  m.scenario_yaml(s.yaml);
  m.scenario_name(s.name);
  mission_writer.Write(m);
  spdlog::info("domain {}: cao mission '{}' published: {} drones, {} iterations, {}", domain, s.name, n,
               c.iterations, core::ToString(c.optimizer.kind));

  // The last waypoints sent: said again (common/repair.hpp) while a live agent's state shows it
  // has not headed for them yet (a waypoint lost on its way); agents take a repeat as a no-op.
  std::vector<msg::Waypoint> sent_wp;
  std::int64_t sent_iteration = -1;
  auto waypoints = [&](std::int64_t iteration, const core::Configuration& X, bool final) {
    sent_wp.clear();
    for (int i = 0; i < n; ++i) {
      sent_wp.push_back(dds::ToMsg(dds::WaypointData{i + 1, iteration, X[i], final}));
      wp_writer.Write(sent_wp.back());
    }
    sent_iteration = iteration;
  };
  if (!resume) waypoints(0, c.starts, false);
  dds::MetricsData metrics;
  metrics.ticks_total = c.iterations;
  metrics.live_agents = n;
  std::map<std::int64_t, std::map<int, dds::ObservationData>> obs;
  std::int64_t next = 0;
  // Robots out of the lockstep (their agent lost): CAO keeps them where they are (Freeze). What
  // freezes and unfreezes a robot is the `member` flag of its observation, which the simulator
  // sets, so the optimiser and the simulator agree at every iteration.
  std::set<int> frozen;    // 0-based
  std::set<int> reported;  // drones whose loss is in `faults` and who are not back since
  auto note_fault = [&](const nlohmann::json& f) {
    if (f.value("kind", "") == "agent_lost") reported.insert(f.value("drone", 0));
    if (f.value("kind", "") == "agent_rejoined") reported.erase(f.value("drone", 0));
    faults.push_back(f);
  };
  auto record_fault = [&](nlohmann::json f) {
    f["wall_time_s"] = process::WallSeconds();
    log->Append(4, wal::Encoder().PutString(f.dump()));
    note_fault(f);
  };
  auto set_frozen = [&](int robot, bool frozen_now) {
    if (frozen_now ? !frozen.insert(robot).second : frozen.erase(robot) == 0) return;
    if (frozen_now) {
      core.Freeze(robot);
    } else {
      core.Unfreeze(robot);
    }
  };
  auto freeze = [&](int robot, bool frozen_now) {
    log->Append(3, wal::Encoder().Put(static_cast<std::int32_t>(robot)).Put(static_cast<std::uint8_t>(frozen_now)));
    set_frozen(robot, frozen_now);
  };
  if (resume) {  // replay the log, then send the waypoints the last iteration chose
    const auto t0 = Clock::now();
    std::optional<core::Configuration> step = c.starts;
    for (std::size_t r = 1; r < replay.records.size(); ++r) {
      wal::Decoder d(replay.records[r].payload);
      const std::uint8_t type = replay.records[r].type;
      if (type == 3) {
        const auto robot = d.Get<std::int32_t>();
        set_frozen(robot, d.Get<std::uint8_t>() != 0);
      } else if (type == 4) {
        note_fault(nlohmann::json::parse(d.GetString()));
      } else if (type == 5) {
        dds::ExpectHolder(d, simulator);
      } else if (type == 2) {
        const auto it_no = d.Get<std::int64_t>();
        if (it_no != next || d.Get<std::int32_t>() != n) {
          spdlog::error("--resume: {} record {} is for iteration {}, expected {}", wal_path, r, it_no, next);
          return process::kExitFailure;
        }
        const auto violations = d.Get<std::int64_t>();
        core::Configuration X(n);
        std::vector<mission::CaoCoordinator::Report> reports(n);
        for (int i = 0; i < n; ++i) {
          X[i].x() = d.Get<double>();
          X[i].y() = d.Get<double>();
          X[i].z() = d.Get<double>();
          reports[i].cells = d.GetVector<int>();
          reports[i].heights = d.GetVector<double>();
        }
        step = core.Iterate(X, reports, violations);
        ++next;
        if (!step) {  // the log holds the last iteration: the mission had ended
          waypoints(next, X, true);
          core.Finish({{"mode", "multi_process"}, {"dropped_samples", drops.total()}, {"faults", faults}});
          wp_writer.WaitForAcks(std::chrono::milliseconds(3000));
          return process::kExitOk;
        }
      }
    }
    const double replay_s = std::chrono::duration<double>(Clock::now() - t0).count();
    spdlog::info("resumed from {}: {} iterations replayed in {:.3f} s; going on at iteration {}", wal_path, next,
                 replay_s, next);
    record_fault({{"kind", "coordinator_restored"}, {"drone", 0}, {"at_iteration", next}, {"replayed_iterations", next},
                  {"replay_s", replay_s}, {"action", "optimiser and run record rebuilt from the write-ahead log"}});
    waypoints(next, *step, next > c.iterations);
  }
  lockstep::RepairTimer repair(std::chrono::milliseconds(20), std::chrono::milliseconds(250),
                              participant.liveliness_lease());
  std::map<int, std::int64_t> headed;  // drone → the newest waypoint iteration its state headed for
  std::set<int> finished;              // drones whose state said done
  auto drain_states = [&] {
    dds::DrainAgentStates(state_reader, limits, drops, alive,
                          [&](const dds::AgentStateData& st, const auto& publication) {
                            alive.Saw(st.drone_id, publication, st.status == dds::AgentStatus::kDone);
                            auto [h, fresh] = headed.try_emplace(st.drone_id, st.heading_to);
                            if (!fresh) h->second = std::max(h->second, st.heading_to);
                            if (st.status == dds::AgentStatus::kDone) finished.insert(st.drone_id);
                          });
  };
  // Whether a live agent (not done) has not headed for the waypoints of `sent_iteration` yet.
  auto lagging = [&] {
    for (int i = 1; i <= n; ++i) {
      // A robot out of the lockstep (its last observation said so) has no agent to head anywhere,
      // whether or not this coordinator ever saw that agent (a restart after it died).
      if (finished.count(i) || !alive.live(i) || frozen.count(i - 1)) continue;
      const auto h = headed.find(i);
      if (h == headed.end() || h->second < sent_iteration) return true;
    }
    return false;
  };
  auto repair_waypoints = [&] {
    if (!lagging()) {
      repair.Progress(Clock::now());
      return;
    }
    if (!repair.Due(Clock::now())) return;
    if (repair.RenewDue() && wp_writer.Renew()) {
      spdlog::warn("iteration {}: {} repairs without progress: renewed the waypoint writer", next, repair.count());
    }
    if (repair.count() % 20 == 1) {
      spdlog::info("iteration {}: an agent has not headed for waypoint {} yet: re-sent the waypoints ({} repairs so far)",
                   next, sent_iteration, repair.count());
    }
    for (const msg::Waypoint& w : sent_wp) wp_writer.Write(w);
  };
  std::optional<Clock::time_point> first;
  auto last_progress = Clock::now();
  const auto stall = std::chrono::duration<double>(3 * (s.stall_timeout_s + s.startup_timeout_s));
  while (true) {
    if (process::StopRequested()) return process::kExitStopped;
    drain_states();
    for (int d : alive.Apply(state_reader.DrainLiveliness())) {
      if (reported.count(d)) continue;
      spdlog::warn("agent {} lost (liveliness lapsed) at iteration {}: its robot hovers where it is", d, next);
      record_fault({{"kind", "agent_lost"}, {"drone", d}, {"detected_at_iteration", next},
                    {"action", "robot hovers; CAO keeps it where it is until its agent is back"}});
    }

    dds::DrainValid(obs_reader, limits, drops, dds::topic::kObservation, [&](const dds::ObservationData& o) {
      if (o.iteration >= next) obs[o.iteration][o.drone_id] = o;
    });
    auto it = obs.find(next);
    if (it != obs.end() && static_cast<int>(it->second.size()) == n) {
      if (!first) first = Clock::now();
      core::Configuration X(n);
      std::vector<mission::CaoCoordinator::Report> reports(n);
      std::int64_t violations = 0;
      metrics.live_agents = 0;
      for (int i = 0; i < n; ++i) {
        const dds::ObservationData& o = it->second[i + 1];
        metrics.live_agents += o.member;
        if (o.member == !frozen.count(i)) continue;
        if (!o.member) {  // out of the lockstep: the loss was noticed by the simulator first
          if (!reported.count(i + 1)) {
            spdlog::warn("robot {} is out of the lockstep at iteration {}: its agent is lost", i + 1, next);
            record_fault({{"kind", "agent_lost"}, {"drone", i + 1}, {"detected_at_iteration", next},
                          {"action", "robot hovers; CAO keeps it where it is until its agent is back"}});
          }
        } else {
          spdlog::info("agent {} is back at iteration {}: CAO moves its robot again", i + 1, next);
          record_fault({{"kind", "agent_rejoined"}, {"drone", i + 1}, {"at_iteration", next},
                        {"action", "robot back in the lockstep; CAO moves it again from where it hovered"}});
        }
        freeze(i, !o.member);
      }
      for (int i = 0; i < n; ++i) {
        dds::ObservationData& o = it->second[i + 1];
        X[i] = o.p;
        reports[i].cells = std::move(o.cells);
        reports[i].heights = std::move(o.heights);
        violations = std::max(violations, o.violations);
      }
      {
        wal::Encoder e;
        e.Put(next).Put(static_cast<std::int32_t>(n)).Put(violations);
        for (int i = 0; i < n; ++i) {
          e.Put(X[i].x()).Put(X[i].y()).Put(X[i].z()).PutVector(reports[i].cells).PutVector(reports[i].heights);
        }
        log->Append(2, e);
      }
      const auto step = core.Iterate(X, reports, violations);
      metrics.tick = next;
      metrics.t_s = static_cast<double>(next);  // fault times (vantage-launch) count iterations here
      metrics.j = core.last_j();
      metrics.j_ratio = core.final_coverage() / 100.0;
      metrics.state = step ? dds::RunState::kRunning : dds::RunState::kDone;
      const double loop_s = std::chrono::duration<double>(Clock::now() - *first).count();
      metrics.ticks_per_second = loop_s > 0 ? next / loop_s : 0.0;
      metrics_writer.Write(dds::ToMsg(metrics));
      obs.erase(obs.begin(), std::next(it));
      ++next;
      last_progress = Clock::now();
      if (step) {
        waypoints(next, *step, false);
        continue;
      }
      waypoints(next, X, true);  // stay: the mission is over
      nlohmann::json extra = {{"mode", "multi_process"},
                              {"iteration_ms", 1000.0 * loop_s / std::max<std::int64_t>(1, next - 1)},
                              {"wall_time_s", loop_s},
                              {"startup_s", std::chrono::duration<double>(*first - started).count()},
                              {"dropped_samples", drops.total()},
                              {"faults", faults}};
      if (s.time_mode == config::TimeMode::kRealTime) {
        extra["time_mode"] = "real_time";
        extra["rate"] = s.real_time.rate;
      }
      core.Finish(extra);
      process::MarkResultsSafe();  // the run record is complete on disk
      // The final waypoints may be lost like any other: said again until every live agent has
      // headed for them (or is done), bounded by the stall time-out.
      {
        const auto end_by = Clock::now() + std::chrono::duration_cast<Clock::duration>(stall);
        repair.Progress(Clock::now());
        while (Clock::now() < end_by && !process::StopRequested()) {
          drain_states();
          alive.Apply(state_reader.DrainLiveliness());
          if (!lagging()) break;
          repair_waypoints();
          notifier.WaitFor(std::chrono::milliseconds(20));
        }
      }
      wp_writer.WaitForAcks(std::chrono::milliseconds(3000));
      spdlog::info("cao mission complete: coverage {:.2f} % -> {:.2f} % (ceiling {:.2f} %), {} violations",
                   core.initial_coverage(), core.final_coverage(), 100.0 * ceiling, violations);
      dds::LogFinalCounts(drops, repair.count());
      return process::kExitOk;
    }
    repair_waypoints();
    if (Clock::now() - last_progress > stall) {
      spdlog::error("no observation for iteration {} for a long time: stopping", next);
      return process::kExitTimeout;
    }
    notifier.WaitFor(std::chrono::milliseconds(20));
  }
}

}  // namespace vantage::coordinator
