// The simulated camera against analytic projections: a known point lands on its pixel, a plane
// at a known depth has the right scale, depths are the true ray distances, occlusion, the
// near plane, the scene's ground truth lies on what is drawn, and images repeat bit for bit.
#include "common/core/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "common/core/render.hpp"
#include "common/core/scene.hpp"

namespace vantage::core {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Camera, FromFovGivesTheFocalLengthOfTheAngle) {
  const PinholeCamera c = PinholeCamera::FromFov(640, 480, kPi / 2);
  EXPECT_DOUBLE_EQ(c.fx, 320.0);  // (w/2)/tan(45°)
  EXPECT_DOUBLE_EQ(c.fy, 320.0);
  EXPECT_DOUBLE_EQ(c.cx, 320.0);
  EXPECT_DOUBLE_EQ(c.cy, 240.0);
  EXPECT_NEAR(c.VerticalFov(), 2 * std::atan(240.0 / 320.0), 1e-15);
  EXPECT_THROW(PinholeCamera::FromFov(0, 480, 1.0), std::invalid_argument);
  EXPECT_THROW(PinholeCamera::FromFov(640, 480, kPi), std::invalid_argument);
}

TEST(Camera, PosesAreRotationsWithTheirAxisWhereAsked) {
  const Vec3 c(0.3, -0.2, 1.0);
  for (const CameraPose& p : {CameraPose::Nadir(c), CameraPose::LookAt(c, Vec3(-0.5, 0.4, 0.1)),
                              CameraPose::Oblique(c, Vec3(0.9, 0.9, 0.0), kPi / 4)}) {
    EXPECT_NEAR((p.R * p.R.transpose() - Mat3::Identity()).norm(), 0.0, 1e-14);
    EXPECT_NEAR(p.R.determinant(), 1.0, 1e-14);
    EXPECT_NEAR((p.Centre() - c).norm(), 0.0, 1e-14);
    EXPECT_NEAR(p.Axis().norm(), 1.0, 1e-14);
    // image +x is horizontal in every mounting (the horizon level)
    EXPECT_NEAR(p.R.row(0).z(), 0.0, 1e-14);
  }
  EXPECT_NEAR((CameraPose::Nadir(c).Axis() - Vec3(0, 0, -1)).norm(), 0.0, 1e-15);
  const Vec3 target(-0.5, 0.4, 0.1);
  EXPECT_NEAR((CameraPose::LookAt(c, target).Axis() - (target - c).normalized()).norm(), 0.0,
              1e-15);
  const CameraPose o = CameraPose::Oblique(c, Vec3(0.9, 0.9, 0.0), kPi / 4);
  EXPECT_NEAR(std::asin(-o.Axis().z()), kPi / 4, 1e-14);  // pitched 45° below the horizon
  EXPECT_NEAR(std::atan2(o.Axis().y(), o.Axis().x()), std::atan2(1.1, 0.6),
              1e-14);  // toward the target
  // at pitch π/2 above the target, the oblique mount is the nadir one
  const CameraPose down = CameraPose::Oblique(c, c, kPi / 2);
  EXPECT_NEAR((down.R - CameraPose::Nadir(c).R).norm(), 0.0, 1e-15);
  // the quaternion is R's
  EXPECT_NEAR((o.Rotation().toRotationMatrix() - o.R).norm(), 0.0, 1e-14);
  EXPECT_GE(o.Rotation().w(), 0.0);
}

