#include "common/core/scene.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace vantage::core {

const char* SurfaceName(SurfaceKind k) {
  switch (k) {
    case SurfaceKind::kGround:
      return "ground";
    case SurfaceKind::kRoof:
      return "roof";
    case SurfaceKind::kWallPosX:
      return "wall_+x";
    case SurfaceKind::kWallNegX:
      return "wall_-x";
    case SurfaceKind::kWallPosY:
      return "wall_+y";
    case SurfaceKind::kWallNegY:
      return "wall_-y";
  }
  return "?";
}

float Texture::Sample(double u, double v) const {
  const double x = std::clamp(u - 0.5, 0.0, static_cast<double>(width - 1));
  const double y = std::clamp(v - 0.5, 0.0, static_cast<double>(height - 1));
  const int x0 = std::min(static_cast<int>(x), width - 1),
            y0 = std::min(static_cast<int>(y), height - 1);
  const int x1 = std::min(x0 + 1, width - 1), y1 = std::min(y0 + 1, height - 1);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const float* row0 = &texels[static_cast<std::size_t>(y0) * width];
  const float* row1 = &texels[static_cast<std::size_t>(y1) * width];
  const float top = row0[x0] + fx * (row0[x1] - row0[x0]);
  const float bottom = row1[x0] + fx * (row1[x1] - row1[x0]);
  return top + fy * (bottom - top);
}

Vec3 Scene::Sun() {
  const double el = 55.0 * std::numbers::pi / 180.0, az = 30.0 * std::numbers::pi / 180.0;
  return Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
}

