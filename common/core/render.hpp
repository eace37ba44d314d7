// The simulated camera's image: a scanline rasteriser with a depth buffer over the scene's
// triangles (scene.hpp), through the ideal pinhole of camera.hpp.
//
// Each pixel's value is the surface seen through its centre: the triangle nearest along the
// ray (depth test on the camera-frame z), its texture sampled bilinearly at the perspective-
// correct texture coordinates, times the face's Lambertian shade; then exposure (a gain), and,
// when asked, Gaussian sensor noise drawn from a seeded generator, rounded to 8 bits. Pixels
// that see no surface get the sky value. Triangles are clipped against the near plane
// z = near_m, so a face reaching behind the camera still draws what lies in front.
//
// Pixel centres are at (ix + 0.5, iy + 0.5) (COLMAP's convention, camera.hpp). A pixel belongs
// to a triangle when its centre lies inside it or on a top-left edge (the usual fill rule:
// shared edges draw once).
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "common/core/camera.hpp"
#include "common/core/scene.hpp"

namespace vantage::core {

struct GreyImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  ///< row-major, top row first
  std::uint8_t at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

struct RenderOptions {
  double near_m = 0.02;      ///< the near clipping plane
  double exposure = 1.0;     ///< gain on the shaded albedo (1: albedo 1 in full sun is white)
  double noise_sigma = 0.0;  ///< sensor noise, standard deviation in grey levels (0: none)
  std::uint8_t sky = 0;      ///< what a pixel that sees nothing shows
};

/// What the renderer leaves beside the image: per pixel the camera-frame depth of the surface
/// seen (+inf where none) and the index of its triangle (−1 where none).
struct RenderBuffers {
  std::vector<float> depth;
  std::vector<std::int32_t> triangle;
};

/// Renders `scene` from `pose` through `cam` into `image` (resized to the camera's size).
/// `noise_rng` is drawn from only when options.noise_sigma > 0. `buffers`, when given, gets the
/// depth and triangle buffers.
void Render(const Scene& scene, const PinholeCamera& cam, const CameraPose& pose,
            const RenderOptions& options, GreyImage* image, std::mt19937_64* noise_rng = nullptr,
            RenderBuffers* buffers = nullptr);

}  // namespace vantage::core