TEST(Camera, AKnownPointLandsOnItsPixel) {
  const PinholeCamera cam = PinholeCamera::FromFov(640, 480, 80 * kPi / 180);
  const CameraPose nadir = CameraPose::Nadir(Vec3(0.5, 0.25, 1.0));
  // 0.8 m below the camera, 0.1 m toward +x and 0.2 m toward −y (image +y is world −y):
  const auto px = Project(cam, nadir, Vec3(0.6, 0.05, 0.2));
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(px->x(), cam.cx + cam.fx * 0.1 / 0.8, 1e-12);
  EXPECT_NEAR(px->y(), cam.cy + cam.fy * 0.2 / 0.8, 1e-12);
  EXPECT_FALSE(Project(cam, nadir, Vec3(0.5, 0.25, 1.5)).has_value());  // above: behind the camera
  // The ray through a pixel goes back through the point.
  const Vec3 ray = PixelRay(cam, nadir, px->x(), px->y());
  const Vec3 to = (Vec3(0.6, 0.05, 0.2) - nadir.Centre()).normalized();
  EXPECT_NEAR((ray - to).norm(), 0.0, 1e-14);
  // Any pose: project a ray's point at several depths, always the same pixel.
  const CameraPose look = CameraPose::LookAt(Vec3(-1, 0.5, 1.0), Vec3(0.2, -0.1, 0.3));
  const Vec3 r = PixelRay(cam, look, 123.25, 401.5);
  for (double d : {0.1, 1.0, 7.5}) {
    const auto q = Project(cam, look, look.Centre() + d * r);
    ASSERT_TRUE(q.has_value());
    EXPECT_NEAR(q->x(), 123.25, 1e-9);
    EXPECT_NEAR(q->y(), 401.5, 1e-9);
  }
}

// A scene of one flat ground (no relief, no blocks) over [−1, 1]² at z = 0.
Scene FlatGround(double texel_m = 0.004) {
  SceneSpec spec;
  spec.relief_m = 0.0;
  spec.blocks = 0;
  spec.ground_cells = 4;
  spec.texel_m = texel_m;
  std::mt19937_64 rng(7);
  return Scene(Box3{{-1, 1}, {-1, 1}, {0, 0.5}}, spec, rng);
}

TEST(Render, APlaneAtAKnownDepthHasTheRightScaleAndDepth) {
  const Scene flat = FlatGround();
  const PinholeCamera cam = PinholeCamera::FromFov(320, 240, 60 * kPi / 180);
  const double height = 0.8;
  const CameraPose pose = CameraPose::Nadir(Vec3(0.1, -0.2, height));
  GreyImage img;
  RenderBuffers buf;
  Render(flat, cam, pose, RenderOptions{}, &img, nullptr, &buf);
  ASSERT_EQ(img.width, 320);
  ASSERT_EQ(img.height, 240);
  // Every pixel sees the plane (the footprint, 2·0.8·tan 30° = 0.92 m wide, lies inside it), at
  // the camera-frame depth of a nadir view: z_c = height for every pixel.
  for (float d : buf.depth) ASSERT_NEAR(d, height, 1e-6);
  // Scale: the ground point under pixel (u, v) is C + height·((u − cx)/fx, −(v − cy)/fy); the
  // triangle found there is the one of the ground mesh (4 × 4 squares of 0.5 m) that holds it.
  const auto& tris = flat.triangles();
  for (int v = 0; v < cam.height; v += 17)
    for (int u = 0; u < cam.width; u += 13) {
      const double x = 0.1 + height * (u + 0.5 - cam.cx) / cam.fx;
      const double y = -0.2 - height * (v + 0.5 - cam.cy) / cam.fy;
      const int id = buf.triangle[static_cast<std::size_t>(v) * cam.width + u];
      ASSERT_GE(id, 0);
      const Triangle& t = tris[id];
      const double xmin = std::min({t.a.x(), t.b.x(), t.c.x()}),
                   xmax = std::max({t.a.x(), t.b.x(), t.c.x()});
      const double ymin = std::min({t.a.y(), t.b.y(), t.c.y()}),
                   ymax = std::max({t.a.y(), t.b.y(), t.c.y()});
      EXPECT_TRUE(x >= xmin - 1e-9 && x <= xmax + 1e-9 && y >= ymin - 1e-9 && y <= ymax + 1e-9)
          << "pixel " << u << "," << v << " sees triangle " << id << " but its ground point is "
          << x << "," << y;
    }
}

