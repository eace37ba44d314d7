#include "agent/agent_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <map>

#include "agent/cao_agent.hpp"
#include "agent/links.hpp"
#include "agent/mission_end.hpp"
#include "agent/realtime_agent.hpp"
#include "agent/realtime_cao_agent.hpp"
#include "common/camera_rig.hpp"
#include "common/core/angle_aware.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/impairment.hpp"
#include "common/dds/mission_link.hpp"
#include "common/lockstep_driver.hpp"
#include "common/process.hpp"
#include "common/repair.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::agent {

using Clock = std::chrono::steady_clock;

namespace {

// The angle-aware mission's agent in lockstep: a role of lockstep::Drive. Its tick has two
// steps (TryTick): its pose for tick k is here → its state goes out; its patch (or terms) for k
// is here → u_k goes out. Its parts: the mailbox of poses, patches and terms by tick, what a
// repair says again (the last states and command), and the watch on the simulator's clock.
class LockstepAgent {
 public:
  LockstepAgent(const AgentLinks& io, dds::Reader<msg::ImportancePatchPubSubType>& patch_reader,
                dds::Reader<msg::CoverageTermsPubSubType>& terms_reader)
      : io_(io),
        patch_reader_(patch_reader),
        terms_reader_(terms_reader),
        scenario_(io.s),
        core_(scenario_.angle_aware, io.id),
        ticks_(scenario_.ticks()),
        use_terms_(scenario_.angle_aware.exact_field && !scenario_.angle_aware.angle_blind),
        repair_(std::chrono::milliseconds(20), std::chrono::milliseconds(250),
                io.participant.liveliness_lease()) {  // heard within the quiet (repair.hpp)
    if (scenario_.tracker) {  // the velocity tracker's margins (core::LockstepMargins)
      const core::BarrierMargins m = core::LockstepMargins(
          scenario_.tracker, scenario_.angle_aware.controller.speed_limit_mps);
      core_.set_delay_margins(m.collision_m, m.fence_m);
    }
    if (scenario_.angle_aware.survey)
      survey_.emplace(core::PlanSurvey(mission::SurveySpecOf(scenario_))[io.id - 1]);
    state_.drone_id = io.id;
    state_.tick = -1;
    state_.status = dds::AgentStatus::kReady;
    state_.p = scenario_.angle_aware.starts[io.id - 1];
    last_state_ = dds::ToMsg(state_);
  }

  int Run() {
    io_.state_writer.Write(last_state_);
    spdlog::info("mission '{}': drone {} of {} ready at ({}, {})", scenario_.name, io_.id,
                 scenario_.drone_count(), state_.p.x(), state_.p.y());
    return lockstep::Drive(*this, io_.notifier, repair_);
  }

  // --- lockstep::Drive's role ---

  std::optional<int> Drain() {
    // Poses and patches of the other drones are not ours (see the header): skip them.
    dds::DrainValid(io_.pose_reader, io_.limits, io_.drops, dds::topic::kPose,
                    [&](const dds::PoseData& d) {
                      if (d.drone_id == io_.id && d.tick >= tick_) poses_[d.tick] = d;
                    });
    dds::DrainValid(patch_reader_, io_.limits, io_.drops, dds::topic::kImportancePatch,
                    [&](dds::PatchData& d) {
                      if (d.drone_id == io_.id && d.tick >= tick_) patches_[d.tick] = std::move(d);
                    });
    dds::DrainValid(terms_reader_, io_.limits, io_.drops, dds::topic::kCoverageTerms,
                    [&](const dds::TermsData& d) {
                      if (d.drone_id == io_.id && d.tick >= tick_) terms_[d.tick] = d.terms;
                    });
    // Our own partition: a state for this drone from another participant, in the agent's first
    // second, is a second process started at the same moment (IdAlreadyFlown missed it): stop;
    // later it is taken by no one, and ignored (mission_link.hpp).
    if (io_.second_flyer.Stop(io_.state_reader, io_.state_writer.handle(), io_.limits))
      return process::kExitBadInput;
    return std::nullopt;
  }

