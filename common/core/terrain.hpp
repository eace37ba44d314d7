// Terrain for the CAO coverage mission (Renzaglia et al. 2012, Section III): a height map on a
// regular grid, z = f(x, y) piecewise constant over each cell, and the paper's kinds of
// terrain as seeded generators.
//
// Choices (also in docs/terrain.md): a terrain point q is the centre of a cell at the cell's
// height; each cell stands for its horizontal area (the "area" of (3.10)–(3.11) and of the coverage
// percentage is the area projected on the (x, y) plane). Between the centres the surface is
// read by the map's SurfaceModel (segment.hpp): flat-topped columns, exact for boxes, or
// triangles through the centres for smooth relief.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "common/core/geometry.hpp"
#include "common/core/segment.hpp"

namespace vantage::core {

class HeightMap {
 public:
  /// Throws std::invalid_argument when `heights` does not match the grid or holds a
  /// non-finite value.
  HeightMap(const Grid2D& grid, std::vector<double> heights,
            SurfaceModel model = SurfaceModel::kColumns);

  const Grid2D& grid() const { return grid_; }
  SurfaceModel model() const { return model_; }
  /// The same heights read by another model.
  HeightMap WithModel(SurfaceModel model) const { return HeightMap(grid_, z_, model); }
  double At(int ix, int iy) const { return z_[grid_.Index(ix, iy)]; }
  double AtIndex(int k) const { return z_[k]; }
  /// Height of the cell holding (x, y); NaN outside the grid.
  double HeightAt(double x, double y) const;
  /// The model's surface at (x, y): HeightAt for columns (the highest cell on a boundary), the
  /// interpolated height for triangles; NaN outside the grid.
  double SurfaceAt(double x, double y) const;
  double min_height() const;
  double max_height() const;
  const std::vector<double>& heights() const { return z_; }

 private:
  Grid2D grid_;
  std::vector<double> z_;
  SurfaceModel model_;
};

/// The paper's kinds of terrain (Section IV), and a stand-in for a surveyed one; all seeded
/// and reproducible.
struct TerrainSpec {
  enum class Kind { kFlatBoxes, kUnevenBoxes, kHills, kFractal };
  Kind kind = Kind::kFlatBoxes;
  Interval x{0.0, 10.0};
  Interval y{0.0, 10.0};
  double cell_m = 0.1;
  int obstacles = 7;  ///< boxes or hills
  double height_m =
      1.0;  ///< box height (flat boxes), or the largest height (uneven, hills, fractal relief)
  double min_size_m = 0.5;  ///< box side (or hill σ) range; fractal: the smallest feature
  double max_size_m = 1.5;  ///< fractal: the largest feature (the coarsest lattice)
  std::uint64_t seed = 1;
  /// Obstacles are drawn again (up to 100 times) until their footprint keeps `clear_radius_m`
  /// from each of these points — the robots' starts, so that every seed gives a valid start.
  std::vector<Vec2> keep_clear;
  double clear_radius_m = 0.5;
  /// How the map is read between centres (scenario terrain.surface; default DefaultSurface).
  SurfaceModel surface = SurfaceModel::kColumns;
};

/// The model a kind of terrain is read by unless the scenario says otherwise: columns for the
/// box terrains (where they are the terrain itself), triangles for hills and files (smooth or
/// surveyed relief sampled at the cell centres).
inline SurfaceModel DefaultSurface(TerrainSpec::Kind kind) {
  return kind == TerrainSpec::Kind::kHills || kind == TerrainSpec::Kind::kFractal
             ? SurfaceModel::kTriangles
             : SurfaceModel::kColumns;
}

/// Generates the terrain: axis-aligned boxes of one height or of uniform random heights in
/// [0.2, height] on flat ground, a sum of Gaussian hills, or fractal relief (a stand-in for a
/// surveyed model at any size: octaves of smoothly interpolated lattice noise from the largest
/// feature, max_size, down to the smallest, min_size, each half the wavelength and half the
/// amplitude of the one before, scaled to span [0, height]; `keep_clear` is not applied).
/// Throws std::invalid_argument on a bad spec (non-positive sizes, ranges out of order).
HeightMap GenerateTerrain(const TerrainSpec& spec);

}  // namespace vantage::core