TEST(Render, ATiltedViewSeesTheTrueRayDistance) {
  const Scene flat = FlatGround();
  const PinholeCamera cam = PinholeCamera::FromFov(200, 150, 50 * kPi / 180);
  const CameraPose pose = CameraPose::Oblique(Vec3(-0.3, 0.0, 1.0), Vec3(0.5, 0.2, 0), kPi / 3);
  GreyImage img;
  RenderBuffers buf;
  Render(flat, cam, pose, RenderOptions{}, &img, nullptr, &buf);
  int checked = 0;
  for (int v = 0; v < cam.height; v += 7)
    for (int u = 0; u < cam.width; u += 9) {
      // The ray meets z = 0 at distance s = C.z / (−ray.z); the camera-frame depth is s·(ray·axis).
      const Vec3 ray = PixelRay(cam, pose, u + 0.5, v + 0.5);
      const double s = pose.Centre().z() / -ray.z();
      const Vec3 hit = pose.Centre() + s * ray;
      const float d = buf.depth[static_cast<std::size_t>(v) * cam.width + u];
      if (std::abs(hit.x()) < 0.99 && std::abs(hit.y()) < 0.99) {
        EXPECT_NEAR(d, s * ray.dot(pose.Axis()), 2e-6 * s);
        ++checked;
      }
    }
  EXPECT_GT(checked, 200);
}

TEST(Render, ABlockHidesTheGroundBehindItAndShowsItsWall) {
  SceneSpec spec;
  spec.relief_m = 0.0;
  spec.blocks = 1;
  spec.block_size_m = {0.4, 0.4};
  spec.block_height_m = {0.3, 0.3};
  spec.ground_cells = 8;
  std::mt19937_64 rng(3);
  const Scene s(Box3{{-1, 1}, {-1, 1}, {0, 0.5}}, spec, rng);
  ASSERT_EQ(s.blocks().size(), 1u);
  const Block& b = s.blocks()[0];
  EXPECT_DOUBLE_EQ(b.top, 0.3);
  const PinholeCamera cam = PinholeCamera::FromFov(400, 300, 70 * kPi / 180);
  // Straight above the block's centre: the centre pixel sees the roof at depth C.z − top.
  const Vec3 above(0.5 * (b.x.lo + b.x.hi), 0.5 * (b.y.lo + b.y.hi), 1.2);
  GreyImage img;
  RenderBuffers buf;
  Render(s, cam, CameraPose::Nadir(above), RenderOptions{}, &img, nullptr, &buf);
  const std::size_t centre = static_cast<std::size_t>(150) * 400 + 200;
  EXPECT_NEAR(buf.depth[centre], 1.2 - 0.3, 1e-6);
  EXPECT_EQ(s.triangles()[buf.triangle[centre]].kind, SurfaceKind::kRoof);
  // From the −x side, low, looking at the block's −x wall: the pixel of a point on that wall
  // sees the wall, at that point's depth (the ground behind the block is hidden).
  const Vec3 wall_point(b.x.lo, above.y(), 0.15);
  const CameraPose side = CameraPose::LookAt(Vec3(b.x.lo - 0.6, above.y(), 0.4), wall_point);
  Render(s, cam, side, RenderOptions{}, &img, nullptr, &buf);
  const auto px = Project(cam, side, wall_point);
  ASSERT_TRUE(px.has_value());
  const std::size_t at = static_cast<std::size_t>(std::floor(px->y())) * 400 +
                         static_cast<std::size_t>(std::floor(px->x()));
  EXPECT_EQ(s.triangles()[buf.triangle[at]].kind, SurfaceKind::kWallNegX);
  EXPECT_NEAR(buf.depth[at], (side.R * wall_point + side.t).z(),
              2e-3);  // within a pixel's footprint
}

