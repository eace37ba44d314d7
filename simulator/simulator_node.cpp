#include "simulator/simulator_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <map>
#include <optional>
#include <set>

#include "common/camera_rig.hpp"
#include "common/core/angle_aware.hpp"
#include "common/core/safety_filter.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/impairment.hpp"
#include "common/dds/mission_link.hpp"
#include "common/lockstep_driver.hpp"
#include "common/process.hpp"
#include "common/repair.hpp"
#include "common/wal.hpp"
#include "simulator/cao_simulator.hpp"
#include "simulator/links.hpp"
#include "simulator/realtime_cao_simulator.hpp"
#include "simulator/realtime_simulator.hpp"
#include "simulator/startup.hpp"
#include "simulator/state_log.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::simulator {

using Clock = std::chrono::steady_clock;

namespace {

// The angle-aware mission's simulator in lockstep: a role of lockstep::Drive. Its tick is
// Step; its parts: the mailbox of commands by tick, the state log (state_log.hpp, Checkpoint),
// the poses as sent (LastRounds, for repairs) and the end, where the final pose is said again
// until the agents and the coordinator have it (Ended).
class LockstepSimulator {
 public:
  explicit LockstepSimulator(const SimulatorLinks& io)
      : io_(io),
        scenario_(io.mission.scenario),
        drones_(scenario_.drone_count()),
        ticks_(scenario_.ticks()),
        dt_(scenario_.dt_s()),
        z_(scenario_.angle_aware.altitude_m),
        limits_(dds::LimitsFor(scenario_)),
        drops_("simulator"),
        p_(scenario_.angle_aware.starts),
        vel_(static_cast<std::size_t>(drones_), core::Vec2::Zero()),
        member_(static_cast<std::size_t>(drones_) + 1, true),
        // An agent's state writer is known from its first sample on: only its participant may
        // command the drone (a command of another is dropped), from tick 0 on. The log keeps it
        // (kAgentRecord), so a resumed simulator expects the same writers.
        alive_(io.participant, drones_, 2 * io.participant.liveliness_lease()),  // quiet: the lease
        fence_(core::FenceOf(scenario_.angle_aware)),
        repair_(std::chrono::milliseconds(20), std::chrono::milliseconds(250),
                io.participant.liveliness_lease()) {  // heard within the quiet (repair.hpp)
    dds::ApplyNetwork(scenario_.network, "simulator");
    if (scenario_.camera.enabled) {
      cameras_.emplace(scenario_);
      image_writer_.emplace(io.participant, dds::topic::kImage, dds::qos::Images());
    }
    spdlog::info("mission '{}' ({}): {} drones, {} ticks of {} s", scenario_.name,
                 io_.mission.mission_id, drones_, ticks_, dt_);
  }

  int Run() {
    if (const auto code = Start()) return *code;
    if (tick_ >= ticks_) return Ended();  // resumed after the last step: only the end is left
    return lockstep::Drive(*this, io_.notifier, repair_);
  }

  // --- lockstep::Drive's role ---

