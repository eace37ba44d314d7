#include "common/core/safety_filter.hpp"

#include <gtest/gtest.h>

#include <random>

#include "common/core/cao_world.hpp"
#include "common/core/terrain.hpp"

namespace vantage::core {
namespace {

const Geofence kFence{{-1.5, 1.5}, {-1.5, 1.5}, 0.5};

bool Inside(const Vec2& q) {
  return q.x() >= -1.5 && q.x() <= 1.5 && q.y() >= -1.5 && q.y() <= 1.5;
}

TEST(SafetyFilter, AStepIntoANeighbourOrOutOfTheFieldHovers) {
  const std::vector<Vec2> p = {{0.0, 0.0}, {0.6, 0.0}, {1.45, 1.0}};
  std::vector<Vec2> next = {
      {0.2, 0.0}, {0.6, 0.0}, {1.55, 1.0}};  // 1 → 0.4 m from 2; 3 leaves the field
  EXPECT_EQ(RefuseUnsafe(p, &next, kFence), 2);
  EXPECT_EQ(next[0], p[0]);
  EXPECT_EQ(next[2], p[2]);
  // Safe steps pass untouched, to the bit.
  std::vector<Vec2> safe = {{-0.05, 0.0}, {0.65, 0.01}, {1.45, 1.02}};
  const std::vector<Vec2> copy = safe;
  EXPECT_EQ(RefuseUnsafe(p, &safe, kFence), 0);
  EXPECT_EQ(safe, copy);
  // A pair already closer than d_ca may move apart, not closer.
  const std::vector<Vec2> close = {{0.0, 0.0}, {0.3, 0.0}};
  std::vector<Vec2> apart = {{-0.05, 0.0}, {0.35, 0.0}}, closer = {{0.05, 0.0}, {0.3, 0.0}};
  EXPECT_EQ(RefuseUnsafe(close, &apart, kFence), 0);
  EXPECT_EQ(RefuseUnsafe(close, &closer, kFence), 1);
}

// Invariant over seeded random teams and random steps (some hostile, as a peer that is not ours
// would send): after the filter no pair is closer than min(d_ca, its distance before), no drone
// that was inside the field has left it, and a step refused is exactly a hover.
TEST(SafetyFilter, NeverLetsAPairCloseBelowDcaNorADroneLeaveTheField) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> pos(-1.5, 1.5), step(-0.2, 0.2);
  int refused = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    const int n = 2 + static_cast<int>(rng() % 6);
    std::vector<Vec2> p(n), next(n);
    for (int i = 0; i < n; ++i) {
      p[i] = {pos(rng), pos(rng)};
      next[i] = p[i] + Vec2(step(rng), step(rng));
    }
    const std::vector<Vec2> asked = next;
    refused += RefuseUnsafe(p, &next, kFence);
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(next[i] == asked[i] || next[i] == p[i]) << trial;
      if (Inside(p[i])) {
        ASSERT_TRUE(Inside(next[i])) << trial << " drone " << i;
      }
      for (int j = i + 1; j < n; ++j) {
        const double before = (p[i] - p[j]).norm(), after = (next[i] - next[j]).norm();
        ASSERT_GE(after, std::min(kFence.d_ca_m - 1e-6, before) - 1e-12)
            << trial << " pair " << i << "," << j;
      }
    }
  }
  EXPECT_GT(refused, 500);  // the random steps did ask for unsafe ones
}

// The terrain mission's filter, over seeded random teams on the paper's uneven boxes with
// random (partly hostile) 3-D steps: from a legal configuration, what passes the filter counts
// no violation (CountViolations, the simulator's own count, is the independent judge), a step
// refused is exactly a hover, and a step that counts nothing passes untouched.
TEST(SafetyFilter, TerrainMissionStepsThatWouldViolateBecomeHovers) {
  TerrainSpec spec;
  spec.kind = TerrainSpec::Kind::kUnevenBoxes;
  spec.seed = 3;
  const HeightMap truth = GenerateTerrain(spec);
  const CaoConstraints c{{0, 10}, {0, 10}, 2.0, 0.1, 0.3};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> xy(0.0, 10.0), z(0.0, 2.0), step(-0.6, 0.6);
  int refused = 0, trials = 0;
  while (trials < 3000) {
    const int n = 2 + static_cast<int>(rng() % 5);
    Configuration from(n), to(n);
    for (int i = 0; i < n; ++i) {
      from[i] = {xy(rng), xy(rng), z(rng)};
      to[i] = from[i] + Vec3(step(rng), step(rng), step(rng));
    }
    // Only legal starting points (each robot clear of the terrain where it is, pairs apart).
    Configuration still = from;
    if (CountViolations(truth, c, from, still) > 0) continue;
    bool apart = true;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) apart = apart && (from[i] - from[j]).norm() >= c.d_r;
    if (!apart) continue;
    ++trials;
    const Configuration asked = to;
    const bool clean = CountViolations(truth, c, from, asked) == 0;
    refused += RefuseUnsafe(truth, c, from, &to);
    ASSERT_EQ(CountViolations(truth, c, from, to), 0) << trials;
    for (int i = 0; i < n; ++i) ASSERT_TRUE(to[i] == asked[i] || to[i] == from[i]) << trials;
    if (clean) {
      ASSERT_EQ(to, asked) << trials;
    }
  }
  EXPECT_GT(refused, 300);  // the random steps did ask for unsafe ones
}

}  // namespace
}  // namespace vantage::core
