// Imperfect links on request (scenario `network:`): samples a reader takes are dropped on
// receipt with probability `loss`, from a seeded generator, on the chosen topics. This kernel
// has no netem, so loss is imposed here, in the DDS layer, after Fast DDS delivered the sample
// — which is exactly a lost sample for the application: reliable QoS will not bring it back,
// and the lockstep's repair (a process that waits too long re-sends its last outputs) must.
//
// Latency and jitter (`network.latency_ms`, `network.jitter_ms`): a sample taken on a chosen
// topic is held in the reader's mailbox for latency + U(0, jitter) from its receipt, each sample
// drawing its own delay, so jitter wider than the gap between two samples reorders them (also
// two of one writer, which DDS itself never does: a link that reorders is the harder case).
// The process's one wake-up thread (DelayedWake) notifies the reader's node when a held sample
// falls due, so a delay costs what it says, not a poll period.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace vantage::dds {

class Notifier;

/// Turns loss on for this process from now on. `process` ("simulator", "agent-2", ...) is mixed
/// into the seed, so every process draws its own sequence. topics: names without "vantage/"
/// ("pose", "agent_state", ...); empty = every topic. loss 0 turns it off.
void SetImpairment(double loss, std::uint64_t seed, const std::vector<std::string>& topics,
                   const std::string& process);

/// True when the sample just taken on `topic` ("vantage/pose") is to be dropped. Thread-safe.
bool DropOnReceipt(const std::string& topic);

/// Samples dropped so far by DropOnReceipt in this process.
std::uint64_t ImpairedDrops();

/// Turns latency and jitter on (both in ms, ≥ 0) for the topics chosen by SetImpairment (call it
/// after SetImpairment; 0, 0 turns it off).
void SetDelay(double latency_ms, double jitter_ms);

/// The delay a sample just taken on `topic` is to be held for (zero when off). Thread-safe.
std::chrono::microseconds DelayOnReceipt(const std::string& topic);

/// A notifier that may be woken later: the reader owns it and clears it when it goes, so a
/// wake-up that falls due after the reader is gone does nothing.
struct WakeTarget {
  std::mutex mutex;
  Notifier* notifier = nullptr;
};

/// SetImpairment and SetDelay from a scenario's network spec (a config::NetworkSpec). In real
/// time the delays are simulated time: held latency / `rate` of wall time, so that a run at
/// time.rate 10 flies the same link as one at rate 1, ten times faster.
template <typename Spec>
void ApplyNetwork(const Spec& n, const std::string& process, double rate = 1.0) {
  SetImpairment(n.loss, n.seed, n.topics, process);
  SetDelay(n.latency_ms / rate, n.jitter_ms / rate);
}

/// Notifies `target` at `when`, from the process's wake-up thread.
void WakeAt(std::chrono::steady_clock::time_point when, const std::shared_ptr<WakeTarget>& target);

}  // namespace vantage::dds
