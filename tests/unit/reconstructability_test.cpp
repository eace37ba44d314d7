// The pose-only reconstructability estimate: its visibility test agrees with the renderer's
// depth buffer, and two views make a point reconstructable only when far enough apart.
#include "common/core/reconstructability.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>

#include "common/core/render.hpp"

namespace vantage::core {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Reconstructability, ItsVisibilityIsWhatTheRendererDraws) {
  SceneSpec spec;  // relief and four blocks
  std::mt19937_64 rng(2);
  const Scene scene(Box3{{-1, 1}, {-1, 1}, {0, 0.5}}, spec, rng);
  Reconstructability r(scene, 0.03, 1.5 * kPi / 180);
  const PinholeCamera cam = PinholeCamera::FromFov(320, 240, 80 * kPi / 180);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  int agree = 0, total = 0, seen = 0, edge = 0;
  for (int v = 0; v < 12; ++v) {
    const Vec3 c(u(rng), u(rng), 1.0);
    const CameraPose pose = v % 2 ? CameraPose::Nadir(c) : CameraPose::LookAt(c, Vec3(0, 0, 0.1));
    GreyImage img;
    RenderBuffers buf;
    Render(scene, cam, pose, RenderOptions{}, &img, nullptr, &buf);
    for (std::size_t i = 0; i < r.points().size(); ++i) {
      const auto& p = r.points()[i];
      const auto px = Project(cam, pose, p.p);
      if (!px || px->x() < 0 || px->y() < 0 || px->x() >= cam.width || px->y() >= cam.height)
        continue;
      const int x0 = static_cast<int>(px->x()), y0 = static_cast<int>(px->y());
      const double z = (pose.R * p.p + pose.t).z();
      // Drawn where the 3 × 3 pixels around it all show a surface of its kind at its depth
      // (within a pixel's footprint), hidden where none does; a point on a silhouette or an edge,
      // where the pixels disagree, is left out: a raster cannot say.
      int match = 0, pixels = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = x0 + dx, y = y0 + dy;
          if (x < 0 || y < 0 || x >= cam.width || y >= cam.height) continue;
          ++pixels;
          const std::size_t at = static_cast<std::size_t>(y) * cam.width + x;
          match += buf.triangle[at] >= 0 && scene.triangles()[buf.triangle[at]].kind == p.kind &&
                   std::abs(buf.depth[at] - z) < 0.01 + 0.01 * z;
        }
      if (match != 0 && match != pixels) {
        ++edge;
        continue;
      }
      // The estimate's own rule on top of what is drawn: no view beyond 75° of the normal.
      const bool steep = (c - p.p).normalized().dot(p.normal) < std::cos(75 * kPi / 180);
      const bool drawn = match == pixels && !steep;
      const bool sees = r.Sees(cam, pose, i);
      agree += drawn == sees;
      seen += sees;
      if (drawn != sees && std::getenv("VANTAGE_DEBUG")) {
        std::printf("%s kind %d drawn %d sees %d p %.3f %.3f %.3f c %.3f %.3f %.3f dz %.4f\n",
                    v % 2 ? "nadir" : "look", static_cast<int>(p.kind), drawn, sees, p.p.x(),
                    p.p.y(), p.p.z(), c.x(), c.y(), c.z(),
                    buf.depth[static_cast<std::size_t>(y0) * cam.width + x0] - z);
      }
      ++total;
    }
  }
  ASSERT_GT(total, 20000);
  EXPECT_GT(seen, total / 2);
  EXPECT_LT(edge, total / 10);
  EXPECT_GT(static_cast<double>(agree) / total, 0.999)
      << agree << " of " << total << " (" << edge << " on edges left out)";
}

TEST(Reconstructability, TwoViewsCountOnlyWhenFarEnoughApart) {
  SceneSpec flat;
  flat.relief_m = 0;
  flat.blocks = 0;
  flat.ground_cells = 4;
  std::mt19937_64 rng(1);
  const Scene scene(Box3{{-1, 1}, {-1, 1}, {0, 0.5}}, flat, rng);
  const PinholeCamera cam = PinholeCamera::FromFov(320, 240, 60 * kPi / 180);
  // The ground point under the camera: two views 1 m up and d apart see it d/1 rad apart.
  auto share_after = [&](double d) {
    Reconstructability r(scene, 0.05, 1.5 * kPi / 180);
    r.AddView(cam, CameraPose::Nadir(Vec3(0, 0, 1)));
    r.AddView(cam, CameraPose::Nadir(Vec3(d, 0, 1)));
    return r.Share();
  };
  EXPECT_EQ(share_after(0.0), 0.0);      // the same view twice: no baseline
  EXPECT_EQ(share_after(0.01), 0.0);     // 0.57°, below 1.5°
  const double wide = share_after(0.1);  // 5.7°: every point both see
  // Both footprints: 2·tan 30° = 1.155 m by 0.866 m, overlapping over 1.055 m of x: 22 % of 4 m².
  EXPECT_NEAR(wide, 1.055 * 0.866 / 4.0, 0.02);
  EXPECT_EQ(Reconstructability(scene, 0.05, 0.1).Share(), 0.0);
  EXPECT_THROW(Reconstructability(scene, 0.05, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace vantage::core
