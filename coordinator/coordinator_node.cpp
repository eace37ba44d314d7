#include "coordinator/coordinator_node.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>
#include <set>

#include "common/core/angle_aware.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/impairment.hpp"
#include "common/dds/mission_link.hpp"
#include "common/inprocess.hpp"
#include "common/lockstep_driver.hpp"
#include "common/process.hpp"
#include "common/repair.hpp"
#include "common/run_record.hpp"
#include "common/wal.hpp"
#include "coordinator/cao_coordinator.hpp"
#include "coordinator/fold_log.hpp"
#include "coordinator/image_capture.hpp"
#include "coordinator/realtime_coordinator.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::coordinator {

using Clock = std::chrono::steady_clock;

namespace {

// The angle-aware mission's coordinator in lockstep: a role of lockstep::Drive. Its tick is
// Fold; its parts: the mailbox (states and drone 1's poses by tick, Complete), the outbox
// (patches or terms, maps, metrics; LastRounds for repairs), the write-ahead log and the
// Checkpointer (fold_log.hpp), and the replay that rebuilds the fold from them (Resume).
class LockstepCoordinator {
 public:
  LockstepCoordinator(const CoordinatorOptions& options, const config::Scenario& s)
      : options_(options),
        scenario_(s),
        domain_(options.domain_id >= 0 ? options.domain_id : s.domain_id),
        drones_(s.drone_count()),
        ticks_(s.ticks()),
        dt_(s.dt_s()),
        core_(s.angle_aware, s.angle_points),
        snapshots_(mission::SnapshotTicks(s)),
        angle_ticks_(mission::AngleTicks(s)),
        map_every_(std::max<std::int64_t>(1, std::llround(s.map_period_s / dt_))),
        participant_(domain_, "vantage-coordinator", options.transport),
        bounded_((dds::BoundMissionSamples(participant_, s), true)),
        simulator_(participant_, "simulator"),
        mission_writer_(participant_, dds::topic::kMission, dds::qos::Mission()),
        // Drone i's patch (or terms) goes out in partition drone_i: to agent i only.
        patch_writer_(participant_, dds::topic::kImportancePatch, dds::qos::Lockstep(), drones_),
        terms_writer_(participant_, dds::topic::kCoverageTerms, dds::qos::Lockstep(), drones_),
        map_writer_(participant_, dds::topic::kImportanceMap, dds::qos::ImportanceMap()),
        metrics_writer_(participant_, dds::topic::kMetrics, dds::qos::Metrics()),
        state_reader_(participant_, dds::topic::kAgentState, dds::qos::AgentState(), &notifier_,
                      dds::kAllDrones),
        // Poses tell whose camera to wait for at a tick (Pose::member) and where a lost drone
        // hovers. Drone 1's pose is enough: it carries every other drone's position and
        // membership, and the simulator publishes it whether or not drone 1's agent is alive
        // (one sample a tick instead of N: at 32 drones that is 31 fewer deliveries per tick).
        pose_reader_(participant_, dds::topic::kPose, dds::qos::Lockstep(), &notifier_,
                     dds::DronePartition(1)),
        limits_(dds::LimitsFor(s)),
        drops_("coordinator"),
        alive_(participant_, drones_, 2 * participant_.liveliness_lease()),  // quiet: the lease
        checkpoint_(options.out_dir + "/state/coordinator.snap"),
        repair_(std::chrono::milliseconds(20), std::chrono::milliseconds(250),
                participant_.liveliness_lease()) {  // heard within the quiet (repair.hpp)
    pose_reader_.PinTo(&simulator_);
    dds::ApplyNetwork(s.network, "coordinator");
    fold_.stop_tick = ticks_;
    fold_.pending.drones.resize(drones_);
    fold_.last_p = s.angle_aware.starts;
    fold_.counted.assign(static_cast<std::size_t>(drones_), true);
    metrics_.ticks_total = ticks_;
    metrics_.live_agents = drones_;
  }

  int Run() {
    if (const auto failed = OpenLog()) return *failed;
    if (scenario_.camera.enabled) {
      try {
        capture_.emplace(participant_, &notifier_, &simulator_, scenario_, options_.out_dir,
                         resume_);
      } catch (const std::exception& e) {
        spdlog::error("image set: {}", e.what());
        return process::kExitFailure;
      }
    }
    PublishMission();
    if (resume_) {
      if (const auto code = Resume()) return *code;
    } else {
      if (!core_.sends_terms()) PublishPatches(0, scenario_.angle_aware.starts);  // p_{−1} := p_0
      if (maps_) PublishMap(0);
      PublishMetrics(0, dds::RunState::kWaiting, 0.0);
    }
    return lockstep::Drive(*this, notifier_, repair_);
  }