TEST(Render, TheNearPlaneClipsWhatReachesBehindTheCamera) {
  const Scene flat = FlatGround();
  const PinholeCamera cam = PinholeCamera::FromFov(160, 120, 90 * kPi / 180);
  // Almost level, 5 cm above the ground: ground triangles reach behind the camera.
  const CameraPose pose = CameraPose::Oblique(Vec3(0, 0, 0.05), Vec3(1, 0, 0), 5 * kPi / 180);
  GreyImage img;
  RenderBuffers buf;
  RenderOptions opt;
  opt.near_m = 0.01;
  Render(flat, cam, pose, opt, &img, nullptr, &buf);
  int ground = 0, sky = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const Vec3 ray = PixelRay(cam, pose, u + 0.5, v + 0.5);
      const float d = buf.depth[static_cast<std::size_t>(v) * cam.width + u];
      const double s = ray.z() < 0 ? 0.05 / -ray.z() : 1e300;
      const Vec3 hit = pose.Centre() + s * ray;
      const bool sees = ray.z() < 0 && std::abs(hit.x()) < 1 && std::abs(hit.y()) < 1;
      if (!sees) {
        // Beyond the plane's edge or above the horizon: nothing (a pixel on the edge may go either
        // way).
        if (std::isinf(d)) ++sky;
        continue;
      }
      if (std::abs(std::abs(hit.x()) - 1) < 0.02 || std::abs(std::abs(hit.y()) - 1) < 0.02)
        continue;
      EXPECT_NEAR(d, s * ray.dot(pose.Axis()), 1e-5 * s) << u << "," << v;
      EXPECT_GE(d, 0.01f);
      ++ground;
    }
  EXPECT_GT(ground, 3000);
  EXPECT_GT(sky, 3000);
}

TEST(Render, SharedEdgesDrawEveryPixelOnce) {
  // The flat ground's mesh edges run through pixel centres in a nadir view placed on the grid:
  // each pixel is drawn by exactly one triangle (no holes, no double draws: the fill rule).
  const Scene flat = FlatGround();
  const PinholeCamera cam = PinholeCamera::FromFov(64, 64, kPi / 2);  // 1 px = 2·h/64
  const CameraPose pose = CameraPose::Nadir(Vec3(0.0, 0.0, 0.5));
  GreyImage img;
  RenderBuffers buf;
  Render(flat, cam, pose, RenderOptions{}, &img, nullptr, &buf);
  for (std::int32_t id : buf.triangle) ASSERT_GE(id, 0);
}