namespace {

constexpr double kAmbient = 0.35;

float Shade(const Vec3& normal) {
  return static_cast<float>(kAmbient + (1.0 - kAmbient) *
                                           std::max(0.0, normal.normalized().dot(Scene::Sun())));
}

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

Scene::Scene(const Box3& box, const SceneSpec& spec, std::mt19937_64& rng) : box_(box) {
  Require(box.x.length() > 0 && box.y.length() > 0 && box.z.length() > 0,
          "scene: the target box is empty");
  Require(spec.texel_m > 0, "scene.texel_m: " + std::to_string(spec.texel_m) + ": must be > 0");
  Require(spec.ground_cells >= 1,
          "scene.ground_cells: " + std::to_string(spec.ground_cells) + ": must be >= 1");
  Require(spec.relief_m >= 0 && spec.relief_m < box.z.length(),
          "scene.relief_m: " + std::to_string(spec.relief_m) +
              ": must be >= 0 and below the target box's height");
  Require(spec.blocks >= 0, "scene.blocks: " + std::to_string(spec.blocks) + ": must be >= 0");
  Require(spec.block_size_m.lo > 0 && spec.block_size_m.hi >= spec.block_size_m.lo,
          "scene.block_size_m: must be [min, max] with 0 < min <= max");
  Require(spec.block_height_m.lo > 0 && spec.block_height_m.hi >= spec.block_height_m.lo,
          "scene.block_height_m: must be [min, max] with 0 < min <= max");
  Require(spec.block_gap_m >= 0, "scene.block_gap_m: must be >= 0");
  relief_m_ = spec.relief_m;
  ground_cells_ = spec.ground_cells;
  BuildGround(spec, rng);
  // Blocks: footprints drawn until they fit apart from each other (a bounded number of draws).
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double gap = spec.block_gap_m;
  int tries = 0;
  while (static_cast<int>(blocks_.size()) < spec.blocks) {
    Require(++tries <= 1000 * std::max(1, spec.blocks),
            "scene.blocks: " + std::to_string(spec.blocks) +
                " blocks of scene.block_size_m do not fit in the target box " +
                "at scene.block_gap_m apart");
    const double w = spec.block_size_m.lo + unit(rng) * spec.block_size_m.length();
    const double d = spec.block_size_m.lo + unit(rng) * spec.block_size_m.length();
    const double span_x = box.x.length() - w - 2 * gap, span_y = box.y.length() - d - 2 * gap;
    const double ux = unit(rng), uy = unit(rng), uh = unit(rng);
    if (span_x <= 0 || span_y <= 0) continue;
    Block b;
    b.x = {box.x.lo + gap + ux * span_x, 0.0};
    b.x.hi = b.x.lo + w;
    b.y = {box.y.lo + gap + uy * span_y, 0.0};
    b.y.hi = b.y.lo + d;
    const bool clear = std::all_of(blocks_.begin(), blocks_.end(), [&](const Block& o) {
      return b.x.lo >= o.x.hi + gap || o.x.lo >= b.x.hi + gap || b.y.lo >= o.y.hi + gap ||
             o.y.lo >= b.y.hi + gap;
    });
    if (!clear) continue;
    // The roof stands block_height above the highest ground under the footprint (the mesh's),
    // capped at the box's top.
    double ground_top = box.z.lo;
    const int k = 8;
    for (int i = 0; i <= k; ++i)
      for (int j = 0; j <= k; ++j)
        ground_top = std::max(ground_top, MeshGroundHeight(b.x.lo + b.x.length() * i / k,
                                                           b.y.lo + b.y.length() * j / k));
    b.top =
        std::min(box.z.hi, ground_top + spec.block_height_m.lo + uh * spec.block_height_m.length());
    Require(b.top > ground_top + 1e-6,
            "scene.relief_m: the ground reaches the target box's top: no room for blocks");
    blocks_.push_back(b);
    BuildBlock(b, spec, rng);
  }
}

void Scene::BuildGround(const SceneSpec& spec, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Three waves of wavelength 0.4–1.2 of the box's larger side, in random directions.
  const double side = std::max(box_.x.length(), box_.y.length());
  for (int i = 0; i < 3; ++i) {
    const double wavelength = side * (0.4 + 0.8 * unit(rng));
    const double dir = 2.0 * std::numbers::pi * unit(rng);
    const double k = 2.0 * std::numbers::pi / wavelength;
    waves_.push_back({k * std::cos(dir), k * std::sin(dir), 2.0 * std::numbers::pi * unit(rng)});
  }
  // The sum's range over the box (sampled finely), so that g spans [z_lo, z_lo + relief].
  wave_lo_ = 1e300;
  wave_hi_ = -1e300;
  const int m = 256;
  for (int i = 0; i <= m; ++i)
    for (int j = 0; j <= m; ++j) {
      const double x = box_.x.lo + box_.x.length() * i / m, y = box_.y.lo + box_.y.length() * j / m;
      double s = 0.0;
      for (const Wave& w : waves_) s += std::sin(w.kx * x + w.ky * y + w.phase);
      wave_lo_ = std::min(wave_lo_, s);
      wave_hi_ = std::max(wave_hi_, s);
    }
  if (wave_hi_ <= wave_lo_) wave_hi_ = wave_lo_ + 1.0;
  const int tex = AddTexture(box_.x.length(), box_.y.length(), spec.texel_m, rng);
  const int n = ground_cells_;
  const double cx = box_.x.length() / n, cy = box_.y.length() / n;
  auto vertex = [&](int i, int j) {
    const double x = box_.x.lo + i * cx, y = box_.y.lo + j * cy;
    return Vec3(x, y, GroundHeight(x, y));
  };
  auto texcoord = [&](const Vec3& p) {
    return Vec2((p.x() - box_.x.lo) / spec.texel_m, (p.y() - box_.y.lo) / spec.texel_m);
  };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Vec3 a = vertex(i, j), b = vertex(i + 1, j), c = vertex(i + 1, j + 1),
                 d = vertex(i, j + 1);
      for (const auto& [p, q, r] : {std::tuple{a, b, c}, std::tuple{a, c, d}}) {
        Triangle t{p,
                   q,
                   r,
                   texcoord(p),
                   texcoord(q),
                   texcoord(r),
                   tex,
                   Shade((q - p).cross(r - p)),
                   SurfaceKind::kGround};
        triangles_.push_back(t);
      }
    }
}

double Scene::GroundHeight(double x, double y) const {
  double s = 0.0;
  for (const Wave& w : waves_) s += std::sin(w.kx * x + w.ky * y + w.phase);
  const double unit = std::clamp((s - wave_lo_) / (wave_hi_ - wave_lo_), 0.0, 1.0);
  return box_.z.lo + relief_m_ * unit;
}

