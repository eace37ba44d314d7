// Uses each exported layer of an installed vantage: the core (a grid's cell centre, by hand),
// the support layer (the installed paper scenario: three drones, Shimizu et al. 2022, Sec. VI)
// and the DDS layer (one clock sample written and read back over loopback on domain argv[2]).
// Exit 0 only when every value is the expected one.
#include <chrono>
#include <cstdio>
#include <string>

#include "common/core/geometry.hpp"
#include "common/dds/convert.hpp"
#include "common/dds/participant.hpp"
#include "common/scenario.hpp"
#include "vantagePubSubTypes.h"

int main(int argc, char** argv) {
  using namespace vantage;  // (dds:: stays qualified: Fast DDS declares a ::dds too)
  if (argc != 3) {
    std::fprintf(stderr, "usage: consumer SCENARIO DOMAIN\n");
    return 2;
  }
  // 5 × 2 cells of 2 m over [0, 10] × [0, 4]: cell (1, 1) is centred at (3, 3).
  const core::Grid2D grid({0.0, 10.0}, {0.0, 4.0}, 2.0, 2.0);
  if (grid.size() != 10 || grid.Centre(1, 1).x() != 3.0 || grid.Centre(1, 1).y() != 3.0) {
    std::fprintf(stderr, "core: grid %d cells, centre (%g, %g)\n", grid.size(),
                 grid.Centre(1, 1).x(), grid.Centre(1, 1).y());
    return 1;
  }
  const config::Scenario s = config::LoadScenarioFile(argv[1]);
  if (s.drone_count() != 3) {
    std::fprintf(stderr, "support: %s has %d drones, expected 3\n", argv[1], s.drone_count());
    return 1;
  }
  const int domain = std::stoi(argv[2]);
  vantage::dds::Participant a(domain, "consumer-writer"), b(domain, "consumer-reader");
  vantage::dds::Notifier n;
  vantage::dds::Reader<vantage::msg::ClockPubSubType> r(b, "consumer/clock",
                                                        vantage::dds::qos::Clock(), &n);
  vantage::dds::Writer<vantage::msg::ClockPubSubType> w(a, "consumer/clock",
                                                        vantage::dds::qos::Clock());
  w.Write(
      vantage::dds::ToMsg(vantage::dds::ClockData{42, 4.2, vantage::dds::RunState::kRunning, 3}));
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < end) {
    for (auto& sample : r.Drain()) {
      if (sample.msg.tick() == 42) {
        std::printf("consumer: core, support and dds layers work from the installed package\n");
        return 0;
      }
    }
    n.WaitFor(std::chrono::milliseconds(50));
  }
  std::fprintf(stderr, "dds: the clock sample did not come back within 20 s\n");
  return 1;
}
