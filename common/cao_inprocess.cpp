#include "common/cao_inprocess.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "common/realtime.hpp"
#include "common/run_record.hpp"
#include "common/terrain_io.hpp"

namespace vantage::mission {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

}  // namespace

void WriteTerrainNpy(const std::string& path, const core::HeightMap& t) {
  record::WriteNpy(path, t.grid(), t.heights());
}

namespace {

std::string RangeText(const core::Interval& r) {
  std::string out = "[";  // appended, not "[" + ...: GCC 12's -Wrestrict misfires on that
  out.append(record::Exact(r.lo)).append(", ").append(record::Exact(r.hi)).append("]");
  return out;
}

// A given extent must be the file's to a millionth of a cell; a given cell size to 1e-9.
void CheckAgainstScenario(const config::Scenario& s, const core::Grid2D& g) {
  const config::CaoSetup& c = s.cao;
  const double tol = 1e-6 * g.cell_x();
  auto range = [&](const char* key, const std::optional<core::Interval>& given,
                   const core::Interval& file) {
    if (!given || (std::abs(given->lo - file.lo) <= tol && std::abs(given->hi - file.hi) <= tol))
      return;
    throw std::invalid_argument(
        s.source + ": " + key + ": " + RangeText(*given) + ": the terrain file " + c.terrain_file +
        " covers " + RangeText(file) +
        " m; leave the key unset (~) to take the file's extent, or make it match");
  };
  range("terrain.x_m", c.file_x, g.x());
  range("terrain.y_m", c.file_y, g.y());
  if (c.file_cell_m && std::abs(*c.file_cell_m - g.cell_x()) > 1e-9 * g.cell_x()) {
    throw std::invalid_argument(s.source + ": terrain.cell_m: " + record::Exact(*c.file_cell_m) +
                                ": the terrain file " + c.terrain_file + " has cells of " +
                                record::Exact(g.cell_x()) +
                                " m; leave the key unset (~) or make it match");
  }
}

}  // namespace

terrain_io::TerrainFile CaoTerrainFile(const config::Scenario& s) {
  const config::CaoSetup& c = s.cao;
  terrain_io::FileOptions o;
  o.nodata = c.fill_nodata ? terrain_io::Nodata::kFill : terrain_io::Nodata::kRefuse;
  o.pgm_metres_per_unit = c.pgm_metres_per_unit;
  o.pgm_cell_m = c.file_cell_m.value_or(c.terrain.cell_m);
  o.pgm_x0 = c.file_x ? c.file_x->lo : 0.0;
  o.pgm_y0 = c.file_y ? c.file_y->lo : 0.0;
  terrain_io::TerrainFile f = terrain_io::LoadTerrainFile(c.terrain_file, o);
  CheckAgainstScenario(s, f.map.grid());
  f.map = f.map.WithModel(c.terrain.surface);
  return f;
}

core::HeightMap CaoTerrain(const config::Scenario& s) {
  if (!s.cao.terrain_file.empty()) return CaoTerrainFile(s).map;
  return core::GenerateTerrain(s.cao.terrain);
}

core::VisibilityMethod VisibilityFor(const config::CaoSetup& c, std::int64_t cells) {
  if (c.visibility) return *c.visibility;
  return cells <= config::kExactVisibilityCells ? core::VisibilityMethod::kExact
                                                : core::VisibilityMethod::kSweep;
}

core::CaoConstraints CaoConstraintsFor(const config::CaoSetup& c, const core::Grid2D& grid) {
  core::CaoConstraints cons = c.constraints;
  cons.x = grid.x();
  cons.y = grid.y();
  return cons;
}