double Scene::MeshGroundHeight(double x, double y) const {
  const int n = ground_cells_;
  const double cx = box_.x.length() / n, cy = box_.y.length() / n;
  const double fx = std::clamp((x - box_.x.lo) / cx, 0.0, static_cast<double>(n));
  const double fy = std::clamp((y - box_.y.lo) / cy, 0.0, static_cast<double>(n));
  const int i = std::min(static_cast<int>(fx), n - 1), j = std::min(static_cast<int>(fy), n - 1);
  const double s = fx - i, t = fy - j;
  auto g = [&](int a, int b) { return GroundHeight(box_.x.lo + a * cx, box_.y.lo + b * cy); };
  // The square's two triangles (a b c) and (a c d), split along its diagonal s = t.
  const double ga = g(i, j), gb = g(i + 1, j), gc = g(i + 1, j + 1), gd = g(i, j + 1);
  if (s >= t) return ga + s * (gb - ga) + t * (gc - gb);
  return ga + t * (gd - ga) + s * (gc - gd);
}

bool Scene::InsideBlock(double x, double y) const {
  return std::any_of(blocks_.begin(), blocks_.end(), [&](const Block& b) {
    return x > b.x.lo && x < b.x.hi && y > b.y.lo && y < b.y.hi;
  });
}

int Scene::AddTexture(double width_m, double height_m, double texel_m, std::mt19937_64& rng) {
  Texture t;
  t.width = std::max(2, static_cast<int>(std::ceil(width_m / texel_m)) + 1);
  t.height = std::max(2, static_cast<int>(std::ceil(height_m / texel_m)) + 1);
  t.texels.assign(static_cast<std::size_t>(t.width) * t.height, 0.0f);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  // Value noise, four octaves: a lattice of random values every `wave` texels, interpolated
  // with smoothstep; amplitudes fall with the wavelength.
  const int waves[] = {32, 16, 8, 4};
  const float amps[] = {1.0f, 0.7f, 0.5f, 0.35f};
  for (int o = 0; o < 4; ++o) {
    const int w = waves[o];
    const int lx = t.width / w + 2, ly = t.height / w + 2;
    std::vector<float> lattice(static_cast<std::size_t>(lx) * ly);
    for (float& v : lattice) v = unit(rng);
    for (int y = 0; y < t.height; ++y) {
      const int gy = y / w;
      float fy = static_cast<float>(y % w) / w;
      fy = fy * fy * (3.0f - 2.0f * fy);
      for (int x = 0; x < t.width; ++x) {
        const int gx = x / w;
        float fx = static_cast<float>(x % w) / w;
        fx = fx * fx * (3.0f - 2.0f * fx);
        const float* r0 = &lattice[static_cast<std::size_t>(gy) * lx];
        const float* r1 = r0 + lx;
        const float top = r0[gx] + fx * (r0[gx + 1] - r0[gx]);
        const float bottom = r1[gx] + fx * (r1[gx + 1] - r1[gx]);
        t.texels[static_cast<std::size_t>(y) * t.width + x] +=
            amps[o] * (top + fy * (bottom - top));
      }
    }
  }
  // Stretch to [0.08, 0.92]: contrast without clipping.
  const auto [lo, hi] = std::minmax_element(t.texels.begin(), t.texels.end());
  const float a = *lo, span = std::max(*hi - *lo, 1e-6f);
  for (float& v : t.texels) v = 0.08f + 0.84f * (v - a) / span;
  textures_.push_back(std::move(t));
  return static_cast<int>(textures_.size()) - 1;
}

