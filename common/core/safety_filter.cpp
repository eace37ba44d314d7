#include "common/core/safety_filter.hpp"

#include <algorithm>

namespace vantage::core {

int RefuseUnsafe(const std::vector<Vec2>& p, std::vector<Vec2>* next, const Geofence& fence,
                 int* at_fence) {
  if (!fence.enforce) {
    // The same decisions on a copy: what the filter would refuse, with nothing refused.
    std::vector<Vec2> trial = *next;
    Geofence enforced = fence;
    enforced.enforce = true;
    return RefuseUnsafe(p, &trial, enforced, at_fence);
  }
  // The tolerances keep a run of our own agents untouched: their barriers hold d_ca and the
  // field to rounding, never by more than these margins.
  const double edge = 1e-9 * std::max(fence.x.length(), fence.y.length());
  auto outside = [&](const Vec2& q, double margin) {
    return q.x() < fence.x.lo - margin || q.x() > fence.x.hi + margin ||
           q.y() < fence.y.lo - margin || q.y() > fence.y.hi + margin;
  };
  // A step out of the field (from inside it) hovers; a pair that would come closer than d_ca
  // (and closer than it was) hovers both.
  auto leaves = [&](std::size_t i) { return outside((*next)[i], edge) && !outside(p[i], 0.0); };
  if (at_fence) {
    *at_fence = 0;
    for (std::size_t i = 0; i < p.size(); ++i) *at_fence += leaves(i) && (*next)[i] != p[i];
  }
  return RefuseSteps(p, next, leaves, [&](std::size_t i, std::size_t j) {
    const double d = ((*next)[i] - (*next)[j]).norm();
    return d < fence.d_ca_m - 1e-6 && d < (p[i] - p[j]).norm();
  });
}

}  // namespace vantage::core