void CheckStarts(const config::Scenario& s, const core::HeightMap& truth) {
  const config::CaoSetup& c = s.cao;
  for (std::size_t i = 0; i < c.starts.size();
       ++i) {  // the start must be clear of the true terrain
    const core::Vec3& p = c.starts[i];
    const double h = truth.SurfaceAt(p.x(), p.y());
    auto refuse = [&](const std::string& why) {
      throw std::invalid_argument(s.source + ": robots.start[" + std::to_string(i) + "]: [" +
                                  std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " +
                                  std::to_string(p.z()) + "]: " + why +
                                  " above the terrain there (height " + std::to_string(h) + ")");
    };
    if (std::isfinite(h) && p.z() > h + c.constraints.agl_max)
      refuse("more than constraints.z_max_above_ground_m");
    if (!std::isfinite(h) || p.z() < h + c.constraints.d) refuse("not at least constraints.d_m");
  }
}

namespace {

// Four significant digits, and whole numbers from 10⁴ on (30000 m, not 3e+04).
std::string Num(double v) {
  char b[48];
  std::snprintf(b, sizeof b, std::abs(v) >= 1e4 && std::abs(v) < 1e15 ? "%.0f" : "%.4g", v);
  return b;
}

}  // namespace

CaoDerived DeriveCao(const config::Scenario& s, const core::HeightMap& truth) {
  const config::CaoSetup& c = s.cao;
  const core::CaoConstraints cons = CaoConstraintsFor(c, truth.grid());
  const int M = static_cast<int>(c.starts.size());
  CaoDerived d;
  d.hbar_max = core::HbarMax(truth, cons, M);
  d.K_suggested = core::kKPerHbarMax * d.hbar_max;
  d.K = c.K > 0 ? c.K : d.K_suggested;
  d.alpha_suggested = core::DefaultAlpha(cons, c.range_m);
  d.alpha_basis_m = core::AlphaBasis(cons, c.range_m);
  d.alpha_from_range = d.alpha_basis_m < std::min(cons.x.length(), cons.y.length());
  d.alpha = c.optimizer.alpha > 0 ? c.optimizer.alpha : d.alpha_suggested;
  d.regressor = core::RegressorSize(c.optimizer, M);
  d.explore = core::ExplorationIterations(c.optimizer, M);
  if (c.K > 0 && d.hbar_max > 0 && (c.K < 0.25 * d.hbar_max || c.K > 100.0 * d.hbar_max)) {
    d.warnings.push_back(
        "cost.K: " + Num(c.K) + " is " + Num(c.K / d.hbar_max) +
        " h_max on this terrain (h_max = " + Num(d.hbar_max) + ", from its extent and relief)" +
        (c.K < d.hbar_max
             ? "; below 0.25 h_max the distance term outweighs the visible area and the "
               "team may see less from closer"
             : "; above 100 h_max the distance term no longer counts") +
        ": leave cost.K at 0 for 10 h_max = " + Num(d.K_suggested));
  }
  if (c.optimizer.alpha > 0 && (c.optimizer.alpha < 0.1 * d.alpha_suggested ||
                                c.optimizer.alpha > 10.0 * d.alpha_suggested)) {
    d.warnings.push_back(
        "optimizer.alpha: " + Num(c.optimizer.alpha) + " m is " +
        Num(c.optimizer.alpha / d.alpha_basis_m) + " of " +
        (d.alpha_from_range ? "the sensor's footprint (2 sensor.range_m = "
                            : "the area's shorter side (") +
        Num(d.alpha_basis_m) + " m)" +
        (c.optimizer.alpha < d.alpha_suggested ? "; steps that small spread the team slowly"
                                               : "; steps that large leave the area or the band") +
        ": leave optimizer.alpha at 0 for " + Num(d.alpha_suggested) + " m (0.1 of it)");
  }
  const double reach = c.flight.speed_limit_mps * c.flight.dt_s * c.max_ticks_per_iteration;
  if (3.0 * d.alpha > reach) {
    d.warnings.push_back(
        "flight.speed_limit_mps: " + Num(c.flight.speed_limit_mps) + " m/s flies at most " +
        Num(reach) + " m per axis in an iteration (flight.max_ticks_per_iteration " +
        std::to_string(c.max_ticks_per_iteration) + " x flight.dt_s " + Num(c.flight.dt_s) +
        " s), less than a step of 3 alpha = " + Num(3.0 * d.alpha) +
        " m: robots stop short of their waypoints; raise the speed limit to " +
        Num(3.0 * d.alpha / (c.flight.dt_s * c.max_ticks_per_iteration)) +
        " m/s or flight.max_ticks_per_iteration");
  }
  return d;
}

