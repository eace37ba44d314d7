#include "simulator/simulator_node.hpp"

#include "simulator/cao_simulator.hpp"
#include "simulator/startup.hpp"
#include "simulator/state_log.hpp"
#include "simulator/realtime_simulator.hpp"
#include "simulator/realtime_cao_simulator.hpp"

#include <spdlog/spdlog.h>

#include <map>
#include <optional>
#include <set>

#include "common/core/angle_aware.hpp"
#include "common/core/safety_filter.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/impairment.hpp"
#include "common/repair.hpp"
#include "common/dds/mission_link.hpp"
#include "common/process.hpp"
#include "common/wal.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::simulator {

using Clock = std::chrono::steady_clock;

SimulatorNode::SimulatorNode(const SimulatorOptions& options) : options_(options) {}

int SimulatorNode::Run() {
  dds::Participant participant(options_.domain_id, "vantage-simulator", options_.transport);
  dds::Notifier notifier;
  dds::Writer<msg::ClockPubSubType> clock_writer(participant, dds::topic::kClock, dds::qos::Clock());
  dds::Reader<msg::VelocityCmdPubSubType> cmd_reader(participant, dds::topic::kVelocityCmd,
                                                      dds::qos::Lockstep(), &notifier, dds::kAllDrones);
  dds::Reader<msg::AgentStatePubSubType> state_reader(participant, dds::topic::kAgentState,
                                                       dds::qos::AgentState(), &notifier, dds::kAllDrones);
  const auto mission = dds::WaitForMission(participant, options_.mission_timeout, "simulator", options_.domain_id);
  if (!mission) return process::StopRequested() ? process::kExitStopped : process::kExitTimeout;
  const config::Scenario& s = mission->scenario;
  // Drone i's pose goes out in partition drone_i: it reaches agent i (and the coordinator) only.
  dds::PerDroneWriter<msg::PosePubSubType> pose_writer(
      participant, dds::topic::kPose, dds::qos::Lockstep(),
      s.mission == "cao" ? static_cast<int>(s.cao.starts.size()) : s.drone_count());
  if (s.mission == "cao") {
    if (options_.resume && options_.state_dir.empty()) {
      spdlog::error("--resume needs --state-dir (where the simulator's log is)");
      return process::kExitBadInput;
    }
    if (s.time_mode == config::TimeMode::kRealTime) {
      return RunRealTimeCaoSimulator(participant, notifier, clock_writer, pose_writer, cmd_reader, state_reader,
                                     *mission, options_.state_dir, options_.resume);
    }
    return RunCaoSimulator(participant, notifier, clock_writer, pose_writer, cmd_reader, state_reader, *mission,
                           options_.state_dir, options_.resume);
  }
  if (s.time_mode == config::TimeMode::kRealTime) {
    return RunRealTimeSimulator(participant, notifier, clock_writer, pose_writer, cmd_reader, state_reader, *mission,
                                options_.state_dir, options_.resume);
  }
  const int n = s.drone_count();
  const std::int64_t K = s.ticks();
  const double dt = s.dt_s();
  const double v = s.angle_aware.controller.speed_limit_mps;
  const double z = s.angle_aware.altitude_m;
  const dds::Limits limits = dds::LimitsFor(s);
  dds::DropCounter drops("simulator");
  dds::ApplyNetwork(s.network, "simulator");
  spdlog::info("mission '{}' ({}): {} drones, {} ticks of {} s", s.name, mission->mission_id, n, K, dt);

  auto publish_clock = [&](std::int64_t k, dds::RunState state) {
    clock_writer.Write(dds::ToMsg(dds::ClockData{k, static_cast<double>(k) * dt, state, n}));
  };
  // The checkpoint: a write-ahead log with the whole state (p_k, the tracker's velocities and
  // the lockstep set) of every tick, written before the tick's poses go out. --resume takes the
  // last whole record.
  std::vector<core::Vec2> p = s.angle_aware.starts;
  std::vector<core::Vec2> vel(static_cast<std::size_t>(n), core::Vec2::Zero());  // velocity_tracker's state
  std::vector<bool> member(static_cast<std::size_t>(n) + 1, true);
  std::int64_t k = 0;
  // The tick before the last one logged: a restarted coordinator may still fold it, so its
  // poses are sent again on resume (the coordinator runs one tick behind the simulator).
  std::vector<core::Vec2> prev_p;
  std::vector<bool> prev_member;
  std::int64_t prev_k = -1;
  std::optional<wal::Writer> log;
  bool resumed = false;
  // An agent's state writer is known from its first sample on: only its participant may command
  // the drone (a command of another is dropped), from tick 0 on. The log keeps it (kAgentRecord),
  // so a resumed simulator expects the same writers.
  dds::LivenessTracker alive(participant, n, 2 * participant.liveliness_lease());  // quiet: the lease
  if (!options_.state_dir.empty() || options_.resume) {
    if (options_.state_dir.empty()) {
      spdlog::error("--resume needs --state-dir (where the simulator's log is)");
      return process::kExitBadInput;
    }
    const int opened = OpenStateLog(options_.state_dir, options_.resume, *mission, &log, &resumed,
                                    [&](wal::Decoder& d) {  // k, n, per drone x, y, member (vx, vy)
                                      if (resumed) {
                                        prev_p = p;
                                        prev_member = member;
                                        prev_k = k;
                                      }
                                      k = d.Get<std::int64_t>();
                                      if (d.Get<std::int32_t>() != n)
                                        throw std::runtime_error("a tick record has the wrong number of drones");
                                      for (int i = 0; i < n; ++i) {
                                        p[i].x() = d.Get<double>();
                                        p[i].y() = d.Get<double>();
                                        member[i + 1] = d.Get<std::uint8_t>() != 0;
                                        if (s.tracker) {
                                          vel[i].x() = d.Get<double>();
                                          vel[i].y() = d.Get<double>();
                                        }
                                      }
                                    },
                                    &alive);
    if (opened != process::kExitOk) return opened;
    if (resumed) spdlog::info("resuming at tick {}", k);
  }
  // Takes a state of drone `id` from `publication`; a writer not seen before goes into the log.
  auto saw = [&](int id, const eprosima::fastdds::dds::InstanceHandle_t& publication, bool done) {
    return dds::SawAgent(log, kAgentRecord, alive, id, publication, done);
  };
  auto checkpoint = [&](std::int64_t tick) {
    if (!log) return;
    wal::Encoder e;
    e.Put(tick).Put(static_cast<std::int32_t>(n));
    for (int i = 0; i < n; ++i) {
      e.Put(p[i].x()).Put(p[i].y()).Put(static_cast<std::uint8_t>(member[i + 1]));
      if (s.tracker) e.Put(vel[i].x()).Put(vel[i].y());
    }
    log->Append(kTickRecord, e);
  };

  publish_clock(k, dds::RunState::kWaiting);

  // Start-up barrier: every agent has the mission and announced itself.
  if (!resumed) {
    const int up = WaitForAgents(state_reader, notifier, limits, drops, alive, n, s.startup_timeout_s,
                                 [&](const dds::AgentStateData& st, const auto& publication) {
                                   saw(st.drone_id, publication, false);
                                 });
    if (up == process::kExitTimeout) publish_clock(0, dds::RunState::kAborted);
    if (up != process::kExitOk) return up;
  }

  // member: the lockstep set of the current tick, the drones whose command the step waits for.
  // It is fixed when the tick's poses go out (Pose::member) and every other process follows it,
  // so a restarted agent joins everywhere at the same tick.
  // The poses of the last two ticks, as sent: a repair says both again (the coordinator may
  // still fold the older tick while the agents wait for the newer one's commands).
  lockstep::LastRounds<msg::Pose> sent;
  auto publish_poses_of = [&](std::int64_t tick, const std::vector<core::Vec2>& at, const std::vector<bool>& in) {
    dds::PoseData d;
    d.tick = tick;
    d.z = z;
    sent.Clear(tick);
    for (int i = 0; i < n; ++i) {
      d.drone_id = i + 1;
      d.p = at[i];
      d.member = in[i + 1];
      d.others.clear();
      for (int j = 0; j < n; ++j)
        if (j != i) d.others.push_back({j + 1, at[j], in[j + 1], z});
      const msg::Pose pose = dds::ToMsg(d);
      sent.Add(tick, i + 1, pose);
      if (!pose_writer.Write(i + 1, pose)) {
        spdlog::warn("pose of drone {} for tick {} was refused by Fast DDS", i + 1, tick);
      }
    }
  };
  auto publish_poses = [&](std::int64_t tick) { publish_poses_of(tick, p, member); };
  auto resend_poses = [&]() { sent.Resend([&](int drone, const msg::Pose& m) { pose_writer.Write(drone, m); }); };
  if (!resumed) {
    spdlog::info("all {} agents ready: starting", n);
    checkpoint(0);
  }
  if (resumed && prev_k == k - 1) publish_poses_of(prev_k, prev_p, prev_member);
  publish_poses(k);
  publish_clock(k, dds::RunState::kRunning);
  // A restarted simulator learns who is alive afresh: an agent not heard within the grace
  // (discovery plus the participant lease) is taken as lost.
  bool in_grace = resumed;
  const auto grace_end = Clock::now() + std::chrono::seconds(5);

  std::map<std::int64_t, std::map<int, core::Vec2>> commands;  // tick → drone → u
  const bool completion = s.angle_aware.completion.enabled;
  const core::Geofence fence{s.angle_aware.controller.field_x, s.angle_aware.controller.field_y,
                       s.angle_aware.controller.d_ca_m};
  std::int64_t refused_commands = 0;
  std::set<int> done;
  // An agent whose liveliness lapses (killed) is dropped from the lockstep: its drone hovers
  // (`alive`, above).
  auto last_progress = Clock::now();
  lockstep::RepairTimer repair(std::chrono::milliseconds(20), std::chrono::milliseconds(250),
                              participant.liveliness_lease());  // heard within the quiet (repair.hpp)
  auto renew_if_stuck = [&] {  // after Due(): a forged GAP may have silenced a writer (repair.hpp)
    if (repair.RenewDue() && pose_writer.Renew() && clock_writer.Renew()) {
      spdlog::warn("tick {}: {} repairs without progress: renewed the simulator's writers", k, repair.count());
    }
  };
  const auto stall = std::chrono::duration<double>(s.stall_timeout_s);
  while (k < K) {
    if (process::StopRequested()) {
      publish_clock(k, dds::RunState::kAborted);
      return process::kExitStopped;
    }
    dds::DrainCommands(cmd_reader, limits, drops, alive, k,
                       [&](const dds::CommandData& c) { commands[c.tick][c.drone_id] = c.u; });
    // Completion mode: the agents end the mission at tick k by reporting done instead of a command.
    dds::DrainAgentStates(state_reader, limits, drops, alive,
                        [&](const dds::AgentStateData& st, const auto& publication) {
                          if (saw(st.drone_id, publication, st.status == dds::AgentStatus::kDone)) {
                            spdlog::info("agent {} is back: its drone rejoins the lockstep at tick {}", st.drone_id,
                                         k + 1);
                          }
                          // Only completion mode ends a mission by the agents' word.
                          if (completion && st.status == dds::AgentStatus::kDone && st.tick == k) {
                            done.insert(st.drone_id);
                          }
                        });
    for (int d : alive.Apply(state_reader.DrainLiveliness())) {
      spdlog::warn("agent {} lost (liveliness lapsed) at tick {}: its drone hovers from here on", d, k);
    }
    if (in_grace && Clock::now() > grace_end) {
      in_grace = false;
      for (int d : alive.MarkUnseenLost())
        spdlog::warn("agent {} not heard since the restart: lost, its drone hovers from tick {} on", d, k);
    }
    auto waited_for = [&](int i) { return member[i] && alive.live(i); };
    // Completion mode ends when every drone the step waits for has reported done.
    bool all_done = !done.empty();
    for (int i = 1; i <= n && all_done; ++i) all_done = !waited_for(i) || done.count(i);
    if (all_done) break;
    auto it = commands.find(k);
    bool complete = true;
    for (int i = 1; i <= n && complete; ++i) {
      complete = !waited_for(i) || (it != commands.end() && it->second.count(i));
    }
    if (complete && it == commands.end()) it = commands.emplace(k, std::map<int, core::Vec2>{}).first;
    if (complete) {
      std::vector<core::Vec2> u(n, core::Vec2::Zero());  // a lost agent's drone hovers
      for (const auto& [drone, cmd] : it->second)
        if (drone >= 1 && drone <= n) u[drone - 1] = cmd;
      refused_commands += core::StepTeam(&p, &vel, u, v, dt, s.tracker, fence);
      commands.erase(commands.begin(), std::next(it));
      // A drone out of the lockstep comes back only on evidence (a restarted agent seen), not
      // because a restarted simulator has not heard of it yet.
      for (int i = 1; i <= n; ++i) member[i] = alive.live(i) && (member[i] || alive.heard_live(i));
      ++k;
      checkpoint(k);
      publish_poses(k);
      publish_clock(k, k == K ? dds::RunState::kDone : dds::RunState::kRunning);
      last_progress = Clock::now();
      repair.Progress(last_progress);
      continue;
    }
    if (repair.Due(Clock::now())) {  // a pose or a command of this tick may be lost: say it again
      renew_if_stuck();
      if (repair.count() % 20 == 1) {
        spdlog::info("tick {}: no complete set of commands yet: re-sent the poses ({} repairs so far)", k,
                     repair.count());
      }
      resend_poses();
      publish_clock(k, dds::RunState::kRunning);
    }
    if (Clock::now() - last_progress > stall) {
      std::string missing;
      for (int i = 1; i <= n; ++i)
        if (waited_for(i) && (it == commands.end() || !it->second.count(i))) missing.append(" ").append(std::to_string(i));
      spdlog::error("no command from drone(s){} for tick {} within {} s: stopping", missing, k,
                    s.stall_timeout_s);
      publish_clock(k, dds::RunState::kAborted);
      return process::kExitTimeout;
    }
    notifier.WaitFor(std::chrono::milliseconds(20));
  }
  if (k < K) publish_clock(k, dds::RunState::kDone);
  // The final pose may be lost like any other: until every drone of the lockstep has answered
  // it with its state for tick k (or is lost), it is said again (bounded by the stall time-out).
  if (k == K) {
    std::set<int> answered;
    repair.Progress(Clock::now());
    const auto end_by = Clock::now() + std::chrono::duration_cast<Clock::duration>(stall);
    while (Clock::now() < end_by && !process::StopRequested()) {
      dds::DrainAgentStates(state_reader, limits, drops, alive,
                          [&](const dds::AgentStateData& st, const auto& publication) {
                            saw(st.drone_id, publication, st.status == dds::AgentStatus::kDone);
                            if (st.tick == k) answered.insert(st.drone_id);
                          });
      alive.Apply(state_reader.DrainLiveliness());
      bool all = true;
      for (int i = 1; i <= n && all; ++i) all = !(member[i] && alive.live(i)) || answered.count(i);
      if (all) break;
      if (repair.Due(Clock::now())) {
        renew_if_stuck();
        resend_poses();
      }
      notifier.WaitFor(std::chrono::milliseconds(20));
    }
  }
  // The coordinator, too, may have lost the final pose (it folds the last tick from it, then
  // sends the final patch that lets the agents leave): repeat it until drone 1's pose has no
  // reader left (agent 1 and the coordinator have gone), bounded by the lease and a second.
  if (k == K) {
    const auto end_by = Clock::now() + 2 * participant.liveliness_lease() + std::chrono::seconds(1);
    repair.Progress(Clock::now());
    while (pose_writer.matched(1) > 0 && Clock::now() < end_by && !process::StopRequested()) {
      if (repair.Due(Clock::now())) {
        renew_if_stuck();
        resend_poses();
      }
      notifier.WaitFor(std::chrono::milliseconds(20));
    }
  }
  // Let every agent receive the final pose before the writer goes away.
  pose_writer.WaitForAcks(std::chrono::milliseconds(3000));
  clock_writer.WaitForAcks(std::chrono::milliseconds(1000));
  spdlog::info("mission complete at tick {} (t = {} s); {} commands refused as unsafe", k, k * dt, refused_commands);
  dds::LogFinalCounts(drops, repair.count());
  return process::kExitOk;
}

}  // namespace vantage::simulator