  // --- lockstep::Drive's role ---

  void Drain() {
    dds::DrainAgentStates(
        state_reader_, limits_, drops_, alive_,
        [&](const dds::AgentStateData& st, const auto& publication) {
          // A writer not seen before goes into the log (kWalAgent) first.
          if (dds::SawAgent(log_, kWalAgent, alive_, st.drone_id, publication,
                            st.status == dds::AgentStatus::kDone)) {
            spdlog::info("agent {} is back (tick {}): waiting for the simulator to take it",
                         st.drone_id, fold_.next);
            live_agents_ = alive_.live_count();
          }
          // Older: repeats. A ready state is no tick's (an agent saying it hears the poses).
          if (st.tick >= fold_.next && st.status != dds::AgentStatus::kReady) {
            states_[st.tick][st.drone_id] = st;
          }
        });
    dds::DrainValid(pose_reader_, limits_, drops_, dds::topic::kPose, [&](const dds::PoseData& d) {
      if (d.drone_id != 1) return;
      newest_pose_ = std::max(newest_pose_, d.tick);
      if (d.tick >= fold_.next) poses_[d.tick] = d;
    });
    if (capture_) capture_->Drain(limits_, drops_);
    std::vector<int> lost = alive_.Apply(state_reader_.DrainLiveliness());
    live_agents_ = alive_.live_count();  // also when a writer's liveliness came back
    if (in_grace_ && Clock::now() > grace_end_) {
      in_grace_ = false;
      for (int d : alive_.MarkUnseenLost()) lost.push_back(d);
    }
    for (int d : lost) {
      if (dropped_alive_.count(d)) continue;  // out of the lockstep already, and recorded so
      spdlog::warn("agent {} lost (liveliness lapsed) at tick {}: its camera no longer counts", d,
                   fold_.next);
      live_agents_ = alive_.live_count();
      RecordFault(
          {{"kind", "agent_lost"},
           {"drone", d},
           {"detected_at_tick", fold_.next},
           {"detected_at_s", fold_.next * dt_},
           {"action",
            "drone hovers; dropped from the Voronoi partition, kept in collision avoidance"}});
    }
  }

  lockstep::Turn TryTick() {
    std::optional<TickInputs> in = Complete();
    if (!in) return lockstep::Turn::kWaiting;
    const std::int64_t k = fold_.next;
    try {
      const auto t0 = Clock::now();
      const bool ended = Fold(*in);
      const double took = std::chrono::duration<double>(Clock::now() - t0).count();
      fold_s_ += took;
      fold_max_s_ = std::max(fold_max_s_, took);
      ++folds_;
      if (ended) return lockstep::Turn::kEnded;
      if (Clock::now() - last_snapshot_ >
          std::chrono::duration<double>(scenario_.checkpoint_period_s)) {
        WriteSnapshot();
        last_snapshot_ = Clock::now();
      }
    } catch (const std::exception& e) {  // the log or the run record cannot be written
      spdlog::error("tick {}: {}", k, e.what());
      Finish(false, std::string("cannot write the run record: ") + e.what());
      exit_code_ = process::kExitFailure;
      return lockstep::Turn::kEnded;
    }
    states_.erase(states_.begin(), states_.upper_bound(k));
    poses_.erase(poses_.begin(), poses_.upper_bound(k));
    const auto now = Clock::now();
    if (now - last_metrics_ > std::chrono::milliseconds(100)) {
      const double loop_s = process::WallSeconds() - fold_.first_tick_wall;
      PublishMetrics(fold_.next, dds::RunState::kRunning, loop_s > 0 ? fold_.next / loop_s : 0.0);
      last_metrics_ = now;
    }
    return lockstep::Turn::kTicked;
  }

  // An agent may wait for a patch that was lost.
  void Repair(const lockstep::RepairTimer& repair) {
    RenewIfStuck(repair);
    if (repair.count() % 20 == 1) {
      spdlog::info(
          "tick {}: no state from drone(s){} yet: re-sent the last patches ({} repairs so far)",
          fold_.next, Missing(), repair.count());
    }
    ResendRounds();
  }

