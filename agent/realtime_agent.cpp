#include "agent/realtime_agent.hpp"

#include <spdlog/spdlog.h>

#include <optional>

#include "agent/mission_end.hpp"
#include "agent/realtime_loop.hpp"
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
  RealTimeAgent(const AgentLinks& io, dds::Reader<msg::ImportancePatchPubSubType>& patch_reader)
      : io_(io),
        patch_reader_(patch_reader),
        scenario_(io.s),
        rt_(scenario_.real_time),
        dt_(scenario_.dt_s()),
        step_s_(1.0 / rt_.physics_hz),
        v_(scenario_.angle_aware.controller.speed_limit_mps),
        lag_(scenario_.tracker ? scenario_.tracker->StoppingTime(v_)
                               : 0.0),  // the dynamics' own (realtime.hpp)
        core_(scenario_.angle_aware, io.id),
        timer_(dt_, rt_.rate),
        watch_(scenario_.AgentGiveUp()) {
    state_.drone_id = io.id;
    state_.tick = -1;
    state_.status = dds::AgentStatus::kReady;
    state_.p = scenario_.angle_aware.starts[io.id - 1];
  }

  int Run() {
    io_.state_writer.Write(dds::ToMsg(state_));
    spdlog::info(
        "mission '{}' in real time: drone {} ready at ({}, {}), control period {} s ({} s of wall "
        "time)",
        scenario_.name, io_.id, state_.p.x(), state_.p.y(), dt_, dt_ / rt_.rate);
    return realtime::Drive(*this, io_.notifier);
  }

  // --- realtime::Drive's role ---

  std::optional<int> Drain() {
    newest_.Drain(io_.pose_reader, io_.limits, io_.drops, io_.id, watch_);
    dds::DrainValid(patch_reader_, io_.limits, io_.drops, dds::topic::kImportancePatch,
                    [&](dds::PatchData& d) {
                      if (d.drone_id == io_.id && (!patch_ || d.tick > patch_->tick))
                        patch_ = std::move(d);
                    });
    if (io_.second_flyer.Stop(io_.state_reader, io_.state_writer.handle(), io_.limits))
      return process::kExitBadInput;
    if (const auto e = io_.end.Poll()) {
      nlohmann::json figures = {{"role", "agent"},
                                {"drone", io_.id},
                                {"commands", commands_},
                                {"firings_without_data", without_data_},
                                {"patch_missing", patch_missing_},
                                {"pose_age_ms", pose_age_.Summary()},
                                {"patch_age_ms", patch_age_.Summary()}};
      timer_.AddFigures(&figures);
      return realtime_loop::Leave(*e, figures, &state_, io_.state_writer, io_.drops);
    }
    return watch_.Check(Clock::now(), io_.state_writer, state_);
  }

  // A firing: u_k from the newest pose and patch.
  realtime::Turn Fire(Clock::time_point now) {
    if (!timer_.Due(now)) return realtime::Turn::kGoingOn;
    if (!newest_.pose || !patch_) {
      ++without_data_;
      return realtime::Turn::kGoingOn;
    }
    const double a_pose = timer_.Sim(now - newest_.received);
    const double a_patch = (newest_.pose->tick - patch_->tick) * step_s_ + a_pose;
    pose_age_.Add(a_pose);
    patch_age_.Add(a_patch);
    core_.set_delay_margins(realtime::CollisionMargin(v_, a_pose, dt_, rt_.command_timeout_s, lag_),
                            realtime::FenceMargin(v_, a_pose, dt_, rt_.command_timeout_s, lag_));
    peers_.clear();
    obstacles_.clear();
    for (const dds::PoseData::Other& o : newest_.pose->others) {
      if (o.member) peers_.push_back({o.id, o.p});
      obstacles_.push_back(o.p);
    }
    const core::ControlResult r =
        core_.Step(newest_.pose->p, peers_, obstacles_, patch_->patch.view());
    if (r.patch_missing) {
      ++patch_missing_;  // the patch does not cover this drone's window: no command, it hovers
    } else {
      io_.cmd_writer.Write(dds::ToMsg(dds::CommandData{io_.id, newest_.pose->tick, r.u}));
      ++commands_;
    }
    state_.tick = newest_.pose->tick;
    state_.p = newest_.pose->p;
    state_.status = dds::AgentStatus::kRunning;
    SetDiagnostics(&state_, newest_.pose->tick, r);
    io_.state_writer.Write(dds::ToMsg(state_));
    return realtime::Turn::kGoingOn;
  }

  void Wait(dds::Notifier& notifier) { timer_.Wait(notifier); }
  int Stopped() { return process::kExitStopped; }
  int Ended() { return process::kExitOk; }  // an agent leaves by the simulator's clock (Drain)

 private:
  const AgentLinks io_;
  dds::Reader<msg::ImportancePatchPubSubType>& patch_reader_;
  const config::Scenario& scenario_;
  const config::RealTimeSpec& rt_;
  const double dt_, step_s_, v_, lag_;
  core::AngleAwareAgentCore core_;
  realtime_loop::ControlTimer timer_;
  realtime_loop::SimulatorWatch watch_;
  dds::AgentStateData state_;
  // The newest pose (with when Fast DDS delivered it) and patch.
  realtime_loop::NewestPose newest_;
  std::optional<dds::PatchData> patch_;
  realtime::Quantiles pose_age_, patch_age_;
  std::int64_t commands_ = 0, without_data_ = 0, patch_missing_ = 0;
  std::vector<core::Peer> peers_;
  std::vector<core::Vec2> obstacles_;
};

}  // namespace

int RunRealTimeAgent(const AgentLinks& io,
                     dds::Reader<msg::ImportancePatchPubSubType>& patch_reader) {
  RealTimeAgent agent(io, patch_reader);
  return agent.Run();
}

}  // namespace vantage::agent
