// Real time's small parts (common/realtime.hpp): the quantiles every process reports, the
// collision margin, the simulated clock.
#include "common/realtime.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace vantage::realtime {
namespace {

// Nearest rank: the smallest value with at least q·n values at or below it — checked by
// counting, over random samples with ties.
TEST(Quantiles, AreTheNearestRankByCounting) {
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> value(0, 40), size(1, 300);
  for (int trial = 0; trial < 200; ++trial) {
    Quantiles qs;
    std::vector<double> v(static_cast<std::size_t>(size(rng)));
    for (double& x : v) {
      x = value(rng) * 0.5;
      qs.Add(x);
    }
    for (const double q : {0.01, 0.5, 0.9, 0.99, 1.0}) {
      const double got = qs.At(q);
      const auto at_or_below =
          std::count_if(v.begin(), v.end(), [&](double x) { return x <= got; });
      const auto below = std::count_if(v.begin(), v.end(), [&](double x) { return x < got; });
      EXPECT_GE(static_cast<double>(at_or_below), q * v.size() - 1e-9) << "q " << q;
      EXPECT_LT(static_cast<double>(below), q * v.size())
          << "q " << q;  // nothing smaller qualifies
      EXPECT_NE(std::find(v.begin(), v.end(), got), v.end());
    }
    EXPECT_EQ(qs.At(1.0), *std::max_element(v.begin(), v.end()));
  }
  Quantiles empty;
  EXPECT_TRUE(std::isnan(empty.At(0.5)));
  EXPECT_TRUE(empty.Summary()["p99"].is_null());
}

// 2√2·v·min(2a + dt, T_o), by hand: v = 0.5, dt = 0.05, T_o = 0.25.
TEST(CollisionMargin, IsTheWorstPairDriftOverTheLoop) {
  EXPECT_NEAR(CollisionMargin(0.5, 0.02, 0.05, 0.25), 2.0 * std::sqrt(2.0) * 0.5 * 0.09, 1e-15);
  EXPECT_NEAR(CollisionMargin(0.5, 0.0, 0.05, 0.25), 0.0707106781186548, 1e-15);
  EXPECT_NEAR(CollisionMargin(0.5, 0.2, 0.05, 0.25), 0.3535533905932738, 1e-15);  // capped by T_o
  EXPECT_NEAR(CollisionMargin(0.5, -1.0, 0.05, 0.25), CollisionMargin(0.5, 0.0, 0.05, 0.25), 0.0);
  // The tracker's stopping time adds to the loop: 0.1 + 0.5/(2·2) = 0.225 s.
  EXPECT_NEAR(CollisionMargin(0.5, 0.02, 0.05, 0.25, 0.225),
              2.0 * std::sqrt(2.0) * 0.5 * (0.09 + 0.225), 1e-15);
  EXPECT_NEAR(FenceMargin(0.5, 0.02, 0.05, 0.25, 0.225), 0.5 * (0.09 + 0.225), 1e-15);
}

TEST(SimClock, RunsAtItsRate) {
  const auto start = Clock::now();
  const SimClock c(10.0, start);
  EXPECT_DOUBLE_EQ(c.Now(start + std::chrono::milliseconds(250)), 2.5);
  EXPECT_DOUBLE_EQ(c.Sim(std::chrono::milliseconds(5)), 0.05);
  EXPECT_NEAR(c.Now(c.WallAt(7.3)), 7.3, 1e-8);
}

}  // namespace
}  // namespace vantage::realtime