  lockstep::Turn TryTick() {
    bool progressed = Rejoin();
    // Step 1 of tick k: our pose is here → tell the coordinator and the simulator where we are.
    if (!published_state_) progressed |= PublishState();
    // The last tick: our final state is repeated (repairs) until the coordinator's final patch
    // (stop_tick = K) says it arrived, or the simulator's clock says the mission is over.
    if (published_state_ && tick_ == ticks_) {
      const auto fin = patches_.find(ticks_);
      if (fin != patches_.end() && fin->second.stop_tick == ticks_) {
        spdlog::info("mission complete at tick {}", tick_);
        return lockstep::Turn::kEnded;
      }
    }
    // Step 2: our patch (or the terms) for k is here → u_k.
    if (published_state_ && tick_ < ticks_) {
      const auto patch = patches_.find(tick_);
      const auto term = terms_.find(tick_);
      if (use_terms_ ? term != terms_.end() : patch != patches_.end()) {
        // Completion: the mission ends here. Only in completion mode: a stop_tick from anyone
        // else (a peer that is not ours) is not obeyed.
        if (!use_terms_ && scenario_.angle_aware.completion.enabled &&
            patch->second.stop_tick == tick_) {
          state_.status = dds::AgentStatus::kDone;
          io_.state_writer.Write(dds::ToMsg(state_));
          io_.state_writer.WaitForAcks(std::chrono::milliseconds(3000));
          spdlog::info("completion target reached: mission ends at tick {}", tick_);
          return lockstep::Turn::kEnded;
        }
        Command(use_terms_ ? nullptr : &patch->second, use_terms_ ? &term->second : nullptr);
        progressed = true;
      }
    }
    return progressed ? lockstep::Turn::kTicked : lockstep::Turn::kWaiting;
  }

  // Our last states or command may be lost: say them again.
  void Repair(const lockstep::RepairTimer& repair) {
    if (repair.count() % 20 == 1 || tick_ == ticks_) {
      spdlog::info(
          "tick {}: waiting for {}: re-sent the last state(s) and command ({} repairs so far)",
          tick_, Awaited(), repair.count());
    }
    if (repair.RenewDue() && io_.state_writer.Renew() && io_.cmd_writer.Renew()) {
      spdlog::warn(
          "tick {}: {} repairs without progress: renewed this agent's writers (common/repair.hpp)",
          tick_, repair.count());
    }
    if (previous_state_) io_.state_writer.Write(*previous_state_);
    io_.state_writer.Write(last_state_);
    if (last_cmd_) io_.cmd_writer.Write(*last_cmd_);
    // Out of the lockstep while this agent lived (a one-way cut, now healed: the simulator
    // dropped a drone whose agent heard no poses): the newest pose says so. It says that it
    // hears them again, ready at that tick, and the simulator takes it back
    // (simulator_node.cpp); the coordinator folds no ready state.
    if (const auto newest = poses_.rbegin();
        newest != poses_.rend() && newest->first > tick_ && !newest->second.member) {
      dds::AgentStateData hello = state_;
      hello.tick = newest->first;
      hello.status = dds::AgentStatus::kReady;
      hello.p = newest->second.p;
      io_.state_writer.Write(dds::ToMsg(hello));
    }
  }

  // The simulator's clock may say the mission is over while this agent waits (mission_end.hpp).
  std::optional<int> Idle(std::chrono::duration<double> idle) {
    if (const auto e = io_.end.Poll(); e && idle > kEndGrace) return EndedWithout(*e, tick_);
    const auto now = Clock::now();
    if (now > next_note_ && idle > std::chrono::seconds(2)) {
      spdlog::info("tick {}: waiting for {}", tick_, Awaited());
      next_note_ = now + std::chrono::seconds(2);
    }
    return std::nullopt;
  }

  std::chrono::duration<double> StallLimit() const {
    return std::chrono::duration<double>(
        scenario_.AgentGiveUp());  // run.cut_timeout_s: a cut is outlived
  }

  int Stalled(std::chrono::duration<double> idle) {
    spdlog::error("tick {}: nothing arrived for {} s (waiting for {}): stopping", tick_,
                  idle.count(), Awaited());
    return process::kExitTimeout;
  }

  int Stopped() { return process::kExitStopped; }

  int Ended() {
    dds::LogFinalCounts(io_.drops, repair_.count());
    return process::kExitOk;
  }

