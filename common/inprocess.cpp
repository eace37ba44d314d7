#include "common/inprocess.hpp"

#include <chrono>
#include <cmath>
#include <optional>

#include "common/camera_rig.hpp"
#include "common/core/angle_aware.hpp"
#include "common/image_set.hpp"
#include "common/run_record.hpp"

namespace vantage::mission {

namespace {

// round(t/dt) of each time, within 0..K.
std::set<std::int64_t> TicksAt(const std::vector<double>& times, const config::Scenario& s) {
  std::set<std::int64_t> ticks;
  for (double t : times) {
    const auto k = static_cast<std::int64_t>(std::llround(t / s.dt_s()));
    ticks.insert(std::min<std::int64_t>(k, s.ticks()));
  }
  return ticks;
}

}  // namespace

std::set<std::int64_t> SnapshotTicks(const config::Scenario& s) {
  return TicksAt(s.snapshot_times_s, s);
}

std::set<std::int64_t> AngleTicks(const config::Scenario& s) { return TicksAt(s.angle_times_s, s); }

InProcessResult RunAngleAwareInProcess(const config::Scenario& s, const std::string& out_dir,
                                       const ProgressFn& progress) {
  const auto wall0 = std::chrono::steady_clock::now();
  const core::AngleAwareSetup& setup = s.angle_aware;
  const int n = s.drone_count();
  core::AngleAwareCoordinatorCore coordinator(setup, s.angle_points);
  std::vector<core::AngleAwareAgentCore> agents;
  const core::BarrierMargins margins =
      core::LockstepMargins(s.tracker, setup.controller.speed_limit_mps);
  for (int i = 0; i < n; ++i) {
    agents.emplace_back(setup, i + 1);
    if (s.tracker) agents.back().set_delay_margins(margins.collision_m, margins.fence_m);
  }
  // The simulator's physics (core::StepTeam): the tracker's velocities and the safety filter.
  std::vector<core::Vec2> vel(static_cast<std::size_t>(n), core::Vec2::Zero());
  const core::Geofence fence = core::FenceOf(setup);
  std::int64_t unsafe = 0;                      // the filter's count up to p_k (core::StepTeam)
  std::vector<core::Vec2> p = setup.starts;     // p_k
  std::vector<core::Vec2> prev = setup.starts;  // p_{k−1} (p_0 at k = 0): patch centres
  record::RunRecorder recorder(out_dir, n, coordinator.J0(), setup.exact_field);
  recorder.SetSafetyFilter(setup.safety_filter);
  // The cameras (camera.enabled): every due image of tick k from p_k, into the image set.
  std::optional<CameraRig> cameras;
  std::optional<record::ImageSetWriter> images;
  if (s.camera.enabled) {
    cameras.emplace(s);
    images.emplace(out_dir, cameras->camera());
  }
  auto shoot = [&](std::int64_t k) {
    if (!cameras) return;
    for (const Shot& shot : cameras->Shoot(k, p)) {
      images->Add(shot.drone, shot.tick, shot.t_s, shot.pose.Rotation(), shot.pose.t, shot.image);
    }
  };
  // controller: lawnmower: each drone flies its block of the survey's lanes (core/survey.hpp).
  std::vector<core::SurveyFlight> survey;
  if (setup.survey) {
    for (auto& w : core::PlanSurvey(SurveySpecOf(s))) survey.emplace_back(std::move(w));
  }
  const auto snapshots = SnapshotTicks(s);
  const auto angle_ticks = AngleTicks(s);

  std::vector<core::Peer> live(n), peers;
  std::vector<core::Peer> prev_live(n);
  for (int i = 0; i < n; ++i) prev_live[i] = {i + 1, setup.starts[i]};
  std::vector<core::Vec2> obstacles;
  std::vector<core::PsiPatch> patches(n);
  core::CoordinatorTick tick;
  record::TickRow row;
  row.drones.resize(n);
  std::int64_t end_tick = setup.ticks;  // completion mode may end the mission earlier
  std::vector<std::optional<core::Vec2>> targets(n);
  for (std::int64_t k = 0; k <= end_tick; ++k) {
    const double t = static_cast<double>(k) * setup.dt_s;
    if (snapshots.count(k))
      recorder.Snapshot(k, t, coordinator.grid(), coordinator.PsiSnapshot(), p);
    if (angle_ticks.count(k)) recorder.AngleRecord(t, coordinator.probe());
    shoot(k);
    if (k == end_tick) break;
    row.tick = k;
    row.t_s = t;
    row.j = coordinator.J();
    row.share_5d = coordinator.Share5dBelow();
    row.unsafe_steps = unsafe;
    // The coordinator: patches of ψ_k around p_{k−1}, or the terms of (5) at p_k; then the fold.
    if (!coordinator.sends_terms()) {
      for (int i = 0; i < n; ++i) patches[i] = coordinator.PatchAround(prev[i]);
    }
    for (int i = 0; i < n; ++i) live[i] = {i + 1, p[i]};
    // Completion targets ride with the patch of ψ_k, from the positions the coordinator knew.
    for (int i = 0; i < n; ++i) targets[i] = coordinator.CompletionTarget(i + 1, prev_live);
    coordinator.Tick(live, &tick);
    prev_live = live;
    // The agents.
    std::vector<core::Vec2> u(n);
    for (int i = 0; i < n; ++i) {
      peers.clear();
      obstacles.clear();
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        peers.push_back({j + 1, p[j]});
        obstacles.push_back(p[j]);
      }
      core::ControlResult r;
      if (setup.survey) {  // the lawnmower's lane, no QP (its diagnostics stay 0)
        r.u = survey[i].Command(p[i], setup.controller.speed_limit_mps, setup.dt_s);
      } else {
        r = coordinator.sends_terms()
                ? agents[i].StepWithTerms(p[i], obstacles, tick.terms[i])
                : agents[i].Step(p[i], peers, obstacles, patches[i].view(), targets[i]);
      }
      u[i] = r.u;
      record::DroneRow& d = row.drones[i];
      d.p = p[i];
      d.u = r.u;
      d.importance = r.terms.I;
      d.slack = r.w;
      d.j_near = tick.j_near[i];
      d.active = r.active;
      d.relaxed = r.relaxed;
      d.live = true;
    }
    recorder.Append(row);
    prev = p;
    unsafe +=
        core::StepTeam(&p, &vel, u, setup.controller.speed_limit_mps, setup.dt_s, s.tracker, fence);
    if (progress && !progress(k + 1, (k + 1) * setup.dt_s, coordinator.J() / coordinator.J0())) {
      InProcessResult stopped;  // the record so far, as a killed run leaves it: no summary
      stopped.ticks = k + 1;
      stopped.wall_time_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      stopped.final_j_ratio = coordinator.J() / coordinator.J0();
      stopped.unsafe_steps = unsafe;
      stopped.stopped = true;
      return stopped;
    }
    if (coordinator.Complete() && end_tick == setup.ticks) end_tick = k + 1;
  }
  const double t_end = static_cast<double>(end_tick) * setup.dt_s;
  recorder.Finish(end_tick, t_end, coordinator.J(), p, unsafe);
  if (setup.exact_field) recorder.FinalShare(coordinator.Share5dBelow());
  const double reconstructable =
      images ? images->Finish(cameras->scene(), CameraRig::kTruthSpacingM) : 0.0;
  InProcessResult result;
  result.ticks = end_tick;
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  result.final_j_ratio = coordinator.J() / coordinator.J0();
  result.unsafe_steps = unsafe;
  recorder.WriteSummary({{"mode", "in_process"},
                         {"scenario", s.name},
                         {"field", setup.exact_field ? "exact" : "compressed"},
                         {"controller", setup.angle_blind ? "angle_blind" : "angle_aware"},
                         {"drones", n},
                         {"ticks", end_tick},
                         {"completion", setup.completion.enabled},
                         {"dt_s", setup.dt_s},
                         {"completed", true},
                         {"wall_time_s", result.wall_time_s},
                         {"images", images ? static_cast<std::int64_t>(images->size()) : 0},
                         {"reconstructable_share", reconstructable},
                         {"ticks_per_second", end_tick / std::max(result.wall_time_s, 1e-9)}});
  return result;
}

}  // namespace vantage::mission
