// Which agents are alive, from DDS liveliness on `agent_state` (AUTOMATIC, 1 s lease on the
// writer, 2 s participant lease): a killed agent's writer lapses and every reader is told.
//
// The tracker learns which publication (writer) flies which drone from the samples it sees, so
// a liveliness event, which names only the publication, can be turned into a drone id. A drone
// is live while any publication of its own has not lapsed (or before any was seen: at start-up
// every agent counts as live). An agent restarted with the same id comes back under a new
// publication, so its first sample makes the drone live again (`Saw` says so); a writer whose
// liveliness returns after a lapse (a false loss under load) does too.
//
// A lapse alone does not make a drone lost: a writer heard within `quiet` (the participant
// lease in the nodes) still holds it, and the drone is lost only once it has also been silent
// that long. Liveliness leases are short (1 s) and lapse falsely when cores are busy, while an
// agent that is alive speaks at least every repair period (at most half the quiet, repair.hpp)
// even while the lockstep waits for someone else; so a false lapse no longer drops a live agent
// from the lockstep (which changed the run), and a killed one is lost within quiet of its last
// sample.
//
// Silence is evidence only while this process listens. A process stopped (SIGSTOP, a laptop lid,
// a VM migrated) or starved hears nothing, and on waking Fast DDS reports every lease it could
// not renew as lapsed, before the samples queued meanwhile are read: every agent looked lost at
// once (the coordinator paused 12 s once counted no live agent for two ticks). So a call of
// Apply that comes more than kOwnPause after the previous one forgives the gap: each writer
// counts as heard that much later (never later than now). A real loss during the pause is found
// a quiet after the wake-up instead of at once.
//
// Being live is not being in the lockstep: the simulator decides, per tick, whose command it
// waits for (`Pose::member`), and the other processes follow it (see agent_node.cpp).
#pragma once

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/dds/impostors.hpp"
#include "common/dds/participant.hpp"

namespace vantage::dds {

/// Two DDS handles of entities of one participant: the same 12-byte GUID prefix.
inline bool SameParticipant(const eprosima::fastdds::dds::InstanceHandle_t& a,
                            const eprosima::fastdds::dds::InstanceHandle_t& b) {
  return std::memcmp(a.value, b.value, 12) == 0;
}

template <typename Handle>
class BasicLivenessTracker {
 public:
  using Time = std::chrono::steady_clock::time_point;
  /// `quiet`: how long an agent heard from still holds its drone although its writer lapsed (a
  /// false loss under load: it is still speaking); the participant lease in the nodes.
  /// `same(a, b)`: a and b are of one participant. `book`: the process's impostors, shared with
  /// its roles (impostors.hpp; a book of its own if null): a participant caught writing drone N's
  /// state beside N's agent — refused, and then the agent spoke — speaks for no drone, also once
  /// the agent is gone (a forger of drone 1's state waiting for agent 1 to be killed).
  using Same = std::function<bool(const Handle&, const Handle&)>;
  explicit BasicLivenessTracker(int drones,
                                std::chrono::milliseconds quiet = std::chrono::milliseconds(0),
                                Same same = std::equal_to<Handle>(),
                                std::shared_ptr<BasicImpostorBook<Handle>> book = nullptr)
      : drones_(drones),
        quiet_(quiet),
        reported_live_(static_cast<std::size_t>(drones) + 1, 1),
        same_(std::move(same)),
        book_(book ? std::move(book) : std::make_shared<BasicImpostorBook<Handle>>()) {}

  /// A sample of drone `id` came from `publication`; `done`: it said its mission is over, so
  /// its writer going away later is a clean exit, not a loss. True if this made a lost drone
  /// live again.
  bool Saw(int id, const Handle& publication, bool done = false,
           Time now = std::chrono::steady_clock::now()) {
    const bool was = id >= 1 && id <= drones_ ? reported_live_[static_cast<std::size_t>(id)] != 0
                                              : live(id, now);
    auto it = std::find_if(writers_.begin(), writers_.end(),
                           [&](const Writer& w) { return w.handle == publication; });
    if (it == writers_.end()) {
      writers_.push_back({publication, id, false, done, now, true});
    } else {
      it->drone = id;
      it->done = it->done || done;
      it->heard = now;
      it->confirmed = true;
    }
    const bool is = live(id, now);
    if (is && id >= 1 && id <= drones_) reported_live_[static_cast<std::size_t>(id)] = 1;
    // The agent spoke after those refused for its drone: they were not its successor.
    for (auto s = suspects_.begin(); s != suspects_.end();) {
      if (s->first == id && !same_(s->second, publication)) {
        book_->Add(s->second, same_);
        s = suspects_.erase(s);
      } else {
        ++s;
      }
    }
    return !was && is;
  }