std::string DescribeDerived(const config::Scenario& s, const CaoDerived& d) {
  const config::CaoSetup& c = s.cao;
  const int M = static_cast<int>(c.starts.size());
  std::string out = "# derived from the terrain and the team (docs/terrain.md):\n";
  out += "#   cost.K = " + Num(d.K) +
         (c.K > 0 ? " (set; 10 h_max would be " + Num(d.K_suggested) + ")"
                  : " (0: 10 h_max, h_max = " + Num(d.hbar_max) +
                        " from the terrain's extent and relief)") +
         "\n";
  out += "#   optimizer.alpha = " + Num(d.alpha) + " m" +
         (c.optimizer.alpha > 0
              ? " (set; the terrain suggests " + Num(d.alpha_suggested) + " m)"
              : std::string(" (0: 0.1 x ") +
                    (d.alpha_from_range ? "2 sensor.range_m = " : "the area's shorter side, ") +
                    Num(d.alpha_basis_m) + " m)") +
         "\n";
  out += "#   optimizer.L = " + std::to_string(d.regressor) +
         (c.optimizer.L > 0 ? " (set)" : " (0: 6M + 1, M = " + std::to_string(M) + ")") + "\n";
  out += "#   optimizer.explore = " + std::to_string(d.explore) +
         (c.optimizer.explore > 0 ? " (set, at most L)" : " (0: L)") + "\n";
  out += "#   run.iterations = " + std::to_string(c.iterations) + "\n";
  for (const std::string& w : d.warnings) out += "# warning: " + w + "\n";
  return out;
}

CaoCoordinatorCore::CaoCoordinatorCore(const config::Scenario& s, const core::HeightMap& truth)
    : scenario_(s),
      grid_(truth.grid()),
      known_(truth.grid(), s.cao.terrain.surface),
      rng_(s.cao.optimizer.seed * 7919 + 17),
      noise_rng_(s.cao.optimizer.seed * 104729 + 3),
      owner_(static_cast<std::size_t>(truth.grid().size()), 0.0),
      owner_d2_(owner_.size(), 0.0),
      mask_(owner_.size(), 0) {
  const config::CaoSetup& c = s.cao;
  const core::Grid2D& grid = truth.grid();
  cons_ = CaoConstraintsFor(c, grid);
  // cost.K, or derived from the terrain (the planner's prior: extent and relief, as the paper's
  // ħ_max; the map itself is still built from reports only).
  derived_ = DeriveCao(s, truth);
  core::OptimizerParams op = c.optimizer;
  op.area_x = grid.x();
  op.area_y = grid.y();
  op.alpha = derived_.alpha;
  op.z_lo = std::min(0.0, *std::min_element(truth.heights().begin(), truth.heights().end()));
  optimizer_ = core::MakeOptimizer(op, static_cast<int>(c.starts.size()));
  feasible_.d_r = cons_.d_r;
  // Real time: the agents' collision barrier keeps d_r plus the delay margin for their data's
  // age (realtime.hpp), at most 2√3·v·T_o; candidates keep that much more apart, so that no
  // barrier stops a robot short of a waypoint CAO chose (agent/realtime_cao_agent.hpp).
  if (s.time_mode == config::TimeMode::kRealTime) {
    const double T_o = s.real_time.command_timeout_s;
    feasible_.d_r += realtime::CollisionMargin3D(c.flight.speed_limit_mps, T_o, c.flight.dt_s, T_o);
  }
  feasible_.move = [this](int, const core::Vec3& a, const core::Vec3& b) {
    return core::MoveFeasible(known_, cons_, a, b);
  };
}

