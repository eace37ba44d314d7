#include "agent/realtime_cao_agent.hpp"

#include <spdlog/spdlog.h>

#include <limits>
#include <optional>

#include "agent/mission_end.hpp"
#include "agent/realtime_loop.hpp"
#include "common/core/cao_flight.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/impairment.hpp"
#include "common/process.hpp"
#include "common/realtime.hpp"

namespace vantage::agent {

using realtime::Clock;

// A flight that has not come arrive_m closer to its waypoint for this many control periods is
// blocked (the collision barrier holds it behind another robot): it ends where it stands.
constexpr int kBlockedPeriods = 20;

int RunRealTimeCaoAgent(int id, dds::Participant& participant, dds::Notifier& notifier,
                        dds::Reader<msg::PosePubSubType>& pose_reader,
                        dds::Reader<msg::AgentStatePubSubType>& state_reader,
                        dds::Writer<msg::AgentStatePubSubType>& state_writer,
                        dds::Writer<msg::VelocityCmdPubSubType>& cmd_writer, const dds::MissionInfo& mission,
                        dds::RolePin& simulator, dds::RolePin& coordinator) {
  const config::Scenario& s = mission.scenario;
  const config::CaoSetup& c = s.cao;
  const config::RealTimeSpec& rt = s.real_time;
  const int n = static_cast<int>(c.starts.size());
  if (id < 1 || id > n) {
    spdlog::error("--id {}: mission '{}' has robots 1..{}", id, s.name, n);
    return process::kExitBadInput;
  }
  const double dt = c.flight.dt_s, v = c.flight.speed_limit_mps;
  const double max_flight_s = c.max_ticks_per_iteration * dt;
  const dds::Limits limits = dds::LimitsFor(s);
  dds::DropCounter drops("agent " + std::to_string(id));
  dds::ApplyNetwork(s.network, "agent-" + std::to_string(id), rt.rate);
  dds::Reader<msg::WaypointPubSubType> wp_reader(participant, dds::topic::kWaypoint, dds::qos::Waypoint(), &notifier);
  wp_reader.PinTo(&coordinator);
  dds::MissionEndWatch end(participant, &notifier, &simulator);
  if (const auto tick = dds::IdAlreadyFlown(state_reader, notifier, limits, id, std::chrono::milliseconds(1000))) {
    spdlog::error("robot {} is already flown by another agent (its state for step {} arrived): not starting a second "
                  "one",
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
  spdlog::info("cao mission '{}' in real time: robot {} of {} ready, control period {} s ({} s of wall time)", s.name,
               id, n, dt, dt / rt.rate);

  std::optional<dds::PoseData> pose;
  Clock::time_point pose_received{};
  std::optional<dds::WaypointData> wp;
  std::int64_t reached = -1;
  realtime_loop::ControlTimer timer(dt, rt.rate);
  realtime_loop::SimulatorWatch watch(s.stall_timeout_s + s.startup_timeout_s);
  const auto started = Clock::now();
  auto sim_now = [&](Clock::time_point t) { return timer.Sim(t - started); };  // this agent's clock
  double flight_started = 0.0;  // when the current flight began
  // The flight's closest approach to its waypoint so far, and when it last improved by arrive_m.
  double best_gap = std::numeric_limits<double>::infinity(), progress_at = 0.0;
  const double blocked_s = kBlockedPeriods * dt;
  realtime::Quantiles pose_age;
  std::int64_t commands = 0, without_data = 0, flights = 0, deadlines = 0, blocks = 0;
  std::vector<core::Vec3> others;

  while (true) {
    if (process::StopRequested()) return process::kExitStopped;
    dds::DrainValidSamples(pose_reader, limits, drops, dds::topic::kPose, [&](const dds::PoseData& d, const auto& sm) {
      if (d.drone_id == id && (!pose || d.tick > pose->tick)) {
        pose = d;
        pose_received = sm.received;
        watch.Heard(sm.received);
      }
    });
    dds::DrainValid(wp_reader, limits, drops, dds::topic::kWaypoint, [&](const dds::WaypointData& d) {
      if (d.drone_id == id && (!wp || d.iteration > wp->iteration)) {
        wp = d;
        flight_started = sim_now(Clock::now());
        best_gap = std::numeric_limits<double>::infinity();
        progress_at = flight_started;
        ++flights;
      }
    });
    if (dds::SecondFlyer(state_reader, state_writer.handle(), limits, id)) return process::kExitBadInput;
    if (const auto e = end.Poll()) {
      nlohmann::json figures = {{"role", "agent"},
                                {"drone", id},
                                {"commands", commands},
                                {"firings_without_data", without_data},
                                {"flights", flights},
                                {"flights_ended_by_deadline", deadlines},
                                {"flights_ended_blocked", blocks},
                                {"pose_age_ms", pose_age.Summary()}};
      timer.AddFigures(&figures);
      return realtime_loop::Leave(*e, figures, &state, state_writer, drops);
    }
    const auto now = Clock::now();
    if (const auto stop = watch.Check(now, state_writer, state)) return *stop;
    if (timer.Due(now)) {
      if (pose) {
        const double age = timer.Sim(now - pose_received);
        pose_age.Add(age);
        const core::Vec3 p(pose->p.x(), pose->p.y(), pose->z);
        core::Vec3 u = core::Vec3::Zero();
        if (wp && reached < wp->iteration) {
          const double gap = (p - wp->p).norm(), t = sim_now(now);
          if (gap < best_gap - c.arrive_m) {
            best_gap = gap;
            progress_at = t;
          }
          const bool there = gap <= c.arrive_m;
          const bool late = t - flight_started >= max_flight_s;
          const bool blocked = t - progress_at >= blocked_s;
          if (there || late || blocked) {
            reached = wp->iteration;
            if (!there) {
              ++(late ? deadlines : blocks);
              spdlog::warn("waypoint {}: {} ({:.3f} m short): taken as reached", wp->iteration,
                           late ? fmt::format("not reached within {} s", max_flight_s)
                                : fmt::format("no progress for {} s (the collision barrier holds the robot)", blocked_s),
                           gap);
            }
          } else {
            others.clear();
            for (const dds::PoseData::Other& o : pose->others) others.emplace_back(o.p.x(), o.p.y(), o.z);
            core::FlightParams f = c.flight;
            f.d_r += realtime::CollisionMargin3D(v, age, dt, rt.command_timeout_s);
            u = core::FlightCommand(p, wp->p, others, f);
          }
        }
        state.tick = pose->tick;
        state.p = p.head<2>();
        state.z = p.z();
        state.heading_to = wp ? wp->iteration : -1;
        state.at_iteration = reached;
        const bool final = wp && wp->final && reached >= wp->iteration;
        if (final && state.status != dds::AgentStatus::kDone) spdlog::info("final waypoint reached at step {}", pose->tick);
        state.status = final ? dds::AgentStatus::kDone : dds::AgentStatus::kRunning;
        state_writer.Write(dds::ToMsg(state));
        cmd_writer.Write(dds::ToMsg(dds::CommandData{id, pose->tick, u.head<2>(), u.z()}));
        ++commands;
      } else {
        ++without_data;
      }
    }
    timer.Wait(notifier);
  }
}

}  // namespace vantage::agent
