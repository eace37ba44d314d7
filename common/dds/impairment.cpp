#include "common/dds/impairment.hpp"

#include <algorithm>
#include <atomic>
#include <functional>
#include <mutex>
#include <random>

namespace vantage::dds {
namespace {

struct State {
  std::mutex mutex;
  std::atomic<bool> on{false};
  double loss = 0.0;
  std::vector<std::string> topics;
  std::mt19937_64 rng;
  std::atomic<std::uint64_t> dropped{0};
};

State& Impairment() {
  static State s;
  return s;
}

}  // namespace

void SetImpairment(double loss, std::uint64_t seed, const std::vector<std::string>& topics, const std::string& process) {
  State& s = Impairment();
  std::lock_guard<std::mutex> lock(s.mutex);
  s.loss = loss;
  s.topics.clear();
  for (const auto& t : topics) s.topics.push_back("vantage/" + t);
  s.rng.seed(seed ^ (std::hash<std::string>{}(process) * 0x9E3779B97F4A7C15ull));
  s.on = loss > 0.0;
}

bool DropOnReceipt(const std::string& topic) {
  State& s = Impairment();
  if (!s.on.load(std::memory_order_relaxed)) return false;
  std::lock_guard<std::mutex> lock(s.mutex);
  if (!s.topics.empty() && std::find(s.topics.begin(), s.topics.end(), topic) == s.topics.end()) return false;
  const bool drop = std::uniform_real_distribution<double>(0.0, 1.0)(s.rng) < s.loss;
  if (drop) ++s.dropped;
  return drop;
}

std::uint64_t ImpairedDrops() { return Impairment().dropped.load(); }

}  // namespace vantage::dds
