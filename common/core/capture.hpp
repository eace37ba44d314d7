// When and how a drone's camera takes an image (the camera schedule and the mount), shared by
// the simulator and the in-process run so that both take the same images, bit for bit.
//
// Schedule: an image is due for drone i at tick k when k is a multiple of `every_ticks` and the
// drone has moved at least `min_move_m` since its last image (its first is always taken). The
// positions of the last images are the schedule's whole state (a simulator's checkpoint holds
// them). Mount: camera.hpp's nadir, oblique or look-at pose at the drone's position and
// altitude, toward the target box's centre. Noise: its generator is seeded from (scene seed,
// drone, tick) alone, so an image never depends on which others were taken before it.
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "common/core/camera.hpp"
#include "common/core/render.hpp"
#include "common/core/scene.hpp"

namespace vantage::core {

enum class CameraMount : std::uint8_t { kNadir, kOblique, kLookAt };

class CaptureSchedule {
 public:
  /// Throws std::invalid_argument for every_ticks < 1 or min_move_m < 0.
  CaptureSchedule(int drones, std::int64_t every_ticks, double min_move_m);

  /// Whether drone i (1-based) takes an image at `tick` standing at `p`; when it does, p becomes
  /// its last image's position.
  bool Due(int drone, std::int64_t tick, const Vec2& p);

  /// The last images' positions (nullopt: none yet), for a checkpoint, and back.
  const std::vector<std::optional<Vec2>>& last() const { return last_; }
  void Restore(std::vector<std::optional<Vec2>> last);

 private:
  std::int64_t every_;
  double min_move_;
  std::vector<std::optional<Vec2>> last_;
};

/// The camera's pose for a drone at (p, altitude) with `mount`; oblique and look-at turn toward
/// `target_centre`, oblique pitched `pitch_rad` below the horizon.
CameraPose MountedPose(CameraMount mount, double pitch_rad, const Vec2& p, double altitude_m,
                       const Vec3& target_centre);

/// One image: `scene` from `pose`, with the noise of (seed, drone, tick).
GreyImage TakeImage(const Scene& scene, const PinholeCamera& cam, const CameraPose& pose,
                    const RenderOptions& options, std::uint64_t seed, int drone, std::int64_t tick);

}  // namespace vantage::core