  void Drain() {
    dds::DrainCommands(
        io_.cmd_reader, limits_, drops_, alive_, tick_,
        [&](const dds::CommandData& c) { commands_[c.tick][c.drone_id] = c.u; },
        [&](int drone) {
          if (drone >= 1 && drone <= drones_ && deaf_[drone]) commanded_[drone] = true;
        });
    // Completion mode: the agents end the mission at tick k by reporting done instead of a command.
    dds::DrainAgentStates(
        io_.state_reader, limits_, drops_, alive_,
        [&](const dds::AgentStateData& st, const auto& publication) {
          if (Saw(st.drone_id, publication, st.status == dds::AgentStatus::kDone)) {
            spdlog::info("agent {} is back: its drone rejoins the lockstep at tick {}", st.drone_id,
                         tick_ + 1);
          }
          auto& heard = heard_tick_[st.drone_id];
          heard = std::max(heard, st.tick);
          // Back once it hears (a state past the drop), its commands arrive again
          // (a repeat counts) and its wait is over: the deaf limit, doubled at each
          // drop of the same drone. After a one-way cut an agent may hear the poses
          // but not its patches (Fast DDS: docs/faults.md); taken back at once, it
          // cost the team the deaf limit at every tick it rejoined.
          if (deaf_[st.drone_id] && heard > deaf_since_[st.drone_id] && commanded_[st.drone_id] &&
              Clock::now() >= deaf_until_[st.drone_id]) {
            deaf_[st.drone_id] = false;
            spdlog::info(
                "agent {} hears the poses again (its state for tick {}): its drone rejoins "
                "the lockstep at tick {}",
                st.drone_id, heard, tick_ + 1);
          }
          // Only completion mode ends a mission by the agents' word.
          if (completion_ && st.status == dds::AgentStatus::kDone && st.tick == tick_) {
            done_.insert(st.drone_id);
          }
        });
    // An agent whose liveliness lapses (killed) is dropped from the lockstep: its drone hovers.
    for (int d : alive_.Apply(io_.state_reader.DrainLiveliness())) {
      spdlog::warn("agent {} lost (liveliness lapsed) at tick {}: its drone hovers from here on", d,
                   tick_);
    }
    if (in_grace_ && Clock::now() > grace_end_) {
      in_grace_ = false;
      for (int d : alive_.MarkUnseenLost())
        spdlog::warn("agent {} not heard since the restart: lost, its drone hovers from tick {} on",
                     d, tick_);
    }
  }

  lockstep::Turn TryTick() {
    DropDeaf();
    // Completion mode ends when every drone the step waits for has reported done.
    bool all_done = !done_.empty();
    for (int i = 1; i <= drones_ && all_done; ++i) all_done = !WaitedFor(i) || done_.count(i);
    if (all_done) return lockstep::Turn::kEnded;
    for (int i = 1; i <= drones_; ++i)
      if (WaitedFor(i) && !HasCommand(i)) return lockstep::Turn::kWaiting;
    Step();
    return tick_ == ticks_ ? lockstep::Turn::kEnded : lockstep::Turn::kTicked;
  }

  // A pose or a command of this tick may be lost: say it again.
  void Repair(const lockstep::RepairTimer& repair) {
    RenewIfStuck(repair);
    if (repair.count() % 20 == 1) {
      spdlog::info(
          "tick {}: no complete set of commands yet: re-sent the poses ({} repairs so far)", tick_,
          repair.count());
    }
    ResendPoses();
    PublishClock(tick_, dds::RunState::kRunning);
  }

  // A resumed simulator whose log lost its tail (a power cut with run.wal_sync: process): an
  // agent has a state for a tick past the log's last, so it had that tick's pose, which went out
  // only after its record. The commands it needs were said for the last time before the crash
  // (their transient-local history keeps a few, enough for a short loss, which is why it waits a
  // while first); once they run out the run cannot go on: it fails naming the gap (issue 28).
  std::optional<int> Idle(std::chrono::duration<double> idle) {
    if (!resumed_ || idle < std::chrono::seconds(5)) return std::nullopt;
    const std::int64_t newest = *std::max_element(heard_tick_.begin(), heard_tick_.end());
    if (newest <= tick_) return std::nullopt;
    spdlog::error(
        "resumed at tick {}, but an agent is at tick {}: the log's records of ticks {}..{} were "
        "lost (a "
        "power cut with run.wal_sync: process loses them; run.wal_sync: power keeps them) and the "
        "commands "
        "of tick {} are not said again: the run cannot go on",
        tick_, newest, tick_ + 1, newest, tick_);
    PublishClock(tick_, dds::RunState::kAborted);
    return process::kExitFailure;
  }

  std::chrono::duration<double> StallLimit() const {
    return std::chrono::duration<double>(scenario_.stall_timeout_s);
  }

  int Stalled(std::chrono::duration<double>) {
    std::string missing;
    for (int i = 1; i <= drones_; ++i)
      if (WaitedFor(i) && !HasCommand(i)) missing.append(" ").append(std::to_string(i));
    spdlog::error("no command from drone(s){} for tick {} within {} s: stopping", missing, tick_,
                  scenario_.stall_timeout_s);
    PublishClock(tick_, dds::RunState::kAborted);
    return process::kExitTimeout;
  }

