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

TEST(Process, AnAbortBeforeTheResultsAreSafeStaysAnAbort) {
  const int st = InChild([] { std::abort(); });
  ASSERT_TRUE(WIFSIGNALED(st));
  EXPECT_EQ(WTERMSIG(st), SIGABRT);
}

TEST(Process, AnAbortAfterTheResultsAreSafeExitsWithTheGivenCode) {
  const int ok = InChild([] {
    MarkResultsSafe();
    std::abort();
  });
  ASSERT_TRUE(WIFEXITED(ok));
  EXPECT_EQ(WEXITSTATUS(ok), kExitOk);
  const int three = InChild([] {
    MarkResultsSafe(kExitTimeout);
    std::abort();
  });
  ASSERT_TRUE(WIFEXITED(three));
  EXPECT_EQ(WEXITSTATUS(three), kExitTimeout);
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
