// What one forged GAP datagram costs the process that receives it (docs/faults.md, Still open):
// Fast DDS 2.9.1 walks a GAP's range one sequence number at a time while it holds the reader's
// lock, so the reader — and every sample that arrives on the same socket — waits. Measured as the
// time from the forged GAP (1 .. R − 1 for a writer at sequence number 10) until a sample of a
// second writer on the same topic reaches the same reader. Loopback, domain 228; one measurement
// per R, without vantage's filter (guard:0, Fast DDS as it is) and with it (guard:1: the GAP is
// dropped).
//   build/bench/gap_cost_bench
#include <benchmark/benchmark.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <chrono>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <set>
#include <string>
#include <thread>

#include "common/dds/convert.hpp"
#include "common/dds/participant.hpp"
#include "tests/integration/gap_forger.hpp"
#include "vantagePubSubTypes.h"

namespace {

using namespace vantage::dds;
using Clock = std::chrono::steady_clock;
constexpr int kDomain = 228;

void BM_ForgedGapStallsTheReader(benchmark::State& state) {
  namespace fdds = eprosima::fastdds::dds;
  const auto range = static_cast<std::uint32_t>(state.range(0));
  const bool guarded = state.range(1) != 0;  // vantage's filter (common/dds/rtps_guard.hpp) on
  TransportOptions options;
  options.rtps_guard = guarded;
  vantage::testing::GapForger forger;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  auto* listener = vantage::testing::JoinAsListener(kDomain, "forger", &forger);
  {
    // Names and topic of this run alone: the forger must not aim at a participant of an earlier
    // one.
    const std::string run = std::to_string(range) + (guarded ? "g" : "");
    Participant a(kDomain, "gap-writer-" + run, options), b(kDomain, "gap-reader-" + run, options),
        c(kDomain, "probe-writer-" + run, options);
    const std::string topic = "gap_bench/" + run;
    Notifier n;
    Reader<vantage::msg::ClockPubSubType> r(b, topic, qos::Lockstep(), &n);
    Writer<vantage::msg::ClockPubSubType> w(a, topic, qos::Lockstep());
    Writer<vantage::msg::ClockPubSubType> probe(c, topic, qos::Lockstep());
    std::set<std::int64_t> got;
    auto wait_for = [&](std::int64_t tick, std::chrono::seconds limit) {
      const auto end = Clock::now() + limit;
      while (Clock::now() < end) {
        for (auto& s : r.Drain()) got.insert(s.msg.tick());
        if (got.count(tick)) return true;
        n.WaitFor(std::chrono::milliseconds(1));
      }
      return false;
    };
    for (int k = 1; k <= 10; ++k) w.Write(ToMsg(ClockData{k, 0.0, RunState::kRunning, 1}));
    probe.Write(
        ToMsg(ClockData{-1, 0.0, RunState::kRunning, 1}));  // the probe's writer matched too
    if (!wait_for(10, std::chrono::seconds(20)) || !wait_for(-1, std::chrono::seconds(20))) {
      state.SkipWithError("the writers' samples did not arrive");
    }
    for (auto _ : state) {
      int sent = 0;
      for (int i = 0; i < 500 && sent == 0; ++i) {  // the forger must have discovered the writer
        sent = forger.Forge("gap-writer-" + run, {topic}, {"gap-reader-" + run}, range);
        if (sent == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      const auto t0 = Clock::now();
      probe.Write(ToMsg(ClockData{-7, 0.0, RunState::kRunning, 1}));
      if (sent == 0 || !wait_for(-7, std::chrono::seconds(300))) {
        state.SkipWithError("no GAP sent, or the probe never arrived");
        break;
      }
      state.SetIterationTime(std::chrono::duration<double>(Clock::now() - t0).count());
      // Without the filter the GAP takes effect (the writer's next sample is skipped); with it,
      // it is dropped and the next sample arrives.
      w.Write(ToMsg(ClockData{11, 0.0, RunState::kRunning, 1}));
      const bool arrived = wait_for(11, std::chrono::seconds(guarded ? 20 : 1));
      if (!guarded && arrived) state.SkipWithError("the forged GAP had no effect");
      if (guarded && !arrived) state.SkipWithError("the filter let the forged GAP through");
    }
  }
  factory->delete_participant(listener);
  state.counters["seq_numbers"] = range - 1;
}
BENCHMARK(BM_ForgedGapStallsTheReader)
    ->ArgNames({"range", "guard"})
    ->Args({10'000, 0})
    ->Args({100'000, 0})
    ->Args({300'000, 0})
    ->Args({1'000'000, 0})
    ->Args({3'000'000, 0})
    ->Args({1'000'000, 1})
    ->Args({1'000'000'000, 1})
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
