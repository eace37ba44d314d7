// Which agents are alive, from DDS liveliness on `agent_state` (AUTOMATIC, 0.5 s lease): a
// killed agent's writer lapses and every reader is told within about half a second.
//
// The tracker learns which publication (writer) flies which drone from the samples it sees, so
// a liveliness event, which names only the publication, can be turned into a drone id. An agent
// restarted with the same id comes back under a new publication.
#pragma once

#include <chrono>
#include <vector>

#include "common/dds/participant.hpp"

namespace vantage::dds {

class LivenessTracker {
 public:
  explicit LivenessTracker(int drones) : live_(static_cast<std::size_t>(drones) + 1, true) {}

  /// A sample of drone `id` came from `publication`.
  void Saw(int id, const eprosima::fastdds::dds::InstanceHandle_t& publication) {
    for (auto& [h, d] : writers_) {
      if (h == publication) {
        d = id;
        return;
      }
    }
    writers_.emplace_back(publication, id);
  }

  /// Applies the reader's liveliness events; returns the drones lost by them. A writer whose
  /// liveliness comes back (a false loss under load) makes its drone live again.
  template <typename Event>
  std::vector<int> Apply(const std::vector<Event>& events) {
    std::vector<int> lost;
    for (const Event& e : events) {
      for (const auto& [h, d] : writers_) {
        if (!(h == e.publication)) continue;
        if (e.alive) {
          live_[d] = true;
          continue;
        }
        if (live_[d]) lost.push_back(d);
        live_[d] = false;
      }
    }
    return lost;
  }

  bool live(int id) const { return live_[id]; }
  int live_count() const {
    int c = 0;
    for (std::size_t i = 1; i < live_.size(); ++i) c += live_[i];
    return c;
  }

 private:
  std::vector<std::pair<eprosima::fastdds::dds::InstanceHandle_t, int>> writers_;
  std::vector<bool> live_;  // index = drone id
};

}  // namespace vantage::dds