 private:
  // Rejoining (a restarted agent, or one the simulator stepped without): the simulator is at
  // the newest tick whose pose takes this drone into the lockstep; start there. In a run
  // without faults no such pose can exist, since the simulator waits for our command at k.
  bool Rejoin() {
    const auto last =
        std::find_if(poses_.rbegin(), poses_.rend(), [](const auto& e) { return e.second.member; });
    if (last == poses_.rend() || last->first <= tick_) return false;
    const std::int64_t t = last->first;
    spdlog::info(
        "tick {}: the simulator takes this drone into the lockstep at tick {}: joining there",
        tick_, t);
    tick_ = t;
    published_state_ = false;
    poses_.erase(poses_.begin(), poses_.lower_bound(tick_));
    patches_.erase(patches_.begin(), patches_.lower_bound(tick_));
    terms_.erase(terms_.begin(), terms_.lower_bound(tick_));
    return true;
  }

  // Our pose of tick k, in the lockstep: our state of tick k goes out.
  bool PublishState() {
    const auto pit = poses_.find(tick_);
    if (pit == poses_.end() || !pit->second.member) return false;
    state_.tick = tick_;
    state_.p = pit->second.p;
    state_.status = tick_ == ticks_ ? dds::AgentStatus::kDone : dds::AgentStatus::kRunning;
    previous_state_ = last_state_;
    last_state_ = dds::ToMsg(state_);
    io_.state_writer.Write(last_state_);
    published_state_ = true;
    return true;
  }

  // u_k from the patch (or the terms) of tick k. The Voronoi partition is shared with the
  // drones in the lockstep; every other drone is avoided.
  void Command(const dds::PatchData* patch, const core::CoverageTerms* terms) {
    peers_.clear();
    obstacles_.clear();
    for (const dds::PoseData::Other& o : poses_.at(tick_).others) {
      if (o.member) peers_.push_back({o.id, o.p});
      obstacles_.push_back(o.p);
    }
    core::ControlResult r;
    if (survey_) {  // controller: lawnmower: the lane, no QP (core/survey.hpp)
      r.u = survey_->Command(state_.p, scenario_.angle_aware.controller.speed_limit_mps,
                             scenario_.dt_s());
    } else {
      r = terms != nullptr
              ? core_.StepWithTerms(state_.p, obstacles_, *terms)
              : core_.Step(state_.p, peers_, obstacles_, patch->patch.view(), patch->target);
    }
    if (r.patch_missing)
      spdlog::warn("tick {}: the importance patch does not cover this drone's window: hovering",
                   tick_);
    last_cmd_ = dds::ToMsg(dds::CommandData{io_.id, tick_, r.u});
    io_.cmd_writer.Write(*last_cmd_);
    SetDiagnostics(&state_, tick_, r);
    // Forget what tick k needed.
    poses_.erase(poses_.begin(), poses_.upper_bound(tick_));
    patches_.erase(patches_.begin(), patches_.upper_bound(tick_));
    terms_.erase(terms_.begin(), terms_.upper_bound(tick_));
    ++tick_;
    published_state_ = false;
  }

  const char* Awaited() const {
    return published_state_ ? "the importance patch" : "the simulator's pose";
  }

  const AgentLinks io_;
  dds::Reader<msg::ImportancePatchPubSubType>& patch_reader_;
  dds::Reader<msg::CoverageTermsPubSubType>& terms_reader_;
  const config::Scenario& scenario_;
  core::AngleAwareAgentCore core_;
  const std::int64_t ticks_;
  const bool use_terms_;
  // controller: lawnmower: this drone's block of lanes (every agent plans the same survey).
  std::optional<core::SurveyFlight> survey_;
  lockstep::RepairTimer repair_;
  Clock::time_point next_note_ = Clock::now() + std::chrono::seconds(2);
  // The tick: k, whether its state went out, our state.
  std::int64_t tick_ = 0;
  bool published_state_ = false;
  dds::AgentStateData state_;
  // What a repair says again (common/repair.hpp): the last state and command, as they were sent.
  // Two states: the coordinator folds tick k − 1 while this agent is already at tick k.
  msg::AgentState last_state_;
  std::optional<msg::AgentState> previous_state_;
  std::optional<msg::VelocityCmd> last_cmd_;
  // The mailbox: tick → own pose (and the others'), patch, terms (exact mode).
  std::map<std::int64_t, dds::PoseData> poses_;
  std::map<std::int64_t, dds::PatchData> patches_;
  std::map<std::int64_t, core::CoverageTerms> terms_;
  std::vector<core::Peer> peers_;
  std::vector<core::Vec2> obstacles_;
};

}  // namespace

AgentNode::AgentNode(const AgentOptions& options) : options_(options) {}