  int Stopped() {
    PublishClock(tick_, dds::RunState::kAborted);
    return process::kExitStopped;
  }

  int Ended() {
    if (tick_ < ticks_)
      PublishClock(tick_, dds::RunState::kDone);  // completion mode: the agents' word
    if (tick_ == ticks_) {
      FinalPoseToAgents();
      FinalPoseToCoordinator();
    }
    // Let every agent receive the final pose before the writer goes away, and the coordinator
    // the last images.
    io_.pose_writer.WaitForAcks(std::chrono::milliseconds(3000));
    if (image_writer_)
      image_writer_->WaitForAcks(
          std::chrono::milliseconds(static_cast<int>(1000 * scenario_.stall_timeout_s)));
    io_.clock_writer.WaitForAcks(std::chrono::milliseconds(1000));
    spdlog::info(
        "mission complete at tick {} (t = {} s); {} steps unsafe ({})", tick_, tick_ * dt_,
        unsafe_steps_,
        fence_.enforce ? "refused: the drone hovered" : "flown as commanded: safety.filter is off");
    dds::LogFinalCounts(drops_, repair_.count());
    return process::kExitOk;
  }

 private:
  // --- the tick ---

  // p_{k+1} from p_k and every command of tick k (a lost agent's drone hovers), through the
  // dynamics and the safety filter (core::StepTeam); the lockstep set of k + 1; logged, then
  // published.
  void Step() {
    std::vector<core::Vec2> u(drones_, core::Vec2::Zero());
    const auto it = commands_.find(tick_);
    if (it != commands_.end()) {
      for (const auto& [drone, cmd] : it->second)
        if (drone >= 1 && drone <= drones_) u[drone - 1] = cmd;
    }
    unsafe_steps_ += core::StepTeam(&p_, &vel_, u, scenario_.angle_aware.controller.speed_limit_mps,
                                    dt_, scenario_.tracker, fence_);
    commands_.erase(commands_.begin(), commands_.upper_bound(tick_));
    // A drone out of the lockstep comes back only on evidence (a restarted agent seen), not
    // because a restarted simulator has not heard of it yet.
    for (int i = 1; i <= drones_; ++i)
      member_[i] = alive_.live(i) && !deaf_[i] && (member_[i] || alive_.heard_live(i));
    ++tick_;
    first_command_.reset();
    Checkpoint(tick_);
    PublishPoses(tick_, p_, member_, unsafe_steps_);
    PublishClock(tick_, tick_ == ticks_ ? dds::RunState::kDone : dds::RunState::kRunning);
    Shoot();
  }

  // camera.enabled: the images due at tick tick_, from p_k (mission::CameraRig, the in-process
  // run's own). The round before must have been acknowledged first (bounded by the stall
  // time-out), so that the keep-last history never overwrites an image the coordinator has not
  // taken; a coordinator that is down holds nothing up (no reader to wait for).
  void Shoot() {
    if (!cameras_) return;
    std::vector<mission::Shot> shots = cameras_->Shoot(tick_, p_);
    if (shots.empty()) return;
    if (!image_writer_->WaitForAcks(
            std::chrono::milliseconds(static_cast<int>(1000 * scenario_.stall_timeout_s)))) {
      spdlog::warn(
          "tick {}: the last images are still not acknowledged after {} s: writing the next", tick_,
          scenario_.stall_timeout_s);
    }
    for (mission::Shot& shot : shots) {
      dds::ImageData d;
      d.drone_id = shot.drone;
      d.tick = shot.tick;
      d.t_s = shot.t_s;
      d.camera = cameras_->camera();
      d.pose = shot.pose;
      d.pixels = std::move(shot.image.pixels);
      if (!image_writer_->Write(dds::ToMsg(d))) {
        spdlog::warn("image of drone {} for tick {} was refused by Fast DDS", shot.drone,
                     shot.tick);
      }
    }
  }

