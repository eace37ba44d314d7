// DDS domain ids for a test process that no other test process on this machine holds while it
// runs, so that two suites at once (two checkouts, or ctest -j) never share a domain.
//
// The ids [first, first + blocks·size) are cut into `blocks` blocks of `size`; a process takes
// the first free block from pid % blocks on, free meaning that nobody holds an exclusive flock on
// $TMPDIR/vantage-test-domains-FIRST-SIZE-K.lock. The lock is held for the life of the process
// and the kernel drops it however the process ends (SIGKILL too); it is not inherited by the
// programs a test starts (O_CLOEXEC). When every block is held, the pid's block is shared, and
// the process says so.
//
// The ranges in use (keep them apart; one range, one block size):
//   100..219  launch_integration_test and lockstep_bench: 6 blocks of 20
//   220..223  dds_test: 4 blocks of 1
//   4..99     the Python tests and the fault campaign: 24 blocks of 4
//             (deploy/tools/vantage_python.py, reserved_domains; install_test.sh alike)
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

namespace vantage::test_domains {

inline int ReservedDomainBlock(int first, int size, int blocks) {
  static std::mutex mu;
  static std::map<std::tuple<int, int, int>, int> held;  // per range, once per process
  std::lock_guard<std::mutex> lock(mu);
  if (const auto it = held.find({first, size, blocks}); it != held.end()) return it->second;
  const std::string dir = std::filesystem::temp_directory_path().string();
  const int start = getpid() % blocks;
  int base = -1;
  for (int i = 0; i < blocks && base < 0; ++i) {
    const int k = (start + i) % blocks;
    const std::string path = dir + "/vantage-test-domains-" + std::to_string(first) + "-" +
                             std::to_string(size) + "-" + std::to_string(k) + ".lock";
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      base = first + k * size;  // fd stays open: the block is held until the process ends
    } else {
      ::close(fd);
    }
  }
  if (base < 0) {
    std::fprintf(stderr,
                 "test domains: all %d blocks of %d from %d are held by other test processes; "
                 "sharing block %d\n",
                 blocks, size, first, start);
    base = first + start * size;
  }
  held[{first, size, blocks}] = base;
  return base;
}

}  // namespace vantage::test_domains
