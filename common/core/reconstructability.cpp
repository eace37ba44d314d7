#include "common/core/reconstructability.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace vantage::core {

namespace {
constexpr double kMaxIncidence = 75.0 * std::numbers::pi / 180.0;
}  // namespace

Reconstructability::Reconstructability(const Scene& scene, double spacing_m, double min_angle_rad)
    : scene_(scene), cos_min_angle_(std::cos(min_angle_rad)) {
  if (!(min_angle_rad > 0 && min_angle_rad < std::numbers::pi)) {
    throw std::invalid_argument("reconstructability: the triangulation angle must be in (0, pi)");
  }
  points_ = scene.SampleSurface(spacing_m);
  first_.assign(points_.size(), Vec3::Zero());
  ok_.assign(points_.size(), 0);
  for (const auto& p : points_) ++kind_total_[static_cast<std::size_t>(p.kind)];
  const Box3& b = scene.box();
  gnx_ = static_cast<int>(std::ceil(b.x.length() / gcell_)) + 1;
  gny_ = static_cast<int>(std::ceil(b.y.length() / gcell_)) + 1;
  ground_.resize(static_cast<std::size_t>(gnx_) * gny_);
  ground_max_ = b.z.lo;
  for (int j = 0; j < gny_; ++j)
    for (int i = 0; i < gnx_; ++i) {
      const double g = scene.MeshGroundHeight(b.x.lo + i * gcell_, b.y.lo + j * gcell_);
      ground_[static_cast<std::size_t>(j) * gnx_ + i] = g;
      ground_max_ = std::max(ground_max_, g);
    }
}

double Reconstructability::Ground(double x, double y) const {
  const Box3& b = scene_.box();
  const double fx = std::clamp((x - b.x.lo) / gcell_, 0.0, gnx_ - 1.0);
  const double fy = std::clamp((y - b.y.lo) / gcell_, 0.0, gny_ - 1.0);
  const int i = std::min(static_cast<int>(fx), gnx_ - 2),
            j = std::min(static_cast<int>(fy), gny_ - 2);
  const double s = fx - i, t = fy - j;
  const double* r0 = &ground_[static_cast<std::size_t>(j) * gnx_ + i];
  const double* r1 = r0 + gnx_;
  return (1 - t) * ((1 - s) * r0[0] + s * r0[1]) + t * ((1 - s) * r1[0] + s * r1[1]);
}

bool Reconstructability::Blocked(const Vec3& from, const Vec3& to) const {
  const Vec3 d = to - from;
  for (const Block& blk : scene_.blocks()) {
    // Slab test of the segment against the block's box (from below the floor to its roof).
    double t0 = 0.0, t1 = 1.0;
    const double lo[3] = {blk.x.lo, blk.y.lo, scene_.box().z.lo - 1.0};
    const double hi[3] = {blk.x.hi, blk.y.hi, blk.top};
    bool hit = true;
    for (int a = 0; a < 3 && hit; ++a) {
      if (std::abs(d[a]) < 1e-15) {
        hit = from[a] > lo[a] && from[a] < hi[a];
        continue;
      }
      double ta = (lo[a] - from[a]) / d[a], tb = (hi[a] - from[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      hit = t0 < t1;
    }
    if (hit) return true;
  }
  // The ground, where the segment is low enough to meet it.
  if (!(d.z() > 0)) return from.z() < Ground(from.x(), from.y()) - 1e-3;
  const double t_low = std::min(1.0, (ground_max_ + 1e-3 - from.z()) / d.z());
  if (t_low <= 0) return false;
  const double run = std::hypot(d.x(), d.y()) * t_low;
  const int steps = std::max(1, static_cast<int>(std::ceil(run / gcell_)));
  for (int k = 1; k <= steps; ++k) {
    const double t = t_low * k / steps;
    const Vec3 q = from + t * d;
    if (q.z() < Ground(q.x(), q.y()) - 1e-3) return true;
  }
  return false;
}

bool Reconstructability::Sees(const PinholeCamera& cam, const CameraPose& pose,
                              std::size_t i) const {
  const Scene::Point& p = points_[i];
  const Vec3 c = pose.Centre();
  // Faces away, or so obliquely (beyond kMaxIncidence from its normal) that no feature on it
  // is found again from another view.
  if ((c - p.p).normalized().dot(p.normal) < std::cos(kMaxIncidence)) return false;
  const auto px = Project(cam, pose, p.p);
  if (!px || px->x() < 0 || px->y() < 0 || px->x() >= cam.width || px->y() >= cam.height)
    return false;
  // Start 2 mm off the surface, along its normal, so it does not hide itself.
  return !Blocked(p.p + 0.002 * p.normal, c);
}

void Reconstructability::AddView(const PinholeCamera& cam, const CameraPose& pose) {
  ++views_;
  const Vec3 c = pose.Centre();
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (ok_[i] || !Sees(cam, pose, i)) continue;
    const Vec3 dir = (c - points_[i].p).normalized();
    if (first_[i].isZero()) {
      first_[i] = dir;
    } else if (dir.dot(first_[i]) <= cos_min_angle_) {
      ok_[i] = 1;
      ++total_ok_;
      ++kind_ok_[static_cast<std::size_t>(points_[i].kind)];
    }
  }
}

double Reconstructability::Share() const {
  return points_.empty() ? 0.0
                         : static_cast<double>(total_ok_) / static_cast<double>(points_.size());
}

std::array<double, kSurfaceKinds> Reconstructability::ShareByKind() const {
  std::array<double, kSurfaceKinds> out{};
  for (int k = 0; k < kSurfaceKinds; ++k) {
    out[static_cast<std::size_t>(k)] =
        kind_total_[static_cast<std::size_t>(k)]
            ? static_cast<double>(kind_ok_[static_cast<std::size_t>(k)]) /
                  static_cast<double>(kind_total_[static_cast<std::size_t>(k)])
            : 0.0;
  }
  return out;
}

}  // namespace vantage::core