  /// Whether a writer of `publication`'s participant was seen (or expected) for drone `id`.
  template <typename SameP>
  bool HeardFrom(int id, const Handle& publication, SameP&& same_participant) const {
    return std::any_of(writers_.begin(), writers_.end(), [&](const Writer& w) {
      return w.drone == id && same_participant(w.handle, publication);
    });
  }

  /// Whether `publication` was seen (or expected) already.
  bool Knows(const Handle& publication) const {
    return std::any_of(writers_.begin(), writers_.end(),
                       [&](const Writer& w) { return w.handle == publication; });
  }

  /// After a restart: `publication` flew drone `id` before it (the process's log says so). It
  /// holds the drone — only its participant speaks for it — until MarkUnseenLost, unless a
  /// sample of it confirms it first; so a peer present at the restart is not taken for the agent.
  void Expect(int id, const Handle& publication, Time now = std::chrono::steady_clock::now()) {
    if (!Knows(publication)) writers_.push_back({publication, id, false, false, now, false});
  }

  /// Applies the reader's liveliness events (with `.publication` and `.alive`); returns the
  /// drones lost since the last call: by these events, or by a lapse whose quiet has run out
  /// since (so call it often, also with no events).
  template <typename Event>
  std::vector<int> Apply(const std::vector<Event>& events,
                         Time now = std::chrono::steady_clock::now()) {
    if (last_apply_ && now - *last_apply_ > kOwnPause) {  // this process was not listening
      const auto gap = now - *last_apply_;
      for (Writer& w : writers_) w.heard = std::min(w.heard + gap, now);
    }
    last_apply_ = now;
    for (const Event& e : events) {
      for (Writer& w : writers_) {
        if (!(w.handle == e.publication) || w.done) continue;
        w.lapsed = !e.alive;
      }
    }
    return Transitions(now);
  }

  /// After a restart the tracker starts with no history: a drone whose agent died before it
  /// could be seen sends no liveliness event either. After a grace long enough for every live
  /// agent to be discovered, this marks the drones never seen as lost; returns them.
  /// Expected writers (Expect) not heard by then are taken as lapsed, too.
  std::vector<int> MarkUnseenLost() {
    unseen_lost_ = true;
    for (Writer& w : writers_) w.lapsed = w.lapsed || !w.confirmed;
    return Transitions(std::chrono::steady_clock::now());
  }

  /// Live: a writer of the drone has not lapsed, or lapsed but was heard within `quiet`
  /// (an expected writer not confirmed by a sample has no such grace).
  bool live(int id, Time now = std::chrono::steady_clock::now()) const {
    bool known = false;
    for (const Writer& w : writers_) {
      if (w.drone != id) continue;
      if (!w.lapsed || (w.confirmed && now - w.heard < quiet_)) return true;
      known = true;
    }
    return !known && !unseen_lost_;
  }

  /// Live on evidence: a publication of the drone has been seen and has not lapsed (unlike
  /// live(), a drone never seen since a restart is not).
  bool heard_live(int id) const {
    return std::any_of(writers_.begin(), writers_.end(),
                       [&](const Writer& w) { return w.drone == id && !w.lapsed && w.confirmed; });
  }

  /// Whether `publication` may speak for drone `id`: it belongs to the same participant
  /// (`same_participant(state_writer, publication)`) as a live agent_state writer of the drone.
  /// Before any state writer of the drone was seen there is nothing to pin to: true.
  /// A writer whose liveliness lapsed but that was heard within `quiet` still holds the drone
  /// (the lapse may be false, under load), so a peer cannot step in during a false loss.
  /// A participant in the impostor book speaks for no drone. One refused is remembered as a
  /// suspect of the drone until its agent speaks again (Saw), which makes it an impostor.
  template <typename SameP>
  bool SpeaksFor(int id, const Handle& publication, SameP&& same_participant,
                 Time now = std::chrono::steady_clock::now()) const {
    if (book_->Has(publication, same_participant)) return false;
    bool known = false;
    for (const Writer& w : writers_) {
      if (w.drone != id || (w.lapsed && now - w.heard >= quiet_)) continue;
      if (same_participant(w.handle, publication)) return true;
      known =
          true;  // also when it said it is done: a forged state for its last tick must not count
    }
    if (known && suspects_.size() < kMaxSuspects &&
        std::none_of(suspects_.begin(), suspects_.end(), [&](const auto& s) {
          return s.first == id && same_participant(s.second, publication);
        })) {
      suspects_.emplace_back(id, publication);
    }
    return !known;
  }
  int live_count() const {
    int c = 0;
    for (int i = 1; i <= drones_; ++i) c += live(i);
    return c;
  }

