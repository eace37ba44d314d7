#include "common/core/surface_score.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vantage::core {

namespace {
constexpr std::int64_t kSpan = 1 << 20;  // cells per axis in a key (±2^19 cells)
std::int64_t Cell(double v, double cell) { return static_cast<std::int64_t>(std::floor(v / cell)); }
}  // namespace

std::int64_t PointGrid::Key(std::int64_t ix, std::int64_t iy, std::int64_t iz) const {
  const std::int64_t h = kSpan / 2;
  return ((ix + h) * kSpan + (iy + h)) * kSpan + (iz + h);
}

PointGrid::PointGrid(std::vector<Vec3> points, double cell_m)
    : points_(std::move(points)), cell_(cell_m) {
  if (!(cell_m > 0)) throw std::invalid_argument("point grid: cell size must be > 0");
  sorted_.reserve(points_.size());
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const Vec3& p = points_[i];
    const std::int64_t ix = Cell(p.x(), cell_), iy = Cell(p.y(), cell_), iz = Cell(p.z(), cell_);
    if (std::abs(ix) >= kSpan / 2 || std::abs(iy) >= kSpan / 2 || std::abs(iz) >= kSpan / 2 ||
        !p.allFinite())
      continue;
    sorted_.emplace_back(Key(ix, iy, iz), static_cast<int>(i));
  }
  std::sort(sorted_.begin(), sorted_.end());
}

int PointGrid::Nearest(const Vec3& q, double radius_m, double* distance) const {
  int best = -1;
  double best_d2 = radius_m * radius_m;
  if (!q.allFinite()) return -1;
  const std::int64_t r = static_cast<std::int64_t>(std::ceil(radius_m / cell_));
  const std::int64_t cx = Cell(q.x(), cell_), cy = Cell(q.y(), cell_), cz = Cell(q.z(), cell_);
  for (std::int64_t ix = cx - r; ix <= cx + r; ++ix)
    for (std::int64_t iy = cy - r; iy <= cy + r; ++iy)
      for (std::int64_t iz = cz - r; iz <= cz + r; ++iz) {
        if (std::abs(ix) >= kSpan / 2 || std::abs(iy) >= kSpan / 2 || std::abs(iz) >= kSpan / 2)
          continue;
        const std::int64_t key = Key(ix, iy, iz);
        auto it = std::lower_bound(sorted_.begin(), sorted_.end(), std::make_pair(key, -1));
        for (; it != sorted_.end() && it->first == key; ++it) {
          const double d2 = (points_[static_cast<std::size_t>(it->second)] - q).squaredNorm();
          if (d2 <= best_d2 && (best < 0 || d2 < best_d2 || it->second < best)) {
            best_d2 = d2;
            best = it->second;
          }
        }
      }
  if (distance)
    *distance = best >= 0 ? std::sqrt(best_d2) : std::numeric_limits<double>::infinity();
  return best;
}

SurfaceScore ScoreSurface(const std::vector<Scene::Point>& truth, const std::vector<Vec3>& recon,
                          double tau_m) {
  if (!(tau_m > 0)) throw std::invalid_argument("surface score: tau must be > 0");
  SurfaceScore s;
  s.tau_m = tau_m;
  std::vector<Vec3> truth_xyz;
  truth_xyz.reserve(truth.size());
  for (const auto& p : truth) truth_xyz.push_back(p.p);
  const PointGrid truth_grid(truth_xyz, tau_m);
  const PointGrid recon_grid(recon, tau_m);
  // Completeness: each true point, against the reconstruction.
  for (const auto& p : truth) {
    KindScore& k = s.by_kind[static_cast<std::size_t>(p.kind)];
    ++k.truth_points;
    ++s.all.truth_points;
    if (recon_grid.Nearest(p.p, tau_m) >= 0) {
      ++k.truth_covered;
      ++s.all.truth_covered;
    }
  }
  // Accuracy: each reconstructed point, against the truth; its kind is its nearest true point's.
  std::vector<double> errors;
  for (const Vec3& q : recon) {
    ++s.all.recon_points;
    double d = 0.0;
    const int near = truth_grid.Nearest(q, 3 * tau_m, &d);
    if (near < 0) continue;
    errors.push_back(d);
    KindScore& k = s.by_kind[static_cast<std::size_t>(truth[static_cast<std::size_t>(near)].kind)];
    ++k.recon_points;
    if (d <= tau_m) {
      ++k.recon_accurate;
      ++s.all.recon_accurate;
    }
  }
  if (!errors.empty()) {
    const auto mid = errors.begin() + static_cast<std::ptrdiff_t>(errors.size() / 2);
    std::nth_element(errors.begin(), mid, errors.end());
    s.median_error_m = *mid;
  }
  return s;
}

Similarity FitSimilarity(const std::vector<Vec3>& from, const std::vector<Vec3>& to) {
  if (from.size() != to.size() || from.size() < 3) {
    throw std::invalid_argument("similarity fit: needs 3 or more pairs of points (" +
                                std::to_string(from.size()) + " and " + std::to_string(to.size()) +
                                ")");
  }
  const double n = static_cast<double>(from.size());
  Vec3 mf = Vec3::Zero(), mt = Vec3::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) {
    mf += from[i];
    mt += to[i];
  }
  mf /= n;
  mt /= n;
  Mat3 cov = Mat3::Zero();
  double var = 0.0;
  for (std::size_t i = 0; i < from.size(); ++i) {
    cov += (to[i] - mt) * (from[i] - mf).transpose();
    var += (from[i] - mf).squaredNorm();
  }
  cov /= n;
  var /= n;
  if (!(var > 0)) throw std::invalid_argument("similarity fit: the points to map are all the same");
  const Eigen::JacobiSVD<Mat3> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 d = Mat3::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0)
    d(2, 2) = -1;  // a rotation, not a reflection
  Similarity s;
  s.R = svd.matrixU() * d * svd.matrixV().transpose();
  s.s = (svd.singularValues().asDiagonal() * d).trace() / var;
  s.t = mt - s.s * s.R * mf;
  return s;
}

}  // namespace vantage::core