  // --- the mailbox ---

  // member: the lockstep set of the current tick, the drones whose command the step waits for.
  // It is fixed when the tick's poses go out (Pose::member) and every other process follows it,
  // so a restarted agent joins everywhere at the same tick.
  bool WaitedFor(int i) const { return member_[i] && alive_.live(i) && !deaf_[i]; }
  // A one-way cut: an agent that still speaks (its liveliness holds) but hears nothing — not
  // the tick's pose, or not its patch — would hold the lockstep to the stall limit. Once another
  // drone's command for the tick is here (so the poses and the patches went out), one with no
  // command after the deaf limit is dropped: its drone hovers until it says that it hears
  // again (a state for a later tick: agent_node.cpp's ready state). A coordinator or a
  // simulator that is slow or cut off holds everyone's command, and drops no one.
  // The limit counts from the tick's first command (not from the tick's start, which a paused
  // simulator would see as long ago), and a turn that comes late (this process paused or
  // starved) starts it again: only the others' commands waiting that long make one deaf.
  void DropDeaf() {
    const auto now = Clock::now();
    if (now - last_turn_ > std::chrono::seconds(1)) first_command_.reset();
    last_turn_ = now;
    bool someone = false;
    for (int i = 1; i <= drones_ && !someone; ++i) someone = WaitedFor(i) && HasCommand(i);
    // A coordinator paused or cut off mid-round (its lease lapsed here) may have sent some
    // patches and not the others: the agents without theirs are not deaf, it is.
    if (!someone || !io_.participant.SeesParticipantNamed("vantage-coordinator")) {
      first_command_.reset();
      return;
    }
    if (!first_command_) first_command_ = now;
    if (now - *first_command_ < deaf_limit_) return;
    for (int i = 1; i <= drones_; ++i) {
      if (!WaitedFor(i) || HasCommand(i)) continue;
      deaf_[i] = true;
      deaf_since_[i] = tick_;
      commanded_[i] = false;
      deaf_until_[i] = now + deaf_limit_ * (1 << std::min(deaf_drops_[i]++, 6));
      spdlog::warn(
          "agent {} speaks but sends no command for tick {} ({:.1f} s after the first; its newest "
          "state "
          "is for tick {}): it hears nothing (a one-way cut?); dropped, its drone hovers until it "
          "hears again",
          i, tick_, std::chrono::duration<double>(now - *first_command_).count(), heard_tick_[i]);
    }
  }
  bool HasCommand(int i) const {
    const auto it = commands_.find(tick_);
    return it != commands_.end() && it->second.count(i);
  }
  // Takes a state of drone `id` from `publication`; a writer not seen before goes into the log.
  bool Saw(int id, const eprosima::fastdds::dds::InstanceHandle_t& publication, bool done) {
    return dds::SawAgent(log_, kAgentRecord, alive_, id, publication, done);
  }

  // --- the outbox ---

  void PublishClock(std::int64_t k, dds::RunState state) {
    io_.clock_writer.Write(
        dds::ToMsg(dds::ClockData{k, static_cast<double>(k) * dt_, state, drones_}));
  }
  // The poses of the last two ticks, as sent: a repair says both again (the coordinator may
  // still fold the older tick while the agents wait for the newer one's commands).
  void PublishPoses(std::int64_t tick, const std::vector<core::Vec2>& at,
                    const std::vector<bool>& in, std::int64_t unsafe) {
    dds::PoseData d;
    d.tick = tick;
    d.unsafe_steps = unsafe;
    d.z = z_;
    sent_.Clear(tick);
    for (int i = 0; i < drones_; ++i) {
      d.drone_id = i + 1;
      d.p = at[i];
      d.member = in[i + 1];
      d.others.clear();
      for (int j = 0; j < drones_; ++j)
        if (j != i) d.others.push_back({j + 1, at[j], in[j + 1], z_});
      const msg::Pose pose = dds::ToMsg(d);
      sent_.Add(tick, i + 1, pose);
      if (!io_.pose_writer.Write(i + 1, pose)) {
        spdlog::warn("pose of drone {} for tick {} was refused by Fast DDS", i + 1, tick);
      }
    }
  }
  void ResendPoses() {
    sent_.Resend([&](int drone, const msg::Pose& m) { io_.pose_writer.Write(drone, m); });
  }
  // After Due(): a forged GAP may have silenced a writer (repair.hpp).
  void RenewIfStuck(const lockstep::RepairTimer& repair) {
    if (repair.RenewDue() && io_.pose_writer.Renew() && io_.clock_writer.Renew()) {
      spdlog::warn("tick {}: {} repairs without progress: renewed the simulator's writers", tick_,
                   repair.count());
    }
  }

