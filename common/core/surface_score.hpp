// How good a 3-D reconstruction is, against the true surface, as the reconstruction benchmarks
// score it (Tanks and Temples, Knapitsch et al. 2017; ETH3D, Schöps et al. 2017):
//
//   accuracy (precision) P(τ): the share of reconstructed points within τ of the true surface;
//   completeness (recall) R(τ): the share of true-surface points within τ of the reconstruction;
//   F(τ) = 2·P·R / (P + R)   (0 when both are 0).
//
// Both distances are point-to-point, the true surface being sampled much finer than τ (truth.ply,
// 5 mm), so a point-to-surface distance is over-estimated by at most half the sampling. Per
// surface kind (ground, roofs, each wall facing): completeness over that kind's true points;
// accuracy over the reconstructed points whose nearest true point (within 3τ) is of that kind.
//
// The reconstruction must be in the true frame first: with known poses it is; otherwise
// FitSimilarity (Umeyama 1991: the least-squares s, R, t from matched points, e.g. the cameras'
// estimated and true centres) brings it there.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "common/core/camera.hpp"
#include "common/core/scene.hpp"

namespace vantage::core {

/// Nearest neighbours among fixed points, through a uniform grid of `cell_m` (points sorted by
/// cell; a query visits the cells within its radius).
class PointGrid {
 public:
  PointGrid(std::vector<Vec3> points, double cell_m);
  /// The index of the point nearest to q within radius_m, or −1; *distance gets its distance.
  int Nearest(const Vec3& q, double radius_m, double* distance = nullptr) const;
  const std::vector<Vec3>& points() const { return points_; }

 private:
  std::int64_t Key(std::int64_t ix, std::int64_t iy, std::int64_t iz) const;
  std::vector<Vec3> points_;
  double cell_;
  std::vector<std::pair<std::int64_t, int>> sorted_;  // (cell key, point index), by key
};

struct KindScore {
  std::int64_t truth_points = 0;
  std::int64_t truth_covered = 0;   ///< true points within τ of the reconstruction
  std::int64_t recon_points = 0;    ///< reconstructed points attributed to this kind
  std::int64_t recon_accurate = 0;  ///< of those, within τ of the truth
  double completeness() const {
    return truth_points ? static_cast<double>(truth_covered) / truth_points : 0.0;
  }
  double accuracy() const {
    return recon_points ? static_cast<double>(recon_accurate) / recon_points : 0.0;
  }
  double f_score() const {
    const double p = accuracy(), r = completeness();
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
};

struct SurfaceScore {
  double tau_m = 0.0;
  KindScore all;
  std::array<KindScore, kSurfaceKinds> by_kind{};
  double median_error_m =
      0.0;  ///< median distance of the reconstructed points to the truth (within 3τ)
};

/// Scores `recon` (points in the true frame) against `truth` at τ. Throws std::invalid_argument
/// for τ ≤ 0.
SurfaceScore ScoreSurface(const std::vector<Scene::Point>& truth, const std::vector<Vec3>& recon,
                          double tau_m);

/// A similarity transform x ↦ s·R·x + t.
struct Similarity {
  double s = 1.0;
  Mat3 R = Mat3::Identity();
  Vec3 t = Vec3::Zero();
  Vec3 Apply(const Vec3& x) const { return s * (R * x) + t; }
};
/// The least-squares similarity taking from[i] to to[i] (Umeyama's closed form, a proper
/// rotation). Throws std::invalid_argument for fewer than 3 pairs, sizes that differ, or points
/// that are all the same.
Similarity FitSimilarity(const std::vector<Vec3>& from, const std::vector<Vec3>& to);

}  // namespace vantage::core
