// The CAO coverage mission (Renzaglia et al. 2012) in one process: the true terrain and the
// robots' sensors, the coordinator's reported map, measured cost and optimiser, and robots
// that reach each next configuration. `vantage-launch --in-process` runs it.
//
// Iteration k: every robot reports what it sees from X_k (cells and heights); the coordinator
// adds the reports to its map, measures J̄ (3.11) over the cells visible now (plus optional
// noise), gives it to the optimiser and gets X_{k+1}, judged feasible from reported terrain
// only. Each step is checked against the true terrain; `constraint_violations` must stay 0.
#pragma once

#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>

#include "common/file_io.hpp"
#include "common/scenario.hpp"
#include "common/terrain_io.hpp"

namespace vantage::mission {

/// The scenario's true terrain: generated, or loaded from terrain.file. Throws
/// std::invalid_argument for a malformed file, or one whose extent or cell size is not the
/// one the scenario gives.
core::HeightMap CaoTerrain(const config::Scenario& s);

/// terrain.kind: file — the loaded file with what it held (format, holes filled, conversions),
/// read by the scenario's surface model and checked against it as CaoTerrain.
terrain_io::TerrainFile CaoTerrainFile(const config::Scenario& s);

/// How the sensors decide line of sight: sensor.visibility, or by the terrain's size (auto).
core::VisibilityMethod VisibilityFor(const config::CaoSetup& c, std::int64_t cells);

/// The scenario's constraints over the terrain's grid (its extent is the area).
core::CaoConstraints CaoConstraintsFor(const config::CaoSetup& c, const core::Grid2D& grid);

/// Refuses (std::invalid_argument, naming the scenario key) a start within d of the true terrain.
void CheckStarts(const config::Scenario& s, const core::HeightMap& truth);

/// terrain.npy: the heights for the plots.
void WriteTerrainNpy(const std::string& path, const core::HeightMap& t);

/// What the cao mission takes from the terrain where the scenario leaves a key at 0 (cost.K,
/// optimizer.alpha; optimizer.explore and run.iterations from the team), and a warning for each
/// key set far from what the terrain suggests: K outside [0.25, 100]·ħ_max (the paper's K = 30
/// is 0.44 ħ_max on its 10 m terrains, where it reaches 98 %, and 0.11 ħ_max on IV.4's 20 m,
/// where it ends at 68 % on average against 93 % with 10 ħ_max), α outside [0.1, 10]× the
/// derived one, or a step of 3α that the robots cannot fly within one iteration. Each warning
/// names the key, its value and the value the terrain suggests.
struct CaoDerived {
  double hbar_max = 0.0;         ///< core::HbarMax over the true terrain
  double K = 0.0;                ///< in use: cost.K, or 10·ħ_max
  double K_suggested = 0.0;      ///< 10·ħ_max
  double alpha = 0.0;            ///< in use: optimizer.alpha, or alpha_suggested
  double alpha_suggested = 0.0;  ///< core::DefaultAlpha
  double alpha_basis_m =
      0.0;  ///< what α_suggested is 0.1 of: the shorter side, or 2·sensor.range_m
  bool alpha_from_range = false;
  int regressor = 0;  ///< L
  int explore = 0;    ///< E
  std::vector<std::string> warnings;
};
CaoDerived DeriveCao(const config::Scenario& s, const core::HeightMap& truth);

/// `--print-config`'s account of DeriveCao: comment lines (the output stays a scenario).
std::string DescribeDerived(const config::Scenario& s, const CaoDerived& d);

/// The coordinator's share of the CAO mission as a pure state machine: the map of reported
/// terrain, the measured cost (3.11), the optimiser and the feasibility judged from reported
/// terrain. No files, no clock, no DDS: a deterministic function of the scenario and of the
/// robots' positions and reports, iteration by iteration (CaoCoordinator adds the run record).
class CaoCoordinatorCore {
 public:
  struct Report {
    std::vector<int> cells;
    std::vector<double> heights;
  };
  /// What iteration k measured: a row of cao_metrics.csv (record::CaoMetricsColumns), the status
  /// and candidates being those of the step that brought the robots to X_k.
  struct Row {
    std::int64_t k = 0;
    double J = 0.0, measured = 0.0, coverage_percent = 0.0, visible_area = 0.0, distance_term = 0.0;
    std::string status;
    int candidates = 0;
    std::int64_t violations = 0;
  };
  /// `truth`: its grid, and its extent and relief for the default K (cost.K unset).
  CaoCoordinatorCore(const config::Scenario& s, const core::HeightMap& truth);
  /// The K of (3.11) in use: cost.K, or DefaultK.
  double K() const { return derived_.K; }
  /// K, α and E in use, and the warnings (DeriveCao).
  const CaoDerived& derived() const { return derived_; }
  /// Iteration k: the robots are at X and reported `reports` (one per robot); `violations` is
  /// the running count from the flight. `row` gets row k; returns X_{k+1}, or nullopt after the
  /// last iteration.
  std::optional<core::Configuration> Iterate(const core::Configuration& X,
                                             const std::vector<Report>& reports,
                                             std::int64_t violations, Row* row);
  /// Robot `index` (0-based) no longer moves (its agent is lost): from now on every next
  /// configuration keeps it where it is and is made feasible around it (the keep-robot rule).
  void Freeze(int index) { frozen_.push_back(index); }
  /// Its agent is back: the robot moves with the others again.
  void Unfreeze(int index) { std::erase(frozen_, index); }
  double last_j() const { return last_j_; }
  double initial_coverage() const { return initial_coverage_; }
  double final_coverage() const { return final_coverage_; }
  std::int64_t iteration() const { return iteration_; }
  std::int64_t violations() const { return violations_; }
  std::int64_t stuck_steps() const { return stuck_; }
  std::int64_t kept_steps() const { return kept_; }
  const core::CaoConstraints& constraints() const { return cons_; }
  const core::Grid2D& grid() const { return grid_; }
  /// Per cell: 0 unseen at the last iteration, else the robot (1-based) nearest among those that
  /// see it.
  const std::vector<double>& owner() const { return owner_; }
  const core::Configuration& last_x() const { return last_x_; }
  const config::Scenario& scenario() const { return scenario_; }

