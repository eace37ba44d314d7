#include "common/core/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace vantage::core {

HeightMap::HeightMap(const Grid2D& grid, std::vector<double> heights, SurfaceModel model)
    : grid_(grid), z_(std::move(heights)), model_(model) {
  if (z_.size() != static_cast<std::size_t>(grid_.size())) {
    std::ostringstream os;
    os << "height map has " << z_.size() << " heights for a grid of " << grid_.size() << " cells";
    throw std::invalid_argument(os.str());
  }
  for (std::size_t k = 0; k < z_.size(); ++k) {
    if (!std::isfinite(z_[k])) {
      std::ostringstream os;
      os << "height map value " << k << " is not finite";
      throw std::invalid_argument(os.str());
    }
  }
}

double HeightMap::HeightAt(double x, double y) const {
  const int ix = grid_.ColumnOf(x), iy = grid_.RowOf(y);
  if (ix < 0 || iy < 0) return std::numeric_limits<double>::quiet_NaN();
  return At(ix, iy);
}

double HeightMap::SurfaceAt(double x, double y) const {
  if (!grid_.x().Contains(x) || !grid_.y().Contains(y))
    return std::numeric_limits<double>::quiet_NaN();
  // The walk's own ground at its start point, so that the two can never disagree.
  double ground = 0.0;
  WalkSegment(
      grid_, model_, Vec3(x, y, 0.0), Vec3(x, y, 0.0), [&](int k) { return z_[k]; },
      [&](const SegmentPoint& p) {
        ground = p.ground;
        return false;
      });
  return ground;
}

double HeightMap::min_height() const { return *std::min_element(z_.begin(), z_.end()); }
double HeightMap::max_height() const { return *std::max_element(z_.begin(), z_.end()); }

namespace {

// Fractal relief: Σ_o a_o·noise(x / λ_o, y / λ_o), λ_o = max_size / 2^o down to min_size,
// a_o = 2^-o; noise is uniform lattice values in [−1, 1] blended with the smoothstep
// 3t² − 2t³ (C¹), each octave on its own seeded lattice. Then scaled to [0, height].
std::vector<double> Fractal(const TerrainSpec& s, const Grid2D& grid) {
  std::vector<double> z(static_cast<std::size_t>(grid.size()), 0.0);
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double amplitude = 1.0;
  for (double lambda = s.max_size_m; lambda >= s.min_size_m * (1 - 1e-12);
       lambda /= 2, amplitude /= 2) {
    const int lx = static_cast<int>(std::ceil(s.x.length() / lambda)) + 2;
    const int ly = static_cast<int>(std::ceil(s.y.length() / lambda)) + 2;
    std::vector<double> lattice(static_cast<std::size_t>(lx) * ly);
    for (double& v : lattice) v = u(rng);
    const double ox = u(rng) * 0.5 + 0.5, oy = u(rng) * 0.5 + 0.5;  // each octave's lattice offset
    auto at = [&](int i, int j) { return lattice[static_cast<std::size_t>(j) * lx + i]; };
    auto smooth = [](double t) { return t * t * (3 - 2 * t); };
    for (int iy = 0; iy < grid.ny(); ++iy) {
      const double fy = (grid.CentreY(iy) - s.y.lo) / lambda + oy;
      const int j = static_cast<int>(fy);
      const double ty = smooth(fy - j);
      for (int ix = 0; ix < grid.nx(); ++ix) {
        const double fx = (grid.CentreX(ix) - s.x.lo) / lambda + ox;
        const int i = static_cast<int>(fx);
        const double tx = smooth(fx - i);
        const double a = at(i, j) + tx * (at(i + 1, j) - at(i, j));
        const double b = at(i, j + 1) + tx * (at(i + 1, j + 1) - at(i, j + 1));
        z[grid.Index(ix, iy)] += amplitude * (a + ty * (b - a));
      }
    }
  }
  const auto [lo, hi] = std::minmax_element(z.begin(), z.end());
  const double zlo = *lo, span = *hi - *lo;
  for (double& v : z) v = span > 0 ? s.height_m * (v - zlo) / span : 0.0;
  return z;
}

}  // namespace

HeightMap GenerateTerrain(const TerrainSpec& s) {
  if (!(s.min_size_m > 0.0 && s.max_size_m >= s.min_size_m) || !(s.height_m > 0.0) ||
      s.obstacles < 0) {
    throw std::invalid_argument("terrain: sizes and height must be positive, min_size <= max_size");
  }
  const Grid2D grid(s.x, s.y, s.cell_m, s.cell_m);
  if (s.kind == TerrainSpec::Kind::kFractal) return HeightMap(grid, Fractal(s, grid), s.surface);
  std::vector<double> z(static_cast<std::size_t>(grid.size()), 0.0);
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> ux(s.x.lo, s.x.hi), uy(s.y.lo, s.y.hi);
  std::uniform_real_distribution<double> size(s.min_size_m, s.max_size_m);
  std::uniform_real_distribution<double> uneven(0.2, s.height_m);
  for (int o = 0; o < s.obstacles; ++o) {
    double cx = ux(rng), cy = uy(rng), w = size(rng), d = size(rng);
    // Boxes: distance from the footprint; hills: 3σ from the centre.
    auto blocks = [&](const Vec2& q) {
      if (s.kind == TerrainSpec::Kind::kHills) {
        return std::hypot((q.x() - cx) / (3 * w), (q.y() - cy) / (3 * d)) <
               1.0 + s.clear_radius_m / (3 * std::min(w, d));
      }
      const double ex = std::max(0.0, std::abs(q.x() - cx) - w / 2),
                   ey = std::max(0.0, std::abs(q.y() - cy) - d / 2);
      return std::hypot(ex, ey) < s.clear_radius_m;
    };
    for (int attempt = 0;
         attempt < 100 && std::any_of(s.keep_clear.begin(), s.keep_clear.end(), blocks);
         ++attempt) {
      cx = ux(rng);
      cy = uy(rng);
    }
    if (s.kind == TerrainSpec::Kind::kHills) {
      const double h = uneven(rng);
      for (int iy = 0; iy < grid.ny(); ++iy)
        for (int ix = 0; ix < grid.nx(); ++ix) {
          const double dx = grid.CentreX(ix) - cx, dy = grid.CentreY(iy) - cy;
          z[grid.Index(ix, iy)] += h * std::exp(-(dx * dx / (2 * w * w) + dy * dy / (2 * d * d)));
        }
      continue;
    }
    const double h = s.kind == TerrainSpec::Kind::kFlatBoxes ? s.height_m : uneven(rng);
    for (int iy = 0; iy < grid.ny(); ++iy)
      for (int ix = 0; ix < grid.nx(); ++ix) {
        if (std::abs(grid.CentreX(ix) - cx) <= w / 2 && std::abs(grid.CentreY(iy) - cy) <= d / 2) {
          double& cell = z[grid.Index(ix, iy)];
          cell = std::max(cell, h);
        }
      }
  }
  return HeightMap(grid, std::move(z), s.surface);
}

}  // namespace vantage::core
