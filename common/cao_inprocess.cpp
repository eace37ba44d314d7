#include "common/cao_inprocess.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <nlohmann/json.hpp>

#include "common/run_record.hpp"
#include "common/terrain_io.hpp"

namespace vantage::mission {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

void WriteNpy(const std::string& path, const core::Grid2D& g, const std::vector<double>& v) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  std::string h = "{'descr': '<f8', 'fortran_order': False, 'shape': (" + std::to_string(g.ny()) + ", " +
                  std::to_string(g.nx()) + "), }";
  h.append((64 - (10 + h.size() + 1) % 64) % 64, ' ');
  h.push_back('\n');
  out.write("\x93NUMPY\x01\x00", 8);
  out.put(static_cast<char>(h.size() & 0xff));
  out.put(static_cast<char>(h.size() >> 8));
  out.write(h.data(), static_cast<std::streamsize>(h.size()));
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(double)));
}

}  // namespace

core::HeightMap CaoTerrain(const config::Scenario& s) {
  const config::CaoSetup& c = s.cao;
  if (!c.terrain_file.empty()) {
    return terrain_io::LoadTerrainFile(c.terrain_file, c.pgm_metres_per_unit, c.terrain.cell_m, c.terrain.x.lo,
                                       c.terrain.y.lo);
  }
  return core::GenerateTerrain(c.terrain);
}

