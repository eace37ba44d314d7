#include "common/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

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
      {"drones: {count: 0}", {}, "drones.count: 0: need at least one drone"},
      {"drones: {start: []}", {}, "need at least one drone"},
      {"drones: {start: [[2.0, 0.0]]}", {}, "drones.start[0]: [2, 0]: outside the drone field"},
      {"drones: {start: [[0.0, 0.0], [0.3, 0.0]]}", {}, "drones.start[1]: [0.3, 0]: only 0.3 m from drone 1"},
      {"coverag: {sigma_m: 0.1}", {}, "coverag: {sigma_m: 0.1}: unknown key"},
      {"coverage: {sigma: 0.1}", {}, "coverage.sigma: 0.1: unknown key (known here: a, delta, epsilon"},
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
      {"time: {mode: warp}", {}, "time.mode: warp: must be one of: lockstep"},
      {"time: {mode: real_time}", {}, "time.mode: real_time: must be one of: lockstep"},
      {"coverage: {sigma_m: .nan}", {}, "coverage.sigma_m: .nan: must be a number"},
      {"a: [", {}, "test.yaml: line 1: not valid YAML"},
      {"- 1\n- 2", {}, "(top level): a scenario must be a mapping"},
      {"", {"coverage.sigma_m=-1"}, "coverage.sigma_m: -1: must be > 0"},
      {"", {"coverage.sigmam=1"}, "coverage.sigmam: 1: unknown key"},
      {"", {"nonsense"}, "override 'nonsense': must be KEY=VALUE"},
      {"", {"coverage.sigma_m.x=1"}, "coverage.sigma_m: {x: 1}: must be a number"},
  };
  for (const BadCase& c : cases) {
    const std::string err = ErrorOf(c.text, c.overrides);
    EXPECT_NE(err.find(c.expect), std::string::npos) << "input: " << c.text << "\nerror: " << err;
  }
}

TEST(Scenario, DefaultsAreThePaper) {
  const Scenario d = LoadScenarioText("", "empty");
  const Scenario p = LoadScenarioFile(kPaper);
  EXPECT_EQ(d.ticks(), p.ticks());
  EXPECT_EQ(d.angle_aware.starts, p.angle_aware.starts);
  EXPECT_EQ(d.angle_aware.controller.coverage.cell_volume, p.angle_aware.controller.coverage.cell_volume);
}

}  // namespace
}  // namespace vantage::config
