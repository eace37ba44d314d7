#include "coordinator/cao_coordinator.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <optional>
#include <set>

#include "common/cao_inprocess.hpp"
#include "common/core/visibility.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/liveness.hpp"
#include "common/dds/mission_link.hpp"
#include "common/lockstep_driver.hpp"
#include "common/process.hpp"
#include "common/repair.hpp"
#include "common/wal.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::coordinator {

using Clock = std::chrono::steady_clock;

namespace {

// Write-ahead log record types (cao_coordinator.wal).
constexpr std::uint8_t kWalIteration = 2;  // i, n, violations, per drone: position, cells, heights
constexpr std::uint8_t kWalFreeze = 3;     // robot (0-based), frozen or not
constexpr std::uint8_t kWalFault = 4;      // a fault record (JSON)
constexpr std::uint8_t kWalSimulator =
    5;  // the simulator's writer the role was pinned to (RolePin)

// The cao mission's coordinator in lockstep: a role of lockstep::Drive. Its tick is Iterate
// (mission::CaoCoordinator: the pure core and its run record); its parts: the mailbox of
// observations by iteration, the waypoints as sent (said again while an agent has not headed
// for them), the write-ahead log and its replay (Resume), the freezes of robots whose agents
// are lost.
class CaoLockstepCoordinator {
 public:
  CaoLockstepCoordinator(const CoordinatorOptions& options, const config::Scenario& s,
                         const core::HeightMap& truth)
      : options_(options),
        scenario_(s),
        cao_(s.cao),
        grid_(truth.grid()),
        drones_(static_cast<int>(cao_.starts.size())),
        domain_(options.domain_id >= 0 ? options.domain_id : s.domain_id),
        ceiling_(core::VisibilityCeiling(truth, cao_.constraints.z_max, cao_.constraints.d,
                                         cao_.range_m, cao_.ceiling_stride,
                                         cao_.constraints.agl_max)),
        core_(s, truth, options.out_dir, ceiling_),
        participant_(domain_, "vantage-coordinator", options.transport),
        bounded_((dds::BoundMissionSamples(participant_, s,
                                           static_cast<std::int64_t>(grid_.nx()) * grid_.ny()),
                  true)),
        simulator_(participant_, "simulator"),
        mission_writer_(participant_, dds::topic::kMission, dds::qos::Mission()),
        wp_writer_(participant_, dds::topic::kWaypoint, dds::qos::Waypoint()),
        metrics_writer_(participant_, dds::topic::kMetrics, dds::qos::Metrics()),
        obs_reader_(participant_, dds::topic::kObservation, dds::qos::Lockstep(), &notifier_),
        // Only to notice a lost agent for the run record, when it happens: its robot hovers (the
        // simulator sees to it), and each observation says whether the robot is in the lockstep.
        state_reader_(participant_, dds::topic::kAgentState, dds::qos::AgentState(), &notifier_,
                      dds::kAllDrones),
        alive_(participant_, drones_, 2 * participant_.liveliness_lease()),  // quiet: the lease
        limits_(CaoLimits(s, grid_)),
        drops_("coordinator"),
        repair_(std::chrono::milliseconds(20), std::chrono::milliseconds(250),
                participant_.liveliness_lease()) {
    mission::WriteTerrainNpy(options.out_dir + "/terrain.npy", truth);
    obs_reader_.PinTo(&simulator_);
    // network.loss, latency_ms, jitter_ms (real time: simulated ms, held latency / rate of wall
    // time)
    dds::ApplyNetwork(s.network, "coordinator",
                      s.time_mode == config::TimeMode::kRealTime ? s.real_time.rate : 1.0);
    metrics_.ticks_total = cao_.iterations;
    metrics_.live_agents = drones_;
  }

  int Run() {
    if (const auto failed = OpenLog()) return *failed;
    msg::Mission m;
    m.mission_id(mission_id_);
    m.scenario_yaml(scenario_.yaml);
    m.scenario_name(scenario_.name);
    mission_writer_.Write(m);
    spdlog::info("domain {}: cao mission '{}' published: {} drones, {} iterations, {}", domain_,
                 scenario_.name, drones_, cao_.iterations, core::ToString(cao_.optimizer.kind));
    if (!resume_) {
      PublishWaypoints(0, cao_.starts, false);
    } else if (const auto code = Resume()) {
      return *code;
    }
    return lockstep::Drive(*this, notifier_, repair_);
  }

  // --- lockstep::Drive's role ---