  // A resumed coordinator whose log lost its tail (a power cut with run.wal_sync: process), or
  // whose snapshot is newer than its log: the simulator is two or more ticks past the tick the
  // fold goes on at. (Without a loss it is at most one ahead: its pose of tick T needs the
  // patches of T − 1, which the fold of T − 2 sent.) The poses and states of the ticks between
  // were said for the last time before the crash — only the last two ticks are said again, and
  // the transient-local history keeps a few more, which is why it waits a while first — so the
  // run cannot go on: it fails naming the gap rather than stalling (issue 28).
  std::optional<int> Idle(std::chrono::duration<double> idle) {
    if (!resume_ || newest_pose_ < fold_.next + 2 || idle < std::chrono::seconds(5)) {
      return std::nullopt;
    }
    spdlog::error(
        "resumed at tick {}, but the simulator is at tick {}: the inputs of ticks {}..{} went with "
        "the tail "
        "of {} (a power cut with run.wal_sync: process loses it; run.wal_sync: power keeps it) and "
        "are not "
        "said again: the run cannot go on",
        fold_.next, newest_pose_, fold_.next, newest_pose_ - 2, wal_path_);
    Finish(false, "the coordinator's log lost ticks " + std::to_string(fold_.next) + ".." +
                      std::to_string(newest_pose_ - 2));
    return process::kExitFailure;
  }

  std::chrono::duration<double> StallLimit() const {
    return std::chrono::duration<double>(fold_.first_tick_wall > 0 ? scenario_.stall_timeout_s
                                                                   : scenario_.startup_timeout_s +
                                                                         scenario_.stall_timeout_s);
  }

  int Stalled(std::chrono::duration<double> idle) {
    spdlog::error("no state from drone(s){} for tick {} within {} s: stopping", Missing(),
                  fold_.next, idle.count());
    Finish(false, "stalled at tick " + std::to_string(fold_.next));
    return process::kExitTimeout;
  }

  int Stopped() {
    Finish(false, "stopped by signal");
    return process::kExitStopped;
  }

  // The final patches may be lost like any other: say them again until the agents have left
  // (each leaves once it has one), bounded by the lease (a killed agent's writer lingers that
  // long) plus a second.
  int Ended() {
    if (exit_code_ != process::kExitOk) return exit_code_;
    const auto end_by =
        Clock::now() +
        std::chrono::milliseconds(static_cast<long>(1000 * options_.transport.lease_s) + 1000);
    repair_.Progress(Clock::now());
    while (state_reader_.matched() > 0 && Clock::now() < end_by && !process::StopRequested()) {
      if (repair_.Due(Clock::now())) {
        RenewIfStuck(repair_);
        ResendRounds();
      }
      notifier_.WaitFor(std::chrono::milliseconds(20));
    }
    dds::LogFinalCounts(drops_, repair_.count());
    return process::kExitOk;
  }

 private:
  // --- the tick ---

  // Folds tick next: the inputs' states and hover poses. Returns true when the mission has
  // ended (summary written).
  bool Fold(TickInputs& in) {
    const std::int64_t k = fold_.next;
    if (!replaying_) {  // write-ahead: the log has the tick before anything depends on it
      if (k == 0) {
        fold_.first_tick_wall = process::WallSeconds();
        log_->Append(kWalStart, wal::Encoder().Put(fold_.first_tick_wall));
      }
      log_->Append(kWalTick, EncodeTick(k, drones_, in));
    }
    std::vector<core::Vec2> p(drones_);
    std::vector<bool> has(drones_);
    for (int i = 0; i < drones_; ++i) {
      has[i] = in.at.count(i + 1) > 0;
      // A lost agent's drone hovers where the simulator holds it.
      fold_.last_p[i] = has[i] ? in.at[i + 1].p : in.hover.at(i + 1);
      p[i] = fold_.last_p[i];
      if (has[i] && !fold_.counted[i] && !replaying_) {
        spdlog::info("agent {} rejoined at tick {}: its camera counts again", i + 1, k);
        RecordFault(
            {{"kind", "agent_rejoined"},
             {"drone", i + 1},
             {"at_tick", k},
             {"at_s", k * dt_},
             {"action", "back in the Voronoi partition and counted from its current pose"}});
      }
      if (k > 0 && !has[i] && fold_.counted[i] && !replaying_ &&
          alive_.live(i + 1)) {  // dropped, its agent alive
        spdlog::warn(
            "agent {} is out of the lockstep at tick {} although it is alive: the simulator heard "
            "nothing "
            "from it for a tick (it hears no poses: a one-way cut?); its drone hovers",
            i + 1, k);
        dropped_alive_.insert(i + 1);
        RecordFault({{"kind", "agent_lost"},
                     {"drone", i + 1},
                     {"detected_at_tick", k},
                     {"detected_at_s", k * dt_},
                     {"action",
                      "out of the lockstep (the simulator dropped it: it heard no poses, or it is "
                      "gone); its "
                      "drone hovers until its agent is back"}});
      }
      if (has[i]) dropped_alive_.erase(i + 1);
      if (k == 0 && !has[i] &&
          !replaying_) {  // the simulator started without it (simulator/startup.hpp)
        spdlog::warn(
            "agent {} was not ready at the start: its drone hovers at its start until it joins",
            i + 1);
        RecordFault(
            {{"kind", "agent_lost"},
             {"drone", i + 1},
             {"detected_at_tick", 0},
             {"detected_at_s", 0.0},
             {"action",
              "not ready at the start (run.boot_wait_s): the team started without it; its drone "
              "hovers at its start until its agent joins"}});
      }
      fold_.counted[i] = has[i];
    }
    if (k >= 1) CompleteRow(in, has);      // the diagnostics of step k−1 complete row k−1
    if (capture_) capture_->Expect(k, p);  // the images of tick k the simulator takes from p_k
    if (snapshots_.count(k)) recorder_->Snapshot(k, k * dt_, core_.grid(), core_.PsiSnapshot(), p);
    if (angle_ticks_.count(k)) recorder_->AngleRecord(k * dt_, core_.probe());
    if (k == fold_.stop_tick) {
      End(p, in.unsafe_steps);
      return true;
    }
    record::TickRow& row = fold_.pending;
    row.tick = k;
    row.t_s = k * dt_;
    row.j = core_.J();
    row.share_5d = core_.Share5dBelow();
    row.unsafe_steps = in.unsafe_steps;
    fold_.live.clear();  // only live agents' cameras count
    for (int i = 0; i < drones_; ++i)
      if (has[i]) fold_.live.push_back({i + 1, p[i]});
    core_.Tick(fold_.live, &fold_.out);
    for (int i = 0, l = 0; i < drones_; ++i) {
      row.drones[i] = record::DroneRow{};
      row.drones[i].p = p[i];
      row.drones[i].live = has[i];
      if (has[i]) row.drones[i].j_near = fold_.out.j_near[l++];
    }
    if (core_.Complete() && fold_.stop_tick == ticks_) fold_.stop_tick = k + 1;
    fold_.next = k + 1;
    if (replaying_) return false;
    PublishFold(k, p);
    if (maps_ && (k + 1) % map_every_ == 0) PublishMap(k + 1);
    return false;
  }