 private:
  // The drones that were live when last told and are not now (and the reported state updated).
  std::vector<int> Transitions(Time now) {
    std::vector<int> lost;
    for (int i = 1; i <= drones_; ++i) {
      const bool is = live(i, now);
      char& was = reported_live_[static_cast<std::size_t>(i)];
      if (was && !is) lost.push_back(i);
      was = is ? 1 : 0;
    }
    return lost;
  }

  struct Writer {
    Handle handle;
    int drone;
    bool lapsed;
    bool done;
    Time heard;      // its last sample
    bool confirmed;  // false: only expected (Expect), not heard since the restart
  };
  static constexpr std::size_t kMaxSuspects = 256;
  /// A turn of the caller's loop (20 ms, a tick's work) never takes this long unless the process
  /// was stopped or starved; longer gaps between calls of Apply are forgiven.
  static constexpr std::chrono::milliseconds kOwnPause{500};
  int drones_;
  std::chrono::milliseconds quiet_;
  bool unseen_lost_ = false;
  std::optional<Time> last_apply_;  // when Apply was last called
  std::vector<char>
      reported_live_;  // per drone (1-based): live when Apply / MarkUnseenLost last told
  std::vector<Writer> writers_;
  Same same_;
  std::shared_ptr<BasicImpostorBook<Handle>> book_;
  // (drone, publication) refused since the drone's agent last spoke: a memo of what SpeaksFor
  // refused, so mutable (SpeaksFor stays a question to its callers).
  mutable std::vector<std::pair<int, Handle>> suspects_;
};

/// The tracker of a process's agent states: participants compared by GUID prefix, impostors in
/// the participant's book (shared with its RolePins).
class LivenessTracker : public BasicLivenessTracker<eprosima::fastdds::dds::InstanceHandle_t> {
 public:
  LivenessTracker(const Participant& participant, int drones, std::chrono::milliseconds quiet)
      : BasicLivenessTracker(drones, quiet, SameParticipant, participant.impostors()) {}
};

/// Which participant plays a role that one process of the mission plays (the simulator: poses,
/// clock, observations; the coordinator: patches, terms, waypoints, metrics). The first
/// participant heard from is pinned; while it is alive, samples of that role from any other
/// participant are refused (a rogue pose for a future tick, a forged clock saying "done"). Once
/// it is gone (it left, or its lease lapsed: killed), the next participant to speak takes the
/// role: the restarted process. One that spoke in the role while the holder was still speaking
/// (refused, and then a sample of the holder arrived) is an impostor and never takes the role,
/// so a flooding rogue cannot step in when the real process dies; a restarted process only
/// speaks after its predecessor fell silent, so it is never marked. The impostors go into a
/// book shared by every role of the process (impostors.hpp): caught in one role, a rogue takes
/// none. Trust on first use: a peer
/// that speaks before the real process, or only while the role is vacant, is taken for it;
/// plain mode has no root of trust, `--secure` is one (docs/security.md).
template <typename Handle>
class BasicRolePin {
 public:
  using Time = std::chrono::steady_clock::time_point;
  /// `quiet`: how long the holder must have been silent, besides gone from discovery, before the
  /// role changes hands (a false loss under load must not hand it to a waiting peer).
  /// `book`: the process's impostors, shared with its other roles (a book of its own if null).
  explicit BasicRolePin(std::chrono::milliseconds quiet = std::chrono::milliseconds(0),
                        std::shared_ptr<BasicImpostorBook<Handle>> book = nullptr)
      : quiet_(quiet),
        book_(book ? std::move(book) : std::make_shared<BasicImpostorBook<Handle>>()) {}
  /// kRefused: the holder is alive (the sample may be from its successor, who speaks before the
  /// holder's lease lapses: ask again); kImpostor: refused for good.
  enum class Verdict { kPinned, kSame, kRepinned, kRefused, kImpostor };
  /// `same(a, b)`: a and b are of one participant; `alive(h)`: h's participant is still there.
  template <typename Same, typename Alive>
  Verdict Check(const Handle& publication, Same&& same, Alive&& alive,
                Time now = std::chrono::steady_clock::now()) {
    auto among = [&](const std::vector<Handle>& v) {
      return std::any_of(v.begin(), v.end(), [&](const Handle& h) { return same(h, publication); });
    };
    if (pinned_ && same(*pinned_, publication)) {
      for (const Handle& h : suspects_) book_->Add(h, same);
      marked_ += suspects_.size();
      suspects_.clear();
      heard_ = now;
      return Verdict::kSame;
    }
    if (book_->Has(publication, same)) return Verdict::kImpostor;
    if (pinned_ && (alive(*pinned_) || now - heard_ < quiet_)) {
      if (!among(suspects_)) suspects_.push_back(publication);
      return Verdict::kRefused;
    }
    const bool first = !pinned_;
    pinned_ = publication;
    suspects_.clear();
    heard_ = now;
    return first ? Verdict::kPinned : Verdict::kRepinned;
  }
  /// After a restart: the role was held by `publication` before it (the process's log says so),
  /// so it is pinned there at once, as if just heard, instead of to whoever speaks first (a
  /// peer present at the restart). If that holder is gone too, the role is handed on as ever.
  void Expect(const Handle& publication, Time now = std::chrono::steady_clock::now()) {
    pinned_ = publication;
    suspects_.clear();
    heard_ = now;
  }
  const std::optional<Handle>& pinned() const { return pinned_; }
  /// How many participants were caught speaking in this role beside its holder.
  std::size_t impostors() const { return marked_; }