int AgentNode::Run() {
  const int id = options_.id;
  const std::string me = "agent " + std::to_string(id);
  dds::Participant participant(options_.domain_id, "vantage-agent-" + std::to_string(id),
                               options_.transport);
  dds::Notifier notifier;
  // What is for this drone alone comes in its partition: nothing of the others' reaches it.
  const std::string mine = dds::DronePartition(id);
  // Our own state and command go out in our drone's partition (the only one we may write to).
  dds::Writer<msg::AgentStatePubSubType> state_writer(
      participant, dds::topic::kAgentState, dds::qos::AgentState(), dds::DronePartition(id));
  dds::Writer<msg::VelocityCmdPubSubType> cmd_writer(participant, dds::topic::kVelocityCmd,
                                                     dds::qos::Lockstep(), dds::DronePartition(id));

  const auto mission =
      dds::WaitForMission(participant, options_.mission_timeout, me, options_.domain_id);
  if (!mission) return process::StopRequested() ? process::kExitStopped : process::kExitTimeout;
  const config::Scenario& s = mission->scenario;
  // The readers come once the mission is known: its size bounds their samples. Poses speak for
  // the simulator, patches and terms for the coordinator: each is pinned to one participant.
  dds::BoundMissionSamples(participant, s);
  dds::RolePin simulator(participant, "simulator");
  dds::RolePin coordinator(participant, "coordinator");
  dds::Reader<msg::PosePubSubType> pose_reader(participant, dds::topic::kPose, dds::qos::Lockstep(),
                                               &notifier, mine);
  pose_reader.PinTo(&simulator);
  // Both agents learn the others' positions from their pose (the simulator plays the
  // motion-capture system) and read agent_state only in their own partition, to see whether
  // the drone is already flown.
  dds::Reader<msg::AgentStatePubSubType> state_reader(participant, dds::topic::kAgentState,
                                                      dds::qos::AgentState(), &notifier, mine);
  const bool cao = s.mission == config::Mission::kCao,
             real_time = s.time_mode == config::TimeMode::kRealTime;
  const int n = cao ? static_cast<int>(s.cao.starts.size()) : s.drone_count();
  if (id < 1 || id > n) {
    spdlog::error("--id {}: mission '{}' has drones 1..{}", id, s.name, n);
    return process::kExitBadInput;
  }
  const dds::Limits limits = dds::LimitsFor(s);
  dds::DropCounter drops(me);
  // network.loss, latency_ms, jitter_ms (real time: simulated ms, held latency / rate of wall time)
  dds::ApplyNetwork(s.network, "agent-" + std::to_string(id), real_time ? s.real_time.rate : 1.0);
  // The mission's own readers: waypoints, or patches and terms, all the coordinator's.
  std::optional<dds::Reader<msg::WaypointPubSubType>> wp_reader;
  std::optional<dds::Reader<msg::ImportancePatchPubSubType>> patch_reader;
  std::optional<dds::Reader<msg::CoverageTermsPubSubType>> terms_reader;
  if (cao) {
    wp_reader.emplace(participant, dds::topic::kWaypoint, dds::qos::Waypoint(), &notifier);
    wp_reader->PinTo(&coordinator);
  } else {
    patch_reader.emplace(participant, dds::topic::kImportancePatch, dds::qos::Lockstep(), &notifier,
                         mine);
    terms_reader.emplace(participant, dds::topic::kCoverageTerms, dds::qos::Lockstep(), &notifier,
                         mine);
    patch_reader->PinTo(&coordinator);
    terms_reader->PinTo(&coordinator);
  }
  dds::MissionEndWatch end(participant, &notifier, &simulator);
  if (const auto tick = dds::IdAlreadyFlown(state_reader, notifier, limits, id,
                                            std::chrono::milliseconds(1000))) {
    spdlog::error(
        "drone {} is already flown by another agent on domain {} (its state for tick {} arrived): "
        "not starting a second one",
        id, options_.domain_id, *tick);
    return process::kExitBadInput;
  }
  dds::SecondFlyerWatch second_flyer(id);
  const AgentLinks io{id,         participant, notifier, pose_reader, state_reader, state_writer,
                      cmd_writer, end,         s,        limits,      drops,        second_flyer};
  if (cao) return real_time ? RunRealTimeCaoAgent(io, *wp_reader) : RunCaoAgent(io, *wp_reader);
  if (real_time) return RunRealTimeAgent(io, *patch_reader);
  LockstepAgent agent(io, *patch_reader, *terms_reader);
  return agent.Run();
}

}  // namespace vantage::agent