  // --- the state log and the start ---

  // The checkpoint: a write-ahead log with the whole state (p_k, the tracker's velocities, the
  // lockstep set and the count of unsafe steps) of every tick, written before the tick's poses
  // go out. --resume takes the last whole record.
  void Checkpoint(std::int64_t tick) {
    if (!log_) return;
    wal::Encoder e;
    e.Put(tick).Put(static_cast<std::int32_t>(drones_));
    for (int i = 0; i < drones_; ++i) {
      e.Put(p_[i].x()).Put(p_[i].y()).Put(static_cast<std::uint8_t>(member_[i + 1]));
      if (scenario_.tracker) e.Put(vel_[i].x()).Put(vel_[i].y());
    }
    e.Put(unsafe_steps_);
    if (cameras_) {  // the camera schedule before tick's images (a resumed simulator takes them
                     // again)
      for (const auto& q : cameras_->schedule().last()) {
        e.Put(static_cast<std::uint8_t>(q.has_value())).Put(q ? q->x() : 0.0).Put(q ? q->y() : 0.0);
      }
    }
    log_->Append(kTickRecord, e);
  }

  // Opens (or resumes) the state log, waits for every agent (a fresh start), publishes the
  // first poses. Returns an exit code when the run cannot start.
  std::optional<int> Start() {
    // The tick before the last one logged: a restarted coordinator may still fold it, so its
    // poses are sent again on resume (the coordinator runs one tick behind the simulator).
    std::vector<core::Vec2> prev_p;
    std::vector<bool> prev_member;
    std::int64_t prev_k = -1, prev_unsafe = 0;
    bool resumed = false;
    if (!io_.state_dir.empty() || io_.resume) {
      if (io_.state_dir.empty()) {
        spdlog::error("--resume needs --state-dir (where the simulator's log is)");
        return process::kExitBadInput;
      }
      const int opened = OpenStateLog(
          io_.state_dir, io_.resume, io_.mission, &log_, &resumed,
          [&](wal::Decoder& d) {  // k, n, per drone x, y, member (vx, vy), unsafe
            if (resumed) {
              prev_p = p_;
              prev_member = member_;
              prev_k = tick_;
              prev_unsafe = unsafe_steps_;
            }
            tick_ = d.Get<std::int64_t>();
            if (d.Get<std::int32_t>() != drones_)
              throw std::runtime_error("a tick record has the wrong number of drones");
            for (int i = 0; i < drones_; ++i) {
              p_[i].x() = d.Get<double>();
              p_[i].y() = d.Get<double>();
              member_[i + 1] = d.Get<std::uint8_t>() != 0;
              if (scenario_.tracker) {
                vel_[i].x() = d.Get<double>();
                vel_[i].y() = d.Get<double>();
              }
            }
            unsafe_steps_ = d.Get<std::int64_t>();
            if (cameras_) {
              std::vector<std::optional<core::Vec2>> last(static_cast<std::size_t>(drones_));
              for (auto& q : last) {
                const bool has = d.Get<std::uint8_t>() != 0;
                const double x = d.Get<double>(), y = d.Get<double>();
                if (has) q = core::Vec2(x, y);
              }
              cameras_->schedule().Restore(std::move(last));
            }
          },
          &alive_);
      if (opened != process::kExitOk) return opened;
      if (resumed) spdlog::info("resuming at tick {}", tick_);
      resumed_ = resumed;
    }
    PublishClock(tick_, dds::RunState::kWaiting);
    if (!resumed) {  // start-up barrier: every agent has the mission and announced itself
      const StartUp up = StartTeam(
          io_.state_reader, io_.notifier, limits_, drops_, alive_, drones_, scenario_,
          [&](const dds::AgentStateData& st, const auto& publication) {
            Saw(st.drone_id, publication, false);
          },
          [&] { PublishClock(0, dds::RunState::kAborted); });
      if (up.code != process::kExitOk) return up.code;
      for (int d : up.missing) member_[d] = false;  // out of the lockstep until heard (Step)
      Checkpoint(0);
    }
    if (resumed && prev_k == tick_ - 1) PublishPoses(prev_k, prev_p, prev_member, prev_unsafe);
    PublishPoses(tick_, p_, member_, unsafe_steps_);
    PublishClock(tick_, dds::RunState::kRunning);
    Shoot();  // tick 0's images, or a resumed tick's again (the coordinator keeps each once)
    first_command_.reset();
    // A restarted simulator learns who is alive afresh: an agent not heard within the grace
    // (discovery plus the participant lease) is taken as lost.
    in_grace_ = resumed;
    grace_end_ = Clock::now() + std::chrono::seconds(5);
    return std::nullopt;
  }

