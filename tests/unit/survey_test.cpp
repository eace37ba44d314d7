// The lawnmower survey (core/survey.hpp): lanes that overlap as asked, one block per drone, and
// a flight that goes back and forth along its block within the speed box.
#include "common/core/survey.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace vantage::core {
namespace {

SurveySpec Paper() {
  SurveySpec s;
  s.target_x = {-1, 1};
  s.target_y = {-1, 1};
  s.field_x = {-1.5, 1.5};
  s.field_y = {-1.5, 1.5};
  s.footprint_x_m = 1.678;  // 640 px at 80°, 1 m above the floor
  s.footprint_y_m = 1.259;
  s.side_overlap = 0.7;
  s.starts = {{1.0, 0.2}, {-1.0, -0.2}, {0.0, 0.5}};
  return s;
}

TEST(Survey, LanesOverlapAsAskedAndEachDroneFliesOneBlock) {
  for (double side : {0.0, 0.3, 0.7, 0.8}) {
    SurveySpec s = Paper();
    s.side_overlap = side;
    const auto plan = PlanSurvey(s);
    ASSERT_EQ(plan.size(), 3u);
    std::vector<double> lanes;
    for (const auto& w : plan) {
      ASSERT_FALSE(w.empty());
      ASSERT_EQ(w.size() % 2, 0u);
      for (std::size_t i = 0; i < w.size(); i += 2) {
        EXPECT_EQ(w[i].x(), w[i + 1].x());  // a lane runs along y
        EXPECT_NEAR(std::abs(w[i + 1].y() - w[i].y()), 3.0,
                    1e-12);  // box ± half a footprint, clamped to the field
        lanes.push_back(w[i].x());
      }
    }
    std::sort(lanes.begin(), lanes.end());
    EXPECT_EQ(std::set<double>(lanes.begin(), lanes.end()).size(), lanes.size())
        << "a lane flown twice";
    // Neighbouring lanes share at least `side` of a footprint, and the outer ones cover the edges.
    for (std::size_t i = 1; i < lanes.size(); ++i) {
      EXPECT_LE(lanes[i] - lanes[i - 1], s.footprint_x_m * (1 - side) + 1e-12) << side;
    }
    EXPECT_LE(lanes.front() - 0.5 * s.footprint_x_m, -1.0);
    EXPECT_GE(lanes.back() + 0.5 * s.footprint_x_m, 1.0);
  }
  // The leftmost start takes the leftmost block: drone 2 (x = −1), then 3 (x = 0), then 1.
  const auto plan = PlanSurvey(Paper());
  EXPECT_LT(plan[1].front().x(), plan[2].front().x());
  EXPECT_LT(plan[2].front().x(), plan[0].front().x());
  SurveySpec bad = Paper();
  bad.side_overlap = 1.0;
  EXPECT_THROW(PlanSurvey(bad), std::invalid_argument);
}

TEST(Survey, TheFlightGoesBackAndForthWithinTheSpeedBox) {
  SurveyFlight f({{0, 0}, {0, 1}, {0.5, 1}});
  Vec2 p(0.2, -0.3);
  const double v = 0.5, dt = 0.05;
  std::vector<std::size_t> visited;
  for (int k = 0; k < 2000; ++k) {
    const Vec2 u = f.Command(p, v, dt);
    ASSERT_LE(std::abs(u.x()), v + 1e-15);
    ASSERT_LE(std::abs(u.y()), v + 1e-15);
    p += u * dt;
    if (visited.empty() || visited.back() != f.next()) visited.push_back(f.next());
  }
  // 0 → 1 → 2 → 1 → 0 → 1 …: it turns back at both ends.
  ASSERT_GE(visited.size(), 6u);
  EXPECT_EQ((std::vector<std::size_t>(visited.begin(), visited.begin() + 6)),
            (std::vector<std::size_t>{0, 1, 2, 1, 0, 1}));
  EXPECT_GE(f.passes(), 2);
}

}  // namespace
}  // namespace vantage::core
