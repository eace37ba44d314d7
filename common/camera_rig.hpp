// The drones' cameras of a scenario (camera.*, scene.*): the scene, the pinhole camera, the
// schedule and the mount, as one part the simulator and the in-process run share, so that both
// take the same images from the same true poses.
#pragma once

#include <cstdint>
#include <vector>

#include "common/core/capture.hpp"
#include "common/core/survey.hpp"
#include "common/scenario.hpp"

namespace vantage::mission {

/// One image a drone took.
struct Shot {
  int drone = 0;
  std::int64_t tick = 0;
  double t_s = 0.0;
  core::CameraPose pose;
  core::GreyImage image;
};

class CameraRig {
 public:
  /// The scenario's cameras (s.camera.enabled must be true; the scene is built from scene.seed).
  explicit CameraRig(const config::Scenario& s);

  /// The images due at `tick` for drones at `positions` (drone i + 1 at positions[i]), taken
  /// now. Every drone's camera runs, its agent lost or not: the camera is the drone's.
  std::vector<Shot> Shoot(std::int64_t tick, const std::vector<core::Vec2>& positions);

  const core::Scene& scene() const { return scene_; }
  const core::PinholeCamera& camera() const { return camera_; }
  core::CaptureSchedule& schedule() { return schedule_; }
  /// The spacing of the ground truth's points (truth.ply), finer than any τ the evaluation uses.
  static constexpr double kTruthSpacingM = 0.005;

 private:
  const config::Scenario& scenario_;
  core::Scene scene_;
  core::PinholeCamera camera_;
  core::CaptureSchedule schedule_;
  core::RenderOptions options_;
  core::Vec3 target_centre_;
};

/// The lawnmower survey of a scenario (controller: lawnmower): the target's footprint, the drone
/// field, the cameras' ground footprint at the target's floor from camera.* (used whether or not
/// the cameras are on) and survey.side_overlap.
core::SurveySpec SurveySpecOf(const config::Scenario& s);

}  // namespace vantage::mission
