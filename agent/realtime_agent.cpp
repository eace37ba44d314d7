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
#include "common/realtime_driver.hpp"

namespace vantage::agent {

using realtime::Clock;

namespace {

// The angle-aware mission's agent in real time: a role of realtime::Drive. Its tick is Fire: at
// each firing of its own timer, u from the newest pose and patch, stamped with their ages, and
// the delay-robust barriers' margins for those ages (realtime.hpp). Its parts: the newest pose
// and patch (with when the pose was delivered), the watch on the simulator, the figures.
class RealTimeAgent {
 public:
  RealTimeAgent(int id, dds::Participant& participant, dds::Notifier& notifier,
                dds::Reader<msg::PosePubSubType>& pose_reader, dds::Reader<msg::ImportancePatchPubSubType>& patch_reader,
                dds::Reader<msg::AgentStatePubSubType>& state_reader,
                dds::Writer<msg::AgentStatePubSubType>& state_writer,
                dds::Writer<msg::VelocityCmdPubSubType>& cmd_writer, const config::Scenario& s,
                dds::RolePin& simulator)
      : id_(id),
        pose_reader_(pose_reader),
        patch_reader_(patch_reader),
        state_reader_(state_reader),
        state_writer_(state_writer),
        cmd_writer_(cmd_writer),
        s_(s),
        rt_(s.real_time),
        dt_(s.dt_s()),
        h_(1.0 / rt_.physics_hz),
        v_(s.angle_aware.controller.speed_limit_mps),
        lag_(s.tracker ? s.tracker->StoppingTime(v_) : 0.0),  // the dynamics' own (realtime.hpp)
        limits_(dds::LimitsFor(s)),
        drops_("agent " + std::to_string(id)),
        core_(s.angle_aware, id),
        end_(participant, &notifier, &simulator),
        timer_(dt_, rt_.rate),
        watch_(s.stall_timeout_s + s.startup_timeout_s) {
    dds::ApplyNetwork(s.network, "agent-" + std::to_string(id), rt_.rate);  // again, with the rate
    state_.drone_id = id;
    state_.tick = -1;
    state_.status = dds::AgentStatus::kReady;
    state_.p = s.angle_aware.starts[id - 1];
  }

  int Run(dds::Notifier& notifier) {
    state_writer_.Write(dds::ToMsg(state_));
    spdlog::info("mission '{}' in real time: drone {} ready at ({}, {}), control period {} s ({} s of wall time)",
                 s_.name, id_, state_.p.x(), state_.p.y(), dt_, dt_ / rt_.rate);
    return realtime::Drive(*this, notifier);
  }

  // --- realtime::Drive's role ---

  std::optional<int> Drain() {
    dds::DrainValidSamples(pose_reader_, limits_, drops_, dds::topic::kPose, [&](const dds::PoseData& d, const auto& sm) {
      if (d.drone_id == id_ && (!pose_ || d.tick > pose_->tick)) {
        pose_ = d;
        pose_received_ = sm.received;
        watch_.Heard(sm.received);
      }
    });
    dds::DrainValid(patch_reader_, limits_, drops_, dds::topic::kImportancePatch, [&](dds::PatchData& d) {
      if (d.drone_id == id_ && (!patch_ || d.tick > patch_->tick)) patch_ = std::move(d);
    });
    if (dds::SecondFlyer(state_reader_, state_writer_.handle(), limits_, id_)) return process::kExitBadInput;
    if (const auto e = end_.Poll()) {
      nlohmann::json figures = {{"role", "agent"},
                                {"drone", id_},
                                {"commands", commands_},
                                {"firings_without_data", without_data_},
                                {"patch_missing", patch_missing_},
                                {"pose_age_ms", pose_age_.Summary()},
                                {"patch_age_ms", patch_age_.Summary()}};
      timer_.AddFigures(&figures);
      return realtime_loop::Leave(*e, figures, &state_, state_writer_, drops_);
    }
    return watch_.Check(Clock::now(), state_writer_, state_);
  }

