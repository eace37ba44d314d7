#include "simulator/cao_simulator.hpp"

#include <spdlog/spdlog.h>

#include <map>
#include <optional>
#include <set>

#include "common/cao_inprocess.hpp"
#include "common/core/visibility.hpp"
#include "common/dds/liveness.hpp"
#include "common/lockstep_driver.hpp"
#include "common/process.hpp"
#include "common/repair.hpp"
#include "common/wal.hpp"
#include "simulator/cao_observation.hpp"
#include "simulator/startup.hpp"
#include "simulator/state_log.hpp"

namespace vantage::simulator {

using Clock = std::chrono::steady_clock;

namespace {

// The cao mission's simulator in lockstep: a role of lockstep::Drive. Its tick (Step): every
// flying drone's state and command of tick k are here → the flight stack steps them (refusing
// what would break a constraint) and the poses of k + 1 go out; and once every drone of the
// lockstep stands on the waypoint of iteration next_obs, the sensors report (Observe). Its
// parts: the mailbox of states and commands by tick, the state log (state_log.hpp), the
// observations as sent (said again until every drone has headed past them), and the watch over
// a team whose agents are all lost.
class CaoLockstepSimulator {
 public:
  explicit CaoLockstepSimulator(const SimulatorLinks& io)
      : io_(io),
        scenario_(io.mission.scenario),
        cao_(scenario_.cao),
        truth_(mission::CaoTerrain(scenario_)),
        visibility_(mission::VisibilityFor(cao_, truth_.grid().size())),
        cons_(mission::CaoConstraintsFor(cao_, truth_.grid())),
        drones_(static_cast<int>(cao_.starts.size())),
        limits_(dds::LimitsFor(scenario_)),
        drops_("simulator"),
        obs_writer_(io.participant, dds::topic::kObservation, dds::qos::Lockstep()),
        p_(cao_.starts),
        member_(static_cast<std::size_t>(drones_) + 1, true),
        heading_(static_cast<std::size_t>(drones_) + 1, -1),
        // As in the angle-aware simulator: each agent's state writer is known from start-up on
        // (and logged, kAgentRecord, so a resumed simulator expects it), and only its
        // participant may command the drone.
        alive_(io.participant, drones_, 2 * io.participant.liveliness_lease()),  // quiet: the lease
        all_lost_(scenario_.stall_timeout_s),
        repair_(std::chrono::milliseconds(20), std::chrono::milliseconds(250),
                io.participant.liveliness_lease()),
        obs_repair_(std::chrono::milliseconds(20), std::chrono::milliseconds(250),
                    io.participant.liveliness_lease()) {
    dds::ApplyNetwork(scenario_.network, "simulator");  // network.latency_ms, jitter_ms
    spdlog::info("cao mission '{}': {} drones over a {}x{} terrain", scenario_.name, drones_,
                 truth_.grid().nx(), truth_.grid().ny());
  }

  int Run() {
    if (const auto code = Start()) return *code;
    return lockstep::Drive(*this, io_.notifier, repair_);
  }

  // --- lockstep::Drive's role ---

