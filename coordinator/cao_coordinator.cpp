#include "coordinator/cao_coordinator.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <map>

#include "common/cao_inprocess.hpp"
#include "common/core/visibility.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/liveness.hpp"
#include "common/dds/mission_link.hpp"
#include "common/process.hpp"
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
  const double ceiling = core::VisibilityCeiling(truth, c.constraints.z_max, c.constraints.d, c.range_m, c.ceiling_stride);
  mission::CaoCoordinator core(s, grid, options.out_dir, ceiling);
  mission::WriteTerrainNpy(options.out_dir + "/terrain.npy", truth);

  dds::Participant participant(domain, "vantage-coordinator", options.transport);
  dds::Notifier notifier;
  dds::Writer<msg::MissionPubSubType> mission_writer(participant, dds::topic::kMission, dds::qos::Mission());
  dds::Writer<msg::WaypointPubSubType> wp_writer(participant, dds::topic::kWaypoint, dds::qos::Waypoint());
  dds::Writer<msg::MetricsPubSubType> metrics_writer(participant, dds::topic::kMetrics, dds::qos::Metrics());
  dds::Reader<msg::ObservationPubSubType> obs_reader(participant, dds::topic::kObservation, dds::qos::Lockstep(),
                                                      &notifier);
  // Only to notice a lost agent for the run record: its robot hovers (the simulator sees to it)
  // and the optimiser goes on with the positions the observations report.
  dds::Reader<msg::AgentStatePubSubType> state_reader(participant, dds::topic::kAgentState, dds::qos::AgentState(),
                                                       &notifier, dds::kAllDrones);
  dds::LivenessTracker alive(n);
  nlohmann::json faults = nlohmann::json::array();
  dds::Limits limits = dds::LimitsFor(s);
  limits.grid_nx = grid.nx();
  limits.grid_ny = grid.ny();
  dds::DropCounter drops("coordinator");
  msg::Mission m;
  m.mission_id(s.name + "-" + std::to_string(::getpid()));
  m.scenario_yaml(s.yaml);
  m.scenario_name(s.name);
  mission_writer.Write(m);
  spdlog::info("domain {}: cao mission '{}' published: {} drones, {} iterations, {}", domain, s.name, n,
               c.iterations, core::ToString(c.optimizer.kind));

  auto waypoints = [&](std::int64_t iteration, const core::Configuration& X, bool final) {
    for (int i = 0; i < n; ++i) wp_writer.Write(dds::ToMsg(dds::WaypointData{i + 1, iteration, X[i], final}));
  };
  waypoints(0, c.starts, false);
  dds::MetricsData metrics;
  metrics.ticks_total = c.iterations;
  metrics.live_agents = n;
  std::map<std::int64_t, std::map<int, dds::ObservationData>> obs;
  std::int64_t next = 0;
  std::optional<Clock::time_point> first;
  auto last_progress = Clock::now();
  const auto stall = std::chrono::duration<double>(3 * (s.stall_timeout_s + s.startup_timeout_s));
  while (true) {
    if (process::StopRequested()) return process::kExitStopped;
    dds::DrainValidFrom(state_reader, limits, drops, dds::topic::kAgentState,
                        [&](const dds::AgentStateData& st, const auto& publication) {
                          alive.Saw(st.drone_id, publication, st.status == dds::AgentStatus::kDone);
                        });
    for (int d : alive.Apply(state_reader.DrainLiveliness())) {
      spdlog::warn("agent {} lost (liveliness lapsed) at iteration {}: its robot hovers where it is", d, next);
      faults.push_back({{"kind", "agent_lost"}, {"drone", d}, {"detected_at_iteration", next},
                        {"wall_time_s", process::WallSeconds()},
                        {"action", "robot hovers for the rest of the mission; CAO goes on with the measured positions"}});
      metrics.live_agents = alive.live_count();
      core.Freeze(d - 1);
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
      for (int i = 0; i < n; ++i) {
        dds::ObservationData& o = it->second[i + 1];
        X[i] = o.p;
        reports[i].cells = std::move(o.cells);
        reports[i].heights = std::move(o.heights);
        violations = std::max(violations, o.violations);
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
      core.Finish({{"mode", "multi_process"},
                   {"iteration_ms", 1000.0 * loop_s / std::max<std::int64_t>(1, next - 1)},
                   {"wall_time_s", loop_s},
                   {"startup_s", std::chrono::duration<double>(*first - started).count()},
                   {"dropped_samples", drops.total()},
                   {"faults", faults}});
      wp_writer.WaitForAcks(std::chrono::milliseconds(3000));
      spdlog::info("cao mission complete: coverage {:.2f} % -> {:.2f} % (ceiling {:.2f} %), {} violations",
                   core.initial_coverage(), core.final_coverage(), 100.0 * ceiling, violations);
      return process::kExitOk;
    }
    if (Clock::now() - last_progress > stall) {
      spdlog::error("no observation for iteration {} for a long time: stopping", next);
      return process::kExitTimeout;
    }
    notifier.WaitFor(std::chrono::milliseconds(20));
  }
}

}  // namespace vantage::coordinator