  // Row k − 1 gets the diagnostics of step k − 1 from the states of tick k.
  void CompleteRow(TickInputs& in, const std::vector<bool>& has) {
    const std::int64_t k = fold_.next;
    for (int i = 0; i < drones_; ++i) {
      record::DroneRow& d = fold_.pending.drones[i];
      if (!has[i]) {
        d.live = false;
        continue;
      }
      const dds::AgentStateData& st = in.at[i + 1];
      if (st.diag_tick == k - 1) {
        d.u = st.u;
        d.importance = st.importance;
        d.slack = st.slack;
        d.active = st.active;
        d.relaxed = st.relaxed;
      } else if (!replaying_) {
        spdlog::warn("tick {}: drone {} sent no diagnostics for step {}", k, i + 1, k - 1);
      }
    }
    recorder_->Append(fold_.pending);
  }

  // Tick k is the last: the run record is finished, the final patches go out.
  void End(const std::vector<core::Vec2>& p, std::int64_t unsafe_steps) {
    const std::int64_t k = fold_.next;
    recorder_->Finish(k, k * dt_, core_.J(), p, unsafe_steps);
    if (scenario_.angle_aware.exact_field) recorder_->FinalShare(core_.Share5dBelow());
    if (capture_) {
      images_missing_ = static_cast<std::int64_t>(capture_->Finish(
          notifier_, limits_, drops_, std::chrono::duration<double>(scenario_.stall_timeout_s)));
    }
    if (maps_) PublishMap(ticks_);
    Finish(true, k < ticks_ ? "completion target reached" : "mission complete");
    PublishPatches(k, p, true);
    metrics_writer_.WaitForAcks(std::chrono::milliseconds(200));
    patch_writer_.WaitForAcks(std::chrono::milliseconds(1000));
    spdlog::info("mission complete: J/J0 = {:.4g}, min separation {:.4f} m; run record in {}",
                 core_.J() / core_.J0(), recorder_->min_separation(), options_.out_dir);
  }

  // --- the mailbox ---

