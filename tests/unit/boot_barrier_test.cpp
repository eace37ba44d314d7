// The start-up barrier's rule (common/boot_barrier.hpp), on a clock the test moves by hand.
#include "common/boot_barrier.hpp"

#include <gtest/gtest.h>

namespace vantage {
namespace {

using D = BootBarrier::Decision;
using std::chrono::milliseconds;
using std::chrono::seconds;

const BootBarrier::Clock::time_point t0{};

TEST(BootBarrier, EveryoneReadyStartsAtOnce) {
  BootBarrier b(3, seconds(30), seconds(10), t0);
  EXPECT_EQ(b.Decide(t0), D::kWait);
  b.Ready(2, t0 + seconds(1));
  b.Ready(1, t0 + seconds(1));
  EXPECT_EQ(b.Decide(t0 + seconds(2)), D::kWait);
  b.Ready(3, t0 + seconds(2));
  EXPECT_EQ(b.Decide(t0 + seconds(2)), D::kEveryone);
  EXPECT_TRUE(b.missing().empty());
}

TEST(BootBarrier, OneThatNeverComesIsLeftBehindAfterTheBootWait) {
  BootBarrier b(3, seconds(30), seconds(10), t0);
  b.Ready(1, t0 + seconds(1));
  b.Ready(3, t0 + seconds(2));
  // The wait counts from the last agent that came (t = 2 s), not from the start.
  EXPECT_EQ(b.Decide(t0 + seconds(12)), D::kWait);
  EXPECT_EQ(b.Decide(t0 + seconds(12) + milliseconds(1)), D::kWithoutMissing);
  EXPECT_EQ(b.missing(), (std::set<int>{2}));
  EXPECT_EQ(b.missing_list(), " 2");
}

TEST(BootBarrier, AgentsStillArrivingKeepTheWaitOpen) {
  // 64 agents, one every 9 s of a slow host: no gap reaches the 10 s boot wait, so none is left
  // behind although the start takes far longer than 10 s; the time-out still bounds it.
  const int n = 64;
  BootBarrier b(n, seconds(1000), seconds(10), t0);
  for (int i = 1; i <= n; ++i) {
    const auto now = t0 + seconds(9 * i);
    EXPECT_EQ(b.Decide(now - milliseconds(1)), D::kWait) << "before agent " << i;
    b.Ready(i, now);
  }
  EXPECT_EQ(b.Decide(t0 + seconds(9 * n)), D::kEveryone);
}

TEST(BootBarrier, TheTimeOutEndsTheWaitWithWhoeverCame) {
  BootBarrier b(4, seconds(30), seconds(10), t0);
  for (int i = 1; i <= 3; ++i) b.Ready(i, t0 + seconds(8 * i));  // 8, 16, 24 s: never a 10 s gap
  EXPECT_EQ(b.Decide(t0 + seconds(30)), D::kWait);
  EXPECT_EQ(b.Decide(t0 + seconds(30) + milliseconds(1)), D::kWithoutMissing);
  EXPECT_EQ(b.missing(), (std::set<int>{4}));
}

TEST(BootBarrier, NobodyReadyIsATimeOut) {
  BootBarrier b(2, seconds(30), seconds(10), t0);
  EXPECT_EQ(b.Decide(t0 + seconds(29)), D::kWait);  // the boot wait needs someone to have come
  EXPECT_EQ(b.Decide(t0 + seconds(31)), D::kTimedOut);
  EXPECT_EQ(b.missing_list(), " 1 2");
}

TEST(BootBarrier, RepeatsAndForeignIdsDoNotCount) {
  BootBarrier b(2, seconds(30), seconds(10), t0);
  b.Ready(1, t0 + seconds(1));
  b.Ready(1, t0 + seconds(9));  // a repeat of agent 1's ready state is no new agent
  EXPECT_FALSE(b.Ready(0, t0 + seconds(9)));
  EXPECT_FALSE(b.Ready(3, t0 + seconds(9)));
  EXPECT_EQ(b.Decide(t0 + seconds(11) + milliseconds(1)), D::kWithoutMissing);
  EXPECT_EQ(b.ready(), (std::set<int>{1}));
}

}  // namespace
}  // namespace vantage
