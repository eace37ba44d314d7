#include "common/camera_rig.hpp"

namespace vantage::mission {

namespace {
core::Scene MakeScene(const config::Scenario& s) {
  std::mt19937_64 rng(s.camera.scene_seed);
  const core::VirtualFieldSpec& t = s.angle_aware.target;
  return core::Scene(core::Box3{t.x, t.y, t.z}, s.camera.scene, rng);
}
}  // namespace

CameraRig::CameraRig(const config::Scenario& s)
    : scenario_(s),
      scene_(MakeScene(s)),
      camera_(
          core::PinholeCamera::FromFov(s.camera.width_px, s.camera.height_px, s.camera.hfov_rad)),
      schedule_(s.drone_count(), s.camera.every_ticks, s.camera.min_move_m) {
  options_.noise_sigma = s.camera.noise_sigma;
  options_.exposure = s.camera.exposure;
  const core::VirtualFieldSpec& t = s.angle_aware.target;
  target_centre_ = core::Vec3(0.5 * (t.x.lo + t.x.hi), 0.5 * (t.y.lo + t.y.hi), t.z.lo);
}

std::vector<Shot> CameraRig::Shoot(std::int64_t tick, const std::vector<core::Vec2>& positions) {
  std::vector<Shot> shots;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const int drone = static_cast<int>(i) + 1;
    if (!schedule_.Due(drone, tick, positions[i])) continue;
    Shot shot;
    shot.drone = drone;
    shot.tick = tick;
    shot.t_s = static_cast<double>(tick) * scenario_.dt_s();
    shot.pose = core::MountedPose(scenario_.camera.mount, scenario_.camera.pitch_rad, positions[i],
                                  scenario_.angle_aware.altitude_m, target_centre_);
    shot.image = core::TakeImage(scene_, camera_, shot.pose, options_, scenario_.camera.scene_seed,
                                 drone, tick);
    shots.push_back(std::move(shot));
  }
  return shots;
}

core::SurveySpec SurveySpecOf(const config::Scenario& s) {
  const core::AngleAwareSetup& a = s.angle_aware;
  core::SurveySpec spec;
  spec.target_x = a.target.x;
  spec.target_y = a.target.y;
  spec.field_x = a.controller.field_x;
  spec.field_y = a.controller.field_y;
  const double h = a.altitude_m - a.target.z.lo;
  const core::PinholeCamera cam =
      core::PinholeCamera::FromFov(s.camera.width_px, s.camera.height_px, s.camera.hfov_rad);
  spec.footprint_x_m = h * cam.width / cam.fx;
  spec.footprint_y_m = h * cam.height / cam.fy;
  spec.side_overlap = a.survey_side_overlap;
  spec.starts = a.starts;
  return spec;
}

}  // namespace vantage::mission
