#include "common/scenario.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <set>
#include <sstream>
#include <typeinfo>

namespace vantage::config {
namespace {

const char* kPaper = VANTAGE_SOURCE_DIR "/deploy/scenarios/angle_aware_paper.yaml";

std::string ErrorOf(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    LoadScenarioText(text, "test.yaml", overrides);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, PaperFileHoldsThePapersNumbers) {
  const Scenario s = LoadScenarioFile(kPaper);
  using std::numbers::pi;
  EXPECT_EQ(s.drone_count(), 3);
  EXPECT_EQ(s.angle_aware.starts[2], core::Vec2(0.0, 0.5));
  EXPECT_EQ(s.ticks(), 4000);
  const auto& c = s.angle_aware.controller;
  EXPECT_EQ(c.coverage.sigma_m, 0.1);
  EXPECT_EQ(c.epsilon, 1e-4);
  EXPECT_EQ(c.d_ca_m, 0.5);
  EXPECT_EQ(c.coverage.gamma, 0.1);
  EXPECT_EQ(c.coverage.delta, 5.0);
  EXPECT_EQ(c.coverage.a, 5.0);
  EXPECT_NEAR(c.coverage.truncation_radius_m, 0.6, 1e-15);
  EXPECT_EQ(c.speed_limit_mps, 0.5);
  EXPECT_NEAR(s.angle_aware.target.theta_v.lo, pi / 3, 1e-15);
  EXPECT_NEAR(s.angle_aware.target.cell_theta_h_rad, pi / 30, 1e-15);
  const core::VirtualField f(s.angle_aware.target, s.angle_aware.altitude_m);
  EXPECT_EQ(f.size(), 15'000'000);
  EXPECT_EQ(core::MakeFieldGrid(s.angle_aware).size(), 10'000);
}

TEST(Scenario, EffectiveTextRoundTrips) {
  const Scenario a = LoadScenarioFile(kPaper, {"coverage.sigma_m=0.12", "time.duration_s=20"});
  EXPECT_EQ(a.angle_aware.controller.coverage.sigma_m, 0.12);
  const Scenario b = LoadScenarioText(a.yaml, "mission topic");
  EXPECT_EQ(b.yaml, a.yaml);
  EXPECT_EQ(b.angle_aware.controller.coverage.sigma_m, 0.12);
  EXPECT_EQ(b.ticks(), 400);
  EXPECT_NEAR(b.angle_aware.controller.coverage.truncation_radius_m, 0.72, 1e-15);
}

TEST(Scenario, PiExpressions) {
  double v = 0;
  ASSERT_TRUE(ParseNumberOrPi("pi/3", &v));
  EXPECT_DOUBLE_EQ(v, std::numbers::pi / 3);
  ASSERT_TRUE(ParseNumberOrPi("-2*pi/3", &v));
  EXPECT_DOUBLE_EQ(v, -2 * std::numbers::pi / 3);
  ASSERT_TRUE(ParseNumberOrPi("-pi", &v));
  EXPECT_DOUBLE_EQ(v, -std::numbers::pi);
  ASSERT_TRUE(ParseNumberOrPi("1.0e-4", &v));
  EXPECT_DOUBLE_EQ(v, 1e-4);
  EXPECT_FALSE(ParseNumberOrPi("pie", &v));
  EXPECT_FALSE(ParseNumberOrPi("pi/0", &v));
  EXPECT_FALSE(ParseNumberOrPi("0x10", &v));
  EXPECT_FALSE(ParseNumberOrPi("", &v));
}

struct BadCase {
  std::string text;
  std::vector<std::string> overrides;
  std::string expect;  // substring of the error: file, key, value and reason
};

TEST(Scenario, RefusesBadInputNamingFileKeyValueAndReason) {
  const std::vector<BadCase> cases = {
      {"coverage: {sigma_m: -0.1}", {}, "test.yaml: coverage.sigma_m: -0.1: must be > 0"},
      {"coverage: {sigma_m: 0}", {}, "coverage.sigma_m: 0: must be > 0"},
      {"time: {dt_s: 0}", {}, "time.dt_s: 0: must be > 0"},
      {"time: {dt_s: -1}", {}, "time.dt_s: -1: must be > 0"},
      {"drones: {count: 0}", {}, "drones.count: 0: must be 1..1000"},
      {"drones: {start: []}", {}, "need at least one drone"},
      {"drones: {start: [[2.0, 0.0]]}", {}, "drones.start[0]: [2, 0]: outside the drone field"},
      {"drones: {start: [[0.0, 0.0], [0.3, 0.0]]}",
       {},
       "drones.start[1]: [0.3, 0]: only 0.3 m from drone 1"},
      {"coverag: {sigma_m: 0.1}", {}, "coverag: {sigma_m: 0.1}: unknown key"},
      {"coverage: {sigma: 0.1}",
       {},
       "coverage.sigma: 0.1: unknown key (known here: a, delta, epsilon"},
      {"field: exact2", {}, "field: exact2: must be one of: compressed, exact"},
      {"controller: blind", {}, "controller: blind: must be one of: angle_aware, angle_blind"},
      {"coverage: {sigma_m: fast}", {}, "coverage.sigma_m: fast: must be a number"},
      {"coverage: {sigma_m: [1, 2]}", {}, "coverage.sigma_m: [1, 2]: must be a number"},
      {"coverage: 3", {}, "coverage: 3: must be a mapping"},
      {"drones: {count: 2.5}", {}, "drones.count: 2.5: must be an integer"},
      {"safety: {boundary: maybe}", {}, "safety.boundary: maybe: must be true or false"},
      {"safety: {collision_mode: closest}", {}, "must be one of: all_in_range, nearest"},
      {"time: {duration_s: 1.01}", {}, "time.duration_s: 1.01: must be a whole number of steps"},
      {"drone_field: {cell_m: 0.07}", {}, "drone_field.cell_m: 0.07:"},
      {"drone_field: {x_m: [1, -1]}", {}, "drone_field.x_m: [1, -1]: low must be below high"},
      {"target: {z_m: [0, 2], cell_z_m: 0.5}", {}, "target: (box and angles):"},
      {"drone_field: {x_m: [-1.2, 1.2], y_m: [-1.2, 1.2]}", {}, "outside the drone field"},
      {"dds: {domain: 300}", {}, "dds.domain: 300: must be 0..232"},
      {"time: {mode: warp}", {}, "time.mode: warp: must be one of: lockstep, real_time"},
      {"time: {mode: real_time}\nfield: exact",
       {},
       "time.mode: real_time: runs with field: compressed only"},
      {"time: {rate: 0}", {}, "time.rate: 0: must be in [0.001, 100]"},
      {"time: {pose_hz: 30}", {}, "time.pose_hz: 30: must divide time.physics_hz = 200"},
      {"time: {command_timeout_s: 0.05}",
       {},
       "time.command_timeout_s: 0.05: must exceed time.dt_s = 0.05"},
      {"time: {mode: real_time}\ncompletion: {enabled: true}",
       {},
       "time.mode: real_time: runs without completion mode"},
      {"mission: cao\ntime: {mode: real_time, command_timeout_s: 0.1}",
       {},
       "time.command_timeout_s: 0.1: must exceed flight.dt_s = 0.1"},
      {"mission: cao\ntime: {mode: real_time, patch_hz: 10}", {}, "time.patch_hz: 10: unknown key"},
      {"mission: cao\ntime: {pose_hz: 30}",
       {},
       "time.pose_hz: 30: must divide time.physics_hz = 200"},
      {"mission: cao\nflight: {arrive_m: 0}", {}, "flight.arrive_m: 0: must be in (0, 1]"},
      {"mission: cao\ndynamics: {model: velocity_tracker}",
       {},
       "dynamics.model: velocity_tracker: the cao mission flies the paper's single integrator"},
      {"dynamics: {model: velocity_tracker, accel_limit_mps2: 0}",
       {},
       "dynamics.accel_limit_mps2: 0: must be > 0"},
      {"time: {mode: real_time}\ndynamics: {model: velocity_tracker, tau_s: -1}",
       {},
       "dynamics.tau_s: -1: must be in [0, 10]"},
      {"dynamics: {model: quad}",
       {},
       "dynamics.model: quad: must be one of: single_integrator, velocity_tracker"},
      {"coverage: {sigma_m: .nan}", {}, "coverage.sigma_m: .nan: must be a number"},
      {"a: [", {}, "test.yaml: line 1: not valid YAML"},
      {"- 1\n- 2", {}, "(top level): a scenario must be a mapping"},
      {"", {"coverage.sigma_m=-1"}, "coverage.sigma_m: -1: must be > 0"},
      {"", {"coverage.sigmam=1"}, "coverage.sigmam: 1: unknown key"},
      {"", {"nonsense"}, "override 'nonsense': must be KEY=VALUE"},
      {"", {"coverage.sigma_m.x=1"}, "coverage.sigma_m: {x: 1}: must be a number"},
      {"faults: 3", {}, "faults: 3: must be a list of"},
      {"faults: [3]", {}, "faults[0]: 3: must be a mapping"},
      {"faults: [{kill: agent 2}]", {}, "faults[0]: {kill: agent 2}: needs at_s"},
      {"faults: [{at_s: 3}]", {}, "faults[0]: {at_s: 3}: needs exactly one of kill or restart"},
      {"faults: [{at_s: 3, kill: agent 2, restart: agent 2}]",
       {},
       "needs exactly one of kill or restart"},
      {"faults: [{at_s: -1, kill: agent 2}]", {}, "faults[0].at_s: -1: must be >= 0"},
      {"faults: [{at_s: 1, kill: agent 4}]",
       {},
       "faults[0].kill: agent 4: the mission has drones 1..3"},
      {"faults: [{at_s: 1, kill: agent 0}]",
       {},
       "faults[0].kill: agent 0: the mission has drones 1..3"},
      {"faults: [{at_s: 1, kill: drone 2}]",
       {},
       "faults[0].kill: drone 2: must be 'agent N', 'coordinator' or 'simulator'"},
      {"faults: [{at_s: 1, restart: coordinator}]",
       {},
       "faults[0].restart: coordinator: only an agent is restarted"},
      {"faults: [{at_s: 1, kill: agent 1, when: now}]",
       {},
       "faults[0].when: now: unknown key (known here: at_s, kill, restart, lose_records, "
       "torn_bytes)"},
      {"faults: [{at_s: 1, kill: agent 1, lose_records: 2}]",
       {},
       "faults[0].lose_records: agent 1: a lost log tail goes with a kill of the coordinator or "
       "the simulator"},
      {"faults: [{at_s: 1, kill: coordinator, lose_records: 1.5}]",
       {},
       "faults[0].lose_records: 1.5: must be a whole number in [0, 1000000]"},
      {"faults: [{at_s: 1, kill: simulator, lose_records: -1}]",
       {},
       "faults[0].lose_records: -1: must be a whole number"},
      {"faults: [{at_s: 1, kill: simulator, torn_bytes: 4}]",
       {},
       "faults[0].torn_bytes: 4: needs lose_records >= 1"},
      {"faults: [{at_s: 1, kill: [agent 1]}]", {}, "faults[0].kill: [agent 1]: must be 'agent N'"},
      // The cao mission's clock counts CAO iterations, the angle-aware one's seconds.
      {"mission: cao\nfaults: [{at_s: 10, kill: coordinator}]",
       {},
       "faults[0].at_s: 10: the cao mission's clock counts CAO iterations: use at_iteration"},
      {"mission: cao\nfaults: [{kill: coordinator}]", {}, "needs at_iteration (the CAO iteration)"},
      {"faults: [{at_iteration: 10, kill: coordinator}]",
       {},
       "faults[0].at_iteration: 10: the angle-aware mission's clock is mission time in seconds: "
       "use at_s"},
  };
  for (const BadCase& c : cases) {
    const std::string err = ErrorOf(c.text, c.overrides);
    EXPECT_NE(err.find(c.expect), std::string::npos) << "input: " << c.text << "\nerror: " << err;
  }
}

// Each of these ran (or crashed after the processes started) before it was refused on load.
TEST(Scenario, RefusesWhatWouldWrapOverflowOrExhaustTheMachine) {
  const std::vector<BadCase> cases = {
      {"coverage: {sigma_m: 0.1, sigma_m: 0.2}",
       {},
       "test.yaml: line 1: coverage.sigma_m: key given twice"},
      {"name: a\nname: b", {}, "line 2: name: key given twice"},
      {"faults: [{at_s: 1, at_s: 2, kill: agent 1}]", {}, "faults[0].at_s: key given twice"},
      {"mission: cao\nrun: {iterations: 4294967336}",
       {},
       "run.iterations: 4294967336: must be 0..1000000"},
      {"mission: cao\nrun: {iterations: 99999999999999999999}",
       {},
       "run.iterations: 99999999999999999999: must be 0..1000000"},
      {"mission: cao\nterrain: {obstacles: 4294967303}",
       {},
       "terrain.obstacles: 4294967303: must be 0..10000"},
      {"mission: cao\noptimizer: {seed: -1}", {}, "optimizer.seed: -1: must be 0.."},
      {"mission: cao\noptimizer: {spsa_steps: 4294967296}",
       {},
       "optimizer.spsa_steps: 4294967296: must be 0..1000000"},
      {"run: {stall_timeout_s: 1e300}",
       {},
       "run.stall_timeout_s: 1e+300: must be >= 1 and <= 86400 s"},
      {"run: {startup_timeout_s: 1e300}",
       {},
       "run.startup_timeout_s: 1e+300: must be >= 1 and <= 86400 s"},
      {"mission: cao\nrun: {stall_timeout_s: 1e300}",
       {},
       "run.stall_timeout_s: 1e+300: must be >= 1"},
      {"mission: cao\nrun: {startup_timeout_s: -1}", {}, "run.startup_timeout_s: -1: must be >= 1"},
      {"run: {checkpoint_period_s: 0}", {}, "run.checkpoint_period_s: 0: must be >= 0.001"},
      {"drone_field: {cell_m: 0.00001}",
       {},
       "drone_field.cell_m: 1e-05: gives 90000000000 cells; at most 16000000"},
      {"mission: cao\nterrain: {cell_m: 0.00001}",
       {},
       "terrain.cell_m: 1e-05: gives 1000000000000 terrain cells"},
      {"mission: cao\nterrain: {surface: smooth}",
       {},
       "terrain.surface: smooth: must be one of: columns, triangles"},
      {"mission: cao\nsensor: {visibility: fast}",
       {},
       "sensor.visibility: fast: must be one of: auto, exact, sweep"},
      {"mission: cao\nterrain: {kind: fractal, cell_m: 0.1, min_size_m: 0.05}",
       {},
       "terrain.min_size_m: 0.05: fractal features must be at least terrain.cell_m (0.1)"},
      {"mission: cao\nterrain: {kind: fractal, cell_m: 0.1, min_size_m: 0.1, max_size_m: 1e6}",
       {},
       "terrain.max_size_m: 1000000: at most 2^16"},
      {"target: {cell_x_m: 0.0002, cell_y_m: 0.0002}",
       {},
       "target: (cell sizes): the virtual field has"},
      {"name: ../../x", {}, "name: ../../x: must be letters, digits"},
      {"name: .hidden", {}, "name: .hidden: must be letters"},
      {"name: a/b", {}, "name: a/b: must be letters"},
      {"output: {angle_points_xy: [" +
           [] {
             std::string p;
             for (int i = 0; i < 101; ++i) p += std::string(i ? ", " : "") + "[0, 0]";
             return p;
           }() +
           "]}",
       {},
       "output.angle_points_xy: 101 points: at most 100"},
      {"output: {snapshot_times_s: [" +
           [] {
             std::string p;
             for (int i = 0; i < 10001; ++i) p += std::string(i ? ", " : "") + "1";
             return p;
           }() +
           "]}",
       {},
       "output.snapshot_times_s: 10001 entries: at most 10000"},
      // A Fig. 4 point outside the target has no φ to record; a snapshot between ticks would
      // be moved to one (0.013 s to 0 s: not the time asked for).
      {"output: {angle_points_xy: [[5, 5]]}",
       {},
       "output.angle_points_xy: [5, 5]: must lie in the target's x and y (target.x_m [-1, 1], "
       "target.y_m [-1, 1])"},
      {"output: {angle_points_xy: [[0, 0]], angle_points_z: [0.7]}",
       {},
       "output.angle_points_z: 0.7: must lie in the target's z (target.z_m [0, 0.5])"},
      {"output: {snapshot_times_s: [0, 0.013]}",
       {},
       "output.snapshot_times_s: 0.013: must be a whole number of steps of time.dt_s = 0.05 "
       "(the nearest are 0 and 0.05)"},
      {"output: {angle_times_s: [40.01]}",
       {},
       "output.angle_times_s: 40.01: must be a whole number of steps of time.dt_s = 0.05"},
      {std::string(kMaxScenarioBytes + 1, '#'),
       {},
       "test.yaml: 4194305 bytes: a scenario is at most 4194304 bytes"},
  };
  for (const BadCase& c : cases) {
    const std::string err = ErrorOf(c.text, c.overrides);
    EXPECT_NE(err.find(c.expect), std::string::npos)
        << "input: " << c.text.substr(0, 200) << "\nerror: " << err;
  }
}

// Times on the tick grid are taken however the division rounds (0.3 / 0.1 is 2.9999999999999996),
// past the end too; the default angle points sit on the target's floor, wherever that is.
TEST(Scenario, TimesOnTheTickGridAndDefaultAnglePointsOnTheTargetsFloor) {
  const Scenario s = LoadScenarioText(
      "time: {dt_s: 0.1, duration_s: 10}\n"
      "target: {z_m: [0.2, 0.6]}\n"
      "output: {snapshot_times_s: [0.3, 0.7, 2.9, 1000], angle_times_s: [0.1]}\n",
      "test.yaml");
  EXPECT_EQ(s.snapshot_times_s, (std::vector<double>{0.3, 0.7, 2.9, 1000.0}));
  ASSERT_EQ(s.angle_points.size(), 3u);
  for (const auto& p : s.angle_points) EXPECT_EQ(p.z(), 0.2);
}

TEST(Scenario, AnEmptyFileIsRefusedNotRunWithTheDefaults) {
  const std::string path = ::testing::TempDir() + "/empty_scenario.yaml";
  for (const char* text : {"", "\n\n", "# only a comment\n   \n"}) {
    std::ofstream(path, std::ios::trunc) << text;
    try {
      LoadScenarioFile(path);
      ADD_FAILURE() << "loaded an empty file: '" << text << "'";
    } catch (const ScenarioError& e) {
      EXPECT_NE(
          std::string(e.what()).find(path + ": (top level): (empty): the scenario file is empty"),
          std::string::npos)
          << e.what();
    }
  }
  std::ofstream(path, std::ios::trunc) << "mission: angle_aware\n";
  EXPECT_EQ(LoadScenarioFile(path).ticks(), LoadScenarioText("", "defaults").ticks());
}

TEST(Scenario, ARelativeTerrainFileIsStoredAbsoluteInTheEffectiveScenario) {
  const std::string dir = ::testing::TempDir() + "/vantage_rel_terrain";
  std::filesystem::create_directories(dir + "/sub");
  std::ofstream(dir + "/sub/t.asc")
      << "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n0 0\n0 0\n";
  std::ofstream(dir + "/sub/s.yaml", std::ios::trunc)
      << "mission: cao\nterrain: {kind: file, file: t.asc, x_m: [0, 2], y_m: [0, 2], cell_m: 1}\n"
         "robots: {start: [[0.5, 0.5, 0.5]]}\n";
  const Scenario s = LoadScenarioFile(dir + "/sub/s.yaml");
  const std::string abs = std::filesystem::canonical(dir + "/sub/t.asc").string();
  EXPECT_EQ(s.cao.terrain_file, abs);
  // The run directory's copy, read from anywhere else, names the same file.
  std::filesystem::create_directories(dir + "/run");
  std::ofstream(dir + "/run/scenario.yaml", std::ios::trunc) << s.yaml;
  EXPECT_EQ(LoadScenarioFile(dir + "/run/scenario.yaml").cao.terrain_file, abs);
}

TEST(Scenario, FaultsAreReadInTimeOrder) {
  const Scenario sc = LoadScenarioText(
      "faults:\n  - {at_s: 60, kill: coordinator}\n  - {at_s: 30, kill: agent 2}\n  - {at_s: 45, "
      "restart: agent 2}\n"
      "  - {at_s: 50, kill: simulator}\n",
      "faults.yaml");
  ASSERT_EQ(sc.faults.size(), 4u);
  EXPECT_EQ(sc.faults[0].target(), "agent 2");
  EXPECT_EQ(sc.faults[0].action, FaultSpec::Action::kKill);
  EXPECT_EQ(sc.faults[0].at_s, 30.0);
  EXPECT_EQ(sc.faults[1].target(), "agent 2");
  EXPECT_EQ(sc.faults[1].action, FaultSpec::Action::kRestart);
  EXPECT_EQ(sc.faults[2].target(), "simulator");
  EXPECT_EQ(sc.faults[3].target(), "coordinator");
  EXPECT_EQ(sc.faults[3].at_s, 60.0);
  EXPECT_EQ(sc.faults[3].lose_records, 0);
  const Scenario tail = LoadScenarioText(
      "faults: [{at_s: 5, kill: simulator, lose_records: 9, torn_bytes: 40}]", "tail.yaml");
  ASSERT_EQ(tail.faults.size(), 1u);
  EXPECT_EQ(tail.faults[0].lose_records, 9);
  EXPECT_EQ(tail.faults[0].torn_bytes, 40);
  EXPECT_TRUE(LoadScenarioText("", "none").faults.empty());
  // The same through an override, and in the cao mission (drones counted from robots.start).
  EXPECT_EQ(LoadScenarioText("", "o", {"faults=[{at_s: 1, kill: agent 3}]"}).faults.size(), 1u);
  EXPECT_NE(
      ErrorOf(
          "mission: cao\nrobots: {start: [[1, 1, 5]]}\nfaults: [{at_iteration: 1, kill: agent 2}]")
          .find("faults[0].kill: agent 2: the mission has drones 1..1"),
      std::string::npos);
}

TEST(Scenario, DefaultsAreThePaper) {
  const Scenario d = LoadScenarioText("", "empty");
  const Scenario p = LoadScenarioFile(kPaper);
  EXPECT_EQ(d.ticks(), p.ticks());
  EXPECT_EQ(d.angle_aware.starts, p.angle_aware.starts);
  EXPECT_EQ(d.angle_aware.controller.coverage.cell_volume,
            p.angle_aware.controller.coverage.cell_volume);
}

}  // namespace
}  // namespace vantage::config

namespace vantage::config {
namespace {

// Fuzz-style: thousands of mutated scenario texts (byte edits, deleted lines, hostile values)
// must each either load or be refused with a ScenarioError — never another exception, never a
// crash.
// The surface model follows the kind of terrain unless the scenario names one; the sensor's
// method is auto (chosen by the terrain's size) unless named.
TEST(Scenario, TheSurfaceModelFollowsTheKindOfTerrain) {
  auto load = [](const std::string& text) { return LoadScenarioText(text, "test.yaml", {}); };
  EXPECT_EQ(load("mission: cao\nterrain: {kind: flat_boxes}").cao.terrain.surface,
            core::SurfaceModel::kColumns);
  EXPECT_EQ(load("mission: cao\nterrain: {kind: uneven_boxes}").cao.terrain.surface,
            core::SurfaceModel::kColumns);
  EXPECT_EQ(load("mission: cao\nterrain: {kind: hills}").cao.terrain.surface,
            core::SurfaceModel::kTriangles);
  EXPECT_EQ(load("mission: cao\nterrain: {kind: fractal}").cao.terrain.surface,
            core::SurfaceModel::kTriangles);
  EXPECT_EQ(load("mission: cao\nterrain: {kind: hills, surface: columns}").cao.terrain.surface,
            core::SurfaceModel::kColumns);
  EXPECT_FALSE(load("mission: cao").cao.visibility.has_value());
  EXPECT_EQ(load("mission: cao\nsensor: {visibility: sweep}").cao.visibility,
            core::VisibilityMethod::kSweep);
}

TEST(Scenario, TheCaoMissionReadsTheRealTimeKeys) {
  auto load = [](const std::string& text) { return LoadScenarioText(text, "test.yaml", {}); };
  const config::Scenario lockstep = load("mission: cao");
  EXPECT_EQ(lockstep.time_mode, config::TimeMode::kLockstep);
  EXPECT_DOUBLE_EQ(lockstep.cao.arrive_m, 0.01);
  const config::Scenario rt = load(
      "mission: cao\ntime: {mode: real_time, rate: 4, physics_hz: 400, pose_hz: 100, "
      "command_timeout_s: 0.3}\n"
      "flight: {arrive_m: 0.02}");
  EXPECT_EQ(rt.time_mode, config::TimeMode::kRealTime);
  EXPECT_DOUBLE_EQ(rt.real_time.rate, 4.0);
  EXPECT_DOUBLE_EQ(rt.real_time.physics_hz, 400.0);
  EXPECT_EQ(rt.real_time.steps_per_pose(), 4);
  EXPECT_DOUBLE_EQ(rt.real_time.command_timeout_s, 0.3);
  EXPECT_DOUBLE_EQ(rt.cao.arrive_m, 0.02);
  EXPECT_FALSE(rt.tracker.has_value());
}

// The velocity tracker flies in lockstep too (core::StepTeam), with its parameters.
TEST(Scenario, TheVelocityTrackerIsReadInLockstep) {
  const config::Scenario s = LoadScenarioText(
      "dynamics: {model: velocity_tracker, tau_s: 0.2, accel_limit_mps2: 3}", "test.yaml", {});
  EXPECT_EQ(s.time_mode, config::TimeMode::kLockstep);
  ASSERT_TRUE(s.tracker.has_value());
  EXPECT_DOUBLE_EQ(s.tracker->tau_s, 0.2);
  EXPECT_DOUBLE_EQ(s.tracker->accel_limit_mps2, 3.0);
  EXPECT_FALSE(LoadScenarioText("dynamics: {model: single_integrator}", "test.yaml", {})
                   .tracker.has_value());
}

TEST(Scenario, MalformedScenariosAreRefusedCleanly) {
  std::ifstream in(kPaper);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string base = ss.str();
  std::vector<std::string> lines;
  {
    std::stringstream ls(base);
    std::string l;
    while (std::getline(ls, l)) lines.push_back(l);
  }
  const std::vector<std::string> hostile = {
      "",      "-1",         "1e400",   "-1e400",        "nan",
      ".nan",  "[",          "{a: 1}",  "pi/0",          "9999999999999999999999",
      "-0",    "true",       "'\\x00'", "[[1, 2], [3]]", "*alias",
      "&a b",  "!!binary x", "1/0",     "0x1p3",         "4294967336",
      "1e300", "-1e300",     "0.00001", "../../x",       "1e-300"};
  std::mt19937_64 rng(42);
  int refused = 0, loaded = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text;
    const int kind = trial % 3;
    if (kind == 0) {  // byte edits
      text = base;
      for (int e = 0; e < 1 + static_cast<int>(rng() % 4); ++e) {
        const std::size_t at = rng() % text.size();
        switch (rng() % 3) {
          case 0:
            text[at] = static_cast<char>(32 + rng() % 95);
            break;
          case 1:
            text.erase(at, 1 + rng() % 5);
            break;
          default:
            text.insert(at, 1, "[]{}:,-#&*!|>'\"%@`\n"[rng() % 19]);
        }
      }
    } else if (kind == 1) {  // a hostile value for a random key
      std::vector<std::string> l = lines;
      for (int e = 0; e < 1 + static_cast<int>(rng() % 3); ++e) {
        std::string& line = l[rng() % l.size()];
        const auto colon = line.find(':');
        if (colon != std::string::npos)
          line = line.substr(0, colon + 1) + " " + hostile[rng() % hostile.size()];
      }
      for (const auto& s : l) text += s + "\n";
    } else {  // deleted and repeated lines
      for (const auto& s : lines) {
        if (rng() % 6) text += s + "\n";
        if (rng() % 12 == 0) text += s + "\n";
      }
    }
    try {
      LoadScenarioText(text, "fuzz.yaml");
      ++loaded;
    } catch (const ScenarioError& e) {
      ++refused;
      ASSERT_EQ(std::string(e.what()).rfind("fuzz.yaml", 0), 0u)
          << e.what();  // names the file first
    } catch (const std::exception& e) {
      FAIL() << "trial " << trial << ": " << typeid(e).name() << ": " << e.what() << "\n" << text;
    }
  }
  EXPECT_GT(refused, 1000);
  EXPECT_GT(loaded, 10);
}

// One schema (scenario.hpp): each key the loader reads has a KeyDoc line, and each line is read by
// one mission's defaults, so neither can hold a key the other lacks.
TEST(Scenario, EverySchemaLineIsReadAndEveryReadKeyHasALine) {
  std::set<std::string> read;
  for (const std::string mission : {"angle_aware", "cao"}) {
    const Scenario s = LoadScenarioText("mission: " + mission, "defaults");
    EXPECT_GT(s.keys.size(), 40u) << mission;
    for (const KeyValue& k : s.keys) {
      EXPECT_NE(FindKeyDoc(k.key), nullptr) << k.key;
      read.insert(k.key);
      if (k.key == "mission") continue;
      EXPECT_FALSE(k.given) << k.key;
      EXPECT_EQ(k.value, k.default_value) << k.key;
    }
  }
  std::set<std::string> documented;
  for (const KeyDoc& d : ScenarioSchema()) {
    EXPECT_TRUE(documented.insert(std::string(d.key)).second) << "twice in the schema: " << d.key;
    EXPECT_FALSE(d.meaning.empty()) << d.key;
    EXPECT_TRUE(read.count(std::string(d.key)))
        << "in the schema but read by neither mission: " << d.key;
  }
  EXPECT_EQ(read.size(), documented.size());
}

// The defaults the effective scenario writes are the numbers the loader uses, digit for digit:
// loading the written text gives the same fields (pi/30 written as 0.10471975511965977 reads
// back as pi/30 exactly).
TEST(Scenario, TheWrittenDefaultsReadBackExactly) {
  using std::numbers::pi;
  const Scenario d = LoadScenarioText("mission: angle_aware", "defaults");
  const Scenario e = LoadScenarioText(d.yaml, "effective");
  for (const KeyValue& k : e.keys)
    EXPECT_TRUE(k.given) << k.key << " missing from the effective text";
  const auto& t = e.angle_aware.target;
  EXPECT_EQ(t.cell_theta_h_rad, pi / 30.0);
  EXPECT_EQ(t.theta_v.lo, pi / 3.0);
  EXPECT_EQ(t.theta_h.lo, -pi);
  EXPECT_EQ(e.angle_aware.completion.target_j_ratio, 1e-6);
  EXPECT_EQ(e.angle_aware.controller.coverage.sigma_m, d.angle_aware.controller.coverage.sigma_m);
  EXPECT_EQ(e.angle_aware.starts, d.angle_aware.starts);
  EXPECT_EQ(e.snapshot_times_s, d.snapshot_times_s);
  EXPECT_EQ(e.ticks(), d.ticks());
  const Scenario c = LoadScenarioText("mission: cao", "defaults");
  const Scenario ce = LoadScenarioText(c.yaml, "effective");
  EXPECT_EQ(ce.cao.starts, c.cao.starts);
  EXPECT_EQ(ce.cao.optimizer.alpha, 0.0);  // derived from the terrain by the mission
  EXPECT_EQ(ce.cao.iterations, 300 + 25);  // 300 + L, L = 6M + 1 for the default four robots
  EXPECT_EQ(ce.cao.terrain.surface, c.cao.terrain.surface);
  EXPECT_EQ(ce.yaml, c.yaml);
}

// Every shipped scenario: its effective text and its described text (the run directory's
// scenario.yaml) load to the same effective text again, with every key present.
TEST(Scenario, EffectiveAndDescribedScenariosAreFixpoints) {
  int loaded = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(VANTAGE_SOURCE_DIR "/deploy/scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    const Scenario s = LoadScenarioFile(entry.path().string());
    const Scenario e = LoadScenarioText(s.yaml, "effective");
    EXPECT_EQ(e.yaml, s.yaml) << entry.path();
    EXPECT_EQ(e.keys.size(), s.keys.size()) << entry.path();
    const std::string described = DescribeScenario(s, "test");
    EXPECT_EQ(LoadScenarioText(described, "described").yaml, s.yaml) << entry.path();
    EXPECT_EQ(DescribeScenario(e, "test"), described) << entry.path();
    ++loaded;
  }
  EXPECT_GT(loaded, 10);
}

TEST(Scenario, TheDescriptionGivesValueUnitDefaultAndMeaning) {
  const Scenario s = LoadScenarioFile(
      kPaper, {"coverage.sigma_m=0.2", "drones.start=[[1, 0], [-1, 0]]", "drones.count=2"});
  const std::string text = DescribeScenario(s, "heading here");
  EXPECT_EQ(text.rfind("# heading here\n", 0), 0u);
  const KeyDoc* sigma = FindKeyDoc("coverage.sigma_m");
  ASSERT_NE(sigma, nullptr);
  const std::string want = "  sigma_m: 0.2";
  const auto at = text.find(want);
  ASSERT_NE(at, std::string::npos) << text;
  const std::string line = text.substr(at, text.find('\n', at) - at);
  EXPECT_NE(line.find("# [m] default 0.1 — " + std::string(sigma->meaning)), std::string::npos)
      << line;
  // A derived default says how it is derived, and its value in this scenario.
  const auto count = text.find("  count: 2 ");
  ASSERT_NE(count, std::string::npos) << text;
  EXPECT_NE(text.find("default 2 (len(drones.start))", count), std::string::npos) << text;
  EXPECT_NE(text.find("  start: [[1, 0], [-1, 0]]"), std::string::npos) << text;
}

TEST(Scenario, ReferenceDocIsTheSchema) {
  std::ifstream in(VANTAGE_SOURCE_DIR "/docs/scenarios.md");
  ASSERT_TRUE(in) << "docs/scenarios.md is missing";
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string reference = ScenarioReference();
  EXPECT_EQ(ss.str(), reference)
      << "docs/scenarios.md differs from the schema: regenerate it with "
         "build/bin/vantage-launch --scenario-reference > docs/scenarios.md";
  // Each key of the schema has its row.
  for (const KeyDoc& d : ScenarioSchema()) {
    EXPECT_NE(reference.find("| `" + std::string(d.key) + "` |"), std::string::npos) << d.key;
  }
}

// Hostile files and values (issue 28): refused before anything starts, in bounded time and
// memory, each naming what is wrong.
TEST(Scenario, RefusesHostileYamlAndValuesQuickly) {
  const auto t0 = std::chrono::steady_clock::now();
  // A self-referencing alias built a cyclic tree and crashed the loader (rc 139).
  EXPECT_NE(ErrorOf("drones: &d {start: *d}").find("line 1: a YAML alias (*name)"),
            std::string::npos);
  // A billion-laughs bomb: ten levels of ten aliases each (10^10 leaves) took minutes.
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i <= 10; ++i) {
    char line[160];  // (snprintf: GCC 12 warns falsely on chains of string sums here)
    std::snprintf(line, sizeof line,
                  "a%d: &a%d [*a%d, *a%d, *a%d, *a%d, *a%d, *a%d, *a%d, *a%d, *a%d, *a%d]\n", i, i,
                  i - 1, i - 1, i - 1, i - 1, i - 1, i - 1, i - 1, i - 1, i - 1, i - 1);
    bomb += line;
  }
  EXPECT_NE(ErrorOf(bomb).find("a YAML alias"), std::string::npos);
  // A second document was ignored.
  EXPECT_NE(ErrorOf("mission: angle_aware\n---\nmission: cao\n").find("a second YAML document"),
            std::string::npos);
  // A file of only `~` kept every default silently.
  EXPECT_NE(ErrorOf("~\n").find("(top level): ~: a scenario must be a mapping"), std::string::npos);
  EXPECT_NE(ErrorOf("null\n").find("not null"), std::string::npos);
  // `--set K=` kept the default silently.
  EXPECT_NE(ErrorOf("mission: angle_aware\n", {"coverage.sigma_m="}).find("no value after '='"),
            std::string::npos);
  EXPECT_NE(ErrorOf("mission: angle_aware\n", {"coverage.sigma_m=*x"}).find("not valid YAML"),
            std::string::npos);
  // Time-outs that could only fail once the mission runs.
  EXPECT_NE(
      ErrorOf("run: {stall_timeout_s: 1e-300}").find("run.stall_timeout_s: 1e-300: must be >= 1"),
      std::string::npos);
  EXPECT_NE(ErrorOf("time: {rate: 1e-300}").find("time.rate: 1e-300: must be in [0.001, 100]"),
            std::string::npos);
  // UTF-16 and UTF-32 (by their byte-order marks) and NUL bytes: vantage reads UTF-8 only.
  EXPECT_NE(ErrorOf(std::string("\xff\xfe"
                                "m\0i\0",
                                6))
                .find("not UTF-8"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string("\x00\x00\xfe\xff", 4)).find("not UTF-8"), std::string::npos);
  EXPECT_NE(ErrorOf(std::string("mission: cao\0", 13)).find("not UTF-8"), std::string::npos);
  EXPECT_EQ(ErrorOf("\xef\xbb\xbfmission: cao\n"), "");  // UTF-8 with its byte-order mark is UTF-8
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0);
}