std::optional<core::Configuration> CaoCoordinatorCore::Iterate(const core::Configuration& X,
                                                               const std::vector<Report>& reports,
                                                               std::int64_t violations, Row* row) {
  std::fill(mask_.begin(), mask_.end(), 0);
  std::fill(owner_.begin(), owner_.end(), 0.0);
  for (std::size_t r = 0; r < reports.size(); ++r) {
    known_.Report(reports[r].cells, reports[r].heights);
    for (std::size_t j = 0; j < reports[r].cells.size(); ++j) {
      const int cell = reports[r].cells[j];
      mask_[cell] = 1;
      const core::Vec3 q(grid_.CentreX(cell % grid_.nx()), grid_.CentreY(cell / grid_.nx()),
                         reports[r].heights[j]);
      const double d2 = (q - X[r]).squaredNorm();
      if (owner_[cell] == 0.0 || d2 < owner_d2_[cell]) {
        owner_[cell] = static_cast<double>(r + 1);
        owner_d2_[cell] = d2;
      }
    }
  }
  visible_.clear();
  for (int cell = 0; cell < grid_.size(); ++cell)
    if (mask_[cell]) visible_.push_back(cell);
  const config::CaoSetup& c = scenario_.cao;
  const core::MeasuredCost cost = core::ComputeMeasuredCost(known_, visible_, X, derived_.K);
  const double measured = cost.J + (c.noise_std > 0 ? c.noise_std * noise_(noise_rng_) : 0.0);
  const double coverage = 100.0 * static_cast<double>(visible_.size()) / grid_.size();
  if (iteration_ == 0) initial_coverage_ = coverage;
  final_coverage_ = coverage;
  last_j_ = cost.J;
  violations_ = violations;
  *row = Row{iteration_,         cost.J,  measured,    coverage,  cost.visible_area,
             cost.distance_term, status_, candidates_, violations};
  last_x_ = X;
  if (iteration_ == c.iterations) return std::nullopt;
  ++iteration_;
  optimizer_->Observe(X, measured);
  const core::StepResult step = optimizer_->Next(X, feasible_, rng_);
  status_ = core::ToString(step.status);
  candidates_ = step.feasible_candidates;
  stuck_ += step.status == core::StepStatus::kNoFeasibleCandidate;
  kept_ += step.status == core::StepStatus::kKept;
  if (frozen_.empty()) return step.next;
  // The optimiser plans for every robot; a frozen one stays, and the others' moves must be
  // feasible against where it really is.
  core::Configuration next = step.next;
  for (int r : frozen_) next[static_cast<std::size_t>(r)] = X[static_cast<std::size_t>(r)];
  return core::ApplyRule(X, std::move(next), feasible_, core::FeasibilityRule::kKeepRobot)
      .value_or(X);
}

CaoCoordinator::CaoCoordinator(const config::Scenario& s, const core::HeightMap& truth,
                               const std::string& out_dir, double ceiling)
    : core_(s, truth), dir_(out_dir), ceiling_(ceiling) {
  std::filesystem::create_directories(dir_);
  file_ = io::OutputFile(dir_ + "/cao_metrics.csv", false);
  const auto columns = record::CaoMetricsColumns(static_cast<int>(s.cao.starts.size()));
  file_.Write(record::HeaderOf(columns));
  record::WriteColumns(dir_, "cao_metrics.csv", columns);
}

