#include "common/dds/impairment.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <queue>
#include <random>
#include <thread>

#include "common/dds/participant.hpp"

namespace vantage::dds {
namespace {

struct State {
  std::mutex mutex;
  std::atomic<bool> on{false};
  double loss = 0.0;
  std::vector<std::string> topics;
  std::mt19937_64 rng;
  std::atomic<std::uint64_t> dropped{0};
  std::atomic<bool> delay_on{false};
  double latency_ms = 0.0, jitter_ms = 0.0;
};

bool Chosen(const State& s, const std::string& topic) {
  return s.topics.empty() || std::find(s.topics.begin(), s.topics.end(), topic) != s.topics.end();
}

// The process's wake-up thread: a heap of (when, target), slept on until the earliest.
class Waker {
 public:
  ~Waker() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  void At(std::chrono::steady_clock::time_point when, std::shared_ptr<WakeTarget> target) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!thread_.joinable()) thread_ = std::thread([this] { Run(); });
      heap_.push({when, std::move(target)});
    }
    cv_.notify_all();
  }

 private:
  struct Entry {
    std::chrono::steady_clock::time_point when;
    std::shared_ptr<WakeTarget> target;
    bool operator>(const Entry& o) const { return when > o.when; }
  };
  void Run() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stop_) {
      if (heap_.empty()) {
        cv_.wait(lock);
        continue;
      }
      const auto when = heap_.top().when;
      if (std::chrono::steady_clock::now() < when) {
        cv_.wait_until(lock, when);
        continue;
      }
      std::shared_ptr<WakeTarget> t = heap_.top().target;
      heap_.pop();
      lock.unlock();
      {
        std::lock_guard<std::mutex> g(t->mutex);
        if (t->notifier != nullptr) t->notifier->Notify();
      }
      lock.lock();
    }
  }
  std::mutex mutex_;
  std::condition_variable cv_;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> heap_;
  bool stop_ = false;
  std::thread thread_;
};

State& Impairment() {
  static State s;
  return s;
}

}  // namespace

void SetImpairment(double loss, std::uint64_t seed, const std::vector<std::string>& topics,
                   const std::string& process) {
  State& s = Impairment();
  std::lock_guard<std::mutex> lock(s.mutex);
  s.loss = loss;
  s.topics.clear();
  for (const auto& t : topics) s.topics.push_back("vantage/" + t);
  s.rng.seed(seed ^ (std::hash<std::string>{}(process)*0x9E3779B97F4A7C15ull));
  s.on = loss > 0.0;
}

bool DropOnReceipt(const std::string& topic) {
  State& s = Impairment();
  if (!s.on.load(std::memory_order_relaxed)) return false;
  std::lock_guard<std::mutex> lock(s.mutex);
  if (!Chosen(s, topic)) return false;
  const bool drop = std::uniform_real_distribution<double>(0.0, 1.0)(s.rng) < s.loss;
  if (drop) ++s.dropped;
  return drop;
}

std::uint64_t ImpairedDrops() { return Impairment().dropped.load(); }

void SetDelay(double latency_ms, double jitter_ms) {
  State& s = Impairment();
  std::lock_guard<std::mutex> lock(s.mutex);
  s.latency_ms = std::max(0.0, latency_ms);
  s.jitter_ms = std::max(0.0, jitter_ms);
  s.delay_on = s.latency_ms > 0.0 || s.jitter_ms > 0.0;
}

std::chrono::microseconds DelayOnReceipt(const std::string& topic) {
  State& s = Impairment();
  if (!s.delay_on.load(std::memory_order_relaxed)) return std::chrono::microseconds(0);
  std::lock_guard<std::mutex> lock(s.mutex);
  if (!Chosen(s, topic)) return std::chrono::microseconds(0);
  const double ms =
      s.latency_ms +
      (s.jitter_ms > 0.0 ? std::uniform_real_distribution<double>(0.0, s.jitter_ms)(s.rng) : 0.0);
  return std::chrono::microseconds(static_cast<std::int64_t>(ms * 1000.0));
}

void WakeAt(std::chrono::steady_clock::time_point when, const std::shared_ptr<WakeTarget>& target) {
  static Waker waker;
  waker.At(when, target);
}

}  // namespace vantage::dds
