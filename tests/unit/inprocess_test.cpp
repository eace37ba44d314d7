// The paper scenario end to end in one process: the paper's claims as invariants.
#include "common/inprocess.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "common/run_record.hpp"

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

// The velocity tracker in lockstep (core::StepTeam, core::LockstepMargins): the paper's team,
// whose barrier holds the pairs at d_ca for long stretches, keeps d_ca with the lag's margin
// alone — the simulator's filter never has to refuse a step — and still covers the target.
// Without the margin (LockstepMargins returning 0) the lagging drones overrun the barrier and
// the filter refuses steps. The single integrator needs no filter either.
// A progress callback that says stop (the launcher's, on Ctrl-C) ends the run after that tick:
// the rows so far, no summary (as a killed run leaves it), and the result says so.
TEST(InProcess, AProgressThatSaysStopEndsTheRunThere) {
  const config::Scenario s = config::LoadScenarioFile(kPaper);
  const std::string dir = TempDir("stopped");
  std::int64_t calls = 0;
  const InProcessResult r = RunAngleAwareInProcess(s, dir, [&](std::int64_t k, double, double) {
    ++calls;
    return k < 10;  // the tenth tick's callback says stop
  });
  EXPECT_TRUE(r.stopped);
  EXPECT_EQ(r.ticks, 10);
  EXPECT_EQ(calls, 10);
  const std::string csv = Slurp(dir + "/metrics.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 10);  // the header and ticks 0..9
  EXPECT_FALSE(std::filesystem::exists(dir + "/summary.json"));
  std::filesystem::remove_all(dir);
}

TEST(InProcess, TheVelocityTrackerKeepsDcaWithTheLagsMarginAlone) {
  const std::vector<std::vector<std::string>> cases = {
      {"dynamics.model=velocity_tracker", "dynamics.tau_s=0.1", "dynamics.accel_limit_mps2=2"},
      {"dynamics.model=velocity_tracker", "dynamics.tau_s=0.3", "dynamics.accel_limit_mps2=1"},
      {"dynamics.model=single_integrator"}};
  for (std::vector<std::string> overrides : cases) {
    SCOPED_TRACE(overrides[0] + (overrides.size() > 1 ? ", " + overrides[1] : ""));
    overrides.push_back("time.duration_s=60");
    const config::Scenario s = config::LoadScenarioFile(kPaper, overrides);
    const std::string dir = TempDir("tracker");
    const InProcessResult r = RunAngleAwareInProcess(s, dir, nullptr);
    EXPECT_EQ(r.unsafe_steps, 0);
    const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
    EXPECT_GE(summary["min_separation_m"].get<double>(), 0.5 - 1e-6);
    EXPECT_LT(r.final_j_ratio, 0.2);
    std::filesystem::remove_all(dir);
  }
}

// The paper's own choices (collision barrier on the nearest drone only, no field barrier,
// β(b) = b) flown exactly with safety.filter: off: every row of metrics.csv obeys the paper's
// dynamics p_{k+1} = p_k + sat(u_k)·dt to the bit, and the pairs come closer than d_ca (the
// paper's nearest-only barrier does not hold them; the README's variant table). With the filter
// on (the default), the steps it alters are exactly the rows where that closed form fails, and
// the unsafe_steps column counts them tick by tick, up to the summary's refused_steps.
TEST(InProcess, ThePapersChoicesFlyExactlyWithTheFilterOffAndEveryAlteredStepIsCounted) {
  for (const std::string filter : {"off", "refuse"}) {
    SCOPED_TRACE("safety.filter=" + filter);
    const config::Scenario s = config::LoadScenarioFile(
        kPaper, {"safety.collision_mode=nearest", "safety.boundary=false",
                 "safety.collision_gain=1", "safety.filter=" + filter, "time.duration_s=100"});
    const std::string dir = TempDir("paper_choices_" + filter);
    const InProcessResult r = RunAngleAwareInProcess(s, dir, nullptr);
    const auto rows = Csv(dir + "/metrics.csv");
    const auto& head = rows[0];
    auto col = [&](const std::string& name) {
      const auto at = std::find(head.begin(), head.end(), name);
      EXPECT_NE(at, head.end()) << name;
      return static_cast<std::size_t>(at - head.begin());
    };
    const double dt = s.angle_aware.dt_s, v = s.angle_aware.controller.speed_limit_mps;
    std::int64_t altered = 0, column_before = 0;
    for (std::size_t k = 1; k + 1 < rows.size(); ++k) {
      std::int64_t altered_now = 0;
      for (int i = 1; i <= 3; ++i) {
        const std::string n = std::to_string(i);
        const core::Vec2 p(std::stod(rows[k][col("x_" + n)]), std::stod(rows[k][col("y_" + n)]));
        const core::Vec2 u(std::stod(rows[k][col("ux_" + n)]), std::stod(rows[k][col("uy_" + n)]));
        const core::Vec2 next(std::stod(rows[k + 1][col("x_" + n)]),
                              std::stod(rows[k + 1][col("y_" + n)]));
        const core::Vec2 sat(std::clamp(u.x(), -v, v), std::clamp(u.y(), -v, v));
        const core::Vec2 paper = p + sat * dt;
        if (next != paper) {
          ++altered_now;
          EXPECT_EQ(next, p) << "row " << k << ", drone " << i << ": an altered step is a hover";
        }
      }
      altered += altered_now;
      // Row k + 1's count takes in the steps from row k.
      const std::int64_t column = std::stoll(rows[k + 1][col("unsafe_steps")]);
      if (filter == "refuse") {
        EXPECT_EQ(column - column_before, altered_now) << "row " << k + 1;
      } else {
        EXPECT_GE(column, column_before) << "row " << k + 1;
      }
      column_before = column;
    }
    const auto summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
    EXPECT_EQ(summary["safety_filter"].get<std::string>(), filter);
    EXPECT_EQ(summary["unsafe_steps"].get<std::int64_t>(), r.unsafe_steps);
    EXPECT_GE(r.unsafe_steps, column_before);  // the last step is in the summary, not in a row
    if (filter == "off") {
      EXPECT_EQ(altered, 0) << "the paper's dynamics, exactly";
      EXPECT_EQ(summary["refused_steps"].get<std::int64_t>(), 0);
      EXPECT_GT(r.unsafe_steps, 0);
      EXPECT_LT(summary["min_separation_m"].get<double>(), 0.5 - 0.05)
          << "nearest-only lets pairs below d_ca";
    } else {
      EXPECT_GT(altered, 0);
      EXPECT_EQ(summary["refused_steps"].get<std::int64_t>(), r.unsafe_steps);
      EXPECT_GE(summary["min_separation_m"].get<double>(), 0.5 - 1e-6);
    }
    std::filesystem::remove_all(dir);
  }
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
  // (see docs/results.md).
  std::vector<std::pair<double, double>> near_speed;
  for (std::size_t r = 1; r < rows.size() && std::stod(rows[r][col("J_ratio")]) > 1e-3; ++r) {
    near_speed.emplace_back(std::stod(rows[r][col("J_near_1")]),
                            std::stod(rows[r][col("speed_1")]));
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
  const std::string base =
      (std::filesystem::temp_directory_path() / ("vantage_rec_" + std::to_string(::getpid())))
          .string();
  const std::string a_dir = base + "_a", b_dir = base + "_b";
  auto row = [](std::int64_t k) {
    TickRow r;
    r.tick = k;
    r.t_s = 0.05 * static_cast<double>(k);
    r.j = 10.0 / (1.0 + 0.1 * static_cast<double>(k));
    r.unsafe_steps = k / 7;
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
    a.Finish(100, 5.0, 0.9, end, 15);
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
    b.Finish(100, 5.0, 0.9, end, 15);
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

// The CSV numbers: each reads back as the same double and is no longer than the shortest of
// printf's %.Ng that does (an independent formatter), over hand cases and 100,000 random bit
// patterns.
TEST(RunRecord, CsvNumbersAreTheShortestThatReadBackExactly) {
  EXPECT_EQ(Exact(0.05), "0.05");
  EXPECT_EQ(Exact(20 * 0.05), "1");
  EXPECT_EQ(Exact(3 * 0.05), "0.15000000000000002");  // another double than 0.15
  EXPECT_EQ(Exact(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(Exact(-2.5e-05), "-2.5e-05");
  EXPECT_EQ(Exact(0.0), "0");
  std::mt19937_64 rng(7);
  for (int i = 0; i < 100000; ++i) {
    std::uint64_t bits = rng();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) continue;
    const std::string s = Exact(v);
    ASSERT_EQ(std::strtod(s.c_str(), nullptr), v) << s;
    // No %.Ng (N = 1..17, an independent formatter) that reads back as v is shorter.
    for (int n = 1; n <= 17; ++n) {
      char buf[400];
      std::snprintf(buf, sizeof buf, "%.*g", n, v);
      if (std::strtod(buf, nullptr) == v) {
        ASSERT_LE(s.size(), std::strlen(buf)) << s << " but " << buf << " reads back too";
        break;
      }
    }
  }
}

// metrics.csv's header is the one the runs have always written (as a run of an earlier version
// printed it) with unsafe_steps added at the end, and the run directory's columns.json lists
// exactly its columns, each with a unit.
TEST(RunRecord, TheColumnDictionaryListsTheHeadersColumnsWithUnits) {
  std::string expect = "tick,t_s,J,J_ratio";
  for (int i = 1; i <= 3; ++i) {
    const std::string n = std::to_string(i);
    expect += ",x_" + n + ",y_" + n + ",ux_" + n + ",uy_" + n + ",speed_" + n + ",I_" + n + ",w_" +
              n + ",J_near_" + n + ",active_" + n + ",live_" + n;
  }
  expect += ",unsafe_steps";
  EXPECT_EQ(HeaderOf(MetricsColumns(3, false)), expect + "\n");
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("vantage_columns_" + std::to_string(getpid())))
          .string();
  { RunRecorder rec(dir, 3, 1.0, false); }
  std::ifstream csv(dir + "/metrics.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, expect);
  std::ifstream in(dir + "/columns.json");
  const auto doc = nlohmann::json::parse(in);
  const auto& cols = doc.at("metrics.csv");
  std::string names;
  for (const auto& c : cols) {
    names += (names.empty() ? "" : ",") + c.at("name").get<std::string>();
    EXPECT_FALSE(c.at("unit").get<std::string>().empty()) << c.dump();
    EXPECT_FALSE(c.at("meaning").get<std::string>().empty()) << c.dump();
  }
  EXPECT_EQ(names, expect);
  EXPECT_EQ(cols[1].at("unit"), "s");    // t_s
  EXPECT_EQ(cols[4].at("unit"), "m");    // x_1
  EXPECT_EQ(cols[6].at("unit"), "m/s");  // ux_1
  const auto cao = CaoMetricsColumns(2);
  EXPECT_EQ(HeaderOf(cao),
            "iteration,J,J_measured,coverage_percent,coverage_of_ceiling_percent,visible_area,"
            "distance_term,status,"
            "feasible_candidates,violations,x_1,y_1,z_1,x_2,y_2,z_2\n");
  std::filesystem::remove_all(dir);
}

// docs/outputs.md lists every column with the unit the CSV's own column list gives it.
TEST(RunRecord, TheOutputsDocGivesEveryColumnItsUnit) {
  std::ifstream in(VANTAGE_SOURCE_DIR "/docs/outputs.md");
  ASSERT_TRUE(in) << "docs/outputs.md is missing";
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("| `", 0) == 0) rows.push_back(line);
  }
  // A per-drone column is one whose "_1" becomes "_2" for the second drone: the doc names it "_i".
  auto check = [&](const std::vector<ColumnDoc>& cols, const std::vector<ColumnDoc>& two,
                   const std::string& table_head) {
    for (const ColumnDoc& c : cols) {
      std::string name = c.name;
      const std::string stem = name.size() > 2 ? name.substr(0, name.size() - 2) : name;
      const bool per_drone = std::any_of(two.begin(), two.end(),
                                         [&](const ColumnDoc& d) { return d.name == stem + "_2"; });
      if (per_drone) name = stem + "_i";
      bool found = false;
      for (const std::string& row : rows) {
        if (row.find("`" + name + "`") == std::string::npos) continue;
        // The name's cell ends at the first " | "; the unit is the next cell.
        const std::size_t a = row.find(" | ") + 3, b = row.find(" | ", a);
        if (b != std::string::npos && row.substr(a, b - a) == c.unit) found = true;
      }
      EXPECT_TRUE(found) << table_head << ": no row gives `" << name << "` the unit " << c.unit;
    }
  };
  check(MetricsColumns(1, true), MetricsColumns(2, true), "metrics.csv");
  check(CaoMetricsColumns(1), CaoMetricsColumns(2), "cao_metrics.csv");
}

// The row writer and the column list are two pieces of code: a row of values that differ in every
// field must land each under the column the list names for it (the list's order is the header's).
TEST(RunRecord, EveryValueOfARowLandsUnderItsColumn) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("vantage_rowcols_" + std::to_string(getpid())))
          .string();
  {
    RunRecorder rec(dir, 2, 4.0, true);
    TickRow row;
    row.tick = 7;
    row.t_s = 0.35;
    row.j = 3.0;
    row.share_5d = 0.125;
    for (int i = 1; i <= 2; ++i) {
      DroneRow d;
      d.p = {10.0 * i + 1, 10.0 * i + 2};
      d.u = {0.3 * i, 0.4 * i};
      d.importance = 10.0 * i + 5;
      d.slack = 10.0 * i + 6;
      d.j_near = 10.0 * i + 7;
      d.active = i == 1 ? core::kActiveCoverage : (core::kActiveSpeed | core::kActiveCollision);
      d.relaxed = i == 2;
      d.live = i == 1;
      row.drones.push_back(d);
    }
    rec.Append(row);
  }
  std::ifstream csv(dir + "/metrics.csv");
  std::string header, line;
  std::getline(csv, header);
  std::getline(csv, line);
  std::vector<std::string> names, values;
  for (std::stringstream h(header); std::getline(h, names.emplace_back(), ',');) {
  }
  for (std::stringstream v(line); std::getline(v, values.emplace_back(), ',');) {
  }
  names.pop_back();
  values.pop_back();
  ASSERT_EQ(names.size(), values.size());
  std::map<std::string, std::string> at;
  for (std::size_t c = 0; c < names.size(); ++c) at[names[c]] = values[c];
  EXPECT_EQ(at["tick"], "7");
  EXPECT_EQ(at["t_s"], "0.35");
  EXPECT_EQ(at["J"], "3");
  EXPECT_EQ(at["J_ratio"], "0.75");  // J / J0 = 3 / 4
  EXPECT_EQ(at["share_5d_below_0_1"], "0.125");
  for (int i = 1; i <= 2; ++i) {
    const std::string n = std::to_string(i);
    EXPECT_EQ(std::stod(at["x_" + n]), 10.0 * i + 1) << n;
    EXPECT_EQ(std::stod(at["y_" + n]), 10.0 * i + 2) << n;
    EXPECT_EQ(std::stod(at["ux_" + n]), 0.3 * i) << n;
    EXPECT_EQ(std::stod(at["uy_" + n]), 0.4 * i) << n;
    EXPECT_NEAR(std::stod(at["speed_" + n]), 0.5 * i, 1e-15) << n;  // ‖(0.3i, 0.4i)‖
    EXPECT_EQ(std::stod(at["I_" + n]), 10.0 * i + 5) << n;
    EXPECT_EQ(std::stod(at["w_" + n]), 10.0 * i + 6) << n;
    EXPECT_EQ(std::stod(at["J_near_" + n]), 10.0 * i + 7) << n;
  }
  EXPECT_EQ(at["active_1"], "C");
  EXPECT_EQ(at["active_2"], core::ActiveString(core::kActiveSpeed | core::kActiveCollision) + "R");
  EXPECT_EQ(at["live_1"], "1");
  EXPECT_EQ(at["live_2"], "0");
  EXPECT_EQ(names.size(), MetricsColumns(2, true).size());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vantage::record