  void Drain() {
    DrainStates();
    for (int d : alive_.Apply(state_reader_.DrainLiveliness())) {
      if (reported_.count(d)) continue;
      spdlog::warn(
          "agent {} lost (liveliness lapsed) at iteration {}: its robot hovers where it is", d,
          next_);
      RecordFault({{"kind", "agent_lost"},
                   {"drone", d},
                   {"detected_at_iteration", next_},
                   {"action", "robot hovers; CAO keeps it where it is until its agent is back"}});
    }
    dds::DrainValid(obs_reader_, limits_, drops_, dds::topic::kObservation,
                    [&](const dds::ObservationData& o) {
                      if (o.iteration >= next_) obs_[o.iteration][o.drone_id] = o;
                    });
  }

  lockstep::Turn TryTick() {
    const auto it = obs_.find(next_);
    if (it == obs_.end() || static_cast<int>(it->second.size()) != drones_)
      return lockstep::Turn::kWaiting;
    if (!first_) first_ = Clock::now();
    return Iteration(it->second) ? lockstep::Turn::kTicked : lockstep::Turn::kEnded;
  }

  // Whether a live agent (not done) has not headed for the waypoints of sent_iteration_ yet.
  bool Lagging() const {
    for (int i = 1; i <= drones_; ++i) {
      if (finished_.count(i) || !alive_.live(i)) continue;
      // A robot out of the lockstep (its last observation said so) whose agent has said nothing
      // to this coordinator has no agent to head anywhere (a restart after it died). One whose
      // agent is heard (restarted, and taken back by the simulator, so the next observation
      // waits for it) lags like any other: the waypoints it got on joining may have been lost,
      // and without the repeat nothing moved again (real-time campaign seed 4 hung so).
      const auto h = headed_.find(i);
      if (frozen_.count(i - 1) && h == headed_.end()) continue;
      if (h == headed_.end() || h->second < sent_iteration_) return true;
    }
    return false;
  }

  // A waypoint may have been lost on its way: say them again (agents take a repeat as a no-op).
  void Repair(const lockstep::RepairTimer& repair) {
    if (repair.RenewDue() && wp_writer_.Renew()) {
      spdlog::warn("iteration {}: {} repairs without progress: renewed the waypoint writer", next_,
                   repair.count());
    }
    if (repair.count() % 20 == 1) {
      spdlog::info(
          "iteration {}: an agent has not headed for waypoint {} yet: re-sent the waypoints ({} "
          "repairs so far)",
          next_, sent_iteration_, repair.count());
    }
    for (const msg::Waypoint& w : sent_wp_) wp_writer_.Write(w);
  }

  // A resumed coordinator whose log lost its tail (a power cut with run.wal_sync: process): the
  // agents head for the waypoints of an iteration two or more past the one the optimiser goes on
  // at. (Without a loss they head at most for that one: its waypoints are published only after
  // the iteration before is in the log.) The observations of the iterations between were said
  // before the crash and are not said again (the simulator repeats only its newest), so the run
  // cannot go on: it fails naming them rather than stalling (issue 28; the angle-aware
  // coordinator's Idle is the same rule).
  std::optional<int> Idle(std::chrono::duration<double> idle) {
    if (!resume_ || idle < std::chrono::seconds(5)) return std::nullopt;
    std::int64_t ahead = -1;
    for (const auto& [drone, heading] : headed_)
      if (alive_.live(drone)) ahead = std::max(ahead, heading);
    if (ahead < next_ + 2) return std::nullopt;
    spdlog::error(
        "resumed at iteration {}, but the agents head for iteration {}: the observations of "
        "iterations {}..{} went with the tail of {} (a power cut with run.wal_sync: process loses "
        "it; run.wal_sync: power keeps it) and are not said again: the run cannot go on",
        next_, ahead, next_, ahead - 1, wal_path_);
    return process::kExitFailure;
  }

  std::chrono::duration<double> StallLimit() const {
    return std::chrono::duration<double>(3 *
                                         (scenario_.stall_timeout_s + scenario_.startup_timeout_s));
  }

  int Stalled(std::chrono::duration<double>) {
    spdlog::error("no observation for iteration {} for a long time: stopping", next_);
    return process::kExitTimeout;
  }

  int Stopped() { return process::kExitStopped; }

