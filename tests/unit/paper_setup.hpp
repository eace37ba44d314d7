// The paper's Section VI set-up in core types, for unit tests (the scenario file
// deploy/scenarios/angle_aware_paper.yaml holds the same numbers for the processes).
#pragma once

#include <numbers>

#include "common/core/angle_aware.hpp"

namespace vantage::testing {

inline core::AngleAwareSetup PaperSetup() {
  using std::numbers::pi;
  core::AngleAwareSetup s;
  s.target.x = {-1.0, 1.0};
  s.target.y = {-1.0, 1.0};
  s.target.z = {0.0, 0.5};
  s.target.theta_h = {-pi, pi};
  s.target.theta_v = {pi / 3.0, pi / 2.0};
  s.target.cell_x_m = 0.02;
  s.target.cell_y_m = 0.02;
  s.target.cell_z_m = 0.1;
  s.target.cell_theta_h_rad = pi / 30.0;
  s.target.cell_theta_v_rad = pi / 30.0;
  s.altitude_m = 1.0;
  s.field_cell_m = 0.03;
  s.controller.field_x = {-1.5, 1.5};
  s.controller.field_y = {-1.5, 1.5};
  s.controller.coverage.sigma_m = 0.1;
  s.controller.coverage.delta = 5.0;
  s.controller.coverage.a = 5.0;
  s.controller.coverage.gamma = 0.1;
  s.controller.coverage.truncation_radius_m = 0.6;
  s.controller.coverage.cell_volume = 0.02 * 0.02 * 0.1 * (pi / 30.0) * (pi / 30.0);
  s.controller.epsilon = 1e-4;
  s.controller.speed_limit_mps = 0.5;
  s.controller.d_ca_m = 0.5;
  s.dt_s = 0.05;
  s.ticks = 4000;
  s.starts = {{1.0, 0.2}, {-1.0, -0.2}, {0.0, 0.5}};
  return s;
}

}  // namespace vantage::testing