TEST(Scenario, ReadsOnlyRegularFilesOfBoundedSize) {
  auto error = [](const std::string& path) {
    try {
      LoadScenarioFile(path);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // /dev/zero grew the loader to 2.2 GiB; a FIFO blocked it forever; a directory.
  EXPECT_NE(error("/dev/zero")
                .find("/dev/zero: the scenario file is a character device, not a regular file"),
            std::string::npos);
  const std::string fifo =
      (std::filesystem::temp_directory_path() / ("vantage_fifo_" + std::to_string(::getpid())))
          .string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(error(fifo).find("is a FIFO, not a regular file"), std::string::npos);
  std::filesystem::remove(fifo);
  EXPECT_NE(error("/tmp").find("is a directory"), std::string::npos);
  EXPECT_NE(error("/nonexistent/s.yaml").find("cannot open the scenario file"), std::string::npos);
  // A terrain .asc that is a link to /dev/zero grew to 3 GiB.
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("vantage_hostile_" + std::to_string(::getpid())))
          .string();
  std::filesystem::create_directories(dir);
  std::filesystem::create_symlink("/dev/zero", dir + "/dem.asc");
  std::ofstream(dir + "/s.yaml") << "mission: cao\nterrain: {kind: file, file: dem.asc}\n";
  EXPECT_NE(error(dir + "/s.yaml")
                .find("terrain.file: " + dir + "/dem.asc: the terrain file is a character device"),
            std::string::npos);
  // A missing terrain file is refused by the scenario's loader (so --print-config exits 2 too).
  std::filesystem::remove(dir + "/dem.asc");
  EXPECT_NE(error(dir + "/s.yaml")
                .find("terrain.file: " + dir + "/dem.asc: cannot open the terrain file"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vantage::config