  // --- the end ---

  // The final pose may be lost like any other: until every drone of the lockstep has answered
  // it with its state for tick K (or is lost), it is said again (bounded by the stall time-out).
  void FinalPoseToAgents() {
    std::set<int> answered;
    repair_.Progress(Clock::now());
    const auto end_by =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(scenario_.stall_timeout_s));
    while (Clock::now() < end_by && !process::StopRequested()) {
      dds::DrainAgentStates(io_.state_reader, limits_, drops_, alive_,
                            [&](const dds::AgentStateData& st, const auto& publication) {
                              Saw(st.drone_id, publication, st.status == dds::AgentStatus::kDone);
                              if (st.tick == tick_) answered.insert(st.drone_id);
                            });
      alive_.Apply(io_.state_reader.DrainLiveliness());
      bool all = true;
      for (int i = 1; i <= drones_ && all; ++i) all = !WaitedFor(i) || answered.count(i);
      if (all) break;
      if (repair_.Due(Clock::now())) {
        RenewIfStuck(repair_);
        ResendPoses();
      }
      io_.notifier.WaitFor(std::chrono::milliseconds(20));
    }
  }
  // The coordinator, too, may have lost the final pose (it folds the last tick from it, then
  // sends the final patch that lets the agents leave): repeat it until drone 1's pose has no
  // reader left (agent 1 and the coordinator have gone), bounded by the lease and a second.
  void FinalPoseToCoordinator() {
    const auto end_by =
        Clock::now() + 2 * io_.participant.liveliness_lease() + std::chrono::seconds(1);
    repair_.Progress(Clock::now());
    while (io_.pose_writer.matched(1) > 0 && Clock::now() < end_by && !process::StopRequested()) {
      if (repair_.Due(Clock::now())) {
        RenewIfStuck(repair_);
        ResendPoses();
      }
      io_.notifier.WaitFor(std::chrono::milliseconds(20));
    }
  }

