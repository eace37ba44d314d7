// The drones' cameras: a pinhole model and its pose, in COLMAP's conventions so that the image
// set a run writes is read as it is (cameras.txt model PINHOLE, images.txt QW QX QY QZ TX TY TZ).
//
// Frames. The world frame is the mission's (x, y on the drone plane, z up). A camera's frame has
// +z along the optical axis, +x to the image's right and +y down the image; a world point X is
//   X_c = R·X + t          (R world → camera, t = −R·C, C the camera's centre in the world),
// and lands on the pixel
//   u = fx·X_c.x/X_c.z + cx,  v = fy·X_c.y/X_c.z + cy
// where (u, v) = (0.5, 0.5) is the centre of the top-left pixel (COLMAP's convention: the image
// spans [0, width] × [0, height]). No distortion: the renderer is an ideal pinhole.
//
// Mounting (a choice the paper leaves open: it only says each drone carries a camera whose
// attitude is constant, Section II). `nadir`: the optical axis straight down, the image's +x
// along the world's +x (the drone keeps a fixed yaw). `oblique`: the axis pitched `pitch` below
// the horizon, turned toward the target box's centre (a gimbal that yaws toward the target).
// `look_at`: the axis through the target box's centre (a gimbal pointed at it).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "common/core/geometry.hpp"

namespace vantage::core {

using Mat3 = Eigen::Matrix3d;

/// COLMAP's PINHOLE model: focal lengths and principal point in pixels.
struct PinholeCamera {
  int width = 640;
  int height = 480;
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;

  /// Square pixels, the principal point at the image centre, and fx from the horizontal field of
  /// view: fx = (width/2)/tan(hfov/2). Throws std::invalid_argument for a size ≤ 0 or a field of
  /// view outside (0, π).
  static PinholeCamera FromFov(int width, int height, double hfov_rad);
  /// The vertical field of view 2·atan((height/2)/fy).
  double VerticalFov() const;
};

/// A camera's pose as COLMAP writes it: X_c = R·X + t.
struct CameraPose {
  Mat3 R = Mat3::Identity();
  Vec3 t = Vec3::Zero();

  /// The camera's centre in the world, C = −Rᵀ·t.
  Vec3 Centre() const { return -R.transpose() * t; }
  /// The optical axis in the world (R's third row).
  Vec3 Axis() const { return R.row(2).transpose(); }
  /// R as a unit quaternion (w ≥ 0), COLMAP's QW QX QY QZ.
  Eigen::Quaterniond Rotation() const;

  /// The camera at `centre` looking straight down, image +x along world +x (so image +y is
  /// world −y).
  static CameraPose Nadir(const Vec3& centre);
  /// The camera at `centre` whose axis passes through `target`; image +x is horizontal (the
  /// horizon level), or along world +x when the axis is vertical. Throws std::invalid_argument
  /// when target == centre.
  static CameraPose LookAt(const Vec3& centre, const Vec3& target);
  /// The axis yawed toward `toward` (its x, y only) and pitched `pitch_rad` below the horizon
  /// (π/2: nadir, with the nadir pose's yaw when `toward` is straight below).
  static CameraPose Oblique(const Vec3& centre, const Vec3& toward, double pitch_rad);
};

/// The pixel (u, v) where world point X lands, or nullopt when it lies behind the camera or on
/// its centre plane (X_c.z ≤ 0). Points outside the image are projected too.
std::optional<Vec2> Project(const PinholeCamera& cam, const CameraPose& pose, const Vec3& X);

/// The world ray through pixel (u, v): its direction (unit), from the camera's centre.
Vec3 PixelRay(const PinholeCamera& cam, const CameraPose& pose, double u, double v);

}  // namespace vantage::core