CaoRunResult RunCaoInProcess(const config::Scenario& s, const std::string& out_dir, const CaoProgressFn& progress) {
  const auto wall0 = Clock::now();
  const config::CaoSetup& c = s.cao;
  const core::HeightMap truth = CaoTerrain(s);
  const core::Grid2D& g = truth.grid();
  core::CaoConstraints cons = c.constraints;
  cons.x = g.x();
  cons.y = g.y();
  core::OptimizerParams op = c.optimizer;
  op.area_x = g.x();
  op.area_y = g.y();
  const int M = static_cast<int>(c.starts.size());
  for (int i = 0; i < M; ++i) {  // the start must be clear of the true terrain
    const core::Vec3& p = c.starts[i];
    const double h = truth.HeightAt(p.x(), p.y());
    if (!std::isfinite(h) || p.z() < h + cons.d) {
      throw std::invalid_argument(s.source + ": robots.start[" + std::to_string(i) + "]: [" + std::to_string(p.x()) +
                                  ", " + std::to_string(p.y()) + ", " + std::to_string(p.z()) +
                                  "]: not at least constraints.d_m above the terrain there (height " +
                                  std::to_string(h) + ")");
    }
  }
  std::filesystem::create_directories(out_dir);
  const double ceiling = core::VisibilityCeiling(truth, cons.z_max, cons.d, c.range_m, c.ceiling_stride);

  core::KnownTerrain known(g);
  auto opt = core::MakeOptimizer(op, M);
  std::mt19937_64 rng(op.seed * 7919 + 17);
  std::mt19937_64 noise_rng(op.seed * 104729 + 3);
  std::normal_distribution<double> noise(0.0, 1.0);
  core::Feasibility feasible;
  feasible.d_r = cons.d_r;
  feasible.move = [&](int, const core::Vec3& a, const core::Vec3& b) { return core::MoveFeasible(known, cons, a, b); };

  std::ofstream csv(out_dir + "/cao_metrics.csv", std::ios::trunc);
  csv << "iteration,J,J_measured,coverage_percent,coverage_of_ceiling_percent,visible_area,distance_term,status,"
         "feasible_candidates,violations";
  for (int i = 1; i <= M; ++i) csv << ",x_" << i << ",y_" << i << ",z_" << i;
  csv << '\n';

  core::Configuration X = c.starts;
  std::vector<int> cells, visible;
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(g.size()));
  // Per cell: the nearest robot among those that see it (1-based; 0 unseen) — its share.
  std::vector<double> owner(static_cast<std::size_t>(g.size()), 0.0), owner_d2(owner.size());
  CaoRunResult result;
  int violations = 0, stuck = 0;
  double vis_ms = 0.0, opt_ms = 0.0;
  std::string status = "start";
  int candidates = 0;
  for (int k = 0;; ++k) {
    // Sensing: each robot reports the cells it sees and their heights.
    const auto t0 = Clock::now();
    std::fill(mask.begin(), mask.end(), 0);
    std::fill(owner.begin(), owner.end(), 0.0);
    for (int r = 0; r < M; ++r) {
      const core::Vec3& x = X[r];
      core::VisibleCells(truth, x, c.range_m, &cells);
      for (int cell : cells) {
        const core::Vec3 q(g.CentreX(cell % g.nx()), g.CentreY(cell / g.nx()), truth.AtIndex(cell));
        const double d2 = (q - x).squaredNorm();
        if (owner[cell] == 0.0 || d2 < owner_d2[cell]) {
          owner[cell] = r + 1;
          owner_d2[cell] = d2;
        }
      }
      std::vector<double> heights(cells.size());
      for (std::size_t j = 0; j < cells.size(); ++j) heights[j] = truth.AtIndex(cells[j]);
      known.Report(cells, heights);
      for (int cell : cells) mask[cell] = 1;
    }
    visible.clear();
    for (int cell = 0; cell < g.size(); ++cell)
      if (mask[cell]) visible.push_back(cell);
    vis_ms += Ms(Clock::now() - t0);
    const core::MeasuredCost cost = core::ComputeMeasuredCost(known, visible, X, c.K);
    const double measured = cost.J + (c.noise_std > 0 ? c.noise_std * noise(noise_rng) : 0.0);
    const double coverage = 100.0 * static_cast<double>(visible.size()) / g.size();
    if (k == 0) result.initial_coverage_percent = coverage;
    result.final_coverage_percent = coverage;
    csv << k << ',' << record::Exact(cost.J) << ',' << record::Exact(measured) << ',' << record::Exact(coverage) << ','
        << record::Exact(ceiling > 0 ? coverage / ceiling : 0.0) << ',' << record::Exact(cost.visible_area) << ','
        << record::Exact(cost.distance_term) << ',' << status << ',' << candidates << ',' << violations;
    for (const core::Vec3& x : X) csv << ',' << record::Exact(x.x()) << ',' << record::Exact(x.y()) << ',' << record::Exact(x.z());
    csv << '\n';
    if (progress) progress(k, cost.J, coverage);
    if (k == c.iterations) break;
    const auto t1 = Clock::now();
    opt->Observe(X, measured);
    const core::StepResult step = opt->Next(X, feasible, rng);
    opt_ms += Ms(Clock::now() - t1);
    violations += core::CountViolations(truth, cons, X, step.next);
    status = core::ToString(step.status);
    candidates = step.feasible_candidates;
    stuck += step.status == core::StepStatus::kNoFeasibleCandidate;
    X = step.next;
  }
  csv.close();
  result.iterations = c.iterations;
  result.ceiling_percent = 100.0 * ceiling;
  result.constraint_violations = violations;
  result.wall_time_s = std::chrono::duration<double>(Clock::now() - wall0).count();

  WriteNpy(out_dir + "/terrain.npy", g, truth.heights());
  WriteNpy(out_dir + "/final_visible.npy", g, owner);  // 0 unseen, else the robot whose share it is
  nlohmann::json pos = nlohmann::json::array();
  for (const core::Vec3& x : X) pos.push_back({x.x(), x.y(), x.z()});
  nlohmann::json summary = {
      {"mode", "in_process"},
      {"mission", "cao"},
      {"scenario", s.name},
      {"optimizer", core::ToString(op.kind)},
      {"feasibility", op.rule == core::FeasibilityRule::kKeepRobot ? "keep_robot" : "discard_candidate"},
      {"alpha", op.alpha},
      {"robots", M},
      {"iterations", c.iterations},
      {"initial_coverage_percent", result.initial_coverage_percent},
      {"final_coverage_percent", result.final_coverage_percent},
      {"ceiling_percent", result.ceiling_percent},
      {"final_coverage_of_ceiling_percent",
       ceiling > 0 ? result.final_coverage_percent / ceiling : 0.0},
      {"constraint_violations", violations},
      {"no_feasible_candidate_steps", stuck},
      {"iteration_ms", (vis_ms + opt_ms) / std::max(1, c.iterations)},
      {"visibility_ms", vis_ms / (c.iterations + 1)},
      {"optimizer_ms", opt_ms / std::max(1, c.iterations)},
      {"terrain", {{"x", {g.x().lo, g.x().hi}}, {"y", {g.y().lo, g.y().hi}}, {"nx", g.nx()}, {"ny", g.ny()}}},
      {"z_max_m", cons.z_max},
      {"final_positions", pos},
      {"completed", true},
      {"wall_time_s", result.wall_time_s}};
  std::ofstream out(out_dir + "/summary.json", std::ios::trunc);
  out << summary.dump(2) << '\n';
  return result;
}

}  // namespace vantage::mission
