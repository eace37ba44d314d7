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
#include "common/repair.hpp"
#include "simulator/startup.hpp"
#include "simulator/state_log.hpp"

namespace vantage::simulator {
namespace {

using realtime::Clock;

struct Held {
  core::Vec3 u = core::Vec3::Zero();
  std::int64_t stamp = -1;  // the physics step of the pose it was computed from; −1 none yet
  bool flown = false;       // false: timed out (or none yet), the robot hovers
};

// What each robot's newest state says (its agent's word).
struct Said {
  std::int64_t at_iteration = -1;
  std::int64_t heading_to = -1;
};

double MinSeparation(const core::Configuration& p) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) d = std::min(d, (p[i] - p[j]).norm());
  return d;
}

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

  dds::LivenessTracker alive(n, 2 * participant.liveliness_lease());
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
      core::VisibleCells(truth, obs_p[i], c.range_m, &cells, visibility);
      dds::ObservationData o;
      o.drone_id = i + 1;
      o.iteration = iteration;
      o.tick = step;
      o.p = obs_p[i];
      o.cells = cells;
      o.heights.resize(cells.size());
      for (std::size_t j = 0; j < cells.size(); ++j) o.heights[j] = truth.AtIndex(cells[j]);
      o.violations = violations;
      o.member = obs_member[i] != 0;
      obs_writer.Write(dds::ToMsg(o));
    }
  };

  std::vector<Held> held(static_cast<std::size_t>(n));
  std::int64_t timed_out = 0, expired = 0, deadline_misses = 0, refused = 0, stale_commands = 0, steps_hovered = 0;
  double min_sep = MinSeparation(p);
  realtime::Quantiles command_age, step_lateness, arrival_s;
  double last_obs_t = step * h;
  const realtime::SimClock clock(rt.rate, Clock::now() - std::chrono::duration_cast<Clock::duration>(
                                                              std::chrono::duration<double>(step * h / rt.rate)));
  publish_poses(step);
  publish_clock(step, dds::RunState::kRunning);
  if (resumed && obs_pending >= 0) send_observations(obs_pending);  // the coordinator may not have them

  auto physics_step = [&]() {
    core::Configuration next(p.size());
    for (int i = 0; i < n; ++i) {
      Held& cm = held[i];
      const bool fresh = !done.count(i + 1) && cm.stamp >= 0 && step - cm.stamp <= timeout_steps;
      if (!fresh && cm.flown) {
        ++timed_out;
        spdlog::warn("robot {}: its command of step {} is {} s old at step {}: braking to a hover", i + 1, cm.stamp,
                     (step - cm.stamp) * h, step);
      }
      cm.flown = fresh;
      if (!fresh) ++steps_hovered;
      next[i] = fresh ? core::StepKinematics3(p[i], cm.u, c.flight.speed_limit_mps, h) : p[i];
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
  bool all_lost = false;
  Clock::time_point all_lost_since{};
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
    dds::DrainValidFrom(cmd_reader, limits, drops, dds::topic::kVelocityCmd,
                        [&](const dds::CommandData& cd, const auto& publication) {
                          if (!alive.SpeaksFor(cd.drone_id, publication, dds::SameParticipant)) {
                            drops.Drop(dds::topic::kVelocityCmd, "command for robot " + std::to_string(cd.drone_id) +
                                                                     " from a participant that is not its agent's");
                            return;
                          }
                          if (cd.tick > step) {
                            drops.Drop(dds::topic::kVelocityCmd, "command stamped at step " + std::to_string(cd.tick) +
                                                                     ", ahead of the clock (" + std::to_string(step) +
                                                                     ")");
                            return;
                          }
                          Held& hd = held[cd.drone_id - 1];
                          if (cd.tick < hd.stamp) {
                            ++stale_commands;
                            return;
                          }
                          hd.u = core::Vec3(cd.u.x(), cd.u.y(), cd.uz);
                          hd.stamp = cd.tick;
                          command_age.Add((step - cd.tick) * h);
                          if (step - cd.tick > timeout_steps) ++expired;
                        });
    // The end: every robot done, or lost with one done at least; every one lost and none done
    // for half the stall time-out: nobody can fly, the mission fails.
    int settled = 0;
    for (int i = 1; i <= n; ++i) settled += done.count(i) || !alive.live(i);
    if (settled == n && !done.empty()) break;
    if (settled == n) {
      const auto now = Clock::now();
      if (!all_lost) {
        all_lost = true;
        all_lost_since = now;
        spdlog::warn("step {}: every agent is lost: waiting {} s for one to come back", step, s.stall_timeout_s / 2);
      }
      if (now - all_lost_since > std::chrono::duration<double>(s.stall_timeout_s / 2)) {
        spdlog::error("every agent was lost at step {} (observation {}) and none came back: no robot can fly; "
                      "stopping the mission",
                      step, next_obs);
        publish_clock(step, dds::RunState::kAborted);
        return process::kExitFailure;
      }
    } else {
      all_lost = false;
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
    const auto now = Clock::now();
    const std::int64_t due = static_cast<std::int64_t>(std::floor(clock.Now(now) / h));
    while (step < due) {
      step_lateness.Add(clock.Now(now) - (step + 1) * h);
      physics_step();
      if (step % per_pose == 0) {
        if (clock.Now(Clock::now()) - step * h > per_pose * h) ++deadline_misses;
        publish_poses(step);
        publish_clock(step, dds::RunState::kRunning);
      }
    }
    const auto wake = clock.WallAt((step + 1) * h);
    notifier.WaitFor(std::chrono::duration_cast<std::chrono::microseconds>(
        std::clamp<Clock::duration>(wake - Clock::now(), Clock::duration::zero(), std::chrono::milliseconds(20))));
  }
  publish_poses(step);
  publish_clock(step, dds::RunState::kDone);
  // As in the angle-aware simulator: the last round and the clock's end are said again until no
  // pose has a reader left, bounded by the lease and a second.
  const auto end_by = Clock::now() + 2 * participant.liveliness_lease() + std::chrono::seconds(1);
  auto next_repeat = Clock::now() + std::chrono::milliseconds(100);
  auto anyone_left = [&] {
    for (int i = 1; i <= n; ++i)
      if (pose_writer.matched(i) > 0) return true;
    return false;
  };
  while (anyone_left() && Clock::now() < end_by && !process::StopRequested()) {
    if (Clock::now() > next_repeat) {
      for (int i = 0; i < n; ++i) pose_writer.Write(i + 1, last_round[i]);
      publish_clock(step, dds::RunState::kDone);
      next_repeat = Clock::now() + std::chrono::milliseconds(100);
    }
    notifier.WaitFor(std::chrono::milliseconds(20));
  }
  obs_writer.WaitForAcks(std::chrono::milliseconds(1000));
  clock_writer.WaitForAcks(std::chrono::milliseconds(1000));
  spdlog::info("cao mission complete at step {} (t = {} s): {} observations, {} constraint violations, {} commands "
               "timed out, {} steps refused as unsafe, min separation {:.4f} m",
               step, step * h, next_obs, violations, timed_out, refused, min_sep);
  realtime::LogFigures({{"role", "simulator"},
                        {"physics_steps", step},
                        {"observations", next_obs},
                        {"constraint_violations", violations},
                        {"commands_timed_out", timed_out},
                        {"commands_expired_on_arrival", expired},
                        {"drone_steps_hovered", steps_hovered},
                        {"deadline_misses", deadline_misses},
                        {"refused_steps", refused},
                        {"stale_commands", stale_commands},
                        {"min_separation_m", min_sep},
                        {"command_age_ms", command_age.Summary()},
                        {"step_lateness_ms", step_lateness.Summary()},
                        {"iteration_s", arrival_s.Summary(1.0)}});
  dds::LogFinalCounts(drops, obs_repair.count());
  return process::kExitOk;
}

}  // namespace vantage::simulator
