// The CAO mission in one process, its scenario, and terrain files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/cao_inprocess.hpp"
#include "common/terrain_io.hpp"

namespace vantage {
namespace {

namespace fs = std::filesystem;
const std::string kScenarios = VANTAGE_SOURCE_DIR "/deploy/scenarios/";

std::string Temp(const std::string& name) {
  return (fs::temp_directory_path() / ("vantage_cao_" + name + "_" + std::to_string(getpid())))
      .string();
}

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = Temp(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(TerrainFiles, AscRoundTripAndNorthFirst) {
  const std::string path =
      Write("ok.asc",
            "ncols 3\nnrows 2\nxllcorner 1.0\nyllcorner 2.0\ncellsize 0.5\nNODATA_value -9999\n"
            "1 2 3\n4 5 6\n");
  const core::HeightMap t = terrain_io::LoadAsc(path);
  EXPECT_EQ(t.grid().nx(), 3);
  EXPECT_EQ(t.grid().ny(), 2);
  EXPECT_DOUBLE_EQ(t.grid().x().lo, 1.0);
  EXPECT_DOUBLE_EQ(t.grid().y().hi, 3.0);
  EXPECT_EQ(t.At(0, 1), 1.0);  // the file's first row is the northern one
  EXPECT_EQ(t.At(2, 0), 6.0);
  fs::remove(path);
}

TEST(TerrainFiles, MalformedAscIsRefusedWithTheReason) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\n1 2 3 4\n", "header lacks cellsize"},
      {"ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n",
       "data ends at row 2, column 2"},
      {"ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 x\n", "'x' is not a number"},
      {"ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\nNODATA_value -9999\n1 -9999\n",
       "1 of 2 cells are NODATA (the first at row 1, column 2"},
      {"ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n",
       "more values than nrows x ncols"},
      {"ncols -2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1\n", "positive integers"},
  };
  for (const auto& [text, expect] : cases) {
    const std::string path = Write("bad.asc", text);
    try {
      terrain_io::LoadAsc(path);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    }
    fs::remove(path);
  }
}

TEST(TerrainFiles, Pgm16) {
  std::string bytes = "P5\n# a comment\n2 2\n65535\n";
  for (int v : {0, 1000, 2000, 65535}) {
    bytes.push_back(static_cast<char>(v >> 8));
    bytes.push_back(static_cast<char>(v & 0xff));
  }
  const std::string path = Write("ok.pgm", bytes);
  const core::HeightMap t = terrain_io::LoadPgm16(path, 0.001, 0.5, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(t.At(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(t.At(1, 1), 1.0);
  EXPECT_DOUBLE_EQ(t.At(1, 0), 65.535);
  const std::string p8 = Write("p8.pgm", std::string("P5\n2 2\n255\n") + std::string(4, '\1'));
  EXPECT_THROW(terrain_io::LoadPgm16(p8, 1, 1, 0, 0), std::invalid_argument);
  const std::string shortf =
      Write("short.pgm", std::string("P5\n2 2\n1000\n") + std::string(5, '\1'));
  EXPECT_THROW(terrain_io::LoadPgm16(shortf, 1, 1, 0, 0), std::invalid_argument);
  const std::string p2 = Write("p2.pgm", "P2\n1 1\n1000\n5\n");
  EXPECT_THROW(terrain_io::LoadPgm16(p2, 1, 1, 0, 0), std::invalid_argument);
  for (const auto& f : {path, p8, shortf, p2}) fs::remove(f);
}

TEST(CaoScenario, RefusesBadInput) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"mission: cao\noptimizer: {kind: genetic}",
       "optimizer.kind: genetic: must be one of: cao, spsa, hybrid, random"},
      {"mission: cao\noptimizer: {eta: 0.7}", "optimizer.eta: 0.7: must be in (0, 0.5)"},
      {"mission: cao\nrobots: {start: [[1, 2]]}",
       "robots.start[0]: [1, 2]: must be a point [x, y, z]"},
      {"mission: cao\nrobots: {start: [[11, 2, 0.5]]}", "outside the terrain"},
      {"mission: cao\nrobots: {start: [[1, 2, 3]]}", "above constraints.z_max_m"},
      {"mission: cao\nterrain: {kind: file}", "terrain.kind: file needs terrain.file"},
      {"mission: cao\ncoverage: {sigma_m: 0.1}", "coverage: {sigma_m: 0.1}: unknown key"},
      {"mission: cao\ncost: {K: -1}", "cost.K: -1: must be > 0 (or 0: derived from the terrain)"},
      {"mission: cao\nnetwork: {loss: 0.6}", "network.loss: 0.6: must be"},
      {"mission: cao\noptimizer: {alpha: -0.3}",
       "optimizer.alpha: -0.3: must be > 0 (or 0: derived from the terrain)"},
      {"mission: cao\noptimizer: {explore: -1}", "optimizer.explore: -1: must be 0..100000"},
  };
  for (const auto& [text, expect] : cases) {
    try {
      config::LoadScenarioText(text, "t.yaml");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const config::ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  }
}

// What the mission derives from the terrain where a key is 0, and the warnings for keys set far
// from it: each names the key, the value and what the terrain suggests. The paper's own 10 m
// cases (K = 30 = 0.44 ħ_max, α = 0.3 m = 0.3 of the derived 1 m) draw none.
TEST(CaoMission, DerivesKAndAlphaFromTheTerrainAndWarnsOfAKeyFarFromThem) {
  const config::Scenario paper = config::LoadScenarioFile(kScenarios + "cao_iv1_1.yaml");
  const core::HeightMap t1 = mission::CaoTerrain(paper);
  const mission::CaoDerived d1 = mission::DeriveCao(paper, t1);
  EXPECT_TRUE(d1.warnings.empty()) << d1.warnings.front();
  EXPECT_EQ(d1.K, 30.0);
  EXPECT_EQ(d1.alpha, 0.3);
  EXPECT_DOUBLE_EQ(d1.alpha_suggested, 1.0);  // 0.1 × 10 m
  EXPECT_EQ(d1.regressor, 25);
  EXPECT_EQ(d1.explore, 25);
  // The same keys unset: derived.
  const config::Scenario derived =
      config::LoadScenarioFile(kScenarios + "cao_iv1_1.yaml", {"cost.K=0", "optimizer.alpha=0"});
  const mission::CaoDerived d0 = mission::DeriveCao(derived, t1);
  EXPECT_DOUBLE_EQ(d0.K,
                   10.0 * core::HbarMax(t1, mission::CaoConstraintsFor(derived.cao, t1.grid()), 4));
  EXPECT_DOUBLE_EQ(d0.alpha, 1.0);
  EXPECT_TRUE(d0.warnings.empty());
  // The paper's K on IV.4's 20 m terrain (0.11 ħ_max) and a paper-sized α on the 186 m relief.
  const config::Scenario iv4 =
      config::LoadScenarioFile(kScenarios + "cao_iv4_m4.yaml", {"cost.K=30"});
  const mission::CaoDerived d4 = mission::DeriveCao(iv4, mission::CaoTerrain(iv4));
  ASSERT_EQ(d4.warnings.size(), 1u);
  EXPECT_EQ(d4.warnings[0].rfind("cost.K: 30 is 0.1", 0), 0u) << d4.warnings[0];
  char k10[32];
  std::snprintf(k10, sizeof k10, "%.4g", d4.K_suggested);
  EXPECT_NE(d4.warnings[0].find(std::string("leave cost.K at 0 for 10 h_max = ") + k10),
            std::string::npos)
      << d4.warnings[0];
  const config::Scenario relief =
      config::LoadScenarioFile(kScenarios + "cao_relief_m10.yaml", {"optimizer.alpha=0.3"});
  const mission::CaoDerived dr = mission::DeriveCao(relief, mission::CaoTerrain(relief));
  ASSERT_EQ(dr.warnings.size(), 1u);
  EXPECT_EQ(dr.warnings[0].rfind(
                "optimizer.alpha: 0.3 m is 0.001613 of the area's shorter side (186 m)", 0),
            0u)
      << dr.warnings[0];
  EXPECT_NE(dr.warnings[0].find("for 18.6 m"), std::string::npos) << dr.warnings[0];
  // A step the robots cannot fly in one iteration: 3α = 55.8 m against 5 m/s × 400 × 0.1 s = 200 m
  // passes; at 0.4 m/s (16 m) it is named, with the speed that would reach it.
  const config::Scenario slow = config::LoadScenarioFile(
      kScenarios + "cao_relief_m10.yaml", {"optimizer.alpha=0", "flight.speed_limit_mps=0.4"});
  const mission::CaoDerived ds = mission::DeriveCao(slow, mission::CaoTerrain(slow));
  ASSERT_EQ(ds.warnings.size(), 1u);
  EXPECT_EQ(ds.warnings[0].rfind("flight.speed_limit_mps: 0.4 m/s flies at most 16 m per axis", 0),
            0u)
      << ds.warnings[0];
  EXPECT_NE(ds.warnings[0].find("raise the speed limit to 1.395 m/s"), std::string::npos)
      << ds.warnings[0];  // 55.8 / 40 s
  EXPECT_TRUE(mission::DeriveCao(config::LoadScenarioFile(kScenarios + "cao_relief_m10.yaml",
                                                          {"optimizer.alpha=0"}),
                                 mission::CaoTerrain(slow))
                  .warnings.empty());
}

// A box terrain written to a file is the paper's case again when read as columns (the same
// cao_metrics.csv, to the byte), and not when read as triangles, the files' default: the slopes
// between a roof and the ground are then seen (IV.1's ceiling 95.9 % → 97.6 %).
TEST(CaoMission, ABoxRasterReadAsColumnsIsThePapersCase) {
  const config::Scenario paper =
      config::LoadScenarioFile(kScenarios + "cao_iv1_1.yaml", {"run.iterations=15"});
  const core::HeightMap t = mission::CaoTerrain(paper);
  const core::Grid2D& g = t.grid();
  const std::string asc = Temp("boxes") + ".asc";
  {
    std::ofstream f(asc);
    f << "ncols " << g.nx() << "\nnrows " << g.ny() << "\nxllcorner 0\nyllcorner 0\ncellsize "
      << g.cell_x() << "\n";
    char b[32];
    for (int r = g.ny() - 1; r >= 0; --r) {  // the northern row first
      for (int c = 0; c < g.nx(); ++c) {
        std::snprintf(b, sizeof b, "%.17g ", t.AtIndex(r * g.nx() + c));
        f << b;
      }
      f << "\n";
    }
  }
  auto run = [&](const config::Scenario& s, const std::string& tag) {
    const std::string dir = Temp(tag);
    const auto result = mission::RunCaoInProcess(s, dir, nullptr);
    std::ifstream f(dir + "/cao_metrics.csv");
    std::stringstream csv;
    csv << f.rdbuf();
    fs::remove_all(dir);
    return std::pair{csv.str(), result.ceiling_percent};
  };
  auto from_file = [&](const char* surface) {
    std::vector<std::string> sets = {"run.iterations=15",   "terrain.kind=file",
                                     "terrain.file=" + asc, "terrain.x_m=~",
                                     "terrain.y_m=~",       "terrain.cell_m=~"};
    if (surface) sets.push_back(std::string("terrain.surface=") + surface);
    return config::LoadScenarioFile(kScenarios + "cao_iv1_1.yaml", sets);
  };
  const auto [generated, ceiling] = run(paper, "gen");
  const auto [columns, ceiling_c] = run(from_file("columns"), "col");
  const auto [triangles, ceiling_t] = run(from_file("triangles"), "tri");
  EXPECT_EQ(columns, generated);
  EXPECT_EQ(ceiling_c, ceiling);
  EXPECT_NE(triangles, generated);
  EXPECT_GT(ceiling_t, ceiling + 1.0);
  EXPECT_EQ(from_file(nullptr).cao.terrain.surface,
            core::SurfaceModel::kTriangles);  // a file's default
  fs::remove(asc);
}

TEST(CaoMission, PaperCaseRaisesCoverageWithoutAViolationAndIsDeterministic) {
  const config::Scenario s =
      config::LoadScenarioFile(kScenarios + "cao_iv1_1.yaml", {"run.iterations=80"});
  const std::string a = Temp("a"), b = Temp("b");
  const auto ra = mission::RunCaoInProcess(s, a, nullptr);
  mission::RunCaoInProcess(s, b, nullptr);
  std::ifstream fa(a + "/cao_metrics.csv"), fb(b + "/cao_metrics.csv");
  std::stringstream sa, sb;
  sa << fa.rdbuf();
  sb << fb.rdbuf();
  EXPECT_EQ(sa.str(), sb.str());
  EXPECT_EQ(ra.constraint_violations, 0);
  EXPECT_GT(ra.final_coverage_percent, ra.initial_coverage_percent + 20.0);
  EXPECT_LE(ra.final_coverage_percent, ra.ceiling_percent + 1e-9);  // the ceiling is an upper bound
  const auto summary = nlohmann::json::parse(std::ifstream(a + "/summary.json"));
  for (const char* key : {"initial_coverage_percent", "final_coverage_percent", "ceiling_percent",
                          "iterations", "constraint_violations", "iteration_ms"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
  fs::remove_all(a);
  fs::remove_all(b);
}

// constraints.z_max_above_ground_m: every flown position of every iteration stays within
// [h + d, h + 0.9] of the true surface under it (read back from cao_metrics.csv), the run
// counts no violation, and a start above the band is refused before anything flies (the
// ceiling under a band: Visibility.TheCeilingIsWhatEveryViewpointTogetherSees).
// A progress callback that says stop ends the terrain run after that iteration: no summary.
TEST(CaoMission, AProgressThatSaysStopEndsTheRunThere) {
  const config::Scenario s =
      config::LoadScenarioFile(VANTAGE_SOURCE_DIR "/deploy/scenarios/cao_iv1_1.yaml");
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("vantage_cao_stop_" + std::to_string(getpid())))
          .string();
  int calls = 0;
  const auto r = mission::RunCaoInProcess(s, dir, [&](int k, double, double) {
    ++calls;
    return k < 3;
  });
  EXPECT_TRUE(r.stopped);
  EXPECT_EQ(r.iterations, 3);
  EXPECT_EQ(calls, 4);  // iterations 0, 1, 2 and 3
  EXPECT_FALSE(std::filesystem::exists(dir + "/summary.json"));
  std::filesystem::remove_all(dir);
}

TEST(CaoMission, TheAltitudeBandAboveTheGroundHoldsInFlight) {
  const std::vector<std::string> sets = {
      "run.iterations=60", "constraints.z_max_above_ground_m=0.9",
      "robots.start=[[0.5, 0.5, 0.8], [0.9, 0.5, 0.8], [0.5, 0.9, 0.8]]"};
  const config::Scenario s =
      config::LoadScenarioFile(kScenarios + "example_terrain_file.yaml", sets);
  const std::string dir = Temp("band");
  const auto r = mission::RunCaoInProcess(s, dir, nullptr);
  EXPECT_EQ(r.constraint_violations, 0);
  const core::HeightMap truth = mission::CaoTerrain(s);
  std::ifstream csv(dir + "/cao_metrics.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) names.push_back(f);
  }
  const auto col = [&](const std::string& n) {
    return std::find(names.begin(), names.end(), n) - names.begin();
  };
  int rows = 0;
  double highest = 0.0;
  while (std::getline(csv, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) v.push_back(std::atof(f.c_str()));
    for (int i = 1; i <= 3; ++i) {
      const std::string n = std::to_string(i);
      const double x = v[col("x_" + n)], y = v[col("y_" + n)], z = v[col("z_" + n)];
      const double h = truth.SurfaceAt(x, y);
      EXPECT_LE(z, h + 0.9 + 1e-9) << "row " << rows << " robot " << i;
      EXPECT_GE(z, h + 0.2 - 1e-9) << "row " << rows << " robot " << i;
      highest = std::max(highest, z - h);
    }
    ++rows;
  }
  EXPECT_EQ(rows, 61);
  EXPECT_GT(highest, 0.6);  // the band is used, not merely never reached
  std::ifstream js(dir + "/summary.json");
  EXPECT_EQ(nlohmann::json::parse(js)["z_max_above_ground_m"], 0.9);
  const config::Scenario open = config::LoadScenarioFile(kScenarios + "example_terrain_file.yaml");
  const core::HeightMap t = mission::CaoTerrain(open);
  try {
    mission::CheckStarts(
        config::LoadScenarioFile(kScenarios + "example_terrain_file.yaml", {sets[1]}), t);
    ADD_FAILURE() << "a start 1.9 m above the ground was accepted under a 0.9 m band";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("robots.start[0]"), std::string::npos) << e.what();
    EXPECT_NE(
        std::string(e.what()).find("more than constraints.z_max_above_ground_m above the terrain"),
        std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

TEST(CaoMission, EveryOptimizerAndRuleKeepsTheConstraints) {
  for (const char* kind : {"spsa", "hybrid", "random"}) {
    for (const char* rule : {"keep_robot", "discard_candidate"}) {
      const config::Scenario s =
          config::LoadScenarioFile(kScenarios + "cao_iv2_1.yaml",
                                   {"run.iterations=40", std::string("optimizer.kind=") + kind,
                                    std::string("optimizer.feasibility=") + rule});
      const std::string dir = Temp(std::string(kind) + rule);
      const auto r = mission::RunCaoInProcess(s, dir, nullptr);
      EXPECT_EQ(r.constraint_violations, 0) << kind << " " << rule;
      fs::remove_all(dir);
    }
  }
}

}  // namespace
}  // namespace vantage