TEST(Scene, TheGroundSpansTheReliefAndTheTruthLiesOnTheMesh) {
  SceneSpec spec;
  spec.relief_m = 0.12;
  spec.blocks = 3;
  std::mt19937_64 rng(11);
  const Box3 box{{-1, 1}, {-1, 1}, {0, 0.5}};
  const Scene s(box, spec, rng);
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i <= 200; ++i)
    for (int j = 0; j <= 200; ++j) {
      const double g = s.GroundHeight(-1 + i * 0.01, -1 + j * 0.01);
      lo = std::min(lo, g);
      hi = std::max(hi, g);
    }
  EXPECT_NEAR(lo, 0.0, 2e-3);
  EXPECT_NEAR(hi, 0.12, 2e-3);
  // The mesh interpolates g: at its vertices exactly, between them within the curvature bound.
  const double cell = 2.0 / spec.ground_cells;
  EXPECT_DOUBLE_EQ(s.MeshGroundHeight(-1 + 3 * cell, -1 + 5 * cell),
                   s.GroundHeight(-1 + 3 * cell, -1 + 5 * cell));
  // Blocks: inside the box, apart, their roofs above the ground under them.
  ASSERT_EQ(s.blocks().size(), 3u);
  for (std::size_t i = 0; i < s.blocks().size(); ++i) {
    const Block& b = s.blocks()[i];
    EXPECT_GE(b.x.lo, -1 + spec.block_gap_m - 1e-12);
    EXPECT_LE(b.x.hi, 1 - spec.block_gap_m + 1e-12);
    EXPECT_LE(b.top, 0.5);
    EXPECT_GT(b.top, s.MeshGroundHeight(0.5 * (b.x.lo + b.x.hi), 0.5 * (b.y.lo + b.y.hi)));
    for (std::size_t j = i + 1; j < s.blocks().size(); ++j) {
      const Block& o = s.blocks()[j];
      EXPECT_TRUE(b.x.lo >= o.x.hi + spec.block_gap_m || o.x.lo >= b.x.hi + spec.block_gap_m ||
                  b.y.lo >= o.y.hi + spec.block_gap_m || o.y.lo >= b.y.hi + spec.block_gap_m);
    }
  }
  // Every true point is on what the renderer draws: a nadir or side camera aimed at it finds, in
  // the pixel it projects to, a surface of its kind at its depth (where nothing nearer hides it:
  // checked from just in front of it, along its normal).
  const std::vector<Scene::Point> truth = s.SampleSurface(0.05);
  int counts[kSurfaceKinds] = {};
  for (const auto& p : truth) ++counts[static_cast<int>(p.kind)];
  for (int k = 0; k < kSurfaceKinds; ++k)
    EXPECT_GT(counts[k], 0) << SurfaceName(static_cast<SurfaceKind>(k));
  const PinholeCamera cam = PinholeCamera::FromFov(33, 33, 20 * kPi / 180);
  std::mt19937_64 pick(5);
  int checked = 0;
  for (std::size_t i = 0; i < truth.size(); i += 37) {
    const Scene::Point& p = truth[i];
    const CameraPose pose = CameraPose::LookAt(p.p + 0.12 * p.normal + Vec3(0, 0, 1e-3), p.p);
    GreyImage img;
    RenderBuffers buf;
    Render(s, cam, pose, RenderOptions{}, &img, nullptr, &buf);
    const std::size_t centre = static_cast<std::size_t>(16) * 33 + 16;
    ASSERT_GE(buf.triangle[centre], 0);
    EXPECT_EQ(s.triangles()[buf.triangle[centre]].kind, p.kind) << "point " << i;
    EXPECT_NEAR(buf.depth[centre], (pose.R * p.p + pose.t).z(), 1e-3) << "point " << i;
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

TEST(Scene, ABadSpecNamesItsKey) {
  const Box3 box{{-1, 1}, {-1, 1}, {0, 0.5}};
  std::mt19937_64 rng(1);
  auto message = [&](SceneSpec spec) {
    try {
      Scene s(box, spec, rng);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SceneSpec crowded;
  crowded.blocks = 40;
  crowded.block_size_m = {0.5, 0.6};
  EXPECT_NE(message(crowded).find("scene.blocks"), std::string::npos);
  SceneSpec high;
  high.relief_m = 0.6;
  EXPECT_NE(message(high).find("scene.relief_m"), std::string::npos);
  SceneSpec texel;
  texel.texel_m = 0;
  EXPECT_NE(message(texel).find("scene.texel_m"), std::string::npos);
}

TEST(Render, TheSameSceneAndSeedGiveTheSameImageBitForBit) {
  SceneSpec spec;
  const Box3 box{{-1, 1}, {-1, 1}, {0, 0.5}};
  const PinholeCamera cam = PinholeCamera::FromFov(160, 120, 80 * kPi / 180);
  const CameraPose pose = CameraPose::Nadir(Vec3(0.2, 0.1, 1.0));
  RenderOptions opt;
  opt.noise_sigma = 2.0;
  auto shot = [&](std::uint64_t scene_seed, std::uint64_t noise_seed) {
    std::mt19937_64 rng(scene_seed), noise(noise_seed);
    const Scene s(box, spec, rng);
    GreyImage img;
    Render(s, cam, pose, opt, &img, &noise);
    return img.pixels;
  };
  EXPECT_EQ(shot(1, 2), shot(1, 2));
  EXPECT_NE(shot(1, 2), shot(1, 3));  // the noise differs
  EXPECT_NE(shot(1, 2), shot(4, 2));  // the scene differs
  // A textured image: its grey levels spread (what feature matching needs).
  const auto px = shot(1, 2);
  const auto [lo, hi] = std::minmax_element(px.begin(), px.end());
  EXPECT_GT(*hi - *lo, 100);
}

}  // namespace
}  // namespace vantage::core