  std::optional<int> Drain() {
    dds::DrainAgentStates(io_.state_reader, limits_, drops_, alive_,
                          [&](const dds::AgentStateData& st, const auto& publication) {
                            Saw(st.drone_id, publication, st.status == dds::AgentStatus::kDone);
                            if (st.status == dds::AgentStatus::kDone) done_.insert(st.drone_id);
                            if (st.tick >= tick_) states_[st.tick][st.drone_id] = st;
                            auto [h, fresh] = headed_.try_emplace(st.drone_id, st.heading_to);
                            if (!fresh) h->second = std::max(h->second, st.heading_to);
                          });
    std::vector<int> gone = alive_.Apply(io_.state_reader.DrainLiveliness());
    if (in_grace_ && Clock::now() > grace_end_) {
      in_grace_ = false;
      for (int d : alive_.MarkUnseenLost()) gone.push_back(d);
    }
    // A drone whose agent is lost (liveliness lapsed) hovers where it is: it counts as standing
    // on every waypoint, its sensor still reports, and its observation says member = false, so
    // CAO keeps it where it is. A restarted agent (a new publication of the drone's state) takes
    // it back into the lockstep from the next tick.
    for (int d : gone) {
      if (done_.count(d) || lost_.count(d)) continue;
      lost_.insert(d);
      spdlog::warn("agent {} lost (liveliness lapsed) at tick {}: its drone hovers where it is", d,
                   tick_);
    }
    // Back: a restarted agent (a new publication) or a writer whose liveliness returned.
    for (auto it = lost_.begin(); it != lost_.end();) {
      if (alive_.heard_live(*it) && !done_.count(*it)) {
        spdlog::info("agent {} is back: its drone rejoins the lockstep at tick {}", *it, tick_ + 1);
        it = lost_.erase(it);
      } else {
        ++it;
      }
    }
    // Drones that reached their final waypoint hover there for good; the others may get theirs
    // a tick later, so the mission ends when every drone is done, each at its own tick.
    settled_ = static_cast<int>(done_.size() + lost_.size()) == drones_;
    if (!(settled_ && !done_.empty()) &&
        all_lost_.Expired(settled_, "tick " + std::to_string(tick_), next_obs_)) {
      PublishClock(tick_, dds::RunState::kAborted);
      return process::kExitFailure;
    }
    dds::DrainCommands(io_.cmd_reader, limits_, drops_, alive_, tick_,
                       [&](const dds::CommandData& d) {
                         cmds_[d.tick][d.drone_id] =
                             core::Vec3(d.u.x(), d.u.y(), d.uz);  // as in the angle-aware simulator
                       });
    return std::nullopt;
  }

  lockstep::Turn TryTick() {
    if (settled_) {  // the mission ended (every drone done, or lost on the way), or every agent is
                     // lost
      return done_.empty() ? lockstep::Turn::kWaiting : lockstep::Turn::kEnded;
    }
    int flying = 0;
    for (int i = 1; i <= drones_; ++i) flying += WaitedFor(i);
    const auto st = states_.find(tick_);
    int have_states = 0;
    bool arrived = true;
    if (st != states_.end()) {
      for (const auto& [id, a] : st->second) {
        if (!WaitedFor(id)) continue;
        ++have_states;
        arrived = arrived && a.at_iteration >= next_obs_;
      }
    }
    // With no drone to wait for, a tick still passes when an agent is coming back (a drone out
    // of the lockstep that is neither done nor lost): it joins at the next tick.
    const bool all_states = have_states == flying;
    bool observed = false;
    if (all_states && arrived && done_.empty() &&
        flying > 0) {  // every drone stands on waypoint next_obs
      Observations();
      observed = true;
    }
    const auto cm = cmds_.find(tick_);
    int have_cmds = 0;
    if (cm != cmds_.end())
      for (const auto& [id, u] : cm->second) have_cmds += WaitedFor(id);
    if (!(all_states && have_cmds == flying))
      return observed ? lockstep::Turn::kTicked : lockstep::Turn::kWaiting;
    Step(st, cm);
    return lockstep::Turn::kTicked;
  }

  // While every agent is lost there is nobody to say anything to.
  bool Lagging() const { return !settled_; }

  // A pose, state or command of this tick may be lost: say it again.
  void Repair(const lockstep::RepairTimer& repair) {
    RenewIfStuck(repair);
    if (repair.count() % 20 == 1) {
      spdlog::info(
          "tick {}: no complete set of states and commands yet: re-sent the poses ({} repairs so "
          "far)",
          tick_, repair.count());
    }
    PublishPoses(tick_);
    PublishClock(tick_, dds::RunState::kRunning);
  }

