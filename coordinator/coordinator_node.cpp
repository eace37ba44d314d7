#include "coordinator/coordinator_node.hpp"

#include "coordinator/cao_coordinator.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <map>

#include "common/core/angle_aware.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/mission_link.hpp"
#include "common/inprocess.hpp"
#include "common/process.hpp"
#include "common/run_record.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::coordinator {

using Clock = std::chrono::steady_clock;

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
  const int domain = options_.domain_id >= 0 ? options_.domain_id : s.domain_id;
  const int n = s.drone_count();
  const std::int64_t K = s.ticks();
  const double dt = s.dt_s();
  if (s.angle_aware.exact_field) {
    const std::int64_t cells = core::VirtualField(s.angle_aware.target, s.angle_aware.altitude_m).size();
    spdlog::info("exact mode: building φ over {} cells ({} MB)", cells, cells * 4 / 1000000);
  }
  core::AngleAwareCoordinatorCore core(s.angle_aware, s.angle_points);
  record::RunRecorder recorder(options_.out_dir, n, core.J0(), s.angle_aware.exact_field);
  const auto snapshots = mission::SnapshotTicks(s);
  const auto angle_ticks = mission::AngleTicks(s);
  const std::int64_t map_every = std::max<std::int64_t>(1, std::llround(s.map_period_s / dt));

  dds::Participant participant(domain, "vantage-coordinator", options_.transport);
  dds::Notifier notifier;
  dds::Writer<msg::MissionPubSubType> mission_writer(participant, dds::topic::kMission, dds::qos::Mission());
  dds::Writer<msg::ImportancePatchPubSubType> patch_writer(participant, dds::topic::kImportancePatch,
                                                           dds::qos::Lockstep());
  dds::Writer<msg::CoverageTermsPubSubType> terms_writer(participant, dds::topic::kCoverageTerms,
                                                         dds::qos::Lockstep());
  dds::Writer<msg::ImportanceMapPubSubType> map_writer(participant, dds::topic::kImportanceMap,
                                                       dds::qos::ImportanceMap());
  dds::Writer<msg::MetricsPubSubType> metrics_writer(participant, dds::topic::kMetrics, dds::qos::Metrics());
  dds::Reader<msg::AgentStatePubSubType> state_reader(participant, dds::topic::kAgentState,
                                                       dds::qos::AgentState(), &notifier);
  const dds::Limits limits = dds::LimitsFor(s);
  dds::DropCounter drops("coordinator");

  msg::Mission m;
  m.mission_id(s.name + "-" + std::to_string(::getpid()) + "-" +
               std::to_string(std::chrono::system_clock::now().time_since_epoch().count()));
  m.scenario_yaml(s.yaml);
  m.scenario_name(s.name);
  mission_writer.Write(m);
  spdlog::info("domain {}: mission '{}' published: {} drones, {} ticks, J0 = {:.6g}", domain, s.name, n,
               K, core.J0());

  std::int64_t stop_tick = K;  // completion mode may end the mission earlier
  auto publish_patches = [&](std::int64_t tick, const std::vector<core::Vec2>& centres) {
    std::vector<core::Peer> known(n);
    for (int i = 0; i < n; ++i) known[i] = {i + 1, centres[i]};
    for (int i = 0; i < n; ++i) {
      dds::PatchData d{i + 1, tick, core.PatchAround(centres[i]), core.CompletionTarget(i + 1, known),
                       stop_tick < K ? stop_tick : -1};
      if (!patch_writer.Write(dds::ToMsg(d))) {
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
  if (!core.sends_terms()) publish_patches(0, s.angle_aware.starts);  // p_{−1} := p_0
  // Exact φ takes 30 ms to compress into a map: then only at the snapshot times.
  const bool maps = !s.angle_aware.exact_field;
  if (maps) publish_map(0);
  publish_metrics(0, dds::RunState::kWaiting, 0.0);

  std::map<std::int64_t, std::map<int, dds::AgentStateData>> states;  // tick → drone → state
  record::TickRow pending;  // row k−1, waiting for the diagnostics of step k−1
  pending.drones.resize(n);
  std::int64_t next = 0;
  std::vector<core::Peer> live;
  core::CoordinatorTick tick_out;
  dds::LivenessTracker alive(n);
  std::vector<core::Vec2> last_p = s.angle_aware.starts;
  nlohmann::json faults = nlohmann::json::array();
  std::optional<Clock::time_point> first_tick;
  auto last_progress = Clock::now();
  auto last_metrics = Clock::now();
  auto finish = [&](bool completed, const std::string& reason) {
    const auto now = Clock::now();
    const double loop_s = first_tick ? std::chrono::duration<double>(now - *first_tick).count() : 0.0;
    const double startup_s =
        std::chrono::duration<double>((first_tick ? *first_tick : now) - started).count();
    recorder.WriteSummary({{"mode", "multi_process"},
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
                           {"startup_s", startup_s},
                           {"ticks_per_second", loop_s > 0 ? next / loop_s : 0.0},
                           {"dropped_samples", drops.total()},
                           {"faults", faults}});
    publish_metrics(next, completed ? dds::RunState::kDone : dds::RunState::kAborted,
                    loop_s > 0 ? next / loop_s : 0.0);
  };

  const auto startup = std::chrono::duration<double>(s.startup_timeout_s);
  const auto stall = std::chrono::duration<double>(s.stall_timeout_s);
  while (true) {
    if (process::StopRequested()) {
      finish(false, "stopped by signal");
      return process::kExitStopped;
    }
    dds::DrainValidFrom(state_reader, limits, drops, dds::topic::kAgentState,
                        [&](const dds::AgentStateData& st, const auto& publication) {
                          alive.Saw(st.drone_id, publication);
                          if (st.tick >= next) states[st.tick][st.drone_id] = st;  // older: readiness, repeats
                        });
    for (int d : alive.Apply(state_reader.DrainLiveliness())) {
      spdlog::warn("agent {} lost (liveliness lapsed) at tick {}: its camera no longer counts", d, next);
      live_agents = alive.live_count();
      faults.push_back({{"kind", "agent_lost"}, {"drone", d}, {"detected_at_tick", next}, {"detected_at_s", next * dt},
                        {"action", "drone hovers; dropped from the Voronoi partition, kept in collision avoidance"}});
    }
    auto it = states.find(next);
    bool complete = it != states.end() || alive.live_count() == 0;
    for (int i = 1; i <= n && complete; ++i) complete = !alive.live(i) || (it != states.end() && it->second.count(i));
    if (complete) {
      if (it == states.end()) it = states.emplace(next, std::map<int, dds::AgentStateData>{}).first;
      const std::int64_t k = next;
      if (!first_tick) first_tick = Clock::now();
      std::vector<core::Vec2> p(n);
      std::vector<bool> has(n);
      for (int i = 0; i < n; ++i) {
        has[i] = it->second.count(i + 1) > 0;  // a lost agent's drone hovers where it was last seen
        if (has[i]) last_p[i] = it->second[i + 1].p;
        p[i] = last_p[i];
      }
      if (k >= 1) {  // the diagnostics of step k−1 complete row k−1
        for (int i = 0; i < n; ++i) {
          if (!has[i]) {
            pending.drones[i].live = false;
            continue;
          }
          const dds::AgentStateData& st = it->second[i + 1];
          record::DroneRow& d = pending.drones[i];
          if (st.diag_tick == k - 1) {
            d.u = st.u;
            d.importance = st.importance;
            d.slack = st.slack;
            d.active = st.active;
            d.relaxed = st.relaxed;
          } else {
            spdlog::warn("tick {}: drone {} sent no diagnostics for step {}", k, i + 1, k - 1);
          }
        }
        recorder.Append(pending);
      }
      if (snapshots.count(k)) recorder.Snapshot(k, k * dt, core.grid(), core.PsiSnapshot(), p);
      if (angle_ticks.count(k)) recorder.AngleRecord(k * dt, core.probe());
      if (k == stop_tick) {
        recorder.Finish(k, k * dt, core.J(), p);
        if (s.angle_aware.exact_field) recorder.FinalShare(core.Share5dBelow());
        if (maps) publish_map(K);
        next = k;
        finish(true, k < K ? "completion target reached" : "mission complete");
        metrics_writer.WaitForAcks(std::chrono::milliseconds(200));
        spdlog::info("mission complete: J/J0 = {:.4g}, min separation {:.4f} m; run record in {}",
                     core.J() / core.J0(), recorder.min_separation(), options_.out_dir);
        return process::kExitOk;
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
      if (core.sends_terms()) {  // the agents' step k waits for these
        for (std::size_t l = 0; l < live.size(); ++l)
          terms_writer.Write(dds::ToMsg(dds::TermsData{live[l].id, k, tick_out.terms[l]}));
      } else {
        publish_patches(k + 1, p);
      }
      if (maps && (k + 1) % map_every == 0) publish_map(k + 1);
      states.erase(states.begin(), std::next(it));
      next = k + 1;
      last_progress = Clock::now();
      if (last_progress - last_metrics > std::chrono::milliseconds(100)) {
        const double loop_s = std::chrono::duration<double>(last_progress - *first_tick).count();
        publish_metrics(next, dds::RunState::kRunning, loop_s > 0 ? next / loop_s : 0.0);
        last_metrics = last_progress;
      }
      continue;
    }
    const auto now = Clock::now();
    if (now - last_progress > (first_tick ? stall : startup + stall)) {
      std::string missing;
      for (int i = 1; i <= n; ++i)
        if (alive.live(i) && (it == states.end() || !it->second.count(i))) missing.append(" ").append(std::to_string(i));
      spdlog::error("no state from drone(s){} for tick {} within {} s: stopping", missing, next,
                    std::chrono::duration<double>(now - last_progress).count());
      finish(false, "stalled at tick " + std::to_string(next));
      return process::kExitTimeout;
    }
    notifier.WaitFor(std::chrono::milliseconds(20));
  }
}

}  // namespace vantage::coordinator