  // Where drone i hovers outside the lockstep at tick next, by drone 1's pose of that tick (or
  // in it, but its agent was lost before sending the state); nullopt when it is in, or no pose.
  // Drone i hovers at tick next: out of that tick's lockstep, its agent lost, or dropped at
  // the tick after without a state for this one (the simulator stepped without its command: an
  // agent that heard no poses, simulator_node.cpp).
  std::optional<core::Vec2> Hovering(int i) const {
    const auto pit = poses_.find(fold_.next);
    if (pit == poses_.end()) return std::nullopt;
    const auto in_tick =
        [&](const dds::PoseData& pose) -> std::optional<std::pair<bool, core::Vec2>> {
      if (i == 1) return std::make_pair(pose.member, pose.p);
      const auto o = std::find_if(pose.others.begin(), pose.others.end(),
                                  [&](const auto& e) { return e.id == i; });
      if (o == pose.others.end()) return std::nullopt;
      return std::make_pair(o->member, o->p);
    };
    const auto here = in_tick(pit->second);
    if (!here) return std::nullopt;
    if (!here->first || !alive_.live(i)) return here->second;
    const auto after = poses_.find(fold_.next + 1);
    if (after != poses_.end()) {
      const auto then = in_tick(after->second);
      if (then && !then->first) return here->second;
    }
    return std::nullopt;
  }
  bool HasState(int i) const {
    const auto it = states_.find(fold_.next);
    return it != states_.end() && it->second.count(i);
  }
  // Tick next's inputs, when drone 1's pose of the tick is here (the simulator's count of unsafe
  // steps rides on it; it left before any agent could send the tick's state, so it is rarely
  // waited for) and every drone's state is here or that pose says it hovers.
  std::optional<TickInputs> Complete() {
    const auto pose = poses_.find(fold_.next);
    if (pose == poses_.end()) return std::nullopt;
    for (int i = 1; i <= drones_; ++i)
      if (!HasState(i) && !Hovering(i)) return std::nullopt;
    TickInputs in;
    in.unsafe_steps = pose->second.unsafe_steps;
    const auto it = states_.find(fold_.next);
    if (it != states_.end())
      in.at = std::move(it->second);  // the tick's entry goes once it is folded
    for (int i = 1; i <= drones_; ++i)
      if (!in.at.count(i)) in.hover[i] = *Hovering(i);
    return in;
  }
  // " 1 3": the drones tick next still waits for.
  std::string Missing() const {
    std::string ids;
    for (int i = 1; i <= drones_; ++i)
      if (!HasState(i) && !Hovering(i)) ids.append(" ").append(std::to_string(i));
    return ids;
  }

  // --- the outbox ---

  void PublishMission() {
    msg::Mission m;
    m.mission_id(mission_id_);
    m.scenario_yaml(scenario_.yaml);
    m.scenario_name(scenario_.name);
    mission_writer_.Write(m);
    spdlog::info("domain {}: mission '{}' published: {} drones, {} ticks, J0 = {:.6g}", domain_,
                 scenario_.name, drones_, ticks_, core_.J0());
  }
  // `final`: the mission ends at `tick` (stop_tick = tick): what tells each agent its last state
  // arrived, so that it may leave (until then it repeats that state, common/repair.hpp).
  void PublishPatches(std::int64_t tick, const std::vector<core::Vec2>& centres,
                      bool final = false) {
    std::vector<core::Peer> known(drones_);
    for (int i = 0; i < drones_; ++i) known[i] = {i + 1, centres[i]};
    if (final) sent_patches_.Clear(tick);  // the final word replaces the tick's patches
    for (int i = 0; i < drones_; ++i) {
      // The final patch carries no importance (an agent at the last tick computes nothing):
      // empty, so it is the same in exact mode, where there is no ψ to cut.
      dds::PatchData d{i + 1, tick, final ? core::PsiPatch{} : core_.PatchAround(centres[i]),
                       final ? std::nullopt : core_.CompletionTarget(i + 1, known),
                       final ? tick : (fold_.stop_tick < ticks_ ? fold_.stop_tick : -1)};
      msg::ImportancePatch out = dds::ToMsg(d);
      sent_patches_.Add(tick, i + 1, out);
      if (!patch_writer_.Write(i + 1, out)) {
        spdlog::warn("patch of drone {} for tick {} was refused by Fast DDS", i + 1, tick);
      }
    }
  }
  // What the agents wait for after the fold of tick k (drones at p): the terms of (5) for their
  // step k, or their patches for step k + 1.
  void PublishFold(std::int64_t k, const std::vector<core::Vec2>& p) {
    if (!core_.sends_terms()) {
      PublishPatches(k + 1, p);
      return;
    }
    for (std::size_t l = 0; l < fold_.live.size(); ++l) {
      msg::CoverageTerms out = dds::ToMsg(dds::TermsData{fold_.live[l].id, k, fold_.out.terms[l]});
      sent_terms_.Add(k, fold_.live[l].id, out);
      terms_writer_.Write(fold_.live[l].id, out);
    }
  }
  void PublishMap(std::int64_t tick) {
    msg::ImportanceMap mm;
    mm.tick(tick);
    mm.t_s(tick * dt_);
    mm.nx(core_.grid().nx());
    mm.ny(core_.grid().ny());
    mm.psi(core_.PsiSnapshot());
    map_writer_.Write(mm);
  }
  void PublishMetrics(std::int64_t tick, dds::RunState state, double tps) {
    metrics_.tick = tick;
    metrics_.live_agents = live_agents_;
    metrics_.t_s = tick * dt_;
    metrics_.j = core_.J();
    metrics_.j_ratio = core_.J() / core_.J0();
    metrics_.ticks_per_second = tps;
    metrics_.state = state;
    metrics_writer_.Write(dds::ToMsg(metrics_));
  }
  // The patches (or terms) of the last two folds, as sent: an agent may still wait for the
  // older round when the newer one went out (the fold of tick k runs while the agents of tick k
  // wait for the patches of the fold of k − 1), so a repair says both again.
  void ResendRounds() {
    sent_patches_.Resend(
        [&](int drone, const msg::ImportancePatch& m) { patch_writer_.Write(drone, m); });
    sent_terms_.Resend(
        [&](int drone, const msg::CoverageTerms& m) { terms_writer_.Write(drone, m); });
  }
  // After Due(): a forged GAP may have silenced a writer (repair.hpp).
  void RenewIfStuck(const lockstep::RepairTimer& repair) {
    if (repair.RenewDue() && patch_writer_.Renew() && terms_writer_.Renew()) {
      spdlog::warn("tick {}: {} repairs without progress: renewed the coordinator's writers",
                   fold_.next, repair.count());
    }
  }

