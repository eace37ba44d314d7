#include "common/core/virtual_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <numeric>

#include "common/core/angle_aware.hpp"
#include "tests/unit/paper_setup.hpp"

namespace vantage::core {
namespace {

using std::numbers::pi;

TEST(Zeta, HandComputedPoints) {
  // θv = π/4: tan(π/2 − θv) = 1, so the drone stands (z_c − z) back along θh.
  Vec2 z = Zeta(0.5, 0.2, 0.0, 0.0, pi / 4.0, 1.0);
  EXPECT_NEAR(z.x(), -0.5, 1e-15);
  EXPECT_NEAR(z.y(), 0.2, 1e-15);
  // θh = π/2, θv = π/3, z = 0.5: offset 0.5·tan(π/6) = 0.5/√3 along −y.
  z = Zeta(0.0, 0.0, 0.5, pi / 2.0, pi / 3.0, 1.0);
  EXPECT_NEAR(z.x(), 0.0, 1e-15);
  EXPECT_NEAR(z.y(), -0.5 / std::sqrt(3.0), 1e-15);
  // Straight down (θv = π/2): ζ is the point itself.
  z = Zeta(0.3, -0.7, 0.25, 1.0, pi / 2.0, 1.0);
  EXPECT_NEAR(z.x(), 0.3, 1e-15);
  EXPECT_NEAR(z.y(), -0.7, 1e-15);
  // θh = π, θv = π/3, z = 0, z_c = 2: offset 2/√3 along +x.
  z = Zeta(0.0, 0.0, 0.0, pi, pi / 3.0, 2.0);
  EXPECT_NEAR(z.x(), 2.0 / std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(z.y(), 0.0, 1e-15);
}

TEST(VirtualField, PaperSizes) {
  const auto setup = vantage::testing::PaperSetup();
  const VirtualField f(setup.target, setup.altitude_m);
  EXPECT_EQ(f.size(), 15'000'000);  // m = 1.5·10⁷
  EXPECT_EQ(f.layers(), 5 * 60 * 5);
  EXPECT_NEAR(f.cell_volume(), 4.0 * pi * pi / 9.0 * 1e-7, 1e-22);  // A of Section VI
}

TEST(VirtualField, LayerOffsetReproducesZeta) {
  const auto setup = vantage::testing::PaperSetup();
  const VirtualField f(setup.target, setup.altitude_m);
  for (int layer : {0, 1, 77, 749, 1499}) {
    int iz, ith, itv;
    f.LayerIndices(layer, &iz, &ith, &itv);
    EXPECT_EQ(f.Layer(iz, ith, itv), layer);
    for (int ix : {0, 42, 99}) {
      const double x = f.CentreX(ix), y = f.CentreY(99 - ix);
      const Vec2 direct = Zeta(x, y, f.CentreZ(iz), f.CentreThetaH(ith), f.CentreThetaV(itv), 1.0);
      const Vec2 via_layer = Vec2(x, y) - f.LayerOffset(layer);
      EXPECT_NEAR((direct - via_layer).norm(), 0.0, 1e-15);
    }
  }
}

TEST(VirtualField, RefusesBoxAboveDrones) {
  auto setup = vantage::testing::PaperSetup();
  setup.target.z = {0.0, 1.5};
  setup.target.cell_z_m = 0.5;
  EXPECT_THROW(VirtualField(setup.target, 1.0), std::invalid_argument);
}

TEST(Compression, PaperFieldSumsToM) {
  const auto setup = vantage::testing::PaperSetup();
  const CompressedImportance psi = MakeInitialImportance(setup);
  double sum = 0.0;
  for (double v : psi.psi()) sum += v;
  EXPECT_EQ(sum, 15'000'000.0);  // Σψ(0) = m, exactly (integer counts)
  EXPECT_NEAR(psi.J(), 15e6 * 4.0 * pi * pi / 9.0 * 1e-7, 1e-9);
}

TEST(Compression, MatchesBruteForceBinningOnSmallField) {
  // A small field, binned cell by cell with Zeta() and floor(), against CompressUniform.
  VirtualFieldSpec spec;
  spec.x = {-0.2, 0.2};
  spec.y = {-0.1, 0.1};
  spec.z = {0.0, 0.4};
  spec.theta_h = {-pi, pi};
  spec.theta_v = {pi / 4.0, pi / 2.0};
  spec.cell_x_m = 0.05;
  spec.cell_y_m = 0.05;
  spec.cell_z_m = 0.2;
  spec.cell_theta_h_rad = pi / 6.0;
  spec.cell_theta_v_rad = pi / 8.0;
  const VirtualField f(spec, 1.0);
  const Grid2D g({-1.0, 1.0}, {-1.0, 1.0}, 0.1, 0.1);
  std::int64_t outside = -1;
  const auto psi = CompressUniform(f, g, 2.0, &outside);
  std::vector<double> expect(g.size(), 0.0);
  std::int64_t lost = 0;
  for (int iz = 0; iz < f.nz(); ++iz)
    for (int ith = 0; ith < f.ntheta_h(); ++ith)
      for (int itv = 0; itv < f.ntheta_v(); ++itv)
        for (int iy = 0; iy < f.ny(); ++iy)
          for (int ix = 0; ix < f.nx(); ++ix) {
            const Vec2 z = Zeta(f.CentreX(ix), f.CentreY(iy), f.CentreZ(iz), f.CentreThetaH(ith),
                                f.CentreThetaV(itv), 1.0);
            const int cx = static_cast<int>(std::floor((z.x() + 1.0) / 0.1));
            const int cy = static_cast<int>(std::floor((z.y() + 1.0) / 0.1));
            if (cx < 0 || cx >= 20 || cy < 0 || cy >= 20) {
              ++lost;
            } else {
              expect[cy * 20 + cx] += 2.0;
            }
          }
  EXPECT_EQ(outside, lost);
  double diff = 0.0;
  for (int k = 0; k < g.size(); ++k) diff += std::abs(psi[k] - expect[k]);
  // Points that sit exactly on a cell edge may bin either way through rounding; allow a handful.
  EXPECT_LE(diff, 2.0 * 4);
  EXPECT_EQ(std::accumulate(psi.begin(), psi.end(), 0.0), 2.0 * (f.size() - outside));
}

}  // namespace
}  // namespace vantage::core
