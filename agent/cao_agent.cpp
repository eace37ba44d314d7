#include "agent/cao_agent.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <map>
#include <optional>

#include "agent/mission_end.hpp"
#include "common/core/cao_flight.hpp"
#include "common/process.hpp"
#include "common/repair.hpp"

namespace vantage::agent {

using Clock = std::chrono::steady_clock;

int RunCaoAgent(int id, dds::Participant& participant, dds::Notifier& notifier,
                dds::Reader<msg::PosePubSubType>& pose_reader, dds::Reader<msg::AgentStatePubSubType>& state_reader,
                dds::Writer<msg::AgentStatePubSubType>& state_writer,
                dds::Writer<msg::VelocityCmdPubSubType>& cmd_writer, const dds::MissionInfo& mission,
                dds::RolePin& simulator, dds::RolePin& coordinator) {
  const config::Scenario& s = mission.scenario;
  const config::CaoSetup& c = s.cao;
  const int n = static_cast<int>(c.starts.size());
  if (id < 1 || id > n) {
    spdlog::error("--id {}: mission '{}' has drones 1..{}", id, s.name, n);
    return process::kExitBadInput;
  }
  const dds::Limits limits = dds::LimitsFor(s);
  dds::DropCounter drops("agent " + std::to_string(id));
  dds::ApplyNetwork(s.network, "agent-" + std::to_string(id));  // network.latency_ms, jitter_ms
  dds::Reader<msg::WaypointPubSubType> wp_reader(participant, dds::topic::kWaypoint, dds::qos::Waypoint(), &notifier);
  wp_reader.PinTo(&coordinator);
  dds::MissionEndWatch end(participant, &notifier, &simulator);
  if (const auto tick = dds::IdAlreadyFlown(state_reader, notifier, limits, id, std::chrono::milliseconds(1000))) {
    spdlog::error("drone {} is already flown by another agent (its state for tick {} arrived): not starting a second one",
                  id, *tick);
    return process::kExitBadInput;
  }

  dds::AgentStateData state;
  state.drone_id = id;
  state.tick = -1;
  state.status = dds::AgentStatus::kReady;
  state.p = c.starts[id - 1].head<2>();
  state.z = c.starts[id - 1].z();
  state_writer.Write(dds::ToMsg(state));
  spdlog::info("cao mission '{}': drone {} of {} ready", s.name, id, n);

  std::map<std::int64_t, dds::PoseData> poses;  // tick → own pose (and the others')
  std::optional<dds::WaypointData> wp;
  std::int64_t k = 0, reached = -1, flight_ticks = 0;
  std::int64_t heading_before = -1;  // the iteration this drone headed for at tick k-1 (-1: none)
  std::map<int, bool> in_lockstep;     // the others' membership at the last tick, for the log
  core::Vec3 p = c.starts[id - 1];
  std::vector<core::Vec3> positions;
  // Lost-sample repair (common/repair.hpp): a tick without progress says the last state and
  // command again (the ready state before the first tick); after the final waypoint, the final
  // state is said again until the simulator's clock says the mission is over.
  std::optional<msg::VelocityCmd> last_cmd;
  lockstep::RepairTimer repair(std::chrono::milliseconds(20), std::chrono::milliseconds(250),
                              participant.liveliness_lease());
  auto resend = [&] {
    if (repair.RenewDue() && state_writer.Renew() && cmd_writer.Renew()) {
      spdlog::warn("tick {}: {} repairs without progress: renewed this agent's writers (common/repair.hpp)", k,
                   repair.count());
    }
    state_writer.Write(dds::ToMsg(state));
    if (last_cmd) cmd_writer.Write(*last_cmd);
  };
  auto last_progress = Clock::now();
  auto next_note = Clock::now() + std::chrono::seconds(2);
  const auto stall = std::chrono::duration<double>(3 * (s.stall_timeout_s + s.startup_timeout_s));
  while (true) {
    if (process::StopRequested()) return process::kExitStopped;
    dds::DrainValid(pose_reader, limits, drops, dds::topic::kPose, [&](const dds::PoseData& d) {
      if (d.drone_id == id && d.tick >= k) poses[d.tick] = d;
    });
    dds::DrainValid(wp_reader, limits, drops, dds::topic::kWaypoint, [&](const dds::WaypointData& d) {
      if (d.drone_id == id && (!wp || d.iteration > wp->iteration)) wp = d;
    });
    if (dds::SecondFlyer(state_reader, state_writer.handle(), limits, id)) return process::kExitBadInput;  // agent_node.cpp
    bool progressed = false;
    // Rejoining (a restarted agent, or one the simulator stepped without): start at the newest
    // tick whose pose takes this drone into the lockstep. In a run without faults no such pose
    // exists, since the simulator waits for our command at k.
    if (auto last = std::find_if(poses.rbegin(), poses.rend(), [](const auto& e) { return e.second.member; });
        last != poses.rend() && last->first > k) {
      spdlog::info("tick {}: the simulator takes this drone into the lockstep at tick {}: joining there", k,
                   last->first);
      k = last->first;
      heading_before = -1;  // we reported nothing for the tick before: hover this one
      poses.erase(poses.begin(), poses.lower_bound(k));
    }
    auto pit = poses.find(k);
    if (pit != poses.end() && pit->second.member) {
      const dds::PoseData& pose = pit->second;
      p = core::Vec3(pose.p.x(), pose.p.y(), pose.z);
      if (wp && wp->iteration > state.heading_to) flight_ticks = 0;  // a new waypoint
      const bool arrived = wp && (core::Arrived(p, wp->p) || flight_ticks >= c.max_ticks_per_iteration);
      if (arrived) reached = wp->iteration;
      state.tick = k;
      state.p = p.head<2>();
      state.z = p.z();
      state.heading_to = wp ? wp->iteration : -1;
      state.at_iteration = reached;
      state.status = arrived && wp->final ? dds::AgentStatus::kDone : dds::AgentStatus::kRunning;
      state_writer.Write(dds::ToMsg(state));
      if (state.status == dds::AgentStatus::kDone) {
        spdlog::info("final waypoint reached at tick {}", k);
        // Said again until the mission is over (the simulator's final clock), or for at most
        // the participant lease and a second once nothing else arrives.
        repair.Progress(Clock::now());
        const auto end_by = Clock::now() + participant.liveliness_lease() + std::chrono::seconds(1);
        while (!end.Poll() && Clock::now() < end_by && !process::StopRequested()) {
          if (repair.Due(Clock::now())) resend();
          notifier.WaitFor(std::chrono::milliseconds(20));
        }
        state_writer.WaitForAcks(std::chrono::milliseconds(3000));
        dds::LogFinalCounts(drops, repair.count());
        return process::kExitOk;
      }
      // Every drone is avoided; the flight starts when the whole lockstep headed here at k-1.
      bool together = wp.has_value() && heading_before == state.heading_to;
      positions.clear();
      for (const dds::PoseData::Other& o : pose.others) {
        positions.emplace_back(o.p.x(), o.p.y(), o.z);
        if (o.member) together = together && o.heading_to == state.heading_to;
        if (auto [it, fresh] = in_lockstep.try_emplace(o.id, o.member); !fresh && it->second != o.member) {
          spdlog::info("tick {}: drone {} {} the lockstep", k, o.id, o.member ? "is back in" : "has left");
          it->second = o.member;
        }
      }
      core::Vec3 u = core::Vec3::Zero();
      if (together && reached < wp->iteration) {
        u = core::FlightCommand(p, wp->p, positions, c.flight);
        ++flight_ticks;
      }
      last_cmd = dds::ToMsg(dds::CommandData{id, k, u.head<2>(), u.z()});
      cmd_writer.Write(*last_cmd);
      heading_before = state.heading_to;
      poses.erase(poses.begin(), poses.upper_bound(k));
      ++k;
      progressed = true;
    }
    const auto now = Clock::now();
    if (progressed) {
      last_progress = now;
      repair.Progress(now);
      continue;
    }
    if (repair.Due(now)) {  // our last state or command may be lost: say them again
      if (repair.count() % 20 == 1) {
        spdlog::info("tick {}: waiting for the simulator's pose: re-sent the last state and command ({} repairs so far)",
                     k, repair.count());
      }
      resend();
    }
    if (const auto e = end.Poll(); e && now - last_progress > kEndGrace) {
      return EndedWithout(*e, k);
    }
    if (now - last_progress > stall) {
      spdlog::error("tick {}: nothing arrived for a long time: stopping", k);
      return process::kExitTimeout;
    }
    if (now > next_note && now - last_progress > std::chrono::seconds(2)) {
      spdlog::info("tick {}: waiting for the simulator's pose", k);
      next_note = now + std::chrono::seconds(2);
    }
    notifier.WaitFor(std::chrono::milliseconds(20));
  }
}

}  // namespace vantage::agent