  // --- the run record and the faults ---

  void RecordFault(nlohmann::json f) {
    f["wall_time_s"] = process::WallSeconds();
    log_->Append(kWalFault, wal::Encoder().PutString(f.dump()));
    faults_.push_back(std::move(f));
  }
  void Finish(bool completed, const std::string& reason) {
    const double now = process::WallSeconds();
    const double loop_s = fold_.first_tick_wall > 0 ? now - fold_.first_tick_wall : 0.0;
    const double startup_s =
        std::chrono::duration<double>(Clock::now() - started_).count() - loop_s;
    const std::int64_t ticks = fold_.next;
    recorder_->WriteSummary(
        {{"mode", "multi_process"},
         {"scenario", scenario_.name},
         {"field", scenario_.angle_aware.exact_field ? "exact" : "compressed"},
         {"controller", scenario_.angle_aware.angle_blind ? "angle_blind" : "angle_aware"},
         {"mission_id", mission_id_},
         {"drones", drones_},
         {"ticks", ticks},
         {"completion", scenario_.angle_aware.completion.enabled},
         {"dt_s", dt_},
         {"completed", completed},
         {"stop_reason", reason},
         {"wall_time_s", loop_s},
         {"startup_s", std::max(0.0, startup_s)},
         {"ticks_per_second", loop_s > 0 ? ticks / loop_s : 0.0},
         {"dropped_samples", drops_.total()},
         {"coordinator_tick_ms_mean",
          folds_ > 0 ? 1e3 * fold_s_ / static_cast<double>(folds_) : 0.0},
         {"coordinator_tick_ms_max", 1e3 * fold_max_s_},
         {"faults", faults_},
         {"images", capture_ ? static_cast<std::int64_t>(capture_->images()) : 0},
         {"images_missing", images_missing_},
         {"reconstructable_share", capture_ ? capture_->reconstructable() : 0.0}});
    PublishMetrics(ticks, completed ? dds::RunState::kDone : dds::RunState::kAborted,
                   loop_s > 0 ? ticks / loop_s : 0.0);
  }

  // --- the write-ahead log, the snapshot, the replay ---

  // The write-ahead log (DESIGN.md, Faults; fold_log.hpp). --resume replays it (publishing
  // nothing) into the same field, the same run record and the same patches, and goes on from
  // the next tick. The launcher's mission id (it prefixes every partition) is checked against
  // it: a log of another mission is refused. Returns an exit code when it cannot be opened.
  std::optional<int> OpenLog() {
    const std::string state_dir = options_.out_dir + "/state";
    wal_path_ = state_dir + "/coordinator.wal";
    mission_id_ = options_.transport.mission_id;
    try {
      std::filesystem::create_directories(state_dir);
      replay_ = wal::OpenMissionLog(wal_path_, options_.resume, scenario_.yaml, &mission_id_, &log_,
                                    scenario_.wal_sync);
      resume_ = !replay_.records.empty();
      if (options_.resume && !resume_)
        spdlog::warn("--resume: no write-ahead log {} yet: starting afresh", wal_path_);
      if (!resume_) {
        std::filesystem::remove(checkpoint_.path());
        recorder_.emplace(options_.out_dir, drones_, core_.J0(), scenario_.angle_aware.exact_field);
        recorder_->SetSafetyFilter(scenario_.angle_aware.safety_filter);
      }
    } catch (const wal::MissionMismatch& e) {
      spdlog::error("--resume: {} (scenario {})", e.what(), options_.scenario_path);
      return process::kExitBadInput;
    } catch (const std::exception& e) {
      spdlog::error("coordinator write-ahead log: {}", e.what());
      return process::kExitFailure;
    }
    // The simulator's writer goes into the log when the role is pinned to it; a resumed
    // coordinator expects it again, so a peer speaking poses at the restart is not taken for it.
    dds::LogRoleHolder(simulator_, log_, kWalSimulator);
    return std::nullopt;
  }

