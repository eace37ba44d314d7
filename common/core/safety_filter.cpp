#include "common/core/safety_filter.hpp"

#include <algorithm>

namespace vantage::core {

int RefuseUnsafe(const std::vector<Vec2>& p, std::vector<Vec2>* next, const Geofence& fence) {
  const std::size_t n = p.size();
  std::vector<bool> refused(n, false);
  auto refuse = [&](std::size_t i) {
    if (refused[i] || (*next)[i] == p[i]) return false;
    (*next)[i] = p[i];
    refused[i] = true;
    return true;
  };
  // The tolerances keep a run of our own agents untouched: their barriers hold d_ca and the
  // field to rounding, never by more than these margins.
  const double edge = 1e-9 * std::max(fence.x.length(), fence.y.length());
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& q = (*next)[i];
    const bool out = q.x() < fence.x.lo - edge || q.x() > fence.x.hi + edge || q.y() < fence.y.lo - edge ||
                     q.y() > fence.y.hi + edge;
    const bool was_out = p[i].x() < fence.x.lo || p[i].x() > fence.x.hi || p[i].y() < fence.y.lo || p[i].y() > fence.y.hi;
    if (out && !was_out) refuse(i);
  }
  // A pair that would come closer than d_ca (and closer than it was): whoever of the two moved
  // hovers instead. Hovering cannot bring a pair closer, so this ends within n rounds.
  for (std::size_t round = 0; round < n; ++round) {
    bool changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) {
        const double d = ((*next)[i] - (*next)[j]).norm();
        if (d >= fence.d_ca_m - 1e-6 || d >= (p[i] - p[j]).norm()) continue;
        changed = refuse(i) | changed;
        changed = refuse(j) | changed;
      }
    }
    if (!changed) break;
  }
  return static_cast<int>(std::count(refused.begin(), refused.end(), true));
}

}  // namespace vantage::core