  // The observations of an iteration are said again while a drone of the lockstep has not yet
  // headed for the waypoint they lead to (the coordinator may have lost one; it takes a repeat
  // of an iteration it has as a no-op).
  std::optional<int> Idle(std::chrono::duration<double>) {
    if (settled_ || obs_pending_ < 0) return std::nullopt;
    bool all_headed = true;
    for (int i = 1; i <= drones_ && all_headed; ++i) {
      const auto h = headed_.find(i);
      all_headed = !WaitedFor(i) || (h != headed_.end() && h->second > obs_pending_);
    }
    if (all_headed) {
      obs_pending_ = -1;
    } else if (obs_repair_.Due(Clock::now())) {
      RenewIfStuck(obs_repair_);
      if (obs_repair_.count() % 20 == 1) {
        spdlog::info(
            "iteration {}: a drone has not headed for the next waypoint yet: re-sent the "
            "observations ({} "
            "repairs so far)",
            obs_pending_, obs_repair_.count());
      }
      for (const msg::Observation& o : sent_obs_) obs_writer_.Write(o);
    }
    return std::nullopt;
  }

  // Hovering while the coordinator thinks is normal; the stall limit covers it generously. While
  // every agent is lost, the watch over the team decides (AllLostWatch).
  std::chrono::duration<double> StallLimit() const {
    if (settled_) return std::chrono::duration<double>::max();
    return std::chrono::duration<double>(scenario_.stall_timeout_s + scenario_.startup_timeout_s);
  }

  int Stalled(std::chrono::duration<double>) {
    std::string missing;
    const auto st = states_.find(tick_);
    const auto cm = cmds_.find(tick_);
    for (int i = 1; i <= drones_; ++i) {
      if (!WaitedFor(i)) continue;
      const bool has_state = st != states_.end() && st->second.count(i);
      const bool has_cmd = cm != cmds_.end() && cm->second.count(i);
      if (!has_state || !has_cmd)
        missing += " " + std::to_string(i) + (has_state ? "(command)" : "(state)");
    }
    spdlog::error("tick {}: no progress for {} s, waiting for drone(s){}: stopping", tick_,
                  scenario_.stall_timeout_s + scenario_.startup_timeout_s, missing);
    PublishClock(tick_, dds::RunState::kAborted);
    return process::kExitTimeout;
  }

  int Stopped() { return process::kExitStopped; }

  int Ended() {
    PublishClock(tick_, dds::RunState::kDone);
    obs_writer_.WaitForAcks(std::chrono::milliseconds(3000));
    io_.pose_writer.WaitForAcks(std::chrono::milliseconds(3000));
    spdlog::info("cao mission complete at tick {}: {} observations, {} constraint violations",
                 tick_, next_obs_, violations_);
    dds::LogFinalCounts(drops_, repair_.count() + obs_repair_.count());
    return process::kExitOk;
  }

 private:
  // --- the tick ---

  // The drones tick k waits for: in its lockstep set, not done and not lost since.
  bool WaitedFor(int id) const { return member_[id] && !done_.count(id) && !lost_.count(id); }

  // Every robot's sensor reports what it sees from where it stands (observation next_obs).
  void Observations() {
    sent_obs_.clear();
    for (int i = 0; i < drones_; ++i) {
      sent_obs_.push_back(
          dds::ToMsg(Observe(truth_, p_[i], i + 1, cao_.range_m, visibility_, next_obs_, tick_,
                             violations_, WaitedFor(i + 1), &cells_)));
      obs_writer_.Write(sent_obs_.back());
    }
    obs_pending_ = next_obs_;
    obs_repair_.Progress(Clock::now());
    ++next_obs_;
  }

  using StateMap = std::map<std::int64_t, std::map<int, dds::AgentStateData>>;
  using CommandMap = std::map<std::int64_t, std::map<int, core::Vec3>>;

