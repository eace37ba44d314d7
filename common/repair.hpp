// Lost-sample repair of the lockstep (DESIGN.md, Time: "a lost sample is repaired, re-sent for
// its tick, bounded, never waited for forever"). Reliable DDS does not bring back a sample that
// was dropped after delivery, declared irrelevant by a (forged) GAP, or written before a
// restarted peer matched. So a process that has made no progress for a while re-sends its last
// outputs for the tick it is at — the simulator its poses and clock, an agent its last state and
// command, the coordinator the patches (or terms) of its last fold. Every reader already takes
// a repeat of a tick it has as a no-op, so a repair never changes a result: a run with repairs
// is byte-identical to one without.
//
// When: after a first wait without progress, then after 2×, 4×, … up to `max` between repairs,
// until progress resets it (the nodes pass their writers' liveliness lease, half the participant
// lease: a process waiting for someone else is still heard within the quiet that keeps a false
// liveliness lapse from dropping it, dds/liveness.hpp); the stall time-out still ends a run that
// repairs cannot save. The first wait follows the pace of the run: 8× its pace, the time between
// progress as a running minimum that may grow by 10 % a tick (so ticks slowed by a repair do not
// raise it, while a run that is slow throughout is followed within tens of ticks), within
// [min_first, max_first] — 20 ms on a run of ~1 ms ticks, so a lost sample costs tens of
// milliseconds, not a lease; up to 250 ms where ticks are slow (many drones, busy cores), so a slow
// peer is not flooded with repeats.
//
// Renewal: a GAP forged for *future* sequence numbers (RTPS has no authentication of clear
// submessages; Fast DDS 2.9.1 accepts them even on protected topics) makes a reader skip every
// later sample of that writer, repeats included. So at the kRenewAfter-th repair without
// progress (once a stretch), the process renews the writers it repairs with (dds::Writer::Renew: a
// new GUID, sequence numbers from 1), and what it says again reaches the reader through the new
// writer.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

namespace vantage::lockstep {

class RepairTimer {
 public:
  using Clock = std::chrono::steady_clock;
  explicit RepairTimer(std::chrono::milliseconds min_first = std::chrono::milliseconds(20),
                       std::chrono::milliseconds max_first = std::chrono::milliseconds(250),
                       std::chrono::milliseconds max = std::chrono::milliseconds(2000))
      : min_first_(min_first), max_first_(max_first), max_(max), wait_(max_first) {}

  static constexpr std::uint64_t kRenewAfter = 4;

  /// Something moved on at `now`: the next repair is the first wait from here.
  void Progress(Clock::time_point now) {
    stretch_ = 0;
    if (progressed_) {
      const double dt_ms = std::chrono::duration<double, std::milli>(now - since_).count();
      mean_ms_ = mean_ms_ < 0 ? dt_ms : std::min(dt_ms, 1.1 * mean_ms_);
    }
    progressed_ = true;
    since_ = now;
    wait_ = first_wait();
  }
  /// The wait before the first repair after progress.
  std::chrono::milliseconds first_wait() const {
    if (mean_ms_ < 0) return max_first_;
    const auto ms = std::chrono::milliseconds(static_cast<long>(8.0 * mean_ms_));
    return std::clamp(ms, min_first_, max_first_);
  }
  /// True when a repair is due at `now` (then the next one is twice as far, up to `max`).
  bool Due(Clock::time_point now) {
    if (now - since_ < wait_) return false;
    since_ = now;
    wait_ = std::min<std::chrono::milliseconds>(max_, wait_ * 2);
    ++count_;
    ++stretch_;
    return true;
  }
  /// After Due(): true when this repair is the kRenewAfter-th without progress (once a stretch:
  /// a new writer needs time to be discovered and matched, and renewing it again before that
  /// only adds discovery traffic), so the writers it goes through should be renewed first.
  bool RenewDue() const { return stretch_ == kRenewAfter; }
  /// Repairs so far.
  std::uint64_t count() const { return count_; }

 private:
  std::chrono::milliseconds min_first_, max_first_, max_, wait_;
  Clock::time_point since_ = Clock::now();
  bool progressed_ = false;
  double mean_ms_ = -1.0;  // the pace (ms between progress); < 0 until two progress calls
  std::uint64_t count_ = 0;
  std::uint64_t stretch_ = 0;  // repairs since the last progress
};

/// The samples a writer sent for its last two ticks, each with the drone it went to, as sent:
/// what a repair says again (the reader may still be a tick behind the newest round).
template <typename Msg>
class LastRounds {
 public:
  /// Forgets what was sent for `tick` (a round about to be replaced whole).
  void Clear(std::int64_t tick) { rounds_[tick].clear(); }
  /// Keeps `m`, sent to `drone` for `tick`; a third tick pushes out the oldest.
  void Add(std::int64_t tick, int drone, Msg m) {
    rounds_[tick].emplace_back(drone, std::move(m));
    while (rounds_.size() > 2) rounds_.erase(rounds_.begin());
  }
  /// write(drone, msg) for every kept sample, oldest tick first, in the order they were sent.
  template <typename Write>
  void Resend(Write&& write) const {
    for (const auto& [tick, round] : rounds_)
      for (const auto& [drone, m] : round) write(drone, m);
  }

 private:
  std::map<std::int64_t, std::vector<std::pair<int, Msg>>> rounds_;
};

}  // namespace vantage::lockstep