  // The final waypoints may be lost like any other: said again until every live agent has
  // headed for them (or is done), bounded by the stall limit.
  int Ended() {
    const auto end_by = Clock::now() + std::chrono::duration_cast<Clock::duration>(StallLimit());
    repair_.Progress(Clock::now());
    while (Clock::now() < end_by && !process::StopRequested()) {
      DrainStates();
      alive_.Apply(state_reader_.DrainLiveliness());
      if (!Lagging()) break;
      if (repair_.Due(Clock::now())) Repair(repair_);
      notifier_.WaitFor(std::chrono::milliseconds(20));
    }
    wp_writer_.WaitForAcks(std::chrono::milliseconds(3000));
    spdlog::info(
        "cao mission complete: coverage {:.2f} % -> {:.2f} % (ceiling {:.2f} %), {} violations",
        core_.initial_coverage(), core_.final_coverage(), 100.0 * ceiling_, violations_);
    dds::LogFinalCounts(drops_, repair_.count());
    return process::kExitOk;
  }

 private:
  static dds::Limits CaoLimits(const config::Scenario& s, const core::Grid2D& grid) {
    dds::Limits l = dds::LimitsFor(s);
    l.grid_nx = grid.nx();
    l.grid_ny = grid.ny();
    return l;
  }

  // --- the tick ---

  // Iteration next_ from every robot's observation: freezes and unfreezes first (by the
  // simulator's member flag, so the optimiser and the simulator agree), then the log, the
  // optimiser, the metrics and the waypoints. False when the mission has ended.
  bool Iteration(std::map<int, dds::ObservationData>& at) {
    core::Configuration X(drones_);
    std::vector<mission::CaoCoordinator::Report> reports(drones_);
    std::int64_t violations = 0;
    metrics_.live_agents = 0;
    for (int i = 0; i < drones_; ++i) {
      const dds::ObservationData& o = at[i + 1];
      metrics_.live_agents += o.member;
      if (o.member == !frozen_.count(i)) continue;
      if (!o.member) {  // out of the lockstep: the loss was noticed by the simulator first
        if (!reported_.count(i + 1)) {
          spdlog::warn("robot {} is out of the lockstep at iteration {}: its agent is lost", i + 1,
                       next_);
          RecordFault(
              {{"kind", "agent_lost"},
               {"drone", i + 1},
               {"detected_at_iteration", next_},
               {"action", "robot hovers; CAO keeps it where it is until its agent is back"}});
        }
      } else {
        spdlog::info("agent {} is back at iteration {}: CAO moves its robot again", i + 1, next_);
        RecordFault(
            {{"kind", "agent_rejoined"},
             {"drone", i + 1},
             {"at_iteration", next_},
             {"action", "robot back in the lockstep; CAO moves it again from where it hovered"}});
      }
      Freeze(i, !o.member);
    }
    for (int i = 0; i < drones_; ++i) {
      dds::ObservationData& o = at[i + 1];
      X[i] = o.p;
      reports[i].cells = std::move(o.cells);
      reports[i].heights = std::move(o.heights);
      violations = std::max(violations, o.violations);
    }
    log_->Append(kWalIteration, EncodeIteration(X, reports, violations));
    const auto step = core_.Iterate(X, reports, violations);
    violations_ = violations;
    metrics_.tick = next_;
    metrics_.t_s =
        static_cast<double>(next_);  // fault times (vantage-launch) count iterations here
    metrics_.j = core_.last_j();
    metrics_.j_ratio = core_.final_coverage() / 100.0;
    metrics_.state = step ? dds::RunState::kRunning : dds::RunState::kDone;
    const double loop_s = std::chrono::duration<double>(Clock::now() - *first_).count();
    metrics_.ticks_per_second = loop_s > 0 ? next_ / loop_s : 0.0;
    metrics_writer_.Write(dds::ToMsg(metrics_));
    obs_.erase(obs_.begin(), obs_.upper_bound(next_));
    ++next_;
    if (step) {
      PublishWaypoints(next_, *step, false);
      return true;
    }
    PublishWaypoints(next_, X, true);  // stay: the mission is over
    nlohmann::json extra = {
        {"mode", "multi_process"},
        {"iteration_ms", 1000.0 * loop_s / std::max<std::int64_t>(1, next_ - 1)},
        {"wall_time_s", loop_s},
        {"startup_s", std::chrono::duration<double>(*first_ - started_).count()},
        {"dropped_samples", drops_.total()},
        {"faults", faults_}};
    if (scenario_.time_mode == config::TimeMode::kRealTime) {
      extra["time_mode"] = "real_time";
      extra["rate"] = scenario_.real_time.rate;
    }
    core_.Finish(extra);
    return false;
  }

  // --- the mailbox ---

  void DrainStates() {
    dds::DrainAgentStates(state_reader_, limits_, drops_, alive_,
                          [&](const dds::AgentStateData& st, const auto& publication) {
                            alive_.Saw(st.drone_id, publication,
                                       st.status == dds::AgentStatus::kDone);
                            auto [h, fresh] = headed_.try_emplace(st.drone_id, st.heading_to);
                            if (!fresh) h->second = std::max(h->second, st.heading_to);
                            if (st.status == dds::AgentStatus::kDone) finished_.insert(st.drone_id);
                          });
  }

