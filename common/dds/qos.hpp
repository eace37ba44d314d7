// QoS presets of vantage's topics (DESIGN.md, Topics), in code.
//
// Deviation from DESIGN.md's table, for the lockstep: the per-tick topics (pose, agent_state,
// velocity_cmd, importance_patch) keep the last 8 samples per drone, not 1. A reader may be up
// to one tick behind its writer (the coordinator can receive state k+1 before it has taken
// state k), and with keep-last 1 the older sample would be overwritten and the tick lost.
// They are also transient-local, so a reader that matches late still gets what it missed.
#pragma once

#include <chrono>
#include <string>
#include <vector>

namespace vantage::dds {

struct TopicQos {
  bool reliable = true;
  bool transient_local = true;
  int depth = 1;
  /// AUTOMATIC liveliness lease on the writer (and the reader's requested lease); 0 = infinite.
  std::chrono::milliseconds liveliness_lease{0};
};

namespace qos {
inline constexpr int kLockstepDepth = 8;
inline TopicQos Mission() { return {true, true, 1, {}}; }
inline TopicQos Clock() { return {true, true, 1, {}}; }
inline TopicQos Lockstep() { return {true, true, kLockstepDepth, {}}; }
/// agent_state: lockstep plus AUTOMATIC liveliness. The lease here is a marker: the
/// participant sets it to half its own lease (TransportOptions::lease_s, 2 s by default, so
/// 1 s: a killed agent is noticed in about 2 s; shorter leases gave false losses under load).
inline TopicQos AgentState() {
  return {true, true, kLockstepDepth, std::chrono::milliseconds(1000)};
}
inline TopicQos ImportanceMap() { return {true, true, 1, {}}; }
/// waypoint: DESIGN.md's reliable, transient-local, keep-last 1 per drone.
inline TopicQos Waypoint() { return {true, true, 1, {}}; }
inline TopicQos Metrics() { return {false, false, 1, {}}; }
/// image: reliable and transient-local, 2 per drone. The simulator waits for the coordinator's
/// acknowledgement of one round of images before it writes the next (bounded by the stall
/// time-out), so no image is overwritten unread; a restarted coordinator gets the last round
/// again on matching (it keeps each image once, by name). Keep-last, not keep-all: memory stays
/// bounded whatever a reader does. (Real time, where a late image is worth less than the next,
/// would make it best effort, keep-last 1.)
inline TopicQos Images() { return {true, true, 2, {}}; }
}  // namespace qos

namespace topic {
inline const std::string kMission = "vantage/mission";
inline const std::string kClock = "vantage/clock";
inline const std::string kPose = "vantage/pose";
inline const std::string kAgentState = "vantage/agent_state";
inline const std::string kVelocityCmd = "vantage/velocity_cmd";
inline const std::string kImportancePatch = "vantage/importance_patch";
inline const std::string kCoverageTerms = "vantage/coverage_terms";
inline const std::string kObservation = "vantage/observation";
inline const std::string kWaypoint = "vantage/waypoint";
inline const std::string kImportanceMap = "vantage/importance_map";
inline const std::string kMetrics = "vantage/metrics";
inline const std::string kImage = "vantage/image";
/// Every topic above (an XML profile is named after one of them: ProfileNamesProblem).
inline const std::vector<std::string> kAll = {
    kMission,       kClock,       kPose,     kAgentState,    kVelocityCmd, kImportancePatch,
    kCoverageTerms, kObservation, kWaypoint, kImportanceMap, kMetrics,     kImage};
}  // namespace topic

}  // namespace vantage::dds
