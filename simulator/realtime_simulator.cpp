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
#include "simulator/realtime_parts.hpp"
#include "simulator/startup.hpp"
#include "simulator/state_log.hpp"

namespace vantage::simulator {

using realtime_parts::MinSeparation;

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

  dds::LivenessTracker alive(participant, n, 2 * participant.liveliness_lease());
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

  realtime_parts::CommandMailbox<core::Vec2> commands(n, timeout_steps, h);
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
  std::int64_t refused = 0, refused_at_fence = 0;
  double min_sep = MinSeparation(p);
  // The clock reads step·h now (0 at the start, the logged round's step on --resume).
  realtime_parts::PhysicsClock clock(rt.rate, h, per_pose, step);
  publish_poses(step);
  publish_clock(step, dds::RunState::kRunning);

  // One physics step: each drone flies its command while it is fresh, the filter, the step.
  auto physics_step = [&]() {
    std::vector<core::Vec2> next(p.size());
    for (int i = 0; i < n; ++i) {
      const core::Vec2 u = commands.Flown(i, step);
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
    commands.Drain(cmd_reader, limits, drops, alive, step, [](const dds::CommandData& c) { return c.u; });
    clock.CatchUp(&step, last_step, physics_step, [&] {
      publish_poses(step);
      publish_clock(step, step == last_step ? dds::RunState::kDone : dds::RunState::kRunning);
    });
    if (step >= last_step) break;
    clock.WaitForNext(notifier, step);
  }
  realtime_parts::RepeatLastRound(participant, notifier, pose_writer, last_round,
                                  [&] { publish_clock(step, dds::RunState::kDone); });
  clock_writer.WaitForAcks(std::chrono::milliseconds(1000));
  spdlog::info("mission complete at step {} (t = {} s): {} commands timed out, {} too old on arrival, {} pose rounds "
               "late, {} steps refused as unsafe ({} at the fence), min separation {:.4f} m",
               step, step * h, commands.timed_out(), commands.expired(), clock.deadline_misses(), refused,
               refused_at_fence, min_sep);
  nlohmann::json figures = {{"role", "simulator"},
                            {"physics_steps", step},
                            {"refused_steps", refused},
                            {"refused_at_fence", refused_at_fence},
                            {"min_separation_m", min_sep}};
  commands.AddFigures(&figures);
  clock.AddFigures(&figures);
  realtime::LogFigures(figures);
  dds::LogFinalCounts(drops, 0);
  return process::kExitOk;
}

}  // namespace vantage::simulator