std::optional<core::Configuration> CaoCoordinator::Iterate(const core::Configuration& X,
                                                           const std::vector<Report>& reports,
                                                           std::int64_t violations) {
  const auto t0 = Clock::now();
  CaoCoordinatorCore::Row r;
  auto next = core_.Iterate(X, reports, violations, &r);
  std::ostringstream csv;
  csv << r.k << ',' << record::Exact(r.J) << ',' << record::Exact(r.measured) << ','
      << record::Exact(r.coverage_percent) << ','
      << record::Exact(ceiling_ > 0 ? r.coverage_percent / ceiling_ : 0.0) << ','
      << record::Exact(r.visible_area) << ',' << record::Exact(r.distance_term) << ',' << r.status
      << ',' << r.candidates << ',' << r.violations;
  for (const core::Vec3& x : X)
    csv << ',' << record::Exact(x.x()) << ',' << record::Exact(x.y()) << ','
        << record::Exact(x.z());
  csv << '\n';
  file_.Write(csv.str());
  if (r.k % 50 == 0) file_.Flush();
  if (next) ms_ += Ms(Clock::now() - t0);  // the optimiser's iterations (the last only measures)
  return next;
}

void CaoCoordinator::Finish(const nlohmann::json& extra) {
  file_.Close();  // every row on disk, or an error naming the file
  const config::Scenario& s = core_.scenario();
  const core::Grid2D& grid = core_.grid();
  const core::CaoConstraints& cons = core_.constraints();
  record::WriteNpy(dir_ + "/final_visible.npy", grid,
                   core_.owner());  // 0 unseen, else the robot whose share it is
  nlohmann::json pos = nlohmann::json::array();
  for (const core::Vec3& x : core_.last_x()) pos.push_back({x.x(), x.y(), x.z()});
  const core::OptimizerParams& op = s.cao.optimizer;
  const std::int64_t k = core_.iteration();
  nlohmann::json summary = extra;
  summary.update(
      {{"mission", "cao"},
       {"scenario", s.name},
       {"optimizer", core::ToString(op.kind)},
       {"feasibility",
        op.rule == core::FeasibilityRule::kKeepRobot ? "keep_robot" : "discard_candidate"},
       {"alpha", core_.derived().alpha},
       {"alpha_derived", !(op.alpha > 0)},
       {"explore_iterations", core_.derived().explore},
       {"warnings", core_.derived().warnings},
       {"robots", s.cao.starts.size()},
       {"iterations", k},
       {"initial_coverage_percent", core_.initial_coverage()},
       {"final_coverage_percent", core_.final_coverage()},
       {"ceiling_percent", 100.0 * ceiling_},
       {"surface", s.cao.terrain.surface == core::SurfaceModel::kColumns ? "columns" : "triangles"},
       {"visibility",
        VisibilityFor(s.cao, grid.size()) == core::VisibilityMethod::kExact ? "exact" : "sweep"},
       {"K", core_.K()},
       {"K_derived", !(s.cao.K > 0)},
       {"final_coverage_of_ceiling_percent",
        ceiling_ > 0 ? core_.final_coverage() / ceiling_ : 0.0},
       {"final_J", core_.last_j()},
       {"constraint_violations", core_.violations()},
       {"no_feasible_candidate_steps", core_.stuck_steps()},
       {"kept_steps", core_.kept_steps()},
       {"coordinator_ms_per_iteration", ms_ / std::max<std::int64_t>(1, k)},
       {"terrain",
        {{"x", {grid.x().lo, grid.x().hi}},
         {"y", {grid.y().lo, grid.y().hi}},
         {"nx", grid.nx()},
         {"ny", grid.ny()}}},
       {"z_max_m", cons.z_max},
       {"z_max_above_ground_m", std::isfinite(cons.agl_max) ? cons.agl_max : 0.0},
       {"final_positions", pos},
       {"completed", true}});
  io::WriteFileAtomic(dir_ + "/summary.json", summary.dump(2) + "\n");
}

