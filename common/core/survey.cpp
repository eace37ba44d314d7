#include "common/core/survey.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace vantage::core {

std::vector<std::vector<Vec2>> PlanSurvey(const SurveySpec& spec) {
  if (!(spec.side_overlap >= 0.0 && spec.side_overlap < 1.0)) {
    throw std::invalid_argument("survey.side_overlap: " + std::to_string(spec.side_overlap) +
                                ": must be in [0, 1)");
  }
  if (!(spec.footprint_x_m > 0.0 && spec.footprint_y_m > 0.0)) {
    throw std::invalid_argument("survey: the camera's ground footprint must be > 0");
  }
  const int n = static_cast<int>(spec.starts.size());
  if (n < 1) throw std::invalid_argument("survey: no drones");
  const double width = spec.target_x.length();
  const double spacing = spec.footprint_x_m * (1.0 - spec.side_overlap);
  const int lanes = std::max(n, static_cast<int>(std::ceil(width / spacing - 1e-9)));
  const double y0 =
      std::clamp(spec.target_y.lo - 0.5 * spec.footprint_y_m, spec.field_y.lo, spec.field_y.hi);
  const double y1 =
      std::clamp(spec.target_y.hi + 0.5 * spec.footprint_y_m, spec.field_y.lo, spec.field_y.hi);
  // The drones by their start's x: the leftmost takes the leftmost block.
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return spec.starts[static_cast<std::size_t>(a)].x() <
           spec.starts[static_cast<std::size_t>(b)].x();
  });
  std::vector<std::vector<Vec2>> plan(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const int drone = order[static_cast<std::size_t>(j)];
    const int first = j * lanes / n, last = (j + 1) * lanes / n;  // lanes [first, last)
    const Vec2& start = spec.starts[static_cast<std::size_t>(drone)];
    // From the lane end nearest the start: the block's first lane, from the y end nearer it.
    bool up = std::abs(start.y() - y0) <= std::abs(start.y() - y1);
    std::vector<Vec2>& w = plan[static_cast<std::size_t>(drone)];
    for (int i = first; i < last; ++i) {
      const double x = std::clamp(spec.target_x.lo + (i + 0.5) * width / lanes, spec.field_x.lo,
                                  spec.field_x.hi);
      w.emplace_back(x, up ? y0 : y1);
      w.emplace_back(x, up ? y1 : y0);
      up = !up;
    }
  }
  return plan;
}

SurveyFlight::SurveyFlight(std::vector<Vec2> waypoints) : waypoints_(std::move(waypoints)) {}

Vec2 SurveyFlight::Command(const Vec2& p, double speed_limit_mps, double dt_s) {
  if (waypoints_.empty()) return Vec2::Zero();
  for (int guard = 0; guard < 2 && (waypoints_[next_] - p).norm() < 1e-6; ++guard) {
    // Reached: the next one, turning back at either end of the block.
    if (waypoints_.size() == 1) return Vec2::Zero();
    if ((direction_ > 0 && next_ + 1 == waypoints_.size()) || (direction_ < 0 && next_ == 0)) {
      direction_ = -direction_;
      ++passes_;
    }
    next_ = static_cast<std::size_t>(static_cast<long>(next_) + direction_);
  }
  Vec2 u = (waypoints_[next_] - p) / dt_s;
  u.x() = std::clamp(u.x(), -speed_limit_mps, speed_limit_mps);
  u.y() = std::clamp(u.y(), -speed_limit_mps, speed_limit_mps);
  return u;
}

}  // namespace vantage::core