void Scene::BuildBlock(const Block& b, const SceneSpec& spec, std::mt19937_64& rng) {
  // Walls start below the lowest ground under the block (buried: the z-buffer hides the rest).
  const double base = box_.z.lo - 0.01;
  const double texel = spec.texel_m;
  auto wall = [&](const Vec3& from, const Vec3& to, SurfaceKind kind) {
    const double len = (to - from).norm(), h = b.top - base;
    const int tex = AddTexture(len, h, texel, rng);
    const Vec3 a(from.x(), from.y(), base), c(to.x(), to.y(), b.top);
    const Vec3 bb(to.x(), to.y(), base), d(from.x(), from.y(), b.top);
    const Vec2 ta(0, h / texel), tb(len / texel, h / texel), tc(len / texel, 0), td(0, 0);
    // Wound so that the normal (q − p) × (r − p) points out of the block.
    const float shade = Shade((bb - a).cross(c - a));
    triangles_.push_back({a, bb, c, ta, tb, tc, tex, shade, kind});
    triangles_.push_back({a, c, d, ta, tc, td, tex, shade, kind});
  };
  // Walking each face with the block on its left seen from above puts the outward normal first.
  wall({b.x.lo, b.y.lo, 0}, {b.x.hi, b.y.lo, 0}, SurfaceKind::kWallNegY);
  wall({b.x.hi, b.y.lo, 0}, {b.x.hi, b.y.hi, 0}, SurfaceKind::kWallPosX);
  wall({b.x.hi, b.y.hi, 0}, {b.x.lo, b.y.hi, 0}, SurfaceKind::kWallPosY);
  wall({b.x.lo, b.y.hi, 0}, {b.x.lo, b.y.lo, 0}, SurfaceKind::kWallNegX);
  const int tex = AddTexture(b.x.length(), b.y.length(), texel, rng);
  const Vec3 a(b.x.lo, b.y.lo, b.top), bb(b.x.hi, b.y.lo, b.top), c(b.x.hi, b.y.hi, b.top),
      d(b.x.lo, b.y.hi, b.top);
  auto tc = [&](const Vec3& p) { return Vec2((p.x() - b.x.lo) / texel, (p.y() - b.y.lo) / texel); };
  const float shade = Shade(Vec3::UnitZ());
  triangles_.push_back({a, bb, c, tc(a), tc(bb), tc(c), tex, shade, SurfaceKind::kRoof});
  triangles_.push_back({a, c, d, tc(a), tc(c), tc(d), tex, shade, SurfaceKind::kRoof});
}

std::vector<Scene::Point> Scene::SampleSurface(double spacing_m) const {
  if (!(spacing_m > 0)) throw std::invalid_argument("surface sampling spacing must be > 0");
  std::vector<Point> out;
  auto steps = [&](double len) {
    return std::max(1, static_cast<int>(std::round(len / spacing_m)));
  };
  // The ground outside the blocks, at the mesh's heights, with the mesh's normal.
  const int nx = steps(box_.x.length()), ny = steps(box_.y.length());
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x = box_.x.lo + (i + 0.5) * box_.x.length() / nx,
                   y = box_.y.lo + (j + 0.5) * box_.y.length() / ny;
      if (InsideBlock(x, y)) continue;
      const double e = 1e-4;
      const Vec3 n(-(MeshGroundHeight(x + e, y) - MeshGroundHeight(x - e, y)) / (2 * e),
                   -(MeshGroundHeight(x, y + e) - MeshGroundHeight(x, y - e)) / (2 * e), 1.0);
      out.push_back({Vec3(x, y, MeshGroundHeight(x, y)), n.normalized(), SurfaceKind::kGround});
    }
  for (const Block& b : blocks_) {
    const int bx = steps(b.x.length()), by = steps(b.y.length());
    for (int j = 0; j < by; ++j)
      for (int i = 0; i < bx; ++i)
        out.push_back({Vec3(b.x.lo + (i + 0.5) * b.x.length() / bx,
                            b.y.lo + (j + 0.5) * b.y.length() / by, b.top),
                       Vec3::UnitZ(), SurfaceKind::kRoof});
    // Walls: the parts above the ground.
    auto wall = [&](double x0, double y0, double x1, double y1, const Vec3& n, SurfaceKind kind) {
      const double len = std::hypot(x1 - x0, y1 - y0);
      const int m = steps(len), h = steps(b.top - box_.z.lo);
      for (int i = 0; i < m; ++i) {
        const double f = (i + 0.5) / m, x = x0 + f * (x1 - x0), y = y0 + f * (y1 - y0);
        const double g = MeshGroundHeight(x, y);
        for (int k = 0; k < h; ++k) {
          const double z = box_.z.lo + (k + 0.5) * (b.top - box_.z.lo) / h;
          if (z > g) out.push_back({Vec3(x, y, z), n, kind});
        }
      }
    };
    wall(b.x.lo, b.y.lo, b.x.hi, b.y.lo, -Vec3::UnitY(), SurfaceKind::kWallNegY);
    wall(b.x.hi, b.y.lo, b.x.hi, b.y.hi, Vec3::UnitX(), SurfaceKind::kWallPosX);
    wall(b.x.hi, b.y.hi, b.x.lo, b.y.hi, Vec3::UnitY(), SurfaceKind::kWallPosY);
    wall(b.x.lo, b.y.hi, b.x.lo, b.y.lo, -Vec3::UnitX(), SurfaceKind::kWallNegX);
  }
  return out;
}

}  // namespace vantage::core
