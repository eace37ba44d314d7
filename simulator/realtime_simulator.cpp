#include "simulator/realtime_simulator.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <limits>

#include "common/core/angle_aware.hpp"
#include "common/core/safety_filter.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/impairment.hpp"
#include "common/process.hpp"
#include "common/realtime.hpp"
#include "simulator/startup.hpp"
#include "simulator/state_log.hpp"

namespace vantage::simulator {
namespace {

using realtime::Clock;

// Each drone's newest command and whether it is being flown.
struct Held {
  core::Vec2 u = core::Vec2::Zero();
  std::int64_t stamp = -1;  // the physics step of the pose it was computed from; −1 none yet
  bool flown = false;       // false: timed out (or none yet), the drone hovers
};

double MinSeparation(const std::vector<core::Vec2>& p) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) d = std::min(d, (p[i] - p[j]).norm());
  return d;
}

}  // namespace

int RunRealTimeSimulator(dds::Participant& participant, dds::Notifier& notifier,
                         dds::Writer<msg::ClockPubSubType>& clock_writer,
                         dds::PerDroneWriter<msg::PosePubSubType>& pose_writer,
                         dds::Reader<msg::VelocityCmdPubSubType>& cmd_reader,
                         dds::Reader<msg::AgentStatePubSubType>& state_reader, const dds::MissionInfo& mission,
                         const std::string& state_dir, bool resume) {
  const config::Scenario& s = mission.scenario;
  const config::RealTimeSpec& rt = s.real_time;
  const int n = s.drone_count();
  const double h = 1.0 / rt.physics_hz;
  const std::int64_t last_step = std::llround(static_cast<double>(s.ticks()) * s.dt_s() * rt.physics_hz);
  const int per_pose = rt.steps_per_pose();
  const std::int64_t timeout_steps = static_cast<std::int64_t>(std::floor(rt.command_timeout_s * rt.physics_hz));
  const double v = s.angle_aware.controller.speed_limit_mps;
  const double z = s.angle_aware.altitude_m;
  const dds::Limits limits = dds::LimitsFor(s);
  dds::DropCounter drops("simulator");
  dds::ApplyNetwork(s.network, "simulator", rt.rate);
  spdlog::info("mission '{}' ({}) in real time at rate {}: {} drones, {} s of physics at {} Hz, poses at {} Hz, "
               "commands time out after {} s",
               s.name, mission.mission_id, rt.rate, n, last_step * h, rt.physics_hz, rt.pose_hz,
               rt.command_timeout_s);

  dds::LivenessTracker alive(n, 2 * participant.liveliness_lease());
  auto publish_clock = [&](std::int64_t step, dds::RunState state) {
    clock_writer.Write(dds::ToMsg(dds::ClockData{step, static_cast<double>(step) * h, state, alive.live_count()}));
  };
  // The checkpoint (state_log.hpp): each pose round's step and positions, logged before the
  // round goes out, and each agent's writer when first seen. --resume goes on from the last
  // round: the drones held their state while nothing flew them (a flight controller's hover),
  // and the clock goes on from that round's step, so no pose stamp repeats a different place.
  std::vector<core::Vec2> p = s.angle_aware.starts;
  std::vector<core::Vec2> vel(static_cast<std::size_t>(n), core::Vec2::Zero());  // velocity_tracker's state
  std::int64_t step = 0;
  std::optional<wal::Writer> log;
  bool resumed = false;
  if (!state_dir.empty()) {
    const int opened = OpenStateLog(state_dir, resume, mission, &log, &resumed,
                                    [&](wal::Decoder& d) {
                                      step = d.Get<std::int64_t>();
                                      if (d.Get<std::int32_t>() != n)
                                        throw std::runtime_error("a round record has the wrong number of drones");
                                      for (int i = 0; i < n; ++i) {
                                        p[i].x() = d.Get<double>();
                                        p[i].y() = d.Get<double>();
                                      }
                                    },
                                    &alive);
    if (opened != process::kExitOk) return opened;
  } else if (resume) {
    spdlog::error("--resume needs --state-dir (where the simulator's log is)");
    return process::kExitBadInput;
  }
  auto saw = [&](int id, const eprosima::fastdds::dds::InstanceHandle_t& publication) {
    return dds::SawAgent(log, kAgentRecord, alive, id, publication, false);
  };
  if (resumed) {
    spdlog::info("resumed at step {} (t = {} s): the drones held their positions meanwhile", step, step * h);
  } else {
    publish_clock(0, dds::RunState::kWaiting);
    const int up = WaitForAgents(state_reader, notifier, limits, drops, alive, n, s.startup_timeout_s,
                                 [&](const dds::AgentStateData& st, const auto& publication) {
                                   saw(st.drone_id, publication);
                                 });
    if (up == process::kExitTimeout) publish_clock(0, dds::RunState::kAborted);
    if (up != process::kExitOk) return up;
    spdlog::info("all {} agents ready: the clock starts", n);
  }

  std::vector<Held> held(static_cast<std::size_t>(n));
  std::vector<msg::Pose> last_round(static_cast<std::size_t>(n));
  auto checkpoint = [&](std::int64_t at) {
    if (!log) return;
    wal::Encoder e;
    e.Put(at).Put(static_cast<std::int32_t>(n));
    for (int i = 0; i < n; ++i) e.Put(p[i].x()).Put(p[i].y());
    log->Append(kTickRecord, e);
  };
  auto publish_poses = [&](std::int64_t at) {
    checkpoint(at);
    dds::PoseData d;
    d.tick = at;
    d.z = z;
    for (int i = 0; i < n; ++i) {
      d.drone_id = i + 1;
      d.p = p[i];
      d.member = alive.live(i + 1);
      d.others.clear();
      for (int j = 0; j < n; ++j)
        if (j != i) d.others.push_back({j + 1, p[j], alive.live(j + 1), z});
      last_round[i] = dds::ToMsg(d);
      pose_writer.Write(i + 1, last_round[i]);
    }
  };

  const core::Geofence fence{s.angle_aware.controller.field_x, s.angle_aware.controller.field_y,
                             s.angle_aware.controller.d_ca_m};
  std::int64_t timed_out = 0, expired = 0, deadline_misses = 0, refused = 0, refused_at_fence = 0, stale_commands = 0,
               steps_hovered = 0;
  double min_sep = MinSeparation(p);
  realtime::Quantiles command_age;  // at arrival, simulated seconds
  realtime::Quantiles step_lateness;  // wall lateness of each physics step, simulated seconds
  // The clock reads step·h now (0 at the start, the logged round's step on --resume).
  const realtime::SimClock clock(rt.rate, Clock::now() - std::chrono::duration_cast<Clock::duration>(
                                                              std::chrono::duration<double>(step * h / rt.rate)));
  publish_poses(step);
  publish_clock(step, dds::RunState::kRunning);

  // One physics step: each drone flies its command while it is fresh, the filter, the step.
  auto physics_step = [&]() {
    std::vector<core::Vec2> next(p.size());
    for (int i = 0; i < n; ++i) {
      Held& c = held[i];
      const bool fresh = c.stamp >= 0 && step - c.stamp <= timeout_steps;
      if (!fresh && c.flown) {
        ++timed_out;
        spdlog::warn("drone {}: its command of step {} is {} s old at step {}: braking to a hover", i + 1, c.stamp,
                     (step - c.stamp) * h, step);
      }
      c.flown = fresh;
      if (!fresh) ++steps_hovered;
      const core::Vec2 u = fresh ? c.u : core::Vec2::Zero();
      if (s.tracker) {
        next[i] = p[i];
        core::StepTracker(*s.tracker, u, v, h, &next[i], &vel[i]);
      } else {
        next[i] = core::StepKinematics(p[i], u, v, h);
      }
    }
    int at_fence = 0;
    refused += core::RefuseUnsafe(p, &next, fence, &at_fence);
    refused_at_fence += at_fence;
    for (int i = 0; i < n; ++i)
      if (next[i] == p[i]) vel[i] = core::Vec2::Zero();  // held by the filter: a hard stop
    p = std::move(next);
    ++step;
    min_sep = std::min(min_sep, MinSeparation(p));
  };

  while (step < last_step) {
    if (process::StopRequested()) {
      publish_clock(step, dds::RunState::kAborted);
      return process::kExitStopped;
    }
    dds::DrainAgentStates(state_reader, limits, drops, alive,
                          [&](const dds::AgentStateData& st, const auto& publication) {
                            if (saw(st.drone_id, publication)) {
                              spdlog::info("agent {} is back at step {}: its commands are flown again", st.drone_id,
                                           step);
                            }
                          });
    for (int d : alive.Apply(state_reader.DrainLiveliness())) {
      spdlog::warn("agent {} lost (liveliness lapsed) at step {}: its drone hovers once its last command times out",
                   d, step);
    }
    // Commands: only from the drone's agent; the newest stamp wins (a link that reorders may
    // deliver an older one after it); none from the future.
    dds::DrainValidFrom(cmd_reader, limits, drops, dds::topic::kVelocityCmd,
                        [&](const dds::CommandData& c, const auto& publication) {
                          if (!alive.SpeaksFor(c.drone_id, publication, dds::SameParticipant)) {
                            drops.Drop(dds::topic::kVelocityCmd, "command for drone " + std::to_string(c.drone_id) +
                                                                     " from a participant that is not its agent's");
                            return;
                          }
                          if (c.tick > step) {
                            drops.Drop(dds::topic::kVelocityCmd, "command stamped at step " + std::to_string(c.tick) +
                                                                     ", ahead of the clock (" + std::to_string(step) +
                                                                     ")");
                            return;
                          }
                          Held& hd = held[c.drone_id - 1];
                          if (c.tick < hd.stamp) {
                            ++stale_commands;
                            return;
                          }
                          hd.u = c.u;
                          hd.stamp = c.tick;
                          command_age.Add((step - c.tick) * h);
                          if (step - c.tick > timeout_steps) ++expired;  // too old to fly already
                        });
    // Catch up with the wall clock: every step due by now.
    const auto now = Clock::now();
    const std::int64_t due = std::min(last_step, static_cast<std::int64_t>(std::floor(clock.Now(now) / h)));
    while (step < due) {
      step_lateness.Add(clock.Now(now) - (step + 1) * h);  // ≥ 0
      physics_step();
      if (step % per_pose == 0 || step == last_step) {
        // A pose round out more than one pose period after its stamp is a deadline missed.
        if (clock.Now(Clock::now()) - step * h > per_pose * h) ++deadline_misses;
        publish_poses(step);
        publish_clock(step, step == last_step ? dds::RunState::kDone : dds::RunState::kRunning);
      }
    }
    if (step >= last_step) break;
    const auto wake = clock.WallAt((step + 1) * h);
    notifier.WaitFor(std::chrono::duration_cast<std::chrono::microseconds>(
        std::clamp<Clock::duration>(wake - Clock::now(), Clock::duration::zero(), std::chrono::milliseconds(20))));
  }
  // The final round (and the clock's end) may be lost like any other: said again until no pose
  // has a reader left (every agent and the coordinator have gone), bounded by the lease and a
  // second.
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
  pose_writer.WaitForAcks(std::chrono::milliseconds(1000));
  clock_writer.WaitForAcks(std::chrono::milliseconds(1000));
  spdlog::info("mission complete at step {} (t = {} s): {} commands timed out, {} too old on arrival, {} pose rounds "
               "late, {} steps refused as unsafe ({} at the fence), min separation {:.4f} m",
               step, step * h, timed_out, expired, deadline_misses, refused, refused_at_fence, min_sep);
  realtime::LogFigures({{"role", "simulator"},
                        {"physics_steps", step},
                        {"commands_timed_out", timed_out},
                        {"commands_expired_on_arrival", expired},
                        {"drone_steps_hovered", steps_hovered},
                        {"deadline_misses", deadline_misses},
                        {"refused_steps", refused},
                        {"refused_at_fence", refused_at_fence},
                        {"stale_commands", stale_commands},
                        {"min_separation_m", min_sep},
                        {"command_age_ms", command_age.Summary()},
                        {"step_lateness_ms", step_lateness.Summary()}});
  dds::LogFinalCounts(drops, 0);
  return process::kExitOk;
}

}  // namespace vantage::simulator
