// The CAO coverage mission (Renzaglia et al. 2012) in one process: the true terrain and the
// robots' sensors, the coordinator's reported map, measured cost and optimiser, and robots
// that reach each next configuration. `vantage-launch --in-process` runs it.
//
// Iteration k: every robot reports what it sees from X_k (cells and heights); the coordinator
// adds the reports to its map, measures J̄ (3.11) over the cells visible now (plus optional
// noise), gives it to the optimiser and gets X_{k+1}, judged feasible from reported terrain
// only. Each step is checked against the true terrain; `constraint_violations` must stay 0.
#pragma once

#include <functional>
#include <string>

#include "common/scenario.hpp"

namespace vantage::mission {

/// The scenario's true terrain: generated, or loaded from terrain.file. Throws
/// std::invalid_argument for a malformed file.
core::HeightMap CaoTerrain(const config::Scenario& s);

struct CaoRunResult {
  int iterations = 0;
  double initial_coverage_percent = 0.0;
  double final_coverage_percent = 0.0;
  double ceiling_percent = 0.0;
  int constraint_violations = 0;
  double wall_time_s = 0.0;
};

using CaoProgressFn = std::function<void(int iteration, double J, double coverage_percent)>;

CaoRunResult RunCaoInProcess(const config::Scenario& s, const std::string& out_dir, const CaoProgressFn& progress);

}  // namespace vantage::mission