CaoRunResult RunCaoInProcess(const config::Scenario& s, const std::string& out_dir,
                             const CaoProgressFn& progress) {
  const auto wall0 = Clock::now();
  const config::CaoSetup& c = s.cao;
  const core::HeightMap truth = CaoTerrain(s);
  CheckStarts(s, truth);
  const core::Grid2D& g = truth.grid();
  const core::CaoConstraints cons = CaoConstraintsFor(c, g);
  const int M = static_cast<int>(c.starts.size());
  const core::VisibilityMethod visibility = VisibilityFor(c, truth.grid().size());
  const double ceiling =
      core::VisibilityCeiling(truth, cons.z_max, cons.d, c.range_m, c.ceiling_stride, cons.agl_max);
  CaoCoordinator coordinator(s, truth, out_dir, ceiling);
  WriteTerrainNpy(out_dir + "/terrain.npy", truth);

  core::Configuration X = c.starts;
  std::vector<CaoCoordinator::Report> reports(M);
  std::int64_t violations = 0, flight_ticks = 0;
  double vis_ms = 0.0, fly_ms = 0.0;
  for (int k = 0;; ++k) {
    // The simulator's share: each robot's sensor reports what it sees from where it is.
    const auto t0 = Clock::now();
    for (int r = 0; r < M; ++r) {
      core::VisibleCells(truth, X[r], c.range_m, &reports[r].cells, visibility);
      reports[r].heights.resize(reports[r].cells.size());
      for (std::size_t j = 0; j < reports[r].cells.size(); ++j)
        reports[r].heights[j] = truth.AtIndex(reports[r].cells[j]);
    }
    vis_ms += Ms(Clock::now() - t0);
    const auto next = coordinator.Iterate(X, reports, violations);
    if (progress && !progress(k, coordinator.last_j(), coordinator.final_coverage())) {
      CaoRunResult stopped;  // the record so far, as a killed run leaves it: no summary
      stopped.iterations = k;
      stopped.initial_coverage_percent = coordinator.initial_coverage();
      stopped.final_coverage_percent = coordinator.final_coverage();
      stopped.constraint_violations = static_cast<int>(violations);
      stopped.stopped = true;
      return stopped;
    }
    if (!next) break;
    // The agents' share: fly there, tick by tick; every tick is checked against the truth.
    const auto t2 = Clock::now();
    for (int tick = 0; tick < c.max_ticks_per_iteration; ++tick) {
      bool all = true;
      for (int i = 0; i < M; ++i) all = all && core::Arrived(X[i], (*next)[i]);
      if (all) break;
      core::Configuration after(M);
      std::vector<core::Vec3> others;
      for (int i = 0; i < M; ++i) {
        others.clear();
        for (int j = 0; j < M; ++j)
          if (j != i) others.push_back(X[j]);
        const core::Vec3 u = core::FlightCommand(X[i], (*next)[i], others, c.flight);
        after[i] = core::StepKinematics3(X[i], u, c.flight.speed_limit_mps, c.flight.dt_s);
      }
      violations += core::CountViolations(truth, cons, X, after);
      X = after;
      ++flight_ticks;
    }
    fly_ms += Ms(Clock::now() - t2);
  }
  CaoRunResult result;
  result.iterations = c.iterations;
  result.initial_coverage_percent = coordinator.initial_coverage();
  result.final_coverage_percent = coordinator.final_coverage();
  result.ceiling_percent = 100.0 * ceiling;
  result.constraint_violations = static_cast<int>(violations);
  result.wall_time_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  coordinator.Finish({{"mode", "in_process"},
                      {"iteration_ms", (vis_ms + coordinator.ms()) / std::max(1, c.iterations)},
                      {"visibility_ms", vis_ms / (c.iterations + 1)},
                      {"optimizer_ms", coordinator.ms() / std::max(1, c.iterations)},
                      {"flight_ticks", flight_ticks},
                      {"flight_time_s", flight_ticks * c.flight.dt_s},
                      {"wall_time_s", result.wall_time_s}});
  return result;
}

}  // namespace vantage::mission
