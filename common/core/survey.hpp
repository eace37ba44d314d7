// The survey a mapping pilot flies (`controller: lawnmower`), the baseline beside the paper's
// controller: parallel lanes over the target box at the mission's altitude, flown back and
// forth, their spacing set by the side overlap of the cameras' ground footprints, split among the
// drones in contiguous blocks. Not in either paper; the standard pattern of photogrammetric
// flight planning (e.g. 80 % front, 70 % side overlap).
//
// Choices made here: the lanes run along y (the image's short side, 480 of 640 px by default,
// along track; its long side across); the footprint is taken at the target's floor (z_lo), the
// farthest surface, so every surface above it overlaps more; lane i of L sits at
// x_lo + (i + ½)·w/L with L = ⌈w / (f_x·(1 − side))⌉, so the spacing is at most the overlap's;
// each lane reaches half a footprint beyond the box at both ends, clamped into the drone field;
// drone j of n flies lanes [⌊jL/n⌋, ⌊(j+1)L/n⌋) (the drones sorted by their start's x), from
// the lane end nearest its start, and when its block is done flies it again the other way,
// until the mission ends. The command toward the current waypoint is the speed box's fastest
// (each axis clamped to ±v), or exactly what reaches it within the step.
#pragma once

#include <cstdint>
#include <vector>

#include "common/core/geometry.hpp"

namespace vantage::core {

struct SurveySpec {
  Interval target_x, target_y;  ///< the target box's footprint
  Interval field_x, field_y;    ///< where the drones may fly
  double footprint_x_m =
      1.0;  ///< the image's ground extent across track (world x) at the target's floor
  double footprint_y_m = 1.0;  ///< along track (world y)
  double side_overlap = 0.7;   ///< share of a footprint two neighbouring lanes share
  std::vector<Vec2> starts;    ///< p_0 of every drone (id = index + 1)
};

/// Each drone's waypoints, in flying order (one block's lanes end to end). Throws
/// std::invalid_argument for an overlap outside [0, 1), a footprint ≤ 0, or no drones.
std::vector<std::vector<Vec2>> PlanSurvey(const SurveySpec& spec);

/// One drone flying its waypoints: back and forth along them for ever.
class SurveyFlight {
 public:
  explicit SurveyFlight(std::vector<Vec2> waypoints);
  /// The command for a step of dt_s from p: toward the current waypoint at the speed box's
  /// fastest (or exactly onto it), moving on to the next once it is reached.
  Vec2 Command(const Vec2& p, double speed_limit_mps, double dt_s);
  std::size_t next() const { return next_; }
  int passes() const { return passes_; }

 private:
  std::vector<Vec2> waypoints_;
  std::size_t next_ = 0;
  int direction_ = 1;
  int passes_ = 0;
};

}  // namespace vantage::core
