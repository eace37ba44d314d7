// The coordinator core's checkpoint (AngleAwareCoordinatorCore::State): a core restored from a
// state saved mid-run goes on bit for bit like the core that never stopped — the invariant the
// coordinator's --resume relies on — and a state that does not fit is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/core/angle_aware.hpp"
#include "tests/unit/paper_setup.hpp"

namespace vantage::core {
namespace {

std::vector<Peer> Drones(int k) {  // three drones on slow circles: every tick folds new cells
  std::vector<Peer> live;
  for (int i = 0; i < 3; ++i) {
    const double a = 0.05 * k + 2.0 * i;
    live.push_back({i + 1, {0.6 * std::cos(a), 0.6 * std::sin(a)}});
  }
  return live;
}

void ExpectSameRun(AngleAwareSetup setup, int ticks, int save_at) {
  const std::vector<Vec3> points = {{0.0, 0.0, 0.0}, {0.5, -0.3, 0.2}};
  AngleAwareCoordinatorCore a(setup, points), b(setup, points);
  CoordinatorTick out_a, out_b;
  for (int k = 0; k < save_at; ++k) a.Tick(Drones(k), &out_a);
  b.RestoreState(a.SaveState());
  EXPECT_EQ(b.J(), a.J());
  for (int k = save_at; k < ticks; ++k) {
    a.Tick(Drones(k), &out_a);
    b.Tick(Drones(k), &out_b);
    ASSERT_EQ(a.J(), b.J()) << "tick " << k;
    ASSERT_EQ(out_a.j_near, out_b.j_near) << "tick " << k;
    ASSERT_EQ(out_a.terms.size(), out_b.terms.size());
    for (std::size_t i = 0; i < out_a.terms.size(); ++i)
      ASSERT_EQ(out_a.terms[i].I, out_b.terms[i].I);
  }
  EXPECT_EQ(a.PsiSnapshot(), b.PsiSnapshot());
  if (std::isnan(a.Share5dBelow())) {
    EXPECT_TRUE(std::isnan(b.Share5dBelow()));  // compressed mode has no 5-D share
  } else {
    EXPECT_EQ(a.Share5dBelow(), b.Share5dBelow());
  }
  for (int p = 0; p < a.probe().points(); ++p)
    for (int i = 0; i < a.probe().ntheta_h(); ++i)
      for (int j = 0; j < a.probe().ntheta_v(); ++j)
        ASSERT_EQ(a.probe().At(p, i, j), b.probe().At(p, i, j));
  EXPECT_LT(a.J(), a.J0());  // the run did something
}

TEST(Checkpoint, CompressedCoreResumesBitForBit) {
  ExpectSameRun(vantage::testing::PaperSetup(), 60, 25);
}

TEST(Checkpoint, AngleBlindCoreResumesBitForBit) {
  AngleAwareSetup s = vantage::testing::PaperSetup();
  s.angle_blind = true;
  ExpectSameRun(s, 60, 25);
}

TEST(Checkpoint, ExactCoreResumesBitForBit) {
  AngleAwareSetup s = vantage::testing::PaperSetup();
  s.exact_field = true;
  s.target.cell_theta_h_rad = std::numbers::pi / 6.0;  // a coarser angle grid keeps the test quick
  s.controller.coverage.cell_volume =
      0.02 * 0.02 * 0.1 * (std::numbers::pi / 6.0) * (std::numbers::pi / 30.0);
  ExpectSameRun(s, 12, 5);
}

TEST(Checkpoint, AStateThatDoesNotFitIsRefused) {
  const AngleAwareSetup s = vantage::testing::PaperSetup();
  AngleAwareCoordinatorCore a(s);
  AngleAwareCoordinatorCore::State st = a.SaveState();
  st.psi.pop_back();
  EXPECT_THROW(a.RestoreState(st), std::invalid_argument);
  st = a.SaveState();
  st.psi[7] = -1.0;
  EXPECT_THROW(a.RestoreState(st), std::invalid_argument);
  st = a.SaveState();
  st.phi.assign(10, 1.0f);  // an exact field this mission does not have
  EXPECT_THROW(a.RestoreState(st), std::invalid_argument);
  st = a.SaveState();
  st.probe.push_back(1.0);
  EXPECT_THROW(a.RestoreState(st), std::invalid_argument);
}

}  // namespace
}  // namespace vantage::core