  // --- the outbox ---

  // The last waypoints sent: said again (common/repair.hpp) while a live agent's state shows it
  // has not headed for them yet (a waypoint lost on its way).
  void PublishWaypoints(std::int64_t iteration, const core::Configuration& X, bool final) {
    sent_wp_.clear();
    for (int i = 0; i < drones_; ++i) {
      sent_wp_.push_back(dds::ToMsg(dds::WaypointData{i + 1, iteration, X[i], final}));
      wp_writer_.Write(sent_wp_.back());
    }
    sent_iteration_ = iteration;
  }

  // --- faults and freezes ---

  // Robots out of the lockstep (their agent lost): CAO keeps them where they are (Freeze). What
  // freezes and unfreezes a robot is the `member` flag of its observation, which the simulator
  // sets, so the optimiser and the simulator agree at every iteration.
  void NoteFault(const nlohmann::json& f) {
    if (f.value("kind", "") == "agent_lost") reported_.insert(f.value("drone", 0));
    if (f.value("kind", "") == "agent_rejoined") reported_.erase(f.value("drone", 0));
    faults_.push_back(f);
  }
  void RecordFault(nlohmann::json f) {
    f["wall_time_s"] = process::WallSeconds();
    log_->Append(kWalFault, wal::Encoder().PutString(f.dump()));
    NoteFault(f);
  }
  void SetFrozen(int robot, bool frozen_now) {
    if (frozen_now ? !frozen_.insert(robot).second : frozen_.erase(robot) == 0) return;
    if (frozen_now) {
      core_.Freeze(robot);
    } else {
      core_.Unfreeze(robot);
    }
  }
  void Freeze(int robot, bool frozen_now) {
    log_->Append(kWalFreeze, wal::Encoder()
                                 .Put(static_cast<std::int32_t>(robot))
                                 .Put(static_cast<std::uint8_t>(frozen_now)));
    SetFrozen(robot, frozen_now);
  }

  // --- the write-ahead log and the replay ---

  wal::Encoder EncodeIteration(const core::Configuration& X,
                               const std::vector<mission::CaoCoordinator::Report>& reports,
                               std::int64_t violations) const {
    wal::Encoder e;
    e.Put(next_).Put(static_cast<std::int32_t>(drones_)).Put(violations);
    for (int i = 0; i < drones_; ++i) {
      e.Put(X[i].x())
          .Put(X[i].y())
          .Put(X[i].z())
          .PutVector(reports[i].cells)
          .PutVector(reports[i].heights);
    }
    return e;
  }

  // The write-ahead log: the mission, then before each iteration what it uses (every robot's
  // position and sensor report), and each freeze and fault. Iterate is deterministic in these,
  // so --resume replays them (publishing nothing) and goes on with the next waypoints.
  std::optional<int> OpenLog() {
    wal_path_ = options_.out_dir + "/state/cao_coordinator.wal";
    mission_id_ = options_.transport.mission_id;  // as in the angle-aware coordinator
    try {
      std::filesystem::create_directories(options_.out_dir + "/state");
      replay_ = wal::OpenMissionLog(wal_path_, options_.resume, scenario_.yaml, &mission_id_, &log_,
                                    scenario_.wal_sync);
    } catch (const std::exception& e) {
      spdlog::error("cao coordinator write-ahead log: {}", e.what());
      return options_.resume ? process::kExitBadInput : process::kExitFailure;
    }
    // The simulator's writer, when the role is pinned (a resumed coordinator expects it).
    dds::LogRoleHolder(simulator_, log_, kWalSimulator);
    resume_ = !replay_.records.empty();  // --resume and a log to resume from
    if (options_.resume && !resume_)
      spdlog::warn("--resume: no write-ahead log {} yet: starting afresh", wal_path_);
    return std::nullopt;
  }

