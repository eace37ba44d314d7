#include "agent/realtime_agent.hpp"

#include "agent/mission_end.hpp"
#include "agent/realtime_loop.hpp"

#include <spdlog/spdlog.h>

#include <optional>

#include "common/core/angle_aware.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/impairment.hpp"
#include "common/process.hpp"
#include "common/realtime.hpp"

namespace vantage::agent {

using realtime::Clock;

int RunRealTimeAgent(int id, dds::Participant& participant, dds::Notifier& notifier,
                     dds::Reader<msg::PosePubSubType>& pose_reader,
                     dds::Reader<msg::ImportancePatchPubSubType>& patch_reader,
                     dds::Reader<msg::AgentStatePubSubType>& state_reader,
                     dds::Writer<msg::AgentStatePubSubType>& state_writer,
                     dds::Writer<msg::VelocityCmdPubSubType>& cmd_writer, const dds::MissionInfo& mission,
                     dds::RolePin& simulator) {
  const config::Scenario& s = mission.scenario;
  const config::RealTimeSpec& rt = s.real_time;
  const double dt = s.dt_s(), h = 1.0 / rt.physics_hz, v = s.angle_aware.controller.speed_limit_mps;
  const double lag = s.tracker ? s.tracker->StoppingTime(v) : 0.0;  // the dynamics' own (realtime.hpp)
  const dds::Limits limits = dds::LimitsFor(s);
  dds::DropCounter drops("agent " + std::to_string(id));
  dds::ApplyNetwork(s.network, "agent-" + std::to_string(id), rt.rate);  // again, with the rate
  core::AngleAwareAgentCore core(s.angle_aware, id);
  dds::MissionEndWatch end(participant, &notifier, &simulator);

  dds::AgentStateData state;
  state.drone_id = id;
  state.tick = -1;
  state.status = dds::AgentStatus::kReady;
  state.p = s.angle_aware.starts[id - 1];
  state_writer.Write(dds::ToMsg(state));
  spdlog::info("mission '{}' in real time: drone {} ready at ({}, {}), control period {} s ({} s of wall time)",
               s.name, id, state.p.x(), state.p.y(), dt, dt / rt.rate);

  // The newest pose and patch, with when Fast DDS delivered them.
  std::optional<dds::PoseData> pose;
  Clock::time_point pose_received{};
  std::optional<dds::PatchData> patch;
  realtime_loop::ControlTimer timer(dt, rt.rate);
  realtime_loop::SimulatorWatch watch(s.stall_timeout_s + s.startup_timeout_s);
  realtime::Quantiles pose_age, patch_age;
  std::int64_t commands = 0, without_data = 0, patch_missing = 0;
  std::vector<core::Peer> peers;
  std::vector<core::Vec2> obstacles;

  while (true) {
    if (process::StopRequested()) return process::kExitStopped;
    dds::DrainValidSamples(pose_reader, limits, drops, dds::topic::kPose, [&](const dds::PoseData& d, const auto& sm) {
      if (d.drone_id == id && (!pose || d.tick > pose->tick)) {
        pose = d;
        pose_received = sm.received;
        watch.Heard(sm.received);
      }
    });
    dds::DrainValid(patch_reader, limits, drops, dds::topic::kImportancePatch, [&](dds::PatchData& d) {
      if (d.drone_id == id && (!patch || d.tick > patch->tick)) patch = std::move(d);
    });
    if (dds::SecondFlyer(state_reader, state_writer.handle(), limits, id)) return process::kExitBadInput;
    if (const auto e = end.Poll()) {
      nlohmann::json figures = {{"role", "agent"},
                                {"drone", id},
                                {"commands", commands},
                                {"firings_without_data", without_data},
                                {"patch_missing", patch_missing},
                                {"pose_age_ms", pose_age.Summary()},
                                {"patch_age_ms", patch_age.Summary()}};
      timer.AddFigures(&figures);
      return realtime_loop::Leave(*e, figures, &state, state_writer, drops);
    }
    const auto now = Clock::now();
    if (const auto stop = watch.Check(now, state_writer, state)) return *stop;
    if (timer.Due(now)) {
      if (pose && patch) {
        const double a_pose = timer.Sim(now - pose_received);
        const double a_patch = (pose->tick - patch->tick) * h + a_pose;
        pose_age.Add(a_pose);
        patch_age.Add(a_patch);
        core.set_delay_margins(realtime::CollisionMargin(v, a_pose, dt, rt.command_timeout_s, lag),
                               realtime::FenceMargin(v, a_pose, dt, rt.command_timeout_s, lag));
        peers.clear();
        obstacles.clear();
        for (const dds::PoseData::Other& o : pose->others) {
          if (o.member) peers.push_back({o.id, o.p});
          obstacles.push_back(o.p);
        }
        const core::ControlResult r = core.Step(pose->p, peers, obstacles, patch->patch.view());
        if (r.patch_missing) {
          ++patch_missing;  // the patch does not cover this drone's window: no command, it hovers
        } else {
          cmd_writer.Write(dds::ToMsg(dds::CommandData{id, pose->tick, r.u}));
          ++commands;
        }
        state.tick = pose->tick;
        state.p = pose->p;
        state.status = dds::AgentStatus::kRunning;
        SetDiagnostics(&state, pose->tick, r);
        state_writer.Write(dds::ToMsg(state));
      } else {
        ++without_data;
      }
    }
    timer.Wait(notifier);
  }
}

}  // namespace vantage::agent