  const SimulatorLinks io_;
  const config::Scenario& scenario_;
  const int drones_;
  const std::int64_t ticks_;
  const double dt_, z_;
  const dds::Limits limits_;
  dds::DropCounter drops_;
  // The state: p_k, the tracker's velocities, the lockstep set, k.
  std::vector<core::Vec2> p_;
  std::vector<core::Vec2> vel_;
  std::vector<bool> member_;
  std::int64_t tick_ = 0;
  std::optional<wal::Writer> log_;
  dds::LivenessTracker alive_;
  bool in_grace_ = false;
  bool resumed_ = false;  // from its log (--resume)
  // Deaf agents (DropDeaf): the newest state tick heard of each drone, which ones are out for
  // it and since which tick; when the tick began; how long a tick waits for a deaf one.
  std::vector<std::int64_t> heard_tick_ =
      std::vector<std::int64_t>(static_cast<std::size_t>(drones_) + 1, -1);
  std::vector<bool> deaf_ = std::vector<bool>(static_cast<std::size_t>(drones_) + 1, false);
  std::vector<std::int64_t> deaf_since_ =
      std::vector<std::int64_t>(static_cast<std::size_t>(drones_) + 1, 0);
  std::vector<bool> commanded_ =
      std::vector<bool>(static_cast<std::size_t>(drones_) + 1, false);  // since its drop
  std::vector<int> deaf_drops_ = std::vector<int>(static_cast<std::size_t>(drones_) + 1, 0);
  std::vector<Clock::time_point> deaf_until_ =
      std::vector<Clock::time_point>(static_cast<std::size_t>(drones_) + 1);
  std::optional<Clock::time_point> first_command_;  // of the tick, by a drone waited for
  Clock::time_point last_turn_ = Clock::now();
  const Clock::duration deaf_limit_ =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
          std::max(4e-3 * static_cast<double>(io_.participant.liveliness_lease().count()), 5.0)));
  Clock::time_point grace_end_ = Clock::now();
  // The mailbox: tick → drone → u; the drones done (completion mode).
  std::map<std::int64_t, std::map<int, core::Vec2>> commands_;
  const bool completion_ = scenario_.angle_aware.completion.enabled;
  std::set<int> done_;
  lockstep::LastRounds<msg::Pose> sent_;
  const core::Geofence fence_;
  std::int64_t unsafe_steps_ =
      0;  // steps the safety filter found unsafe so far (refused, or flown with it off)
  // camera.enabled: the cameras and the image topic.
  std::optional<mission::CameraRig> cameras_;
  std::optional<dds::Writer<msg::ImagePubSubType>> image_writer_;
  lockstep::RepairTimer repair_;
};

}  // namespace

SimulatorNode::SimulatorNode(const SimulatorOptions& options) : options_(options) {}

int SimulatorNode::Run() {
  dds::Participant participant(options_.domain_id, "vantage-simulator", options_.transport);
  dds::Notifier notifier;
  dds::Writer<msg::ClockPubSubType> clock_writer(participant, dds::topic::kClock,
                                                 dds::qos::Clock());
  dds::Reader<msg::VelocityCmdPubSubType> cmd_reader(
      participant, dds::topic::kVelocityCmd, dds::qos::Lockstep(), &notifier, dds::kAllDrones);
  dds::Reader<msg::AgentStatePubSubType> state_reader(
      participant, dds::topic::kAgentState, dds::qos::AgentState(), &notifier, dds::kAllDrones);
  const auto mission =
      dds::WaitForMission(participant, options_.mission_timeout, "simulator", options_.domain_id);
  if (!mission) return process::StopRequested() ? process::kExitStopped : process::kExitTimeout;
  const config::Scenario& s = mission->scenario;
  // Drone i's pose goes out in partition drone_i: it reaches agent i (and the coordinator) only.
  dds::PerDroneWriter<msg::PosePubSubType> pose_writer(
      participant, dds::topic::kPose, dds::qos::Lockstep(),
      s.mission == config::Mission::kCao ? static_cast<int>(s.cao.starts.size()) : s.drone_count());
  // What every role gets (links.hpp).
  const SimulatorLinks io{participant,  notifier, clock_writer,       pose_writer,    cmd_reader,
                          state_reader, *mission, options_.state_dir, options_.resume};
  if (s.mission == config::Mission::kCao) {
    if (options_.resume && options_.state_dir.empty()) {
      spdlog::error("--resume needs --state-dir (where the simulator's log is)");
      return process::kExitBadInput;
    }
    return s.time_mode == config::TimeMode::kRealTime ? RunRealTimeCaoSimulator(io)
                                                      : RunCaoSimulator(io);
  }
  if (s.time_mode == config::TimeMode::kRealTime) return RunRealTimeSimulator(io);
  LockstepSimulator simulator(io);
  return simulator.Run();
}

}  // namespace vantage::simulator
