// The one place that sees both the generated IDL types and the core types: conversions both
// ways, and the sanitising of every received sample. A sample that is non-finite, out of
// range, for an unknown drone or malformed comes back as nullopt with the reason; the caller
// drops it and counts it (DropCounter), and nothing else happens.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "common/core/camera.hpp"
#include "common/core/controller.hpp"
#include "common/core/importance.hpp"
#include "vantage.h"

namespace vantage::dds {

enum class AgentStatus : std::uint8_t { kStarting = 0, kReady = 1, kRunning = 2, kDone = 3 };
enum class RunState : std::uint8_t { kWaiting = 0, kRunning = 1, kDone = 2, kAborted = 3 };

struct PoseData {
  int drone_id = 0;
  std::int64_t tick = 0;
  core::Vec2 p = core::Vec2::Zero();
  double z = 0.0;
  bool member = true;  ///< in the lockstep set at this tick (the simulator waits for its command)
  /// Every other drone: where it is and whether it is in the lockstep set at this tick; in the
  /// cao mission also its altitude and the waypoint iteration it headed for at the tick before.
  struct Other {
    int id = 0;
    core::Vec2 p = core::Vec2::Zero();
    bool member = true;
    double z = 0.0;
    std::int64_t heading_to = -1;
    bool operator==(const Other&) const = default;
  };
  std::vector<Other> others{};
  /// The angle-aware simulator's running count of unsafe steps up to this tick (the safety
  /// filter's: refused, or flown with safety.filter off); 0 in the cao mission.
  std::int64_t unsafe_steps = 0;
};

struct AgentStateData {
  int drone_id = 0;
  std::int64_t tick = -1;
  AgentStatus status = AgentStatus::kStarting;
  core::Vec2 p = core::Vec2::Zero();
  std::int64_t diag_tick = -1;  ///< the step the diagnostics below belong to; −1 none
  core::Vec2 u = core::Vec2::Zero();
  double importance = 0.0;
  double slack = 0.0;
  double xi2 = 0.0;
  std::uint32_t active = 0;
  core::QpStatus qp_status = core::QpStatus::kOptimal;
  bool relaxed = false;
  bool patch_missing = false;
  double z = 0.0;                  ///< cao
  std::int64_t heading_to = -1;    ///< cao: the waypoint iteration being flown to
  std::int64_t at_iteration = -1;  ///< cao: the last waypoint iteration reached
};

struct CommandData {
  int drone_id = 0;
  std::int64_t tick = 0;
  core::Vec2 u = core::Vec2::Zero();
  double uz = 0.0;  ///< cao
};

struct ObservationData {
  int drone_id = 0;
  std::int64_t iteration = 0;
  std::int64_t tick = 0;
  core::Vec3 p = core::Vec3::Zero();
  std::vector<int> cells;
  std::vector<double> heights;
  std::int64_t violations = 0;
  bool member = true;  ///< stepped with its agent's commands (false: the agent is lost)
};

struct WaypointData {
  int drone_id = 0;
  std::int64_t iteration = 0;
  core::Vec3 p = core::Vec3::Zero();
  bool final = false;
};

struct PatchData {
  int drone_id = 0;
  std::int64_t tick = 0;
  core::PsiPatch patch;
  std::optional<core::Vec2> target;  ///< completion mode
  std::int64_t stop_tick = -1;       ///< completion mode: the mission ends at this tick
};

struct TermsData {
  int drone_id = 0;
  std::int64_t tick = 0;
  core::CoverageTerms terms;
};

struct MetricsData {
  std::int64_t tick = 0;
  std::int64_t ticks_total = 0;
  double t_s = 0.0;
  double j = 0.0;
  double j_ratio = 0.0;
  double ticks_per_second = 0.0;
  int live_agents = 0;
  RunState state = RunState::kWaiting;
};

/// One camera image of drone N at `tick` with the pose it was taken from (vantage/image).
struct ImageData {
  int drone_id = 0;
  std::int64_t tick = 0;
  double t_s = 0.0;
  core::PinholeCamera camera;
  core::CameraPose pose;
  Eigen::Quaterniond q =
      Eigen::Quaterniond::Identity();  ///< pose.R as sent (FromMsg keeps the bits)
  std::vector<std::uint8_t> pixels;    ///< camera.width × camera.height, row-major
};

struct ClockData {
  std::int64_t tick = 0;
  double t_s = 0.0;
  RunState state = RunState::kWaiting;
  int live_agents = 0;
};

msg::Pose ToMsg(const PoseData& d);
msg::AgentState ToMsg(const AgentStateData& d);
msg::VelocityCmd ToMsg(const CommandData& d);
msg::ImportancePatch ToMsg(const PatchData& d);
msg::CoverageTerms ToMsg(const TermsData& d);
msg::Metrics ToMsg(const MetricsData& d);
msg::Observation ToMsg(const ObservationData& d);
msg::Waypoint ToMsg(const WaypointData& d);
msg::Clock ToMsg(const ClockData& d);
msg::Image ToMsg(const ImageData& d);

/// Bounds a sample must respect: drone ids 1..drones, ticks 0..max_tick, positions within
/// `reach` metres of the origin, patches within the grid.
struct Limits {
  int drones = 0;
  std::int64_t max_tick = 0;
  double reach_m = 1e6;
  int grid_nx = 0;
  int grid_ny = 0;
  /// Real time: ticks are physics steps, and a state's diagnostics belong to the pose it
  /// carries (diag_tick == tick) rather than to the step before.
  bool real_time = false;
};

std::optional<PoseData> FromMsg(const msg::Pose& m, const Limits& lim, std::string* why);
std::optional<AgentStateData> FromMsg(const msg::AgentState& m, const Limits& lim,
                                      std::string* why);
std::optional<CommandData> FromMsg(const msg::VelocityCmd& m, const Limits& lim, std::string* why);
std::optional<PatchData> FromMsg(const msg::ImportancePatch& m, const Limits& lim,
                                 std::string* why);
std::optional<TermsData> FromMsg(const msg::CoverageTerms& m, const Limits& lim, std::string* why);
std::optional<MetricsData> FromMsg(const msg::Metrics& m, std::string* why);
/// `lim.grid_nx × grid_ny` bounds the cell indices; `max_tick` bounds the iteration.
std::optional<ObservationData> FromMsg(const msg::Observation& m, const Limits& lim,
                                       std::string* why);
std::optional<WaypointData> FromMsg(const msg::Waypoint& m, const Limits& lim, std::string* why);
std::optional<ClockData> FromMsg(const msg::Clock& m, std::string* why);
/// An image: a drone of the mission, a tick in range, 16..8192 px a side with as many pixels,
/// finite positive intrinsics, a unit quaternion (to 1e-6), a finite translation within reach.
std::optional<ImageData> FromMsg(const msg::Image& m, const Limits& lim, std::string* why);

/// Counts dropped samples and logs them rate-limited: every new reason once (up to 64), and
/// per topic the 1st, 2nd, 4th, 8th, … drop.
class DropCounter {
 public:
  explicit DropCounter(std::string who) : who_(std::move(who)) {}
  void Drop(const std::string& topic, const std::string& why);
  std::uint64_t total() const { return total_; }

 private:
  std::string who_;
  std::uint64_t total_ = 0;
  std::map<std::string, std::uint64_t> per_topic_;
  std::set<std::string> reasons_;
};

}  // namespace vantage::dds
