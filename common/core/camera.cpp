#include "common/core/camera.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace vantage::core {

PinholeCamera PinholeCamera::FromFov(int width, int height, double hfov_rad) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("camera image size " + std::to_string(width) + " x " +
                                std::to_string(height) + ": must be > 0");
  }
  if (!(hfov_rad > 0.0 && hfov_rad < std::numbers::pi)) {
    throw std::invalid_argument("camera field of view " + std::to_string(hfov_rad) +
                                " rad: must be in (0, pi)");
  }
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = 0.5 * width / std::tan(0.5 * hfov_rad);
  c.fy = c.fx;
  c.cx = 0.5 * width;
  c.cy = 0.5 * height;
  return c;
}

double PinholeCamera::VerticalFov() const { return 2.0 * std::atan(0.5 * height / fy); }

Eigen::Quaterniond CameraPose::Rotation() const {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

namespace {

// The pose whose camera axes (x right, y down, z forward) are the given world directions.
CameraPose FromAxes(const Vec3& centre, const Vec3& x, const Vec3& y, const Vec3& z) {
  CameraPose p;
  p.R.row(0) = x.transpose();
  p.R.row(1) = y.transpose();
  p.R.row(2) = z.transpose();
  p.t = -p.R * centre;
  return p;
}

// Camera axes for a forward direction f (unit): x horizontal (f × up, to the right of f), y
// completing a right-handed frame (z × x = y, pointing down the image). A vertical f takes
// x = world +x.
CameraPose Facing(const Vec3& centre, const Vec3& f) {
  Vec3 x = f.cross(Vec3::UnitZ());
  if (x.norm() < 1e-12) x = Vec3::UnitX();
  x.normalize();
  const Vec3 y = f.cross(x).normalized();
  return FromAxes(centre, x, y, f);
}

}  // namespace

CameraPose CameraPose::Nadir(const Vec3& centre) { return Facing(centre, -Vec3::UnitZ()); }

CameraPose CameraPose::LookAt(const Vec3& centre, const Vec3& target) {
  const Vec3 d = target - centre;
  if (d.norm() == 0.0)
    throw std::invalid_argument("camera look-at target is the camera's own centre");
  return Facing(centre, d.normalized());
}

CameraPose CameraPose::Oblique(const Vec3& centre, const Vec3& toward, double pitch_rad) {
  Vec2 h(toward.x() - centre.x(), toward.y() - centre.y());
  if (h.norm() < 1e-12) h = Vec2(0.0, 1.0);  // straight above: the nadir pose's yaw (x along +x)
  h.normalize();
  const double c = std::cos(pitch_rad), s = std::sin(pitch_rad);
  const Vec3 f(c * h.x(), c * h.y(), -s);
  // Keep the nadir pose's frame at pitch π/2 (f × up vanishes there): x = the horizontal
  // direction to the right of h.
  const Vec3 x = Vec3(h.y(), -h.x(), 0.0);
  const Vec3 y = f.cross(x).normalized();
  return FromAxes(centre, x, y, f.normalized());
}

std::optional<Vec2> Project(const PinholeCamera& cam, const CameraPose& pose, const Vec3& X) {
  const Vec3 c = pose.R * X + pose.t;
  if (!(c.z() > 0.0)) return std::nullopt;
  return Vec2(cam.fx * c.x() / c.z() + cam.cx, cam.fy * c.y() / c.z() + cam.cy);
}

Vec3 PixelRay(const PinholeCamera& cam, const CameraPose& pose, double u, double v) {
  const Vec3 d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
  return (pose.R.transpose() * d).normalized();
}

}  // namespace vantage::core