 private:
  config::Scenario scenario_;
  core::Grid2D grid_;
  CaoDerived derived_;
  core::CaoConstraints cons_;
  core::KnownTerrain known_;
  std::unique_ptr<core::CostOptimizer> optimizer_;
  core::Feasibility feasible_;
  std::vector<int> frozen_;
  std::mt19937_64 rng_, noise_rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  std::vector<double> owner_, owner_d2_;
  std::vector<std::uint8_t> mask_;
  std::vector<int> visible_;
  core::Configuration last_x_;
  std::int64_t iteration_ = 0, stuck_ = 0, kept_ = 0, violations_ = 0;
  std::string status_ = "start";
  int candidates_ = 0;
  double initial_coverage_ = 0, final_coverage_ = 0, last_j_ = 0;
};

/// The coordinator's share of the CAO mission, shared by vantage-coordinator and the
/// single-process run so both write the same cao_metrics.csv: the pure core above and its run
/// record (cao_metrics.csv row by row, final_visible.npy and summary.json at the end).
class CaoCoordinator {
 public:
  using Report = CaoCoordinatorCore::Report;
  /// `ceiling`: the share of the terrain visible from some feasible position (for the record).
  CaoCoordinator(const config::Scenario& s, const core::HeightMap& truth,
                 const std::string& out_dir, double ceiling);
  double K() const { return core_.K(); }
  /// CaoCoordinatorCore::Iterate, and its row written to cao_metrics.csv.
  std::optional<core::Configuration> Iterate(const core::Configuration& X,
                                             const std::vector<Report>& reports,
                                             std::int64_t violations);
  /// summary.json: the mission's figures plus `extra`.
  void Finish(const nlohmann::json& extra);
  void Freeze(int index) { core_.Freeze(index); }
  void Unfreeze(int index) { core_.Unfreeze(index); }
  double last_j() const { return core_.last_j(); }
  double initial_coverage() const { return core_.initial_coverage(); }
  double final_coverage() const { return core_.final_coverage(); }
  /// The coordinator's own work, ms over every iteration so far (wall time).
  double ms() const { return ms_; }
  std::int64_t iteration() const { return core_.iteration(); }

 private:
  CaoCoordinatorCore core_;
  std::string dir_;
  double ceiling_;
  io::OutputFile file_;  // cao_metrics.csv
  double ms_ = 0;
};

struct CaoRunResult {
  int iterations = 0;
  double initial_coverage_percent = 0.0;
  double final_coverage_percent = 0.0;
  double ceiling_percent = 0.0;
  int constraint_violations = 0;
  double wall_time_s = 0.0;
  /// The progress callback said stop: the record holds the iterations so far, no summary.
  bool stopped = false;
};

/// Called after every iteration; false stops the run there.
using CaoProgressFn = std::function<bool(int iteration, double J, double coverage_percent)>;

CaoRunResult RunCaoInProcess(const config::Scenario& s, const std::string& out_dir,
                             const CaoProgressFn& progress);

}  // namespace vantage::mission