  // Tick k: every flying drone steps by its command (a drone not waited for hovers), checked
  // against the truth; the headings relayed in pose k + 1 and the lockstep set of k + 1.
  void Step(StateMap::iterator st, CommandMap::iterator cm) {
    core::Configuration after(drones_);
    for (int i = 0; i < drones_; ++i) {
      const bool hover = !WaitedFor(i + 1) || !cm->second.count(i + 1);
      after[i] = hover ? p_[i]
                       : core::StepKinematics3(p_[i], cm->second[i + 1],
                                               cao_.flight.speed_limit_mps, cao_.flight.dt_s);
    }
    // The flight stack's last line of defence (core::RefuseUnsafe): our agents' steps never
    // trip it, a rogue's that would break a constraint become hovers.
    if (const int refused = core::RefuseUnsafe(truth_, cons_, p_, &after); refused > 0) {
      refused_steps_ += refused;
      if (refused_steps_ == refused || refused_steps_ % 100 == 0) {
        spdlog::warn(
            "tick {}: refused {} step(s) that would break a constraint ({} so far): those robots "
            "hover",
            tick_, refused, refused_steps_);
      }
    }
    violations_ += core::CountViolations(truth_, cons_, p_, after);
    p_ = after;
    for (int i = 1; i <= drones_; ++i) {
      heading_[i] = WaitedFor(i) ? st->second.at(i).heading_to : -1;
      member_[i] = !done_.count(i) && !lost_.count(i);
    }
    if (st != states_.end()) states_.erase(states_.begin(), std::next(st));
    if (cm != cmds_.end()) cmds_.erase(cmds_.begin(), std::next(cm));
    ++tick_;
    Checkpoint();
    PublishPoses(tick_);
    if (tick_ % 50 == 0) PublishClock(tick_, dds::RunState::kRunning);
  }

  // --- the outbox ---

  void PublishClock(std::int64_t k, dds::RunState st) {
    io_.clock_writer.Write(dds::ToMsg(dds::ClockData{k, k * cao_.flight.dt_s, st, drones_}));
  }
  // member: the lockstep set of tick k, fixed when the tick's poses go out (Pose::member): the
  // drones whose state and command the step waits for. heading: what each member reported
  // heading for at tick k-1 (-1: no report), relayed in pose k so that the agents decide alike
  // whether to fly (see agent/cao_agent.hpp).
  void PublishPoses(std::int64_t tick) {
    dds::PoseData d;
    d.tick = tick;
    for (int i = 0; i < drones_; ++i) {
      d.drone_id = i + 1;
      d.p = p_[i].head<2>();
      d.z = p_[i].z();
      d.member = member_[i + 1];
      d.others.clear();
      for (int j = 0; j < drones_; ++j)
        if (j != i)
          d.others.push_back({j + 1, p_[j].head<2>(), member_[j + 1], p_[j].z(), heading_[j + 1]});
      io_.pose_writer.Write(i + 1, dds::ToMsg(d));
    }
  }
  // A forged GAP may have silenced a writer (repair.hpp).
  void RenewIfStuck(const lockstep::RepairTimer& r) {
    if (r.RenewDue() && io_.pose_writer.Renew() && io_.clock_writer.Renew() &&
        obs_writer_.Renew()) {
      spdlog::warn("tick {}: {} repairs without progress: renewed the simulator's writers", tick_,
                   r.count());
    }
  }

  // --- the state log and the start ---

  void Saw(int id, const eprosima::fastdds::dds::InstanceHandle_t& publication, bool said_done) {
    dds::SawAgent(log_, kAgentRecord, alive_, id, publication, said_done);
  }
  // The checkpoint: the whole state of every tick (positions, observation count, violations,
  // who is done or lost, the lockstep set and the relayed headings), logged before the tick's
  // poses go out; --resume takes the last one.
  void Checkpoint() {
    if (!log_) return;
    const std::vector<std::int32_t> d(done_.begin(), done_.end()), l(lost_.begin(), lost_.end());
    const std::vector<std::uint8_t> m(member_.begin(), member_.end());
    log_->Append(kTickRecord, wal::Encoder()
                                  .Put(tick_)
                                  .Put(next_obs_)
                                  .Put(violations_)
                                  .PutVector(Flatten(p_))
                                  .PutVector(d)
                                  .PutVector(l)
                                  .PutVector(m)
                                  .PutVector(heading_));
  }

