// The scene the drones photograph: a true 3-D surface inside the target box (Shimizu et al.
// 2022 photograph a target box "for 3-D map reconstruction", Section I; the paper gives the box,
// not what is in it, so the contents are vantage's choice, made here).
//
// What is in the box (SceneSpec, the scenario's `scene` block):
//  - the ground: a height field z = g(x, y) over the box's x × y, z_lo plus `relief_m` times a
//    sum of three seeded sinusoids scaled to [0, 1] (smooth hills, known in closed form: the
//    ground truth is exact, not a sampled mesh), triangulated on a regular grid of
//    `ground_cells` × `ground_cells` squares;
//  - `blocks` axis-aligned blocks (buildings, crates): footprints of `block_size_m` [min, max]
//    per side drawn uniformly inside the box, at least `block_gap_m` apart, heights above the
//    ground drawn in `block_height_m` [min, max] and capped at z_hi; four vertical walls (one per
//    facing: +x, −x, +y, −y) that only oblique views see, and a flat roof.
//
// Texture. Every surface carries its own grey-level texture, made once from seeded value noise
// (four octaves, wavelengths 4–32 texels of `texel_m`), over its own 2-D coordinates: (x, y) for
// the ground and roofs, (distance along the wall, z) for walls. It is fixed to the surface, so
// every view of a point sees the same texture (what feature matching needs), and a surface lit
// by a fixed sun (Lambertian: ambient + (1 − ambient)·max(0, n·sun)) keeps its brightness from
// every view.
//
// Randomness: every draw comes from the one std::mt19937_64 passed in (the scenario's seed).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "common/core/geometry.hpp"

namespace vantage::core {

/// The box the scene fills (the mission's target box).
struct Box3 {
  Interval x, y, z;
};

struct SceneSpec {
  double relief_m = 0.1;               ///< height of the ground's hills above z_lo
  int ground_cells = 48;               ///< the ground mesh: ground_cells × ground_cells squares
  int blocks = 4;                      ///< how many blocks stand on the ground
  Interval block_size_m{0.25, 0.5};    ///< side of a block's footprint
  Interval block_height_m{0.15, 0.4};  ///< height of a block's roof above the ground's top
  double block_gap_m = 0.1;  ///< least distance between two footprints (and to the box's edge)
  double texel_m = 0.004;    ///< texture resolution on every surface
};

/// What a surface is, for scoring a reconstruction per orientation.
enum class SurfaceKind : std::uint8_t {
  kGround,
  kRoof,
  kWallPosX,
  kWallNegX,
  kWallPosY,
  kWallNegY
};
inline constexpr int kSurfaceKinds = 6;
/// "ground", "roof", "wall_+x", "wall_-x", "wall_+y", "wall_-y".
const char* SurfaceName(SurfaceKind k);

/// A grey-level texture over [0, 1]² (row-major, texel (0, 0) at u = v = 0).
struct Texture {
  int width = 0;
  int height = 0;
  std::vector<float> texels;  ///< albedo in [0, 1]
  /// Bilinear lookup at (u, v) in texel units, clamped to the texture.
  float Sample(double u, double v) const;
};

struct Triangle {
  Vec3 a, b, c;
  Vec2 ta, tb, tc;  ///< texture coordinates, in texels of `texture`
  int texture = 0;
  float shade = 1.0f;  ///< the sun's Lambertian factor on this face
  SurfaceKind kind = SurfaceKind::kGround;
};

/// A block: footprint [x0, x1] × [y0, y1], from below the ground to its roof at `top`.
struct Block {
  Interval x, y;
  double top = 0.0;
};

class Scene {
 public:
  /// Builds the scene in `box` from `spec`, drawing from `rng`. Throws std::invalid_argument for
  /// a spec that cannot fit (a key named in the message: blocks that cannot be placed, a texel
  /// or size ≤ 0, relief above the box).
  Scene(const Box3& box, const SceneSpec& spec, std::mt19937_64& rng);

  const Box3& box() const { return box_; }
  const std::vector<Triangle>& triangles() const { return triangles_; }
  const std::vector<Texture>& textures() const { return textures_; }
  const std::vector<Block>& blocks() const { return blocks_; }
  /// The unit vector toward the sun (elevation 55°, azimuth 30° from +x).
  static Vec3 Sun();

  /// The ground's height g(x, y) in closed form (the mesh interpolates it on its grid).
  double GroundHeight(double x, double y) const;

  /// The true surface, sampled every `spacing_m` (m) on each face: only what is open to the
  /// sky-side of the scene (ground outside the blocks, roofs, the walls' parts above the
  /// ground), each point with its outward normal and kind. Point heights on the ground are the
  /// mesh's (what the renderer draws), so the truth and the images agree.
  struct Point {
    Vec3 p;
    Vec3 normal;
    SurfaceKind kind;
  };
  std::vector<Point> SampleSurface(double spacing_m) const;

  /// The mesh's ground height at (x, y): the triangle of the ground grid under it, interpolated.
  double MeshGroundHeight(double x, double y) const;

 private:
  void BuildGround(const SceneSpec& spec, std::mt19937_64& rng);
  void BuildBlock(const Block& b, const SceneSpec& spec, std::mt19937_64& rng);
  int AddTexture(double width_m, double height_m, double texel_m, std::mt19937_64& rng);
  bool InsideBlock(double x, double y) const;

  Box3 box_;
  double relief_m_ = 0.0;
  int ground_cells_ = 1;
  struct Wave {
    double kx, ky, phase;
  };
  std::vector<Wave> waves_;
  double wave_lo_ = 0.0, wave_hi_ = 1.0;  ///< the sum's range, for scaling to [0, 1]
  std::vector<Triangle> triangles_;
  std::vector<Texture> textures_;
  std::vector<Block> blocks_;
};

}  // namespace vantage::core
