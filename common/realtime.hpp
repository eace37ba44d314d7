// Real-time mode's small parts (DESIGN.md, Time; `time.mode: real_time`), shared by the
// real-time drivers of both missions (simulator/realtime_simulator.cpp,
// simulator/realtime_cao_simulator.cpp, agent/realtime_agent.cpp, agent/realtime_cao_agent.cpp,
// coordinator/realtime_coordinator.cpp; the cao mission's coordinator is its lockstep one).
//
// Time: the simulator's physics step s is the mission's clock, t = s / time.physics_hz
// (simulated seconds); every pose carries the step it was taken at, every command the step of
// the pose it was computed from, every patch the step of the last pose folded into it. On the
// wall clock, t advances time.rate simulated seconds per second. An age is simulated time: at
// rate 10 a 20 ms link delay is a 200 ms age, which is what the controller lives with.
//
// Ages are measured from what the stamps and the receipt times say, never from another
// process's clock: an agent's pose age is the time since Fast DDS delivered the pose (which
// includes every delay network.latency_ms/jitter_ms imposed, but not the DDS transport itself,
// 0.1–1 ms on one host); its patch age is the pose's stamp plus that age minus the patch's stamp;
// the simulator's command age is its own step minus the command's stamp (the whole loop: pose
// out, agent, command back).
//
// The collision margin (the delay-robust barrier, derived): an agent computes u at sim time t_c
// from positions measured at t_m = t_c − a (a: the pose age). The command reaches the simulator
// ℓ later and is flown until the next one replaces it, dt + ℓ after that, but never beyond
// time.command_timeout_s T_o from t_m (the simulator then holds the drone). So a command
// decides motion up to min(a + ℓ + dt, T_o) after the positions it saw; taking the command's
// way back as long as the pose's way out (ℓ = a: a symmetric link), that is
// τ = min(2a + dt, T_o). Over τ each drone of a pair moves at most √2·v·τ (the box |u_x|,
// |u_y| ≤ v), so the pair's true distance differs from the measured one by at most 2√2·v·τ.
// The barrier of (Shimizu et al. 2022, eq. 10) is therefore written for d_ca + 2√2·v·τ on the
// measured positions: while it holds there, the true distance stays ≥ d_ca. Its assumptions:
// both drones of the pair obey such a barrier, their data are no older than the a it was
// computed with, and the link is symmetric. A drone whose agent is lost hovers (zero speed),
// which only helps. The boundary barrier likewise keeps v·τ from the field's edge (one drone,
// each axis of the box). Where the loop takes longer than T_o, commands time out and drones hover
// between them: the barrier no longer shapes that motion, and the simulator's safety filter
// (safety_filter.hpp) is what keeps d_ca (its refusals are counted).
//
// With the velocity tracker (dynamics.model: velocity_tracker, angle_aware.hpp) a drone does
// not stop when its command does: flying at v it still goes v·τ + v²/(2a) per axis (the lag,
// plus the acceleration limit). That stopping time is added to τ in both margins.
#pragma once

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "common/process.hpp"

namespace vantage::realtime {

using Clock = std::chrono::steady_clock;

/// The loop time τ = min(2·age + dt, timeout) of the header: how long after the positions it saw
/// a command may still decide the motion.
inline double LoopTime(double age_s, double dt_s, double timeout_s) {
  return std::min(2.0 * std::max(0.0, age_s) + dt_s, timeout_s);
}

/// The margin the boundary barrier keeps from the field's edge: v·(τ + lag) (one drone, each
/// axis); `lag_s`: the dynamics' stopping time (VelocityTracker::StoppingTime; 0: the paper's).
inline double FenceMargin(double speed_limit_mps, double age_s, double dt_s, double timeout_s,
                          double lag_s = 0.0) {
  return speed_limit_mps * (LoopTime(age_s, dt_s, timeout_s) + lag_s);
}

/// The margin added to d_ca for data `age_s` old, a control period `dt_s` and the command
/// time-out `timeout_s` (header): 2√2·v·(min(2·age + dt, timeout) + lag).
inline double CollisionMargin(double speed_limit_mps, double age_s, double dt_s, double timeout_s,
                              double lag_s = 0.0) {
  return 2.0 * std::sqrt(2.0) * speed_limit_mps * (LoopTime(age_s, dt_s, timeout_s) + lag_s);
}

/// The same margin in 3-D (the cao mission's robots, a speed box of v per axis in x, y and z):
/// each robot moves at most √3·v·τ, a pair closes by at most 2√3·v·τ.
inline double CollisionMargin3D(double speed_limit_mps, double age_s, double dt_s,
                                double timeout_s) {
  return 2.0 * std::sqrt(3.0) * speed_limit_mps * LoopTime(age_s, dt_s, timeout_s);
}

/// Simulated seconds since `start` on this process's wall clock at `rate`.
class SimClock {
 public:
  SimClock(double rate, Clock::time_point start = Clock::now()) : rate_(rate), start_(start) {}
  double Now(Clock::time_point now = Clock::now()) const {
    return rate_ * std::chrono::duration<double>(now - start_).count();
  }
  /// The wall time at which the simulated time reaches t_s.
  Clock::time_point WallAt(double t_s) const {
    return start_ +
           std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t_s / rate_));
  }
  /// Simulated seconds in a wall duration.
  double Sim(Clock::duration d) const { return rate_ * std::chrono::duration<double>(d).count(); }

 private:
  double rate_;
  Clock::time_point start_;
};

/// A sample of values (ages, periods) for its quantiles: nearest rank, q·n rounded up.
class Quantiles {
 public:
  void Add(double x) {
    values_.push_back(x);
    sorted_ = false;
  }
  std::size_t count() const { return values_.size(); }
  /// The q-quantile (0 < q ≤ 1); NaN when empty.
  double At(double q) {
    if (values_.empty()) return std::nan("");
    if (!sorted_) std::sort(values_.begin(), values_.end());
    sorted_ = true;
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values_.size())));
    return values_[std::clamp<std::size_t>(rank, 1, values_.size()) - 1];
  }
  /// {"p50": ..., "p99": ..., "max": ...} scaled by `scale` (1000: seconds to ms); nulls when
  /// empty.
  nlohmann::json Summary(double scale = 1000.0) {
    if (values_.empty())
      return {{"p50", nullptr}, {"p99", nullptr}, {"max", nullptr}, {"count", 0}};
    return {{"p50", scale * At(0.5)},
            {"p99", scale * At(0.99)},
            {"max", scale * At(1.0)},
            {"count", count()}};
  }

 private:
  std::vector<double> values_;
  bool sorted_ = true;
};

/// The prefix of the line each real-time process logs at its end, with a JSON object after it
/// (for a reader of the log); the same object is the `real_time` entry of the process's results
/// file (process::Report), which vantage-launch gathers into summary.json (`real_time`).
inline constexpr const char* kFiguresPrefix = "real-time figures: ";

inline void LogFigures(const nlohmann::json& figures) {
  spdlog::info("{}{}", kFiguresPrefix, figures.dump());
  process::Report("real_time", figures);
}

}  // namespace vantage::realtime
