// Imperfect links on request (scenario `network:`): samples a reader takes are dropped on
// receipt with probability `loss`, from a seeded generator, on the chosen topics. This kernel
// has no netem, so loss is imposed here, in the DDS layer, after Fast DDS delivered the sample
// — which is exactly a lost sample for the application: reliable QoS will not bring it back,
// and the lockstep's repair (a process that waits too long re-sends its last outputs) must.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vantage::dds {

/// Turns loss on for this process from now on. `process` ("simulator", "agent-2", ...) is mixed
/// into the seed, so every process draws its own sequence. topics: names without "vantage/"
/// ("pose", "agent_state", ...); empty = every topic. loss 0 turns it off.
void SetImpairment(double loss, std::uint64_t seed, const std::vector<std::string>& topics, const std::string& process);

/// True when the sample just taken on `topic` ("vantage/pose") is to be dropped. Thread-safe.
bool DropOnReceipt(const std::string& topic);

/// Samples dropped so far by DropOnReceipt in this process.
std::uint64_t ImpairedDrops();

}  // namespace vantage::dds
