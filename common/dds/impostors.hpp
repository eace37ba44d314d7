// The participants a process has caught speaking in a role beside the role's holder
// (liveness.hpp, BasicRolePin), one book for every role of the process.
//
// Why one book: a vantage process speaks in one role only (the simulator: poses, clock,
// observations; the coordinator: patches, terms, waypoints, metrics), so a participant caught
// in one role beside its holder is a rogue in every role. Kept per role, a forger caught
// forging poses beside the simulator was still taken for the coordinator when the coordinator
// was killed, because none of its forged patches had been refused before the kill (fault
// campaign, seed 5022: two agents followed the forger's patches and the mission stalled).
#pragma once

#include <algorithm>
#include <cstddef>
#include <mutex>
#include <vector>

namespace vantage::dds {

template <typename Handle>
class BasicImpostorBook {
 public:
  /// Writes down the participant of `h`, unless it is there already (`same`: one participant).
  template <typename Same>
  void Add(const Handle& h, Same&& same) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (std::none_of(caught_.begin(), caught_.end(), [&](const Handle& c) { return same(c, h); })) {
      caught_.push_back(h);
    }
  }
  /// Whether the participant of `h` was caught in any role.
  template <typename Same>
  bool Has(const Handle& h, Same&& same) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::any_of(caught_.begin(), caught_.end(), [&](const Handle& c) { return same(c, h); });
  }
  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return caught_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Handle> caught_;
};

}  // namespace vantage::dds