  // A firing: u_k from the newest pose and patch.
  realtime::Turn Fire(Clock::time_point now) {
    if (!timer_.Due(now)) return realtime::Turn::kGoingOn;
    if (!pose_ || !patch_) {
      ++without_data_;
      return realtime::Turn::kGoingOn;
    }
    const double a_pose = timer_.Sim(now - pose_received_);
    const double a_patch = (pose_->tick - patch_->tick) * h_ + a_pose;
    pose_age_.Add(a_pose);
    patch_age_.Add(a_patch);
    core_.set_delay_margins(realtime::CollisionMargin(v_, a_pose, dt_, rt_.command_timeout_s, lag_),
                            realtime::FenceMargin(v_, a_pose, dt_, rt_.command_timeout_s, lag_));
    peers_.clear();
    obstacles_.clear();
    for (const dds::PoseData::Other& o : pose_->others) {
      if (o.member) peers_.push_back({o.id, o.p});
      obstacles_.push_back(o.p);
    }
    const core::ControlResult r = core_.Step(pose_->p, peers_, obstacles_, patch_->patch.view());
    if (r.patch_missing) {
      ++patch_missing_;  // the patch does not cover this drone's window: no command, it hovers
    } else {
      cmd_writer_.Write(dds::ToMsg(dds::CommandData{id_, pose_->tick, r.u}));
      ++commands_;
    }
    state_.tick = pose_->tick;
    state_.p = pose_->p;
    state_.status = dds::AgentStatus::kRunning;
    SetDiagnostics(&state_, pose_->tick, r);
    state_writer_.Write(dds::ToMsg(state_));
    return realtime::Turn::kGoingOn;
  }

  void Wait(dds::Notifier& notifier) { timer_.Wait(notifier); }
  int Stopped() { return process::kExitStopped; }
  int Ended() { return process::kExitOk; }  // an agent leaves by the simulator's clock (Drain)

 private:
  const int id_;
  dds::Reader<msg::PosePubSubType>& pose_reader_;
  dds::Reader<msg::ImportancePatchPubSubType>& patch_reader_;
  dds::Reader<msg::AgentStatePubSubType>& state_reader_;
  dds::Writer<msg::AgentStatePubSubType>& state_writer_;
  dds::Writer<msg::VelocityCmdPubSubType>& cmd_writer_;
  const config::Scenario& s_;
  const config::RealTimeSpec& rt_;
  const double dt_, h_, v_, lag_;
  const dds::Limits limits_;
  dds::DropCounter drops_;
  core::AngleAwareAgentCore core_;
  dds::MissionEndWatch end_;
  realtime_loop::ControlTimer timer_;
  realtime_loop::SimulatorWatch watch_;
  dds::AgentStateData state_;
  // The newest pose and patch, with when Fast DDS delivered the pose.
  std::optional<dds::PoseData> pose_;
  Clock::time_point pose_received_{};
  std::optional<dds::PatchData> patch_;
  realtime::Quantiles pose_age_, patch_age_;
  std::int64_t commands_ = 0, without_data_ = 0, patch_missing_ = 0;
  std::vector<core::Peer> peers_;
  std::vector<core::Vec2> obstacles_;
};

}  // namespace

int RunRealTimeAgent(int id, dds::Participant& participant, dds::Notifier& notifier,
                     dds::Reader<msg::PosePubSubType>& pose_reader,
                     dds::Reader<msg::ImportancePatchPubSubType>& patch_reader,
                     dds::Reader<msg::AgentStatePubSubType>& state_reader,
                     dds::Writer<msg::AgentStatePubSubType>& state_writer,
                     dds::Writer<msg::VelocityCmdPubSubType>& cmd_writer, const dds::MissionInfo& mission,
                     dds::RolePin& simulator) {
  RealTimeAgent agent(id, participant, notifier, pose_reader, patch_reader, state_reader, state_writer, cmd_writer,
                      mission.scenario, simulator);
  return agent.Run(notifier);
}

}  // namespace vantage::agent
