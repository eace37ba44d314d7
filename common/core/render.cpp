#include "common/core/render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace vantage::core {

namespace {

// A vertex in the camera frame with what is interpolated across the triangle.
struct ClipVertex {
  Vec3 c;   // camera-frame position
  Vec2 uv;  // texture coordinates (texels)
};

// Sutherland–Hodgman against z ≥ near: a triangle becomes at most a quadrilateral.
int ClipNear(const std::array<ClipVertex, 3>& in, double near, std::array<ClipVertex, 4>* out) {
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    const ClipVertex& a = in[i];
    const ClipVertex& b = in[(i + 1) % 3];
    const bool a_in = a.c.z() >= near, b_in = b.c.z() >= near;
    if (a_in) (*out)[n++] = a;
    if (a_in != b_in) {
      const double s = (near - a.c.z()) / (b.c.z() - a.c.z());
      (*out)[n++] = {a.c + s * (b.c - a.c), a.uv + s * (b.uv - a.uv)};
    }
  }
  return n;
}

// A projected vertex: screen position and the perspective-correct attributes (1/z, u/z, v/z).
struct ScreenVertex {
  double x, y, inv_z, u_z, v_z;
};

// Is the edge a → b a top or left edge of a triangle whose area cross(b − a, c − a) is > 0 in
// screen coordinates (y down)? Then pixel centres on it belong to this triangle.
bool TopLeft(const ScreenVertex& a, const ScreenVertex& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  return dy < 0.0 || (dy == 0.0 && dx > 0.0);
}

struct Target {
  const PinholeCamera& cam;
  const Texture& texture;
  float gain;  // shade × exposure × 255
  int triangle;
  std::vector<float>& value;
  std::vector<float>& depth;
  std::vector<std::int32_t>* ids;
};

void Raster(ScreenVertex a, ScreenVertex b, ScreenVertex c, const Target& t) {
  double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  if (area == 0.0 || !std::isfinite(area)) return;
  if (area < 0.0) {
    std::swap(b, c);
    area = -area;
  }
  const int w = t.cam.width, h = t.cam.height;
  const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x}) - 0.5)));
  const int x1 = std::min(w - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x}) - 0.5)));
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y}) - 0.5)));
  const int y1 = std::min(h - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y}) - 0.5)));
  if (x0 > x1 || y0 > y1) return;
  // Edge functions: e_bc(p) weighs a, e_ca(p) weighs b, e_ab(p) weighs c; each is linear in p.
  struct Edge {
    double dx, dy, x, y;  // from (x, y) along (dx, dy)
    bool top_left;
    double At(double px, double py) const { return dx * (py - y) - dy * (px - x); }
  };
  const Edge e0{c.x - b.x, c.y - b.y, b.x, b.y, TopLeft(b, c)};
  const Edge e1{a.x - c.x, a.y - c.y, c.x, c.y, TopLeft(c, a)};
  const Edge e2{b.x - a.x, b.y - a.y, a.x, a.y, TopLeft(a, b)};
  const double inv_area = 1.0 / area;
  for (int iy = y0; iy <= y1; ++iy) {
    const double py = iy + 0.5;
    double w0 = e0.At(x0 + 0.5, py), w1 = e1.At(x0 + 0.5, py), w2 = e2.At(x0 + 0.5, py);
    // Moving one pixel right changes an edge function by −dy.
    const double s0 = -e0.dy, s1 = -e1.dy, s2 = -e2.dy;
    std::size_t idx = static_cast<std::size_t>(iy) * w + x0;
    for (int ix = x0; ix <= x1; ++ix, ++idx, w0 += s0, w1 += s1, w2 += s2) {
      if (w0 < 0.0 || w1 < 0.0 || w2 < 0.0) continue;
      if ((w0 == 0.0 && !e0.top_left) || (w1 == 0.0 && !e1.top_left) || (w2 == 0.0 && !e2.top_left))
        continue;
      const double l0 = w0 * inv_area, l1 = w1 * inv_area, l2 = 1.0 - l0 - l1;
      const double inv_z = l0 * a.inv_z + l1 * b.inv_z + l2 * c.inv_z;
      if (!(inv_z > 0.0)) continue;
      const double z = 1.0 / inv_z;
      if (z >= t.depth[idx]) continue;
      const double u = (l0 * a.u_z + l1 * b.u_z + l2 * c.u_z) * z;
      const double v = (l0 * a.v_z + l1 * b.v_z + l2 * c.v_z) * z;
      t.depth[idx] = static_cast<float>(z);
      t.value[idx] = t.gain * t.texture.Sample(u, v);
      if (t.ids) (*t.ids)[idx] = t.triangle;
    }
  }
}

}  // namespace

void Render(const Scene& scene, const PinholeCamera& cam, const CameraPose& pose,
            const RenderOptions& options, GreyImage* image, std::mt19937_64* noise_rng,
            RenderBuffers* buffers) {
  const std::size_t pixels = static_cast<std::size_t>(cam.width) * cam.height;
  std::vector<float> value(pixels, static_cast<float>(options.sky));
  std::vector<float> depth(pixels, std::numeric_limits<float>::infinity());
  std::vector<std::int32_t> ids;
  if (buffers) ids.assign(pixels, -1);
  const Vec3 centre = pose.Centre();
  const auto& tris = scene.triangles();
  for (std::size_t k = 0; k < tris.size(); ++k) {
    const Triangle& tr = tris[k];
    // A face seen from behind draws nothing (every surface is one-sided: the blocks are closed,
    // the ground is seen from above).
    if ((tr.b - tr.a).cross(tr.c - tr.a).dot(centre - tr.a) <= 0.0) continue;
    const std::array<ClipVertex, 3> in{ClipVertex{pose.R * tr.a + pose.t, tr.ta},
                                       ClipVertex{pose.R * tr.b + pose.t, tr.tb},
                                       ClipVertex{pose.R * tr.c + pose.t, tr.tc}};
    if (in[0].c.z() < options.near_m && in[1].c.z() < options.near_m &&
        in[2].c.z() < options.near_m)
      continue;
    std::array<ClipVertex, 4> poly;
    const int n = ClipNear(in, options.near_m, &poly);
    if (n < 3) continue;
    std::array<ScreenVertex, 4> s;
    for (int i = 0; i < n; ++i) {
      const double iz = 1.0 / poly[i].c.z();
      s[i] = {cam.fx * poly[i].c.x() * iz + cam.cx, cam.fy * poly[i].c.y() * iz + cam.cy, iz,
              poly[i].uv.x() * iz, poly[i].uv.y() * iz};
    }
    const Target t{cam,
                   scene.textures()[tr.texture],
                   static_cast<float>(tr.shade * options.exposure * 255.0),
                   static_cast<int>(k),
                   value,
                   depth,
                   buffers ? &ids : nullptr};
    for (int i = 1; i + 1 < n; ++i) Raster(s[0], s[i], s[i + 1], t);
  }
  image->width = cam.width;
  image->height = cam.height;
  image->pixels.resize(pixels);
  std::normal_distribution<double> noise(0.0, options.noise_sigma);
  const bool noisy = options.noise_sigma > 0.0 && noise_rng != nullptr;
  for (std::size_t i = 0; i < pixels; ++i) {
    double v = value[i];
    if (noisy) v += noise(*noise_rng);
    image->pixels[i] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
  }
  if (buffers) {
    buffers->depth = std::move(depth);
    buffers->triangle = std::move(ids);
  }
}

}  // namespace vantage::core