  // Every run.checkpoint_period_s of wall time: the state after tick next − 1 (a copy, so it
  // matches the log), written off the tick path.
  void WriteSnapshot() {
    if (!checkpoint_.Ready()) return;
    if (capture_) fold_.camera_last = capture_->last();
    checkpoint_.Write(
        EncodeSnapshot(mission_id_, fold_, core_.SaveState(), recorder_->SaveState()));
  }
  // Loads the snapshot; false (and a warning) when there is none fit to use.
  bool ReadSnapshot() {
    try {
      std::optional<Snapshot> snap = checkpoint_.Read(mission_id_, drones_);
      if (!snap) return false;
      core_.RestoreState(std::move(snap->core));  // first: nothing else is changed if it fails
      recorder_.emplace(options_.out_dir, drones_, core_.J0(), scenario_.angle_aware.exact_field,
                        snap->recorder);
      recorder_->SetSafetyFilter(scenario_.angle_aware.safety_filter);
      fold_ = std::move(snap->fold);
      if (capture_ && !fold_.camera_last.empty()) capture_->Restore(fold_.camera_last);
      return true;
    } catch (const std::exception& e) {
      spdlog::warn("--resume: not using the snapshot {} ({}): replaying the whole log",
                   checkpoint_.path(), e.what());
      core_ = core::AngleAwareCoordinatorCore(scenario_.angle_aware, scenario_.angle_points);
      return false;
    }
  }

  // Rebuilds the fold from the snapshot and the log's later ticks, then says again what the
  // agents may not have received before the crash. Returns an exit code when the run is over.
  std::optional<int> Resume() {
    const auto t0 = Clock::now();
    const bool from_snapshot = ReadSnapshot();
    if (!from_snapshot) {
      recorder_.emplace(options_.out_dir, drones_, core_.J0(), scenario_.angle_aware.exact_field);
      recorder_->SetSafetyFilter(scenario_.angle_aware.safety_filter);
    }
    const std::int64_t from = fold_.next;
    replaying_ = true;
    std::int64_t ticks = 0;
    for (std::size_t r = 1; r < replay_.records.size(); ++r) {
      const wal::Record& rec = replay_.records[r];
      wal::Decoder d(rec.payload);
      if (rec.type == kWalStart) {
        fold_.first_tick_wall = d.Get<double>();
      } else if (rec.type == kWalFault) {
        faults_.push_back(nlohmann::json::parse(d.GetString()));
      } else if (rec.type ==
                 kWalAgent) {  // expected again, so a peer present now is not taken for it
        dds::ExpectAgent(d, alive_);
      } else if (rec.type == kWalSimulator) {  // the last one is the simulator's now
        dds::ExpectHolder(d, simulator_);
      } else if (rec.type == kWalTick) {
        const auto k = d.Get<std::int64_t>();
        if (k < from) continue;  // in the snapshot already
        if (k != fold_.next || d.Get<std::int32_t>() != drones_) {
          spdlog::error("--resume: {} record {} is for tick {}, expected {}", wal_path_, r, k,
                        fold_.next);
          return process::kExitFailure;
        }
        TickInputs in = DecodeTick(d, k, drones_);
        ++ticks;
        if (Fold(in)) return process::kExitOk;  // it had ended: the summary is written again
      }
    }
    replaying_ = false;
    const double replay_s = std::chrono::duration<double>(Clock::now() - t0).count();
    spdlog::info(
        "resumed from {}{}: {} ticks replayed, {:.3f} s in all ({} torn bytes dropped); going on "
        "at tick {}",
        from_snapshot ? "the snapshot at tick " + std::to_string(from) + " and " : "", wal_path_,
        ticks, replay_s, replay_.ignored_bytes, fold_.next);
    RecordFault({{"kind", "coordinator_restored"},
                 {"drone", 0},
                 {"at_tick", fold_.next},
                 {"at_s", fold_.next * dt_},
                 {"snapshot_tick", from_snapshot ? nlohmann::json(from) : nlohmann::json()},
                 {"replayed_ticks", ticks},
                 {"replay_s", replay_s},
                 {"action",
                  "field and run record rebuilt from the write-ahead log; the lockstep goes on"}});
    replay_ = {};
    // What the agents may not have received before the crash: the outputs of the last fold.
    if (fold_.next == 0) {
      if (!core_.sends_terms()) PublishPatches(0, scenario_.angle_aware.starts);
    } else {
      PublishFold(fold_.next - 1, fold_.last_p);
    }
    if (maps_) PublishMap(fold_.next);
    PublishMetrics(fold_.next, dds::RunState::kRunning, 0.0);
    in_grace_ = true;  // who is alive is learnt afresh (see the simulator)
    grace_end_ = Clock::now() + std::chrono::seconds(5);
    return std::nullopt;
  }

