#include "agent/cao_agent.hpp"

#include <spdlog/spdlog.h>

#include <map>
#include <optional>

#include "common/core/cao_flight.hpp"
#include "common/dds/liveness.hpp"
#include "common/process.hpp"

namespace vantage::agent {

using Clock = std::chrono::steady_clock;

int RunCaoAgent(int id, dds::Participant& participant, dds::Notifier& notifier,
                dds::Reader<msg::PosePubSubType>& pose_reader, dds::Reader<msg::AgentStatePubSubType>& state_reader,
                dds::Writer<msg::AgentStatePubSubType>& state_writer,
                dds::Writer<msg::VelocityCmdPubSubType>& cmd_writer, const dds::MissionInfo& mission) {
  const config::Scenario& s = mission.scenario;
  const config::CaoSetup& c = s.cao;
  const int n = static_cast<int>(c.starts.size());
  if (id < 1 || id > n) {
    spdlog::error("--id {}: mission '{}' has drones 1..{}", id, s.name, n);
    return process::kExitBadInput;
  }
  const dds::Limits limits = dds::LimitsFor(s);
  dds::DropCounter drops("agent " + std::to_string(id));
  dds::Reader<msg::WaypointPubSubType> wp_reader(participant, dds::topic::kWaypoint, dds::qos::Waypoint(), &notifier);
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

  std::map<std::int64_t, core::Vec3> poses;
  std::map<int, std::map<std::int64_t, dds::AgentStateData>> others;
  std::map<int, dds::AgentStateData> finished;  // drones done with the mission, or lost
  std::map<int, dds::AgentStateData> last;      // every drone's latest state
  dds::LivenessTracker alive(n);
  std::optional<dds::WaypointData> wp;
  std::int64_t k = 0, reached = -1, flight_ticks = 0;
  bool published = false;
  core::Vec3 p = c.starts[id - 1];
  auto last_progress = Clock::now();
  const auto stall = std::chrono::duration<double>(3 * (s.stall_timeout_s + s.startup_timeout_s));
  while (true) {
    if (process::StopRequested()) return process::kExitStopped;
    dds::DrainValid(pose_reader, limits, drops, dds::topic::kPose, [&](const dds::PoseData& d) {
      if (d.drone_id == id && d.tick >= k) poses[d.tick] = core::Vec3(d.p.x(), d.p.y(), d.z);
    });
    dds::DrainValid(wp_reader, limits, drops, dds::topic::kWaypoint, [&](const dds::WaypointData& d) {
      if (d.drone_id == id && (!wp || d.iteration > wp->iteration)) wp = d;
    });
    dds::DrainValidFrom(state_reader, limits, drops, dds::topic::kAgentState,
                        [&](const dds::AgentStateData& d, const auto& publication) {
                          if (d.drone_id == id) return;
                          alive.Saw(d.drone_id, publication, d.status == dds::AgentStatus::kDone);
                          last[d.drone_id] = d;
                          if (d.status == dds::AgentStatus::kDone) finished[d.drone_id] = d;  // hovers there for good
                          if (d.tick >= k) others[d.drone_id][d.tick] = d;
                        });
    for (int d : alive.Apply(state_reader.DrainLiveliness())) {
      if (finished.count(d) || !last.count(d)) continue;
      spdlog::warn("agent {} lost (liveliness lapsed) at tick {}: its drone hovers; flying around it", d, k);
      finished[d] = last[d];  // like a finished drone: it stays where it is
    }
    bool progressed = false;
    if (!published) {
      auto pit = poses.find(k);
      if (pit != poses.end()) {
        p = pit->second;
        if (wp && wp->iteration > state.heading_to) flight_ticks = 0;  // a new waypoint
        const bool arrived =
            wp && (core::Arrived(p, wp->p) || flight_ticks >= c.max_ticks_per_iteration);
        if (arrived) reached = wp->iteration;
        state.tick = k;
        state.p = p.head<2>();
        state.z = p.z();
        state.heading_to = wp ? wp->iteration : -1;
        state.at_iteration = reached;
        state.status = arrived && wp->final ? dds::AgentStatus::kDone : dds::AgentStatus::kRunning;
        state_writer.Write(dds::ToMsg(state));
        if (state.status == dds::AgentStatus::kDone) {
          state_writer.WaitForAcks(std::chrono::milliseconds(3000));
          spdlog::info("final waypoint reached at tick {}; {} samples dropped", k, drops.total());
          return process::kExitOk;
        }
        published = true;
        progressed = true;
      }
    }
    if (published) {
      bool all = true, together = wp.has_value();
      std::vector<core::Vec3> positions;
      for (int j = 1; j <= n && all; ++j) {
        if (j == id) continue;
        if (auto f = finished.find(j); f != finished.end()) {
          positions.emplace_back(f->second.p.x(), f->second.p.y(), f->second.z);
          continue;
        }
        auto oj = others.find(j);
        if (oj == others.end() || !oj->second.count(k)) {
          all = false;
          break;
        }
        const dds::AgentStateData& o = oj->second.at(k);
        positions.emplace_back(o.p.x(), o.p.y(), o.z);
        together = together && o.heading_to == state.heading_to;
      }
      if (all) {
        core::Vec3 u = core::Vec3::Zero();
        if (together && reached < wp->iteration) {
          u = core::FlightCommand(p, wp->p, positions, c.flight);
          ++flight_ticks;
        }
        cmd_writer.Write(dds::ToMsg(dds::CommandData{id, k, u.head<2>(), u.z()}));
        poses.erase(poses.begin(), poses.upper_bound(k));
        for (auto& [j, m] : others) m.erase(m.begin(), m.upper_bound(k));
        ++k;
        published = false;
        progressed = true;
      }
    }
    if (progressed) {
      last_progress = Clock::now();
      continue;
    }
    if (Clock::now() - last_progress > stall) {
      spdlog::error("tick {}: nothing arrived for a long time: stopping", k);
      return process::kExitTimeout;
    }
    notifier.WaitFor(std::chrono::milliseconds(20));
  }
}

}  // namespace vantage::agent
