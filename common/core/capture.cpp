#include "common/core/capture.hpp"

#include <stdexcept>
#include <string>

namespace vantage::core {

CaptureSchedule::CaptureSchedule(int drones, std::int64_t every_ticks, double min_move_m)
    : every_(every_ticks),
      min_move_(min_move_m),
      last_(static_cast<std::size_t>(std::max(drones, 0))) {
  if (every_ticks < 1)
    throw std::invalid_argument("camera schedule: every_ticks " + std::to_string(every_ticks) +
                                " < 1");
  if (!(min_move_m >= 0.0)) throw std::invalid_argument("camera schedule: min_move_m must be >= 0");
}

bool CaptureSchedule::Due(int drone, std::int64_t tick, const Vec2& p) {
  if (drone < 1 || drone > static_cast<int>(last_.size()) || tick % every_ != 0) return false;
  std::optional<Vec2>& last = last_[static_cast<std::size_t>(drone - 1)];
  if (last && (p - *last).norm() < min_move_) return false;
  last = p;
  return true;
}

void CaptureSchedule::Restore(std::vector<std::optional<Vec2>> last) {
  if (last.size() != last_.size())
    throw std::invalid_argument("camera schedule: restored for another team size");
  last_ = std::move(last);
}

CameraPose MountedPose(CameraMount mount, double pitch_rad, const Vec2& p, double altitude_m,
                       const Vec3& target_centre) {
  const Vec3 centre(p.x(), p.y(), altitude_m);
  switch (mount) {
    case CameraMount::kNadir:
      return CameraPose::Nadir(centre);
    case CameraMount::kOblique:
      return CameraPose::Oblique(centre, target_centre, pitch_rad);
    case CameraMount::kLookAt:
      return CameraPose::LookAt(centre, target_centre);
  }
  return CameraPose::Nadir(centre);
}

GreyImage TakeImage(const Scene& scene, const PinholeCamera& cam, const CameraPose& pose,
                    const RenderOptions& options, std::uint64_t seed, int drone,
                    std::int64_t tick) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(drone), static_cast<std::uint32_t>(tick),
                    static_cast<std::uint32_t>(static_cast<std::uint64_t>(tick) >> 32)};
  std::mt19937_64 noise(seq);
  GreyImage image;
  Render(scene, cam, pose, options, &image, &noise);
  return image;
}

}  // namespace vantage::core
