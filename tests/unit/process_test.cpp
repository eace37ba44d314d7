#include "common/process.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace vantage::process {
namespace {

// Runs `body` in a child process with the stop handler installed; returns its wait status.
template <typename Body>
int InChild(Body body) {
  const pid_t pid = fork();
  if (pid == 0) {
    InstallStopHandler();
    body();
    _exit(99);
  }
  int st = 0;
  waitpid(pid, &st, 0);
  return st;
}

TEST(Process, AnAbortStaysAnAbort) {
  const int st = InChild([] { std::abort(); });
  ASSERT_TRUE(WIFSIGNALED(st));
  EXPECT_EQ(WTERMSIG(st), SIGABRT);
}

// A crash never reads as success: a node that completes its work and then aborts (Fast DDS
// asserting while the process winds down) dies of SIGABRT under RunNode, so the launcher names
// the crash. Before, an abort after the coordinator's run record was complete exited 0.
TEST(Process, ANodeThatAbortsAfterItsWorkIsDoneDiesOfTheAbort) {
  struct Node {
    explicit Node(int) {}
    int Run() {
      std::fprintf(stderr, "results written\n");
      std::abort();
    }
  };
  const int st = InChild([] { RunNode<Node>(0); });
  ASSERT_TRUE(WIFSIGNALED(st)) << (WIFEXITED(st) ? WEXITSTATUS(st) : -1);
  EXPECT_EQ(WTERMSIG(st), SIGABRT);
  struct Done {
    explicit Done(int) {}
    ~Done() { std::abort(); }  // the abort in the node's teardown
    int Run() { return kExitOk; }
  };
  const int torn = InChild([] { RunNode<Done>(0); });
  ASSERT_TRUE(WIFSIGNALED(torn));
  EXPECT_EQ(WTERMSIG(torn), SIGABRT);
}

TEST(Process, AChildDiesWithItsParent) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t middle = fork();
  if (middle == 0) {  // parent of the grandchild; dies at once after reporting its pid
    const pid_t me = getpid();
    const pid_t grandchild = fork();
    if (grandchild == 0) {
      DieWithParent(me);
      pause();  // until SIGKILL
      _exit(0);
    }
    (void)!write(fds[1], &grandchild, sizeof grandchild);
    usleep(100000);  // let the grandchild reach prctl
    _exit(0);
  }
  close(fds[1]);
  pid_t grandchild = -1;
  ASSERT_EQ(read(fds[0], &grandchild, sizeof grandchild), static_cast<ssize_t>(sizeof grandchild));
  waitpid(middle, nullptr, 0);
  bool gone = false;
  for (int i = 0; i < 500 && !gone; ++i) {  // up to 5 s; it goes within milliseconds
    gone = kill(grandchild, 0) != 0;
    if (!gone) {
      char path[64];
      std::snprintf(path, sizeof path, "/proc/%d/stat", grandchild);
      if (FILE* f = std::fopen(path, "r")) {  // a zombie waiting for init to reap it is gone too
        char buf[256] = {};
        const std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
        std::fclose(f);
        const char* close = std::strrchr(buf, ')');
        gone = n > 0 && close != nullptr && close[1] == ' ' && close[2] == 'Z';
      }
    }
    if (!gone) usleep(10000);
  }
  EXPECT_TRUE(gone);
  if (!gone) kill(grandchild, SIGKILL);
}

}  // namespace
}  // namespace vantage::process

#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/file_io.hpp"