  // Replays the log, then sends the waypoints the last iteration chose. Returns an exit code
  // when the log is damaged or the mission had ended.
  std::optional<int> Resume() {
    const auto t0 = Clock::now();
    std::optional<core::Configuration> step = cao_.starts;
    for (std::size_t r = 1; r < replay_.records.size(); ++r) {
      wal::Decoder d(replay_.records[r].payload);
      const std::uint8_t type = replay_.records[r].type;
      if (type == kWalFreeze) {
        const auto robot = d.Get<std::int32_t>();
        SetFrozen(robot, d.Get<std::uint8_t>() != 0);
      } else if (type == kWalFault) {
        NoteFault(nlohmann::json::parse(d.GetString()));
      } else if (type == kWalSimulator) {
        dds::ExpectHolder(d, simulator_);
      } else if (type == kWalIteration) {
        const auto it_no = d.Get<std::int64_t>();
        if (it_no != next_ || d.Get<std::int32_t>() != drones_) {
          spdlog::error("--resume: {} record {} is for iteration {}, expected {}", wal_path_, r,
                        it_no, next_);
          return process::kExitFailure;
        }
        const auto violations = d.Get<std::int64_t>();
        core::Configuration X(drones_);
        std::vector<mission::CaoCoordinator::Report> reports(drones_);
        for (int i = 0; i < drones_; ++i) {
          X[i].x() = d.Get<double>();
          X[i].y() = d.Get<double>();
          X[i].z() = d.Get<double>();
          reports[i].cells = d.GetVector<int>();
          reports[i].heights = d.GetVector<double>();
        }
        step = core_.Iterate(X, reports, violations);
        ++next_;
        if (!step) {  // the log holds the last iteration: the mission had ended
          PublishWaypoints(next_, X, true);
          core_.Finish({{"mode", "multi_process"},
                        {"dropped_samples", drops_.total()},
                        {"faults", faults_}});
          wp_writer_.WaitForAcks(std::chrono::milliseconds(3000));
          return process::kExitOk;
        }
      }
    }
    const double replay_s = std::chrono::duration<double>(Clock::now() - t0).count();
    spdlog::info("resumed from {}: {} iterations replayed in {:.3f} s; going on at iteration {}",
                 wal_path_, next_, replay_s, next_);
    RecordFault({{"kind", "coordinator_restored"},
                 {"drone", 0},
                 {"at_iteration", next_},
                 {"replayed_iterations", next_},
                 {"replay_s", replay_s},
                 {"action", "optimiser and run record rebuilt from the write-ahead log"}});
    PublishWaypoints(next_, *step, next_ > cao_.iterations);
    return std::nullopt;
  }

  const Clock::time_point started_ = Clock::now();
  const CoordinatorOptions& options_;
  const config::Scenario& scenario_;
  const config::CaoSetup& cao_;
  const core::Grid2D grid_;
  const int drones_;
  const int domain_;
  const double ceiling_;
  mission::CaoCoordinator core_;
  // DDS.
  dds::Participant participant_;
  const bool bounded_;  // dds::BoundMissionSamples, before any reader is made
  dds::RolePin simulator_;
  dds::Notifier notifier_;
  dds::Writer<msg::MissionPubSubType> mission_writer_;
  dds::Writer<msg::WaypointPubSubType> wp_writer_;
  dds::Writer<msg::MetricsPubSubType> metrics_writer_;
  dds::Reader<msg::ObservationPubSubType> obs_reader_;
  dds::Reader<msg::AgentStatePubSubType> state_reader_;
  dds::LivenessTracker alive_;
  const dds::Limits limits_;
  dds::DropCounter drops_;
  dds::MetricsData metrics_;
  // The iteration and its mailbox: iteration → drone → observation.
  std::int64_t next_ = 0;
  std::map<std::int64_t, std::map<int, dds::ObservationData>> obs_;
  std::optional<Clock::time_point> first_;
  std::int64_t violations_ = 0;
  // The agents: the newest waypoint iteration each state headed for; those done.
  std::map<int, std::int64_t> headed_;
  std::set<int> finished_;
  // The outbox.
  std::vector<msg::Waypoint> sent_wp_;
  std::int64_t sent_iteration_ = -1;
  // Faults and freezes (0-based robots; drones whose loss is in faults_ and who are not back).
  nlohmann::json faults_ = nlohmann::json::array();
  std::set<int> frozen_;
  std::set<int> reported_;
  // The log.
  std::string wal_path_, mission_id_;
  std::optional<wal::Writer> log_;
  wal::ReadResult replay_;
  bool resume_ = false;
  lockstep::RepairTimer repair_;
};

}  // namespace

int RunCaoCoordinator(const CoordinatorOptions& options, const config::Scenario& s) {
  std::optional<core::HeightMap> truth;
  try {
    truth = mission::CaoTerrain(s);
    mission::CheckStarts(s, *truth);
  } catch (const std::invalid_argument& e) {
    spdlog::error("{}", e.what());
    return process::kExitBadInput;
  }
  CaoLockstepCoordinator coordinator(options, s, *truth);
  return coordinator.Run();
}

}  // namespace vantage::coordinator
