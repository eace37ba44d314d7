// What the images could reconstruct, from their poses alone, without running COLMAP: the share
// of the true surface that two images see from directions at least `min_angle` apart (COLMAP's
// triangulation angle; its mapper's default is 1.5°). The estimate a mission can follow as its
// images come, set beside COLMAP's completeness at the end (vantage-reconstruct's report).
//
// A surface point (the scene's truth, sampled every `spacing_m`) is seen from a camera when it
// faces the camera within 75° of its normal (beyond that SIFT finds no feature again from
// another view: a choice, the usual working limit of feature matching), projects inside the image,
// lies in front of the near plane, and nothing is in between: no block (a box test, exact) and no
// ground (the segment marched at 5 mm where it is low enough to meet the relief, against the mesh's
// heights on a 5 mm grid). A point becomes reconstructable when a view's direction is min_angle or
// more from the first view that saw it: conservative (a pair of later views could be wider apart
// than either is from the first; at 1.5° the difference is a few points in ten thousand). The
// estimate knows geometry only: a view of a surface without texture contrast counts as much as any.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "common/core/camera.hpp"
#include "common/core/scene.hpp"

namespace vantage::core {

class Reconstructability {
 public:
  /// Throws std::invalid_argument for spacing ≤ 0 or an angle outside (0, π).
  Reconstructability(const Scene& scene, double spacing_m, double min_angle_rad);

  /// Counts one image taken from `pose` through `cam`.
  void AddView(const PinholeCamera& cam, const CameraPose& pose);
  /// Whether the view sees point i (the test AddView applies).
  bool Sees(const PinholeCamera& cam, const CameraPose& pose, std::size_t i) const;

  /// The share of the surface reconstructable so far, over all points and per SurfaceKind.
  double Share() const;
  std::array<double, kSurfaceKinds> ShareByKind() const;
  const std::vector<Scene::Point>& points() const { return points_; }
  std::int64_t views() const { return views_; }

 private:
  bool Blocked(const Vec3& from, const Vec3& to) const;
  double Ground(double x, double y) const;

  const Scene& scene_;
  double cos_min_angle_;
  std::vector<Scene::Point> points_;
  std::vector<Vec3> first_;       // the first view's direction of each point (zero: none yet)
  std::vector<std::uint8_t> ok_;  // reconstructable
  std::array<std::int64_t, kSurfaceKinds> kind_total_{}, kind_ok_{};
  std::int64_t total_ok_ = 0, views_ = 0;
  // The mesh's ground heights on a fine grid (bilinear between), and their maximum.
  int gnx_ = 0, gny_ = 0;
  double gcell_ = 0.005, ground_max_ = 0.0;
  std::vector<double> ground_;
};

}  // namespace vantage::core
