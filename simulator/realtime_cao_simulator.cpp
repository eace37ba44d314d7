#include "simulator/realtime_cao_simulator.hpp"
#include "simulator/cao_observation.hpp"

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
#include "common/repair.hpp"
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

std::vector<double> Flatten(const core::Configuration& p) {
  std::vector<double> xyz;
  for (const core::Vec3& q : p) xyz.insert(xyz.end(), {q.x(), q.y(), q.z()});
  return xyz;
}

core::Configuration Unflatten(const std::vector<double>& xyz, int n) {
  if (xyz.size() != 3 * static_cast<std::size_t>(n)) throw std::runtime_error("a round record has the wrong size");
  core::Configuration p(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) p[i] = core::Vec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  return p;
}

}  // namespace

int RunRealTimeCaoSimulator(dds::Participant& participant, dds::Notifier& notifier,
                            dds::Writer<msg::ClockPubSubType>& clock_writer,
                            dds::PerDroneWriter<msg::PosePubSubType>& pose_writer,
                            dds::Reader<msg::VelocityCmdPubSubType>& cmd_reader,
                            dds::Reader<msg::AgentStatePubSubType>& state_reader, const dds::MissionInfo& mission,
                            const std::string& state_dir, bool resume) {
  const config::Scenario& s = mission.scenario;
  const config::CaoSetup& c = s.cao;
  const config::RealTimeSpec& rt = s.real_time;
  const core::HeightMap truth = mission::CaoTerrain(s);
  const core::VisibilityMethod visibility = mission::VisibilityFor(c, truth.grid().size());
  core::CaoConstraints cons = c.constraints;
  cons.x = truth.grid().x();
  cons.y = truth.grid().y();
  const int n = static_cast<int>(c.starts.size());
  const double h = 1.0 / rt.physics_hz;
  const int per_pose = rt.steps_per_pose();
  const std::int64_t timeout_steps = static_cast<std::int64_t>(std::floor(rt.command_timeout_s * rt.physics_hz));
  const dds::Limits limits = dds::LimitsFor(s);
  dds::DropCounter drops("simulator");
  dds::ApplyNetwork(s.network, "simulator", rt.rate);
  dds::Writer<msg::ObservationPubSubType> obs_writer(participant, dds::topic::kObservation, dds::qos::Lockstep());
  spdlog::info("cao mission '{}' ({}) in real time at rate {}: {} robots over a {}x{} terrain, physics at {} Hz, "
               "poses at {} Hz, commands time out after {} s",
               s.name, mission.mission_id, rt.rate, n, truth.grid().nx(), truth.grid().ny(), rt.physics_hz,
               rt.pose_hz, rt.command_timeout_s);

  dds::LivenessTracker alive(participant, n, 2 * participant.liveliness_lease());
  auto publish_clock = [&](std::int64_t step, dds::RunState state) {
    clock_writer.Write(dds::ToMsg(dds::ClockData{step, static_cast<double>(step) * h, state, alive.live_count()}));
  };
  core::Configuration p = c.starts;
  std::int64_t step = 0, next_obs = 0, violations = 0;
  std::set<int> done;  // its agent said done: hovers for good
  // The last observations sent, while a live robot has not headed past them (said again).
  std::int64_t obs_pending = -1;
  core::Configuration obs_p;
  std::vector<std::uint8_t> obs_member;
  std::optional<wal::Writer> log;
  bool resumed = false;
  if (!state_dir.empty()) {
    const int opened = OpenStateLog(state_dir, resume, mission, &log, &resumed,
                                    [&](wal::Decoder& d) {
                                      step = d.Get<std::int64_t>();
                                      next_obs = d.Get<std::int64_t>();
                                      violations = d.Get<std::int64_t>();
                                      p = Unflatten(d.GetVector<double>(), n);
                                      done.clear();
                                      for (int id : d.GetVector<std::int32_t>()) done.insert(id);
                                      obs_pending = d.Get<std::int64_t>();
                                      obs_p = obs_pending >= 0 ? Unflatten(d.GetVector<double>(), n) : obs_p;
                                      obs_member = d.GetVector<std::uint8_t>();
                                    },
                                    &alive);
    if (opened != process::kExitOk) return opened;
  } else if (resume) {
    spdlog::error("--resume needs --state-dir (where the simulator's log is)");
    return process::kExitBadInput;
  }
  auto saw = [&](int id, const eprosima::fastdds::dds::InstanceHandle_t& publication, bool said_done) {
    return dds::SawAgent(log, kAgentRecord, alive, id, publication, said_done);
  };
  std::vector<Said> said(static_cast<std::size_t>(n) + 1);
  auto take_state = [&](const dds::AgentStateData& st) {
    Said& w = said[st.drone_id];
    w.at_iteration = std::max(w.at_iteration, st.at_iteration);
    w.heading_to = std::max(w.heading_to, st.heading_to);
    if (st.status == dds::AgentStatus::kDone && done.insert(st.drone_id).second) {
      spdlog::info("robot {} is done (on its final waypoint) at step {}: it hovers there", st.drone_id, step);
    }
  };
  if (resumed) {
    spdlog::info("resumed at step {} (t = {} s), {} observations sent: the robots held their positions meanwhile", step,
                 step * h, next_obs);
  } else {
    publish_clock(0, dds::RunState::kWaiting);
    const int up = WaitForAgents(state_reader, notifier, limits, drops, alive, n, s.startup_timeout_s,
                                 [&](const dds::AgentStateData& st, const auto& publication) {
                                   saw(st.drone_id, publication, false);
                                 });
    if (up == process::kExitTimeout) publish_clock(0, dds::RunState::kAborted);
    if (up != process::kExitOk) return up;
    spdlog::info("all {} agents ready: the clock starts", n);
  }

  auto checkpoint = [&](std::int64_t at) {
    if (!log) return;
    const std::vector<std::int32_t> d(done.begin(), done.end());
    wal::Encoder e;
    e.Put(at).Put(next_obs).Put(violations).PutVector(Flatten(p)).PutVector(d).Put(obs_pending);
    if (obs_pending >= 0) e.PutVector(Flatten(obs_p));
    e.PutVector(obs_member);
    log->Append(kTickRecord, e);
  };
  std::vector<msg::Pose> last_round(static_cast<std::size_t>(n));
  auto publish_poses = [&](std::int64_t at) {
    checkpoint(at);
    dds::PoseData d;
    d.tick = at;
    for (int i = 0; i < n; ++i) {
      d.drone_id = i + 1;
      d.p = p[i].head<2>();
      d.z = p[i].z();
      d.member = alive.live(i + 1);
      d.others.clear();
      for (int j = 0; j < n; ++j)
        if (j != i) d.others.push_back({j + 1, p[j].head<2>(), alive.live(j + 1), p[j].z(), said[j + 1].heading_to});
      last_round[i] = dds::ToMsg(d);
      pose_writer.Write(i + 1, last_round[i]);
    }
  };
  std::vector<int> cells;
  auto send_observations = [&](std::int64_t iteration) {
    for (int i = 0; i < n; ++i) {
      obs_writer.Write(dds::ToMsg(Observe(truth, obs_p[i], i + 1, c.range_m, visibility, iteration, step, violations,
                                          obs_member[i] != 0, &cells)));
    }
  };

  realtime_parts::CommandMailbox<core::Vec3> commands(n, timeout_steps, h);
  std::int64_t refused = 0;
  double min_sep = MinSeparation(p);
  realtime::Quantiles arrival_s;
  double last_obs_t = step * h;
  realtime_parts::PhysicsClock clock(rt.rate, h, per_pose, step);
  publish_poses(step);
  publish_clock(step, dds::RunState::kRunning);
  if (resumed && obs_pending >= 0) send_observations(obs_pending);  // the coordinator may not have them

  auto physics_step = [&]() {
    core::Configuration next(p.size());
    for (int i = 0; i < n; ++i) {  // a robot done hovers for good
      next[i] = core::StepKinematics3(p[i], commands.Flown(i, step, !done.count(i + 1)), c.flight.speed_limit_mps, h);
    }
    refused += core::RefuseUnsafe(truth, cons, p, &next);
    violations += core::CountViolations(truth, cons, p, next);
    p = std::move(next);
    ++step;
    min_sep = std::min(min_sep, MinSeparation(p));
  };
  // Every robot whose agent is live and not done says it stands on waypoint next_obs.
  auto team_arrived = [&] {
    int flying = 0;
    for (int i = 1; i <= n; ++i) {
      if (done.count(i) || !alive.live(i)) continue;
      ++flying;
      if (said[i].at_iteration < next_obs) return false;
    }
    return flying > 0;
  };
  lockstep::RepairTimer obs_repair(std::chrono::milliseconds(20), std::chrono::milliseconds(250),
                                  participant.liveliness_lease());
  AllLostWatch all_lost(s.stall_timeout_s);
  // A resumed simulator learns who is alive afresh, as the lockstep one does (cao_simulator.cpp).
  bool in_grace = resumed;
  const auto grace_end = Clock::now() + std::chrono::seconds(5);
  while (true) {
    if (process::StopRequested()) {
      publish_clock(step, dds::RunState::kAborted);
      return process::kExitStopped;
    }
    dds::DrainAgentStates(state_reader, limits, drops, alive,
                          [&](const dds::AgentStateData& st, const auto& publication) {
                            if (saw(st.drone_id, publication, st.status == dds::AgentStatus::kDone)) {
                              spdlog::info("agent {} is back at step {}: its commands are flown again", st.drone_id,
                                           step);
                            }
                            take_state(st);
                          });
    std::vector<int> gone = alive.Apply(state_reader.DrainLiveliness());
    if (in_grace && Clock::now() > grace_end) {  // an agent that died while we were down never speaks
      in_grace = false;
      for (int d : alive.MarkUnseenLost()) gone.push_back(d);
    }
    for (int d : gone) {
      if (done.count(d)) continue;
      spdlog::warn("agent {} lost (liveliness lapsed) at step {}: its robot hovers once its last command times out", d,
                   step);
    }
    commands.Drain(cmd_reader, limits, drops, alive, step,
                   [](const dds::CommandData& cd) { return core::Vec3(cd.u.x(), cd.u.y(), cd.uz); });
    // The end: every robot done, or lost with one done at least; every one lost and none done
    // for half the stall time-out: nobody can fly, the mission fails.
    int settled = 0;
    for (int i = 1; i <= n; ++i) settled += done.count(i) || !alive.live(i);
    if (settled == n && !done.empty()) break;
    if (all_lost.Expired(settled == n, "step " + std::to_string(step), next_obs)) {
      publish_clock(step, dds::RunState::kAborted);
      return process::kExitFailure;
    }
    if (team_arrived() && done.empty()) {  // the team stands on waypoint next_obs: the sensors report
      obs_p = p;
      obs_member.assign(static_cast<std::size_t>(n), 0);
      for (int i = 0; i < n; ++i) obs_member[i] = alive.live(i + 1) && !done.count(i + 1);
      obs_pending = next_obs;
      arrival_s.Add(step * h - last_obs_t);
      last_obs_t = step * h;
      ++next_obs;
      send_observations(obs_pending);
      obs_repair.Progress(Clock::now());
    }
    if (obs_pending >= 0) {  // said again while a live robot has not headed past them
      bool all_headed = true;
      for (int i = 1; i <= n && all_headed; ++i)
        all_headed = done.count(i) || !alive.live(i) || said[i].heading_to > obs_pending;
      if (all_headed) {
        obs_pending = -1;
      } else if (obs_repair.Due(Clock::now())) {
        if (obs_repair.count() % 20 == 1) {
          spdlog::info("observation {}: a robot has not headed for the next waypoint yet: said again ({} repairs so far)",
                       obs_pending, obs_repair.count());
        }
        send_observations(obs_pending);
      }
    }
    clock.CatchUp(&step, std::numeric_limits<std::int64_t>::max(), physics_step, [&] {
      publish_poses(step);
      publish_clock(step, dds::RunState::kRunning);
    });
    clock.WaitForNext(notifier, step);
  }
  publish_poses(step);
  publish_clock(step, dds::RunState::kDone);
  realtime_parts::RepeatLastRound(participant, notifier, pose_writer, last_round,
                                  [&] { publish_clock(step, dds::RunState::kDone); });
  obs_writer.WaitForAcks(std::chrono::milliseconds(1000));
  clock_writer.WaitForAcks(std::chrono::milliseconds(1000));
  spdlog::info("cao mission complete at step {} (t = {} s): {} observations, {} constraint violations, {} commands "
               "timed out, {} steps refused as unsafe, min separation {:.4f} m",
               step, step * h, next_obs, violations, commands.timed_out(), refused, min_sep);
  nlohmann::json figures = {{"role", "simulator"},
                            {"physics_steps", step},
                            {"observations", next_obs},
                            {"constraint_violations", violations},
                            {"refused_steps", refused},
                            {"min_separation_m", min_sep},
                            {"iteration_s", arrival_s.Summary(1.0)}};
  commands.AddFigures(&figures);
  clock.AddFigures(&figures);
  realtime::LogFigures(figures);
  dds::LogFinalCounts(drops, obs_repair.count());
  return process::kExitOk;
}

}  // namespace vantage::simulator
