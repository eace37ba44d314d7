// The cao mission's sensor, as both time modes' simulators report it (cao_simulator.cpp,
// realtime_cao_simulator.cpp): a robot's visible cells of the true terrain, with their heights;
// and how both simulators' state logs hold the robots' positions.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "common/core/visibility.hpp"
#include "common/dds/convert.hpp"

namespace vantage::simulator {

/// What robot `drone_id` at `p` sees for `iteration` (at `tick`): every cell within `range_m`
/// that `method` finds visible, and its true height. `cells` is scratch space.
inline dds::ObservationData Observe(const core::HeightMap& truth, const core::Vec3& p, int drone_id,
                                    double range_m, core::VisibilityMethod method,
                                    std::int64_t iteration, std::int64_t tick,
                                    std::int64_t violations, bool member, std::vector<int>* cells) {
  core::VisibleCells(truth, p, range_m, cells, method);
  dds::ObservationData o;
  o.drone_id = drone_id;
  o.iteration = iteration;
  o.tick = tick;
  o.p = p;
  o.cells = *cells;
  o.heights.resize(cells->size());
  for (std::size_t j = 0; j < cells->size(); ++j) o.heights[j] = truth.AtIndex((*cells)[j]);
  o.violations = violations;
  o.member = member;
  return o;
}

/// The robots' positions as one vector x0, y0, z0, x1, … (a state log record's).
inline std::vector<double> Flatten(const core::Configuration& p) {
  std::vector<double> xyz;
  for (const core::Vec3& q : p) xyz.insert(xyz.end(), {q.x(), q.y(), q.z()});
  return xyz;
}

/// Flatten's inverse for n robots; throws std::runtime_error when the record holds another number.
inline core::Configuration Unflatten(const std::vector<double>& xyz, int n) {
  if (xyz.size() != 3 * static_cast<std::size_t>(n))
    throw std::runtime_error("a state record has the wrong size");
  core::Configuration p(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) p[i] = core::Vec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  return p;
}

}  // namespace vantage::simulator
