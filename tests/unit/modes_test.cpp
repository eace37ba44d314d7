// The mission's modes on the paper's set-up, in one process: completion mode, the angle-blind
// baseline, the angle probes (Fig. 4) and the ground field.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "common/core/angle_aware.hpp"
#include "common/inprocess.hpp"
#include "tests/unit/paper_setup.hpp"

namespace vantage {
namespace {

const char* kPaper = VANTAGE_SOURCE_DIR "/deploy/scenarios/angle_aware_paper.yaml";

nlohmann::json RunSummary(const std::vector<std::string>& overrides, const std::string& name) {
  const config::Scenario s = config::LoadScenarioFile(kPaper, overrides);
  const auto dir = std::filesystem::temp_directory_path() /
                   ("vantage_modes_" + name + "_" + std::to_string(getpid()));
  mission::RunAngleAwareInProcess(s, dir.string(), nullptr);
  std::ifstream in(dir / "summary.json");
  auto j = nlohmann::json::parse(in);
  std::filesystem::remove_all(dir);
  return j;
}

TEST(Completion, ReachesTheTargetThatThePapersControllerNeverReaches) {
  const auto with = RunSummary({"completion.enabled=true", "time.duration_s=1000"}, "with");
  const auto without = RunSummary({"time.duration_s=1000"}, "without");
  ASSERT_FALSE(with["time_to_J_ratio"]["1e-06"].is_null());
  EXPECT_LT(with["final_J_ratio"].get<double>(), 1e-6);
  EXPECT_LT(with["final_t_s"].get<double>(), 1000.0);  // ended early, at the target
  EXPECT_TRUE(without["time_to_J_ratio"]["1e-06"].is_null());
  EXPECT_GT(without["final_J_ratio"].get<double>(), 1e-6);
  EXPECT_GE(with["min_separation_m"].get<double>(), 0.5 - 0.005);  // every CBF still holds
}

TEST(AngleBlind, TheAngleAwareControllerWinsOnThe5DField) {
  // Both scored on the compressed 5-D ψ of (6) after 60 s.
  const auto aware = RunSummary({"time.duration_s=60"}, "aware");
  const auto blind = RunSummary({"time.duration_s=60", "controller=angle_blind"}, "blind");
  EXPECT_EQ(blind["controller"], "angle_blind");
  EXPECT_LT(aware["final_J_ratio"].get<double>() * 10.0, blind["final_J_ratio"].get<double>());
}

TEST(GroundField, SumsToMAndSitsUnderTheTarget) {
  const auto setup = testing::PaperSetup();
  const core::CompressedImportance g = core::MakeGroundImportance(setup);
  double sum = 0.0, outside = 0.0;
  for (int iy = 0; iy < g.grid().ny(); ++iy) {
    for (int ix = 0; ix < g.grid().nx(); ++ix) {
      const double v = g.psi()[g.grid().Index(ix, iy)];
      sum += v;
      const core::Vec2 c = g.grid().Centre(ix, iy);
      if (std::abs(c.x()) > 1.0 + 0.015 || std::abs(c.y()) > 1.0 + 0.015) outside += v;
    }
  }
  EXPECT_EQ(sum, 15'000'000.0);
  EXPECT_EQ(outside, 0.0);  // seen from straight above: nothing beyond the box
}

TEST(CompletionTarget, IsTheNearestWorthyCellOfTheDronesOwnSet) {
  auto setup = testing::PaperSetup();
  setup.completion.enabled = true;
  setup.completion.target_j_ratio = 1e-2;  // a high bar, so the brute force below sees both kinds
  core::AngleAwareCoordinatorCore c(setup);
  std::vector<core::Peer> live = {{1, {0.3, 0.1}}, {2, {-0.8, -0.6}}, {3, {0.9, 0.9}}};
  core::CoordinatorTick out;
  for (int k = 0; k < 400; ++k) c.Tick(live, &out);  // drain ψ around the drones
  const core::Grid2D& g = c.grid();
  const std::vector<double> psi = c.PsiSnapshot();
  const double worth = 0.1 * 1e-2 * 15e6 / g.size();
  for (const core::Peer& d : live) {
    double best = 1e300;
    core::Vec2 expect;
    for (int iy = 0; iy < g.ny(); ++iy)
      for (int ix = 0; ix < g.nx(); ++ix) {
        const core::Vec2 chi = g.Centre(ix, iy);
        if (psi[g.Index(ix, iy)] > worth && core::InVoronoiSet(d.id, d.p, live, chi) &&
            (chi - d.p).squaredNorm() < best) {
          best = (chi - d.p).squaredNorm();
          expect = chi;
        }
      }
    const auto t = c.CompletionTarget(d.id, live);
    ASSERT_TRUE(t.has_value());
    EXPECT_EQ(*t, expect) << "drone " << d.id;
    EXPECT_GT((*t - d.p).norm(), 0.1);  // the drained disc around the drone is not worth it
  }
}

TEST(AngleProbe, FollowsTheExactExponentialOfEveryAngleCell) {
  const auto setup = testing::PaperSetup();
  const core::VirtualField f(setup.target, setup.altitude_m);
  const std::vector<core::Vec3> pts = {{0.7, 0.7, 0.0}};
  core::AngleProbe probe(f, pts);
  EXPECT_EQ(probe.ntheta_h(), 60);
  EXPECT_EQ(probe.ntheta_v(), 5);
  const std::vector<core::Vec2> cams = {{0.5, 0.6}, {0.9, 0.8}};
  probe.Fold(cams, 0.1, 5.0, 0.05);
  probe.Fold(cams, 0.1, 5.0, 0.05);
  const core::Vec3 c = probe.cell_centre(0);
  EXPECT_NEAR(c.x(), 0.71, 1e-12);  // the cell [0.70, 0.72) holds x = 0.7
  EXPECT_NEAR(c.z(), 0.05, 1e-12);
  for (int ith : {0, 17, 59}) {
    for (int itv : {0, 4}) {
      const core::Vec2 z =
          core::Zeta(c.x(), c.y(), c.z(), f.CentreThetaH(ith), f.CentreThetaV(itv), 1.0);
      double h = 0;
      for (const auto& p : cams) h = std::max(h, std::exp(-(p - z).squaredNorm() / 0.02));
      EXPECT_NEAR(probe.At(0, ith, itv), std::exp(-2 * 5.0 * 0.05 * h), 1e-15);
    }
  }
  EXPECT_THROW(core::AngleProbe(f, std::vector<core::Vec3>{{1.5, 0.0, 0.0}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace vantage
