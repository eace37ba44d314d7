#include "agent/agent_node.hpp"

#include "agent/cao_agent.hpp"
#include "agent/realtime_agent.hpp"
#include "agent/realtime_cao_agent.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <map>

#include "agent/mission_end.hpp"
#include "common/core/angle_aware.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/impairment.hpp"
#include "common/repair.hpp"
#include "common/dds/mission_link.hpp"
#include "common/process.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::agent {

using Clock = std::chrono::steady_clock;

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
  dds::Writer<msg::AgentStatePubSubType> state_writer(participant, dds::topic::kAgentState,
                                                       dds::qos::AgentState(), dds::DronePartition(id));
  dds::Writer<msg::VelocityCmdPubSubType> cmd_writer(participant, dds::topic::kVelocityCmd,
                                                      dds::qos::Lockstep(), dds::DronePartition(id));

  const auto mission = dds::WaitForMission(participant, options_.mission_timeout, me, options_.domain_id);
  if (!mission) return process::StopRequested() ? process::kExitStopped : process::kExitTimeout;
  const config::Scenario& s = mission->scenario;
  // The readers come once the mission is known: its size bounds their samples. Poses speak for
  // the simulator, patches and terms for the coordinator: each is pinned to one participant.
  dds::BoundMissionSamples(participant, s);
  dds::RolePin simulator(participant, "simulator");
  dds::RolePin coordinator(participant, "coordinator");
  dds::Reader<msg::PosePubSubType> pose_reader(participant, dds::topic::kPose, dds::qos::Lockstep(), &notifier,
                                                mine);
  pose_reader.PinTo(&simulator);
  // Both agents learn the others' positions from their pose (the simulator plays the
  // motion-capture system) and read agent_state only in their own partition, to see whether
  // the drone is already flown.
  dds::Reader<msg::AgentStatePubSubType> state_reader(participant, dds::topic::kAgentState, dds::qos::AgentState(),
                                                       &notifier, mine);
  if (s.mission == "cao" && s.time_mode == config::TimeMode::kRealTime) {
    return RunRealTimeCaoAgent(id, participant, notifier, pose_reader, state_reader, state_writer, cmd_writer, *mission,
                               simulator, coordinator);
  }
  if (s.mission == "cao") {
    return RunCaoAgent(id, participant, notifier, pose_reader, state_reader, state_writer, cmd_writer, *mission,
                       simulator, coordinator);
  }
  dds::Reader<msg::ImportancePatchPubSubType> patch_reader(
      participant, dds::topic::kImportancePatch, dds::qos::Lockstep(), &notifier, mine);
  dds::Reader<msg::CoverageTermsPubSubType> terms_reader(participant, dds::topic::kCoverageTerms,
                                                         dds::qos::Lockstep(), &notifier, mine);
  patch_reader.PinTo(&coordinator);
  terms_reader.PinTo(&coordinator);
  const int n = s.drone_count();
  if (id < 1 || id > n) {
    spdlog::error("--id {}: mission '{}' has drones 1..{}", id, s.name, n);
    return process::kExitBadInput;
  }
  const std::int64_t K = s.ticks();
  const dds::Limits limits = dds::LimitsFor(s);
  dds::DropCounter drops(me);
  dds::ApplyNetwork(s.network, "agent-" + std::to_string(id));
  core::AngleAwareAgentCore core(s.angle_aware, id);
  if (s.tracker) {  // the velocity tracker's margins (core::LockstepMargins)
    const core::BarrierMargins m = core::LockstepMargins(s.tracker, s.angle_aware.controller.speed_limit_mps);
    core.set_delay_margins(m.collision_m, m.fence_m);
  }
  if (const auto tick = dds::IdAlreadyFlown(state_reader, notifier, limits, id, std::chrono::milliseconds(1000))) {
    spdlog::error("drone {} is already flown by another agent on domain {} (its state for tick {} arrived): "
                  "not starting a second one",
                  id, options_.domain_id, *tick);
    return process::kExitBadInput;
  }

  if (s.time_mode == config::TimeMode::kRealTime) {
    return RunRealTimeAgent(id, participant, notifier, pose_reader, patch_reader, state_reader, state_writer,
                            cmd_writer, *mission, simulator);
  }
  dds::AgentStateData state;
  state.drone_id = id;
  state.tick = -1;
  state.status = dds::AgentStatus::kReady;
  state.p = s.angle_aware.starts[id - 1];
  // What a repair says again (common/repair.hpp): the last state and command, as they were sent.
  // Two states: the coordinator folds tick k − 1 while this agent is already at tick k.
  msg::AgentState last_state = dds::ToMsg(state);
  std::optional<msg::AgentState> previous_state;
  std::optional<msg::VelocityCmd> last_cmd;
  lockstep::RepairTimer repair(std::chrono::milliseconds(20), std::chrono::milliseconds(250),
                              participant.liveliness_lease());  // heard within the quiet (repair.hpp)
  state_writer.Write(last_state);
  spdlog::info("mission '{}': drone {} of {} ready at ({}, {})", s.name, id, n, state.p.x(), state.p.y());

  std::map<std::int64_t, dds::PoseData> poses;               // tick → own pose (and the others')
  std::map<std::int64_t, dds::PatchData> patches;            // tick → patch
  std::map<std::int64_t, core::CoverageTerms> terms;         // tick → terms (exact mode)
  const bool use_terms = s.angle_aware.exact_field && !s.angle_aware.angle_blind;
  std::int64_t k = 0;
  bool published_state = false;
  std::vector<core::Peer> peers;
  std::vector<core::Vec2> obstacles;
  dds::MissionEndWatch end(participant, &notifier, &simulator);
  auto last_progress = Clock::now();
  auto next_note = Clock::now() + std::chrono::seconds(2);
  const auto stall = std::chrono::duration<double>(s.stall_timeout_s + s.startup_timeout_s);

  while (true) {
    if (process::StopRequested()) return process::kExitStopped;
    // Poses and patches of the other drones are not ours (see the header): skip them.
    dds::DrainValid(pose_reader, limits, drops, dds::topic::kPose, [&](const dds::PoseData& d) {
      if (d.drone_id == id && d.tick >= k) poses[d.tick] = d;
    });
    dds::DrainValid(patch_reader, limits, drops, dds::topic::kImportancePatch, [&](dds::PatchData& d) {
      if (d.drone_id == id && d.tick >= k) patches[d.tick] = std::move(d);
    });
    dds::DrainValid(terms_reader, limits, drops, dds::topic::kCoverageTerms, [&](const dds::TermsData& d) {
      if (d.drone_id == id && d.tick >= k) terms[d.tick] = d.terms;
    });
    // Our own partition: a state for this drone from another participant is a second process
    // flying it (started at the same moment, so IdAlreadyFlown missed it, or holding this
    // agent's identity). Two agents for one drone would both command it: stop.
    if (dds::SecondFlyer(state_reader, state_writer.handle(), limits, id)) return process::kExitBadInput;
    bool progressed = false;
    // Rejoining (a restarted agent, or one the simulator stepped without): the simulator is at
    // the newest tick whose pose takes this drone into the lockstep; start there. In a run
    // without faults no such pose can exist, since the simulator waits for our command at k.
    if (auto last = std::find_if(poses.rbegin(), poses.rend(), [](const auto& e) { return e.second.member; });
        last != poses.rend() && last->first > k) {
      const std::int64_t t = last->first;
      spdlog::info("tick {}: the simulator takes this drone into the lockstep at tick {}: joining there", k, t);
      k = t;
      published_state = false;
      poses.erase(poses.begin(), poses.lower_bound(k));
      patches.erase(patches.begin(), patches.lower_bound(k));
      terms.erase(terms.begin(), terms.lower_bound(k));
      progressed = true;
    }
    // Step 1 of tick k: our pose is here → tell the coordinator and the simulator where we are.
    if (!published_state) {
      auto pit = poses.find(k);
      if (pit != poses.end() && pit->second.member) {
        state.tick = k;
        state.p = pit->second.p;
        state.status = k == K ? dds::AgentStatus::kDone : dds::AgentStatus::kRunning;
        previous_state = last_state;
        last_state = dds::ToMsg(state);
        state_writer.Write(last_state);
        published_state = true;
        progressed = true;
      }
    }
    // The last tick: our final state is repeated (repairs) until the coordinator's final patch
    // (stop_tick = K) says it arrived, or the simulator's clock says the mission is over.
    if (published_state && k == K) {
      const auto fin = patches.find(K);
      if (fin != patches.end() && fin->second.stop_tick == K) {
        spdlog::info("mission complete at tick {}", k);
        dds::LogFinalCounts(drops, repair.count());
        return process::kExitOk;
      }
    }
    // Step 2: our patch (or the terms) for k is here → u_k. The Voronoi partition is shared
    // with the drones in the lockstep; every other drone is avoided.
    if (published_state && k < K) {
      const auto patch = patches.find(k);
      const auto term = terms.find(k);
      if (use_terms ? term != terms.end() : patch != patches.end()) {
        peers.clear();
        obstacles.clear();
        for (const dds::PoseData::Other& o : poses.at(k).others) {
          if (o.member) peers.push_back({o.id, o.p});
          obstacles.push_back(o.p);
        }
        // Completion: the mission ends here. Only in completion mode: a stop_tick from anyone
        // else (a peer that is not ours) is not obeyed.
        if (!use_terms && s.angle_aware.completion.enabled && patch->second.stop_tick == k) {
          state.status = dds::AgentStatus::kDone;
          state_writer.Write(dds::ToMsg(state));
          state_writer.WaitForAcks(std::chrono::milliseconds(3000));
          spdlog::info("completion target reached: mission ends at tick {}", k);
          dds::LogFinalCounts(drops, repair.count());
          return process::kExitOk;
        }
        const core::ControlResult r =
            use_terms ? core.StepWithTerms(state.p, obstacles, term->second)
                      : core.Step(state.p, peers, obstacles, patch->second.patch.view(), patch->second.target);
        if (r.patch_missing) {
          spdlog::warn("tick {}: the importance patch does not cover this drone's window: hovering", k);
        }
        last_cmd = dds::ToMsg(dds::CommandData{id, k, r.u});
        cmd_writer.Write(*last_cmd);
        SetDiagnostics(&state, k, r);
        // Forget what tick k needed.
        poses.erase(poses.begin(), poses.upper_bound(k));
        patches.erase(patches.begin(), patches.upper_bound(k));
        terms.erase(terms.begin(), terms.upper_bound(k));
        ++k;
        published_state = false;
        progressed = true;
      }
    }
    const auto now = Clock::now();
    if (progressed) {
      last_progress = now;
      repair.Progress(now);
      continue;
    }
    if (repair.Due(now)) {  // our last states or command may be lost: say them again
      if (repair.count() % 20 == 1 || k == K) {
        spdlog::info("tick {}: waiting for {}: re-sent the last state(s) and command ({} repairs so far)", k,
                     published_state ? "the importance patch" : "the simulator's pose", repair.count());
      }
      if (repair.RenewDue() && state_writer.Renew() && cmd_writer.Renew()) {
        spdlog::warn("tick {}: {} repairs without progress: renewed this agent's writers (common/repair.hpp)", k,
                     repair.count());
      }
      if (previous_state) state_writer.Write(*previous_state);
      state_writer.Write(last_state);
      if (last_cmd) cmd_writer.Write(*last_cmd);
    }
    if (const auto e = end.Poll(); e && now - last_progress > kEndGrace) {
      return EndedWithout(*e, k);
    }
    if (now - last_progress > stall) {
      spdlog::error("tick {}: nothing arrived for {} s ({}): stopping", k,
                    std::chrono::duration<double>(now - last_progress).count(),
                    published_state ? "waiting for the importance patch" : "waiting for the pose");
      return process::kExitTimeout;
    }
    if (now > next_note && now - last_progress > std::chrono::seconds(2)) {
      spdlog::info("tick {}: waiting for {}", k,
                   published_state ? "the importance patch" : "the simulator's pose");
      next_note = now + std::chrono::seconds(2);
    }
    notifier.WaitFor(std::chrono::milliseconds(20));
  }
}

}  // namespace vantage::agent
