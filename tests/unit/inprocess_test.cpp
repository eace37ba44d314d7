// The paper scenario end to end in one process: the paper's claims as invariants.
#include "common/inprocess.hpp"
#include "common/run_record.hpp"

#include <unistd.h>

#include <cmath>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace vantage::mission {
namespace {

const char* kPaper = VANTAGE_SOURCE_DIR "/deploy/scenarios/angle_aware_paper.yaml";

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::vector<std::string>> Csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

std::string TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("vantage_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir.string();
}

TEST(InProcess, PaperScenarioMeetsThePapersClaimsAndIsDeterministic) {
  const config::Scenario s = config::LoadScenarioFile(kPaper);
  const std::string a = TempDir("a"), b = TempDir("b");
  RunAngleAwareInProcess(s, a, nullptr);
  RunAngleAwareInProcess(s, b, nullptr);
  EXPECT_EQ(Slurp(a + "/metrics.csv"), Slurp(b + "/metrics.csv"));  // determinism

  const auto rows = Csv(a + "/metrics.csv");
  ASSERT_EQ(rows.size(), 4001u);  // header + one row per tick
  const auto& head = rows[0];
  auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(head.begin(), head.end(), name) - head.begin());
  };
  // J never increases and J/J0 approaches 0 (Fig. 3a).
  double prev = 1e300;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const double j = std::stod(rows[r][col("J")]);
    ASSERT_LE(j, prev) << "row " << r;
    prev = j;
  }
  const auto summary = nlohmann::json::parse(Slurp(a + "/summary.json"));
  EXPECT_LT(summary["final_J_ratio"].get<double>(), 1e-3);
  EXPECT_FALSE(summary["time_to_J_ratio"]["0.01"].is_null());
  // Never closer than d_ca, beyond the Euler step's second-order term (≈ 5 mm here).
  EXPECT_GE(summary["min_separation_m"].get<double>(), 0.5 - 0.005);
  // Every drone stays in the field 𝒫.
  for (std::size_t r = 1; r < rows.size(); ++r) {
    for (int i = 1; i <= 3; ++i) {
      ASSERT_LE(std::abs(std::stod(rows[r][col("x_" + std::to_string(i))])), 1.5);
      ASSERT_LE(std::abs(std::stod(rows[r][col("y_" + std::to_string(i))])), 1.5);
    }
  }
  // Fig. 3b: ‖u1‖ is small while J_near is large: the mean speed in the quarter of ticks with
  // the largest J_near is well below that in the quarter with the smallest. Only while
  // J/J0 > 10⁻³: later the paper's controller lets the drones come to rest wherever they are
  // (see the README).
  std::vector<std::pair<double, double>> near_speed;
  for (std::size_t r = 1; r < rows.size() && std::stod(rows[r][col("J_ratio")]) > 1e-3; ++r) {
    near_speed.emplace_back(std::stod(rows[r][col("J_near_1")]), std::stod(rows[r][col("speed_1")]));
  }
  std::sort(near_speed.begin(), near_speed.end());
  const std::size_t q = near_speed.size() / 4;
  double low = 0, high = 0;
  for (std::size_t i = 0; i < q; ++i) {
    low += near_speed[i].second;
    high += near_speed[near_speed.size() - 1 - i].second;
  }
  EXPECT_LT(high / q, 0.5 * (low / q));
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

}  // namespace
}  // namespace vantage::mission

namespace vantage::record {
namespace {

// The run record resumed from a checkpoint (SaveState) is the record of a run that never
// stopped, byte for byte: rows appended after the checkpoint and before the crash are cut.
TEST(RunRecorder, ResumedRecordEqualsTheUninterruptedOne) {
  const std::string base = (std::filesystem::temp_directory_path() / ("vantage_rec_" + std::to_string(::getpid()))).string();
  const std::string a_dir = base + "_a", b_dir = base + "_b";
  auto row = [](std::int64_t k) {
    TickRow r;
    r.tick = k;
    r.t_s = 0.05 * static_cast<double>(k);
    r.j = 10.0 / (1.0 + 0.1 * static_cast<double>(k));
    for (int i = 0; i < 2; ++i) {
      DroneRow d;
      d.p = {0.01 * static_cast<double>(k) * (i + 1), std::sin(0.1 * static_cast<double>(k) + i)};
      d.u = {std::cos(0.3 * static_cast<double>(k)), -0.1};  // reverses now and then
      d.importance = 1.0 / (1.0 + static_cast<double>(k));
      d.j_near = 0.5;
      d.relaxed = k % 17 == 0;
      r.drones.push_back(d);
    }
    return r;
  };
  const std::vector<core::Vec2> end = {{1.0, 0.0}, {2.0, 0.5}};
  {
    RunRecorder a(a_dir, 2, 10.0);
    for (std::int64_t k = 0; k < 100; ++k) a.Append(row(k));
    a.Finish(100, 5.0, 0.9, end);
    a.WriteSummary({{"mode", "test"}});
  }
  nlohmann::json state;
  {
    RunRecorder b(b_dir, 2, 10.0);
    for (std::int64_t k = 0; k < 60; ++k) b.Append(row(k));
    state = b.SaveState();
    for (std::int64_t k = 60; k < 75; ++k) b.Append(row(k));  // then the process dies
  }
  {
    RunRecorder b(b_dir, 2, 10.0, false, state);
    for (std::int64_t k = 60; k < 100; ++k) b.Append(row(k));
    b.Finish(100, 5.0, 0.9, end);
    b.WriteSummary({{"mode", "test"}});
  }
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  EXPECT_FALSE(slurp(a_dir + "/metrics.csv").empty());
  EXPECT_EQ(slurp(a_dir + "/metrics.csv"), slurp(b_dir + "/metrics.csv"));
  EXPECT_EQ(slurp(a_dir + "/summary.json"), slurp(b_dir + "/summary.json"));
  nlohmann::json bad = state;
  bad["csv_bytes"] = 1u << 30;  // more than the file holds
  EXPECT_THROW(RunRecorder(b_dir, 2, 10.0, false, bad), std::runtime_error);
  bad = state;
  bad.erase("path_m");
  EXPECT_THROW(RunRecorder(b_dir, 2, 10.0, false, bad), std::invalid_argument);
  std::filesystem::remove_all(a_dir);
  std::filesystem::remove_all(b_dir);
}

}  // namespace
}  // namespace vantage::record