 private:
  std::chrono::milliseconds quiet_;
  std::optional<Handle> pinned_;
  Time heard_{};                                     // the holder's last sample
  std::vector<Handle> suspects_;                     // refused since the holder's last sample
  std::shared_ptr<BasicImpostorBook<Handle>> book_;  // refused, and the holder spoke after them
  std::size_t marked_ = 0;
};

/// A DDS handle as two 64-bit words (for a log record) and back.
inline std::pair<std::uint64_t, std::uint64_t> HandleWords(
    const eprosima::fastdds::dds::InstanceHandle_t& h) {
  std::uint64_t a = 0, b = 0;
  std::memcpy(&a, h.value, 8);
  std::memcpy(&b, h.value + 8, 8);
  return {a, b};
}
inline eprosima::fastdds::dds::InstanceHandle_t HandleFrom(std::uint64_t a, std::uint64_t b) {
  eprosima::fastdds::dds::InstanceHandle_t h;
  std::memcpy(h.value, &a, 8);
  std::memcpy(h.value + 8, &b, 8);
  return h;
}

/// The participant part of a handle (its GUID prefix) in hex, for logs.
inline std::string ParticipantOf(const eprosima::fastdds::dds::InstanceHandle_t& h) {
  std::string out;
  char buf[3];
  for (int i = 0; i < 12; ++i) {
    std::snprintf(buf, sizeof buf, "%02x", h.value[i]);
    out += buf;
  }
  return out;
}

/// BasicRolePin on this process's participant (its discovery says who is alive), as the gate of
/// the readers of the role's topics (Reader::PinTo): a sample of a participant that is not the
/// holder is held while the holder lives (it may be the holder's successor: a restarted
/// process speaks before the old one's lease lapses, and what it says first — a waypoint, a
/// final pose — must not be lost), and refused once it proves an impostor or the hold ends.
class RolePin final : public SampleGate {
 public:
  RolePin(const Participant& participant, std::string role)
      : participant_(participant),
        role_(std::move(role)),
        pin_(2 * participant.liveliness_lease(), participant.impostors()) {}
  Answer Judge(const eprosima::fastdds::dds::InstanceHandle_t& publication,
               std::string* why) override {
    using V = BasicRolePin<eprosima::fastdds::dds::InstanceHandle_t>::Verdict;
    const auto before = pin_.pinned();
    const V v = pin_.Check(
        publication, SameParticipant,
        [&](const eprosima::fastdds::dds::InstanceHandle_t& h) { return participant_.Alive(h); });
    switch (v) {
      case V::kSame:
        return Answer::kTake;
      case V::kPinned:
        if (on_pin_) on_pin_(publication);
        return Answer::kTake;
      case V::kRepinned:
        spdlog::info("the {} is now participant {} (participant {} is gone)", role_,
                     ParticipantOf(publication), ParticipantOf(*before));
        if (on_pin_) on_pin_(publication);
        return Answer::kTake;
      case V::kRefused:
      case V::kImpostor:
        break;
    }
    *why = "from participant " + ParticipantOf(publication) + ", not the " + role_ + "'s (" +
           ParticipantOf(*pin_.pinned()) + ")" + (v == V::kImpostor ? ": it spoke beside it" : "");
    return v == V::kImpostor ? Answer::kRefuse : Answer::kHold;
  }
  const std::string& role() const { return role_; }
  /// Called with the publication the role is pinned (or handed on) to: a process with a log
  /// writes it down, and a resumed one Expects it.
  void OnPin(std::function<void(const eprosima::fastdds::dds::InstanceHandle_t&)> fn) {
    on_pin_ = std::move(fn);
  }
  void Expect(const eprosima::fastdds::dds::InstanceHandle_t& publication) {
    pin_.Expect(publication);
  }

 private:
  const Participant& participant_;
  std::string role_;
  std::function<void(const eprosima::fastdds::dds::InstanceHandle_t&)> on_pin_;
  BasicRolePin<eprosima::fastdds::dds::InstanceHandle_t> pin_;
};

}  // namespace vantage::dds
