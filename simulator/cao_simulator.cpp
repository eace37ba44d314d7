#include "simulator/cao_simulator.hpp"
#include "simulator/cao_observation.hpp"
#include "simulator/startup.hpp"
#include "simulator/state_log.hpp"

#include <spdlog/spdlog.h>

#include <map>
#include <optional>
#include <set>

#include "common/cao_inprocess.hpp"
#include "common/core/visibility.hpp"
#include "common/dds/liveness.hpp"
#include "common/process.hpp"
#include "common/repair.hpp"
#include "common/wal.hpp"

namespace vantage::simulator {

using Clock = std::chrono::steady_clock;

int RunCaoSimulator(dds::Participant& participant, dds::Notifier& notifier,
                    dds::Writer<msg::ClockPubSubType>& clock_writer, dds::PerDroneWriter<msg::PosePubSubType>& pose_writer,
                    dds::Reader<msg::VelocityCmdPubSubType>& cmd_reader,
                    dds::Reader<msg::AgentStatePubSubType>& state_reader, const dds::MissionInfo& mission,
                    const std::string& state_dir, bool resume) {
  const config::Scenario& s = mission.scenario;
  const config::CaoSetup& c = s.cao;
  core::HeightMap truth = mission::CaoTerrain(s);
  const core::VisibilityMethod visibility = mission::VisibilityFor(s.cao, truth.grid().size());
  core::CaoConstraints cons = c.constraints;
  cons.x = truth.grid().x();
  cons.y = truth.grid().y();
  const int n = static_cast<int>(c.starts.size());
  const dds::Limits limits = dds::LimitsFor(s);
  dds::DropCounter drops("simulator");
  dds::ApplyNetwork(s.network, "simulator");  // network.latency_ms, jitter_ms
  dds::Writer<msg::ObservationPubSubType> obs_writer(participant, dds::topic::kObservation, dds::qos::Lockstep());
  auto clock = [&](std::int64_t k, dds::RunState st) {
    clock_writer.Write(dds::ToMsg(dds::ClockData{k, k * c.flight.dt_s, st, n}));
  };
  spdlog::info("cao mission '{}': {} drones over a {}x{} terrain", s.name, n, truth.grid().nx(), truth.grid().ny());

  core::Configuration p = c.starts;
  std::int64_t k = 0, next_obs = 0, violations = 0, refused_steps = 0;
  std::set<int> done;  // reached the final waypoint: hovers there for good
  std::set<int> lost;  // its agent is lost (liveliness lapsed): hovers where it is, until it is back
  // member: the lockstep set of tick k, fixed when the tick's poses go out (Pose::member): the
  // drones whose state and command the step waits for. heading: what each member reported
  // heading for at tick k-1 (-1: no report), relayed in pose k so that the agents decide alike
  // whether to fly (see agent/cao_agent.hpp).
  std::vector<bool> member(static_cast<std::size_t>(n) + 1, true);
  std::vector<std::int64_t> heading(static_cast<std::size_t>(n) + 1, -1);
  // The checkpoint: the whole state of every tick (positions, observation count, violations,
  // who is done or lost, the lockstep set and the relayed headings), logged before the tick's
  // poses go out; --resume takes the last one.
  std::optional<wal::Writer> log;
  bool resumed = false;
  // As in the angle-aware simulator: each agent's state writer is known from start-up on (and
  // logged, kAgentRecord, so a resumed simulator expects it), and only its participant may
  // command the drone.
  dds::LivenessTracker alive(participant, n, 2 * participant.liveliness_lease());  // quiet: the lease
  if (!state_dir.empty()) {
    const int opened = OpenStateLog(state_dir, resume, mission, &log, &resumed, [&](wal::Decoder& d) {
      k = d.Get<std::int64_t>();
      next_obs = d.Get<std::int64_t>();
      violations = d.Get<std::int64_t>();
      const auto xyz = d.GetVector<double>();
      if (xyz.size() != 3 * static_cast<std::size_t>(n)) throw std::runtime_error("a tick record has the wrong size");
      for (int i = 0; i < n; ++i) p[i] = core::Vec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
      done.clear();
      lost.clear();
      for (int id : d.GetVector<std::int32_t>()) done.insert(id);
      for (int id : d.GetVector<std::int32_t>()) lost.insert(id);
      const auto m = d.GetVector<std::uint8_t>();
      const auto h = d.GetVector<std::int64_t>();
      if (m.size() != member.size() || h.size() != heading.size())
        throw std::runtime_error("a tick record has the wrong size");
      for (std::size_t i = 0; i < m.size(); ++i) member[i] = m[i] != 0;
      heading = h;
    }, &alive);
    if (opened != process::kExitOk) return opened;
    if (resumed) spdlog::info("resuming at tick {}, {} observations sent", k, next_obs);
  }
  auto saw = [&](int id, const eprosima::fastdds::dds::InstanceHandle_t& publication, bool said_done) {
    dds::SawAgent(log, kAgentRecord, alive, id, publication, said_done);
  };
  auto checkpoint = [&]() {
    if (!log) return;
    std::vector<double> xyz;
    for (const core::Vec3& q : p) xyz.insert(xyz.end(), {q.x(), q.y(), q.z()});
    const std::vector<std::int32_t> d(done.begin(), done.end()), l(lost.begin(), lost.end());
    const std::vector<std::uint8_t> m(member.begin(), member.end());
    log->Append(kTickRecord, wal::Encoder().Put(k).Put(next_obs).Put(violations).PutVector(xyz).PutVector(d).PutVector(l)
                       .PutVector(m).PutVector(heading));
  };
  std::map<std::int64_t, std::map<int, dds::AgentStateData>> states;
  std::map<std::int64_t, std::map<int, core::Vec3>> cmds;
  std::set<int> ready;
  const auto startup_end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(s.startup_timeout_s));
  while (!resumed && static_cast<int>(ready.size()) < n) {
    if (process::StopRequested()) return process::kExitStopped;
    dds::DrainAgentStates(state_reader, limits, drops, alive,
                        [&](const dds::AgentStateData& st, const auto& publication) {
                          saw(st.drone_id, publication, false);
                          if (st.status != dds::AgentStatus::kStarting) ready.insert(st.drone_id);
                        });
    if (Clock::now() > startup_end) {
      spdlog::error("only {} of {} agents reported ready within {} s", ready.size(), n, s.startup_timeout_s);
      return process::kExitTimeout;
    }
    notifier.WaitFor(std::chrono::milliseconds(50));
  }
  auto publish = [&](std::int64_t tick) {
    dds::PoseData d;
    d.tick = tick;
    for (int i = 0; i < n; ++i) {
      d.drone_id = i + 1;
      d.p = p[i].head<2>();
      d.z = p[i].z();
      d.member = member[i + 1];
      d.others.clear();
      for (int j = 0; j < n; ++j)
        if (j != i) d.others.push_back({j + 1, p[j].head<2>(), member[j + 1], p[j].z(), heading[j + 1]});
      pose_writer.Write(i + 1, dds::ToMsg(d));
    }
  };
  if (!resumed) checkpoint();
  publish(k);
  clock(k, dds::RunState::kRunning);
  // Lost-sample repair (common/repair.hpp), as in the angle-aware simulator: a tick without
  // progress says its poses again. And the observations of an iteration are said again while a
  // drone of the lockstep has not yet headed for the waypoint they lead to (the coordinator may
  // have lost one; it takes a repeat of an iteration it has as a no-op).
  lockstep::RepairTimer repair(std::chrono::milliseconds(20), std::chrono::milliseconds(250),
                              participant.liveliness_lease());
  lockstep::RepairTimer obs_repair(std::chrono::milliseconds(20), std::chrono::milliseconds(250),
                                  participant.liveliness_lease());
  std::vector<msg::Observation> sent_obs;  // the last iteration's, as sent
  std::int64_t obs_pending = -1;           // its iteration while a drone has not headed past it
  std::map<int, std::int64_t> headed;      // drone → the newest waypoint iteration it headed for
  auto renew_if_stuck = [&](const lockstep::RepairTimer& r) {  // a forged GAP may have silenced a writer
    if (r.RenewDue() && pose_writer.Renew() && clock_writer.Renew() && obs_writer.Renew()) {
      spdlog::warn("tick {}: {} repairs without progress: renewed the simulator's writers", k, r.count());
    }
  };
  auto last_progress = Clock::now();
  // Hovering while the coordinator thinks is normal; the stall deadline covers it generously.
  const auto stall = std::chrono::duration<double>(s.stall_timeout_s + s.startup_timeout_s);
  std::vector<int> cells;
  // Drones that reached their final waypoint hover there for good; the others may get theirs a
  // tick later, so the mission ends when every drone is done, each at its own tick.
  // A drone whose agent is lost (liveliness lapsed) hovers where it is: it counts as standing on
  // every waypoint, its sensor still reports, and its observation says member = false, so CAO
  // keeps it where it is. A restarted agent (a new publication of the drone's state) takes it
  // back into the lockstep from the next tick.
  AllLostWatch all_lost(s.stall_timeout_s);
  bool in_grace = resumed;  // a restarted simulator learns who is alive afresh (as in the angle-aware one)
  const auto grace_end = Clock::now() + std::chrono::seconds(5);
  while (true) {
    if (process::StopRequested()) return process::kExitStopped;
    dds::DrainAgentStates(state_reader, limits, drops, alive,
                        [&](const dds::AgentStateData& st, const auto& publication) {
                          saw(st.drone_id, publication, st.status == dds::AgentStatus::kDone);
                          if (st.status == dds::AgentStatus::kDone) done.insert(st.drone_id);
                          if (st.tick >= k) states[st.tick][st.drone_id] = st;
                          auto [h, fresh] = headed.try_emplace(st.drone_id, st.heading_to);
                          if (!fresh) h->second = std::max(h->second, st.heading_to);
                        });
    std::vector<int> gone = alive.Apply(state_reader.DrainLiveliness());
    if (in_grace && Clock::now() > grace_end) {
      in_grace = false;
      for (int d : alive.MarkUnseenLost()) gone.push_back(d);
    }
    for (int d : gone) {
      if (done.count(d) || lost.count(d)) continue;
      lost.insert(d);
      spdlog::warn("agent {} lost (liveliness lapsed) at tick {}: its drone hovers where it is", d, k);
    }
    // Back: a restarted agent (a new publication) or a writer whose liveliness returned.
    for (auto it = lost.begin(); it != lost.end();) {
      if (alive.heard_live(*it) && !done.count(*it)) {
        spdlog::info("agent {} is back: its drone rejoins the lockstep at tick {}", *it, k + 1);
        it = lost.erase(it);
      } else {
        ++it;
      }
    }
    const bool settled = static_cast<int>(done.size() + lost.size()) == n;
    if (settled && !done.empty()) break;  // the mission ended: every drone done, or lost on the way
    if (all_lost.Expired(settled, "tick " + std::to_string(k), next_obs)) {
      clock(k, dds::RunState::kAborted);
      return process::kExitFailure;
    }
    if (settled) {  // every agent lost, none done: waiting for one to come back
      notifier.WaitFor(std::chrono::milliseconds(20));
      continue;
    }
    // The drones tick k waits for: in its lockstep set, not done and not lost since.
    auto waited_for = [&](int id) { return member[id] && !done.count(id) && !lost.count(id); };
    int flying = 0;
    for (int i = 1; i <= n; ++i) flying += waited_for(i);
    dds::DrainCommands(cmd_reader, limits, drops, alive, k, [&](const dds::CommandData& d) {
      cmds[d.tick][d.drone_id] = core::Vec3(d.u.x(), d.u.y(), d.uz);  // as in the angle-aware simulator
    });
    auto st = states.find(k);
    int have_states = 0;
    bool arrived = true;
    if (st != states.end()) {
      for (const auto& [id, a] : st->second) {
        if (!waited_for(id)) continue;
        ++have_states;
        arrived = arrived && a.at_iteration >= next_obs;
      }
    }
    // With no drone to wait for, a tick still passes when an agent is coming back (a drone out
    // of the lockstep that is neither done nor lost): it joins at the next tick.
    const bool all_states = have_states == flying;
    if (all_states) {
      if (arrived && done.empty() && flying > 0) {  // every drone stands on waypoint next_obs: the sensors report
        sent_obs.clear();
        for (int i = 0; i < n; ++i) {
          sent_obs.push_back(dds::ToMsg(
              Observe(truth, p[i], i + 1, c.range_m, visibility, next_obs, k, violations, waited_for(i + 1), &cells)));
          obs_writer.Write(sent_obs.back());
        }
        obs_pending = next_obs;
        obs_repair.Progress(Clock::now());
        ++next_obs;
        last_progress = Clock::now();
      }
    }
    auto cm = cmds.find(k);
    int have_cmds = 0;
    if (cm != cmds.end())
      for (const auto& [id, u] : cm->second) have_cmds += waited_for(id);
    if (all_states && have_cmds == flying) {
      core::Configuration after(n);
      for (int i = 0; i < n; ++i) {
        const bool hover = !waited_for(i + 1) || !cm->second.count(i + 1);
        after[i] = hover ? p[i] : core::StepKinematics3(p[i], cm->second[i + 1], c.flight.speed_limit_mps, c.flight.dt_s);
      }
      // The flight stack's last line of defence (core::RefuseUnsafe): our agents' steps never
      // trip it, a rogue's that would break a constraint become hovers.
      if (const int refused = core::RefuseUnsafe(truth, cons, p, &after); refused > 0) {
        refused_steps += refused;
        if (refused_steps == refused || refused_steps % 100 == 0) {
          spdlog::warn("tick {}: refused {} step(s) that would break a constraint ({} so far): those robots hover",
                       k, refused, refused_steps);
        }
      }
      violations += core::CountViolations(truth, cons, p, after);
      p = after;
      for (int i = 1; i <= n; ++i) {
        heading[i] = waited_for(i) ? st->second.at(i).heading_to : -1;
        member[i] = !done.count(i) && !lost.count(i);
      }
      if (st != states.end()) states.erase(states.begin(), std::next(st));
      if (cm != cmds.end()) cmds.erase(cmds.begin(), std::next(cm));
      ++k;
      checkpoint();
      publish(k);
      if (k % 50 == 0) clock(k, dds::RunState::kRunning);
      last_progress = Clock::now();
      repair.Progress(last_progress);
      continue;
    }
    if (repair.Due(Clock::now())) {  // a pose, state or command of this tick may be lost: say it again
      renew_if_stuck(repair);
      if (repair.count() % 20 == 1) {
        spdlog::info("tick {}: no complete set of states and commands yet: re-sent the poses ({} repairs so far)", k,
                     repair.count());
      }
      publish(k);
      clock(k, dds::RunState::kRunning);
    }
    if (obs_pending >= 0) {
      bool all_headed = true;
      for (int i = 1; i <= n && all_headed; ++i) {
        const auto h = headed.find(i);
        all_headed = !waited_for(i) || (h != headed.end() && h->second > obs_pending);
      }
      if (all_headed) {
        obs_pending = -1;
      } else if (obs_repair.Due(Clock::now())) {
        renew_if_stuck(obs_repair);
        if (obs_repair.count() % 20 == 1) {
          spdlog::info("iteration {}: a drone has not headed for the next waypoint yet: re-sent the observations ({} "
                       "repairs so far)",
                       obs_pending, obs_repair.count());
        }
        for (const msg::Observation& o : sent_obs) obs_writer.Write(o);
      }
    }
    if (Clock::now() - last_progress > stall) {
      std::string missing;
      for (int i = 1; i <= n; ++i) {
        if (!waited_for(i)) continue;
        const bool has_state = st != states.end() && st->second.count(i);
        const bool has_cmd = cm != cmds.end() && cm->second.count(i);
        if (!has_state || !has_cmd) missing += " " + std::to_string(i) + (has_state ? "(command)" : "(state)");
      }
      spdlog::error("tick {}: no progress for {} s, waiting for drone(s){}: stopping", k,
                    s.stall_timeout_s + s.startup_timeout_s, missing);
      clock(k, dds::RunState::kAborted);
      return process::kExitTimeout;
    }
    notifier.WaitFor(std::chrono::milliseconds(20));
  }
  clock(k, dds::RunState::kDone);
  obs_writer.WaitForAcks(std::chrono::milliseconds(3000));
  pose_writer.WaitForAcks(std::chrono::milliseconds(3000));
  spdlog::info("cao mission complete at tick {}: {} observations, {} constraint violations", k, next_obs, violations);
  dds::LogFinalCounts(drops, repair.count() + obs_repair.count());
  return process::kExitOk;
}

}  // namespace vantage::simulator
