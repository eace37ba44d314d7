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
// Being live is not being in the lockstep: the simulator decides, per tick, whose command it
// waits for (`Pose::member`), and the other processes follow it (see agent_node.cpp).
#pragma once

#include <algorithm>
#include <cstring>
#include <vector>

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
  explicit BasicLivenessTracker(int drones) : drones_(drones) {}

  /// A sample of drone `id` came from `publication`; `done`: it said its mission is over, so
  /// its writer going away later is a clean exit, not a loss. True if this made a lost drone
  /// live again.
  bool Saw(int id, const Handle& publication, bool done = false) {
    const bool was = live(id);
    auto it = std::find_if(writers_.begin(), writers_.end(),
                           [&](const Writer& w) { return w.handle == publication; });
    if (it == writers_.end()) {
      writers_.push_back({publication, id, false, done});
    } else {
      it->drone = id;
      it->done = it->done || done;
    }
    return !was && live(id);
  }

  /// Applies the reader's liveliness events (with `.publication` and `.alive`); returns the
  /// drones that they made lost.
  template <typename Event>
  std::vector<int> Apply(const std::vector<Event>& events) {
    std::vector<int> lost;
    for (const Event& e : events) {
      for (Writer& w : writers_) {
        if (!(w.handle == e.publication) || w.done) continue;
        const bool was = live(w.drone);
        w.lapsed = !e.alive;
        if (was && !live(w.drone)) lost.push_back(w.drone);
      }
    }
    return lost;
  }

  /// After a restart the tracker starts with no history: a drone whose agent died before it
  /// could be seen sends no liveliness event either. After a grace long enough for every live
  /// agent to be discovered, this marks the drones never seen as lost; returns them.
  std::vector<int> MarkUnseenLost() {
    std::vector<int> lost;
    unseen_lost_ = true;
    for (int i = 1; i <= drones_; ++i) {
      const bool known = std::any_of(writers_.begin(), writers_.end(), [&](const Writer& w) { return w.drone == i; });
      if (!known) lost.push_back(i);
    }
    return lost;
  }

  bool live(int id) const {
    bool known = false;
    for (const Writer& w : writers_) {
      if (w.drone != id) continue;
      if (!w.lapsed) return true;
      known = true;
    }
    return !known && !unseen_lost_;
  }

  /// Live on evidence: a publication of the drone has been seen and has not lapsed (unlike
  /// live(), a drone never seen since a restart is not).
  bool heard_live(int id) const {
    return std::any_of(writers_.begin(), writers_.end(), [&](const Writer& w) { return w.drone == id && !w.lapsed; });
  }

  /// Whether `publication` may speak for drone `id`: it belongs to the same participant
  /// (`same_participant(state_writer, publication)`) as a live agent_state writer of the drone.
  /// Before any state writer of the drone was seen there is nothing to pin to: true.
  template <typename Same>
  bool SpeaksFor(int id, const Handle& publication, Same&& same_participant) const {
    bool known = false;
    for (const Writer& w : writers_) {
      if (w.drone != id || w.lapsed) continue;
      known = true;
      if (same_participant(w.handle, publication)) return true;
    }
    return !known;
  }
  int live_count() const {
    int c = 0;
    for (int i = 1; i <= drones_; ++i) c += live(i);
    return c;
  }

 private:
  struct Writer {
    Handle handle;
    int drone;
    bool lapsed;
    bool done;
  };
  int drones_;
  bool unseen_lost_ = false;
  std::vector<Writer> writers_;
};

using LivenessTracker = BasicLivenessTracker<eprosima::fastdds::dds::InstanceHandle_t>;

}  // namespace vantage::dds