  // Opens (or resumes) the state log, waits for every agent (a fresh start), publishes the
  // first poses. Returns an exit code when the run cannot start.
  std::optional<int> Start() {
    bool resumed = false;
    if (!io_.state_dir.empty()) {
      const int opened = OpenStateLog(
          io_.state_dir, io_.resume, io_.mission, &log_, &resumed,
          [&](wal::Decoder& d) {
            tick_ = d.Get<std::int64_t>();
            next_obs_ = d.Get<std::int64_t>();
            violations_ = d.Get<std::int64_t>();
            p_ = Unflatten(d.GetVector<double>(), drones_);
            done_.clear();
            lost_.clear();
            for (int id : d.GetVector<std::int32_t>()) done_.insert(id);
            for (int id : d.GetVector<std::int32_t>()) lost_.insert(id);
            const auto m = d.GetVector<std::uint8_t>();
            const auto h = d.GetVector<std::int64_t>();
            if (m.size() != member_.size() || h.size() != heading_.size())
              throw std::runtime_error("a tick record has the wrong size");
            for (std::size_t i = 0; i < m.size(); ++i) member_[i] = m[i] != 0;
            heading_ = h;
          },
          &alive_);
      if (opened != process::kExitOk) return opened;
      if (resumed) spdlog::info("resuming at tick {}, {} observations sent", tick_, next_obs_);
    }
    if (!resumed) {  // start-up barrier (startup.hpp): the agents left behind are lost from tick 0
      const StartUp up = StartTeam(
          io_.state_reader, io_.notifier, limits_, drops_, alive_, drones_, scenario_,
          [&](const dds::AgentStateData& st, const auto& publication) {
            Saw(st.drone_id, publication, false);
          },
          [] {});  // the cao clock has no start to abort
      if (up.code != process::kExitOk) return up.code;
      for (int d : up.missing) lost_.insert(d);
    }
    if (!resumed) Checkpoint();
    PublishPoses(tick_);
    PublishClock(tick_, dds::RunState::kRunning);
    in_grace_ =
        resumed;  // a restarted simulator learns who is alive afresh (as in the angle-aware one)
    grace_end_ = Clock::now() + std::chrono::seconds(5);
    return std::nullopt;
  }

  const SimulatorLinks io_;
  const config::Scenario& scenario_;
  const config::CaoSetup& cao_;
  const core::HeightMap truth_;
  const core::VisibilityMethod visibility_;
  const core::CaoConstraints cons_;
  const int drones_;
  const dds::Limits limits_;
  dds::DropCounter drops_;
  dds::Writer<msg::ObservationPubSubType> obs_writer_;
  // The state: positions, tick, observations sent, violations, who is done or lost, the
  // lockstep set and the relayed headings.
  core::Configuration p_;
  std::int64_t tick_ = 0, next_obs_ = 0, violations_ = 0, refused_steps_ = 0;
  std::set<int> done_;  // reached the final waypoint: hovers there for good
  std::set<int>
      lost_;  // its agent is lost (liveliness lapsed): hovers where it is, until it is back
  std::vector<bool> member_;
  std::vector<std::int64_t> heading_;
  bool settled_ = false;  // every drone done or lost
  std::optional<wal::Writer> log_;
  dds::LivenessTracker alive_;
  bool in_grace_ = false;
  Clock::time_point grace_end_ = Clock::now();
  // The mailbox: tick → drone → state, command; drone → the newest waypoint iteration it headed
  // for.
  StateMap states_;
  CommandMap cmds_;
  std::map<int, std::int64_t> headed_;
  // The observations of the last iteration, as sent, while a drone has not headed past them.
  std::vector<msg::Observation> sent_obs_;
  std::int64_t obs_pending_ = -1;
  std::vector<int> cells_;
  AllLostWatch all_lost_;
  lockstep::RepairTimer repair_, obs_repair_;
};

}  // namespace

int RunCaoSimulator(const SimulatorLinks& io) {
  CaoLockstepSimulator simulator(io);
  return simulator.Run();
}

}  // namespace vantage::simulator