  // The mission.
  const Clock::time_point started_ = Clock::now();
  const CoordinatorOptions& options_;
  const config::Scenario& scenario_;
  const int domain_;
  const int drones_;
  const std::int64_t ticks_;
  const double dt_;
  core::AngleAwareCoordinatorCore core_;
  std::optional<record::RunRecorder> recorder_;  // made in OpenLog (fresh) or Resume
  const std::set<std::int64_t> snapshots_, angle_ticks_;
  const std::int64_t map_every_;
  const bool maps_ =
      !scenario_.angle_aware.exact_field;  // exact φ takes 30 ms to compress into a map
  // DDS.
  dds::Participant participant_;
  const bool bounded_;  // dds::BoundMissionSamples, before any reader is made
  dds::RolePin simulator_;
  dds::Notifier notifier_;
  dds::Writer<msg::MissionPubSubType> mission_writer_;
  dds::PerDroneWriter<msg::ImportancePatchPubSubType> patch_writer_;
  dds::PerDroneWriter<msg::CoverageTermsPubSubType> terms_writer_;
  dds::Writer<msg::ImportanceMapPubSubType> map_writer_;
  dds::Writer<msg::MetricsPubSubType> metrics_writer_;
  dds::Reader<msg::AgentStatePubSubType> state_reader_;
  dds::Reader<msg::PosePubSubType> pose_reader_;
  const dds::Limits limits_;
  dds::DropCounter drops_;
  dds::LivenessTracker alive_;
  int live_agents_ = drones_;
  // The fold.
  FoldState fold_;
  bool replaying_ = false;
  std::int64_t newest_pose_ = -1;  // the newest tick of drone 1's pose heard (the simulator's)
  std::set<int> dropped_alive_;    // out of the lockstep while their agents lived (recorded then)
  // The mailbox: tick → drone → state; tick → drone 1's pose.
  std::map<std::int64_t, std::map<int, dds::AgentStateData>> states_;
  std::map<std::int64_t, dds::PoseData> poses_;
  // The outbox.
  lockstep::LastRounds<msg::ImportancePatch> sent_patches_;
  lockstep::LastRounds<msg::CoverageTerms> sent_terms_;
  dds::MetricsData metrics_;
  Clock::time_point last_metrics_ = Clock::now();
  // The log, the snapshot, the replay.
  std::string wal_path_, mission_id_;
  std::optional<wal::Writer> log_;
  wal::ReadResult replay_;
  bool resume_ = false;  // --resume and a log to resume from (without one it starts afresh)
  Checkpointer checkpoint_;
  Clock::time_point last_snapshot_ = Clock::now();
  bool in_grace_ = false;
  Clock::time_point grace_end_ = Clock::now();
  // Figures and faults.
  nlohmann::json faults_ = nlohmann::json::array();
  double fold_s_ = 0.0, fold_max_s_ = 0.0;  // the coordinator's own work per tick (live ticks)
  std::int64_t folds_ = 0;
  lockstep::RepairTimer repair_;
  int exit_code_ = process::kExitOk;
  // camera.enabled: the capture role (image_capture.hpp).
  std::optional<ImageCapture> capture_;
  std::int64_t images_missing_ = 0;
};

}  // namespace

CoordinatorNode::CoordinatorNode(const CoordinatorOptions& options) : options_(options) {}

int CoordinatorNode::Run() {
  config::Scenario s;
  try {
    s = config::LoadScenarioFile(options_.scenario_path, options_.overrides);
  } catch (const config::ScenarioError& e) {
    spdlog::error("{}", e.what());
    return process::kExitBadInput;
  }
  if (s.mission == config::Mission::kCao) return RunCaoCoordinator(options_, s);
  if (s.time_mode == config::TimeMode::kRealTime) return RunRealTimeCoordinator(options_, s);
  if (s.angle_aware.exact_field) {
    const std::int64_t cells =
        core::VirtualField(s.angle_aware.target, s.angle_aware.altitude_m).size();
    spdlog::info("exact mode: building φ over {} cells ({} MB)", cells, cells * 4 / 1000000);
  }
  LockstepCoordinator coordinator(options_, s);
  return coordinator.Run();
}

}  // namespace vantage::coordinator
