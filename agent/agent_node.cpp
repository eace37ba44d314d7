#include "agent/agent_node.hpp"

#include "agent/cao_agent.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <map>

#include "common/core/angle_aware.hpp"
#include "common/dds/convert.hpp"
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
  dds::Reader<msg::PosePubSubType> pose_reader(participant, dds::topic::kPose, dds::qos::Lockstep(),
                                                &notifier);
  dds::Reader<msg::ImportancePatchPubSubType> patch_reader(
      participant, dds::topic::kImportancePatch, dds::qos::Lockstep(), &notifier);
  dds::Reader<msg::CoverageTermsPubSubType> terms_reader(participant, dds::topic::kCoverageTerms,
                                                         dds::qos::Lockstep(), &notifier);
  dds::Reader<msg::AgentStatePubSubType> state_reader(participant, dds::topic::kAgentState,
                                                       dds::qos::AgentState(), &notifier, dds::kAllDrones);
  // Our own state and command go out in our drone's partition (the only one we may write to).
  dds::Writer<msg::AgentStatePubSubType> state_writer(participant, dds::topic::kAgentState,
                                                       dds::qos::AgentState(), dds::DronePartition(id));
  dds::Writer<msg::VelocityCmdPubSubType> cmd_writer(participant, dds::topic::kVelocityCmd,
                                                      dds::qos::Lockstep(), dds::DronePartition(id));

  const auto mission = dds::WaitForMission(participant, options_.mission_timeout, me, options_.domain_id);
  if (!mission) return process::StopRequested() ? process::kExitStopped : process::kExitTimeout;
  const config::Scenario& s = mission->scenario;
  if (s.mission == "cao") {
    return RunCaoAgent(id, participant, notifier, pose_reader, state_reader, state_writer, cmd_writer, *mission);
  }
  const int n = s.drone_count();
  if (id < 1 || id > n) {
    spdlog::error("--id {}: mission '{}' has drones 1..{}", id, s.name, n);
    return process::kExitBadInput;
  }
  const std::int64_t K = s.ticks();
  const dds::Limits limits = dds::LimitsFor(s);
  dds::DropCounter drops(me);
  core::AngleAwareAgentCore core(s.angle_aware, id);
  if (const auto tick = dds::IdAlreadyFlown(state_reader, notifier, limits, id, std::chrono::milliseconds(1000))) {
    spdlog::error("drone {} is already flown by another agent on domain {} (its state for tick {} arrived): "
                  "not starting a second one",
                  id, options_.domain_id, *tick);
    return process::kExitBadInput;
  }

  dds::AgentStateData state;
  state.drone_id = id;
  state.tick = -1;
  state.status = dds::AgentStatus::kReady;
  state.p = s.angle_aware.starts[id - 1];
  state_writer.Write(dds::ToMsg(state));
  spdlog::info("mission '{}': drone {} of {} ready at ({}, {})", s.name, id, n, state.p.x(), state.p.y());

  std::map<std::int64_t, dds::PoseData> poses;               // tick → own pose
  std::map<int, std::map<std::int64_t, dds::PoseData>> peer_poses;  // drone → tick → pose
  std::map<std::int64_t, dds::PatchData> patches;            // tick → patch
  std::map<std::int64_t, core::CoverageTerms> terms;         // tick → terms (exact mode)
  const bool use_terms = s.angle_aware.exact_field && !s.angle_aware.angle_blind;
  std::map<int, std::map<std::int64_t, core::Vec2>> others;  // drone → tick → position
  dds::LivenessTracker alive(n);
  std::int64_t k = 0;
  bool published_state = false;
  std::vector<core::Peer> peers;
  std::vector<core::Vec2> obstacles;
  auto last_progress = Clock::now();
  auto next_note = Clock::now() + std::chrono::seconds(2);
  const auto stall = std::chrono::duration<double>(s.stall_timeout_s + s.startup_timeout_s);

  while (true) {
    if (process::StopRequested()) return process::kExitStopped;
    // Poses and patches of the other drones are not ours (see the header): skip them.
    dds::DrainValid(pose_reader, limits, drops, dds::topic::kPose, [&](const dds::PoseData& d) {
      if (d.tick < k) return;
      if (d.drone_id == id) {
        poses[d.tick] = d;
      } else {
        peer_poses[d.drone_id][d.tick] = d;
      }
    });
    dds::DrainValid(patch_reader, limits, drops, dds::topic::kImportancePatch, [&](dds::PatchData& d) {
      if (d.drone_id == id && d.tick >= k) patches[d.tick] = std::move(d);
    });
    dds::DrainValid(terms_reader, limits, drops, dds::topic::kCoverageTerms, [&](const dds::TermsData& d) {
      if (d.drone_id == id && d.tick >= k) terms[d.tick] = d.terms;
    });
    dds::DrainValidFrom(state_reader, limits, drops, dds::topic::kAgentState,
                        [&](const dds::AgentStateData& d, const auto& publication) {
                          if (d.drone_id == id) return;
                          if (alive.Saw(d.drone_id, publication, d.status == dds::AgentStatus::kDone)) {
                            spdlog::info("agent {} is back (tick {}): it rejoins when the simulator takes it", d.drone_id, k);
                          }
                          if (d.tick >= k) others[d.drone_id][d.tick] = d.p;
                        });
    for (int d : alive.Apply(state_reader.DrainLiveliness())) {
      spdlog::warn("agent {} lost (liveliness lapsed) at tick {}: out of the Voronoi partition, still avoided", d, k);
    }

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
      for (auto& [j, m] : others) m.erase(m.begin(), m.lower_bound(k));
      for (auto& [j, m] : peer_poses) m.erase(m.begin(), m.lower_bound(k));
      progressed = true;
    }
    // Step 1 of tick k: our pose is here → tell the others where we are.
    if (!published_state) {
      auto pit = poses.find(k);
      if (pit != poses.end() && pit->second.member) {
        state.tick = k;
        state.p = pit->second.p;
        state.status = k == K ? dds::AgentStatus::kDone : dds::AgentStatus::kRunning;
        state_writer.Write(dds::ToMsg(state));
        published_state = true;
        progressed = true;
        if (k == K) {
          state_writer.WaitForAcks(std::chrono::milliseconds(3000));
          spdlog::info("mission complete at tick {}; {} samples dropped", k, drops.total());
          return process::kExitOk;
        }
      }
    }
    // Step 2: everyone's state k and our patch are here → u_k.
    if (published_state) {
      bool all = true;
      peers.clear();
      obstacles.clear();
      for (int j = 1; j <= n && all; ++j) {
        if (j == id) continue;
        const auto pj = peer_poses.find(j);
        const auto pose_j = pj == peer_poses.end() ? nullptr : [&]() -> const dds::PoseData* {
          const auto e = pj->second.find(k);
          return e == pj->second.end() ? nullptr : &e->second;
        }();
        const auto oj = others.find(j);
        const bool has = oj != others.end() && oj->second.count(k);
        if (!has && pose_j && (!pose_j->member || !alive.live(j))) {  // lost: its drone hovers
          obstacles.push_back(pose_j->p);
          continue;
        }
        if (!has) {
          all = false;
          break;
        }
        const core::Vec2 q = oj->second.at(k);
        peers.push_back({j, q});
        obstacles.push_back(q);
      }
      const auto patch = patches.find(k);
      const auto term = terms.find(k);
      if (all && (use_terms ? term != terms.end() : patch != patches.end())) {
        if (!use_terms && patch->second.stop_tick == k) {  // completion: the mission ends here
          state.status = dds::AgentStatus::kDone;
          state_writer.Write(dds::ToMsg(state));
          state_writer.WaitForAcks(std::chrono::milliseconds(3000));
          spdlog::info("completion target reached: mission ends at tick {}; {} samples dropped", k,
                       drops.total());
          return process::kExitOk;
        }
        const core::ControlResult r =
            use_terms ? core.StepWithTerms(state.p, obstacles, term->second)
                      : core.Step(state.p, peers, obstacles, patch->second.patch.view(), patch->second.target);
        if (r.patch_missing) {
          spdlog::warn("tick {}: the importance patch does not cover this drone's window: hovering", k);
        }
        cmd_writer.Write(dds::ToMsg(dds::CommandData{id, k, r.u}));
        state.diag_tick = k;
        state.u = r.u;
        state.importance = r.terms.I;
        state.slack = r.w;
        state.xi2 = r.terms.xi2;
        state.active = r.active;
        state.qp_status = r.status;
        state.relaxed = r.relaxed;
        state.patch_missing = r.patch_missing;
        // Forget what tick k needed.
        poses.erase(poses.begin(), poses.upper_bound(k));
        patches.erase(patches.begin(), patches.upper_bound(k));
        terms.erase(terms.begin(), terms.upper_bound(k));
        for (auto& [j, m] : others) m.erase(m.begin(), m.upper_bound(k));
        for (auto& [j, m] : peer_poses) m.erase(m.begin(), m.upper_bound(k));
        ++k;
        published_state = false;
        progressed = true;
      }
    }
    const auto now = Clock::now();
    if (progressed) {
      last_progress = now;
      continue;
    }
    if (now - last_progress > stall) {
      spdlog::error("tick {}: nothing arrived for {} s ({}): stopping", k,
                    std::chrono::duration<double>(now - last_progress).count(),
                    published_state ? "waiting for the other drones' states or the patch"
                                    : "waiting for the pose");
      return process::kExitTimeout;
    }
    if (now > next_note && now - last_progress > std::chrono::seconds(2)) {
      spdlog::info("tick {}: waiting for {}", k,
                   published_state ? "the other drones' states and the importance patch"
                                   : "the simulator's pose");
      next_note = now + std::chrono::seconds(2);
    }
    notifier.WaitFor(std::chrono::milliseconds(20));
  }
}

}  // namespace vantage::agent