namespace vantage::io {
namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// /dev/full fails every write with ENOSPC, as a full disk does: the error names the path.
TEST(FileIo, AFullDiskIsAnErrorNamingThePath) {
  OutputFile f("/dev/full", true);
  try {
    for (int i = 0; i < 100000; ++i)
      f.Write("0123456789abcdef,0123456789abcdef\n");  // past the buffer
    f.Flush();
    ADD_FAILURE() << "wrote to /dev/full without an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write /dev/full: "), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
}

// The results file (--results): every key reported so far, whole after each report; nothing
// without a file; a file that cannot be written is no crash.
TEST(Process, ResultsAreWrittenWholeAfterEachReport) {
  const std::string dir = ::testing::TempDir() + "/vantage_results_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/agent_2.results.json";
  process::Report("counts", {{"dropped", 9}});  // no file set yet: nothing written
  EXPECT_FALSE(std::filesystem::exists(file));
  process::SetResultsFile(file);
  process::Report("counts", {{"dropped", 3}, {"lost_on_receipt", 1}, {"repairs", 7}});
  EXPECT_EQ(
      nlohmann::json::parse(Slurp(file)),
      nlohmann::json::parse(R"({"counts": {"dropped": 3, "lost_on_receipt": 1, "repairs": 7}})"));
  process::Report("real_time", {{"role", "agent"}});
  process::Report("counts", {{"dropped", 4}});  // a key reported again is replaced
  EXPECT_EQ(nlohmann::json::parse(Slurp(file)),
            nlohmann::json::parse(R"({"counts": {"dropped": 4}, "real_time": {"role": "agent"}})"));
  process::SetResultsFile(dir + "/no/such/dir/x.json");
  EXPECT_NO_THROW(process::Report("counts", {{"dropped", 5}}));
  process::SetResultsFile("");
  std::filesystem::remove_all(dir);
}

TEST(FileIo, AtomicWriteReplacesWholeOrNotAtAll) {
  const std::string dir = ::testing::TempDir() + "/vantage_file_io";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/summary.json";
  WriteFileAtomic(path, "old\n");
  WriteFileAtomic(path, "new\n");
  EXPECT_EQ(Slurp(path), "new\n");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  // A directory that cannot hold the file: an error, and the old file is untouched.
  EXPECT_THROW(WriteFileAtomic(dir + "/missing/summary.json", "x"), std::runtime_error);
  EXPECT_EQ(Slurp(path), "new\n");
  OutputFile csv(dir + "/m.csv", false);
  csv.Write("a,b\n");
  csv.Write("1,2\n");
  EXPECT_EQ(csv.size(), 8);
  csv.Close();
  EXPECT_EQ(Slurp(dir + "/m.csv"), "a,b\n1,2\n");
  OutputFile again(dir + "/m.csv", true);
  EXPECT_EQ(again.size(), 8);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vantage::io

#include "common/repair.hpp"

namespace vantage::lockstep {
namespace {

TEST(RepairTimer, BacksOffFromTheFirstWaitToTheCapAndResetsOnProgress) {
  using namespace std::chrono_literals;
  RepairTimer r(20ms, 250ms, 2000ms);
  const auto t0 = RepairTimer::Clock::now();
  r.Progress(t0);  // no pace known yet: the first wait is the longest
  EXPECT_EQ(r.first_wait(), 250ms);
  EXPECT_FALSE(r.Due(t0 + 249ms));
  EXPECT_TRUE(r.Due(t0 + 250ms));  // then 500 ms
  EXPECT_FALSE(r.Due(t0 + 749ms));
  EXPECT_TRUE(r.Due(t0 + 750ms));   // then 1000 ms
  EXPECT_TRUE(r.Due(t0 + 1750ms));  // then 2000 ms (the cap)
  EXPECT_FALSE(r.Due(t0 + 3749ms));
  EXPECT_TRUE(r.Due(t0 + 3750ms));  // still 2000 ms
  EXPECT_TRUE(r.Due(t0 + 5750ms));
  EXPECT_EQ(r.count(), 5u);
}

// Renewal is due once a stretch without progress, at its kRenewAfter-th repair, and a
// progress starts the count again.
TEST(RepairTimer, RenewalIsDueAtTheFourthRepairWithoutProgress) {
  using namespace std::chrono_literals;
  RepairTimer r(20ms, 20ms, 40ms);
  auto t = RepairTimer::Clock::now();
  r.Progress(t);
  std::vector<int> renew_at;
  for (int i = 1; i <= 9; ++i) {
    t += 40ms;
    ASSERT_TRUE(r.Due(t));
    if (r.RenewDue()) renew_at.push_back(i);
  }
  EXPECT_EQ(renew_at, (std::vector<int>{4}));
  r.Progress(t);
  EXPECT_FALSE(r.RenewDue());
  for (int i = 1; i <= 3; ++i) {
    t += 40ms;
    ASSERT_TRUE(r.Due(t));
    EXPECT_FALSE(r.RenewDue()) << i;
  }
}

TEST(RepairTimer, TheFirstWaitFollowsThePaceOfTheRun) {
  using namespace std::chrono_literals;
  RepairTimer r(20ms, 250ms, 2000ms);
  auto t = RepairTimer::Clock::now();
  r.Progress(t);
  for (int i = 0; i < 50; ++i) r.Progress(t += 1ms);  // 1 ms ticks: 8 ms, raised to the floor
  EXPECT_EQ(r.first_wait(), 20ms);
  EXPECT_FALSE(r.Due(t + 19ms));
  EXPECT_TRUE(r.Due(t + 20ms));
  for (int i = 0; i < 200; ++i) r.Progress(t += 10ms);  // 10 ms ticks: 8 × 10 = 80 ms
  EXPECT_NEAR(static_cast<double>(r.first_wait().count()), 80.0, 1.0);
  for (int i = 0; i < 100; ++i)
    r.Progress(t += (i % 3 == 0 ? 300ms : 10ms));  // repaired ticks do not count
  EXPECT_NEAR(static_cast<double>(r.first_wait().count()), 80.0, 9.0);
  for (int i = 0; i < 200; ++i) r.Progress(t += 100ms);  // slow ticks: capped at 250 ms
  EXPECT_EQ(r.first_wait(), 250ms);
  EXPECT_FALSE(r.Due(t + 249ms));
  EXPECT_TRUE(r.Due(t + 250ms));
}

TEST(LastRounds, KeepsTheLastTwoTicksAsSentAndAReplacedRoundWhole) {
  LastRounds<int> r;
  for (std::int64_t t = 1; t <= 3; ++t)
    for (int d = 1; d <= 2; ++d) r.Add(t, d, static_cast<int>(10 * t + d));
  std::vector<std::pair<int, int>> got;
  r.Resend([&](int drone, int m) { got.emplace_back(drone, m); });
  EXPECT_EQ(got, (std::vector<std::pair<int, int>>{
                     {1, 21}, {2, 22}, {1, 31}, {2, 32}}));  // tick 1 is gone
  r.Clear(3);
  r.Add(3, 2, 99);
  got.clear();
  r.Resend([&](int drone, int m) { got.emplace_back(drone, m); });
  EXPECT_EQ(got, (std::vector<std::pair<int, int>>{{1, 21}, {2, 22}, {2, 99}}));
}

}  // namespace
}  // namespace vantage::lockstep
