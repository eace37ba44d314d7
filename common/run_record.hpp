// The run directory of a mission: metrics.csv (one row per tick), ψ snapshots (.npy) and
// summary.json. Written by the coordinator process and by the single-process reference run
// through this one class, so the two produce byte-identical metrics.csv for the same ticks.
//
// Row k describes the step [t_k, t_k + dt]: J_k before p_k is folded in, each drone's p_k and
// its command u_k (speed ‖u_k‖, I_i, slack w_i, J_near within 2σ, active constraints).
// Numbers are written with the fewest digits that read back exactly (Exact, below). Rows are
// flushed every tick block so that a crash loses at most the rows of the last second.
#pragma once

#include <cstdint>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "common/core/angle_probe.hpp"
#include "common/core/geometry.hpp"
#include "common/file_io.hpp"

namespace vantage::record {

struct DroneRow {
  core::Vec2 p = core::Vec2::Zero();
  core::Vec2 u = core::Vec2::Zero();
  double importance = 0.0;  ///< I_i
  double slack = 0.0;       ///< w_i
  double j_near = 0.0;
  std::uint32_t active = 0;  ///< core::ActiveBits
  bool relaxed = false;
  bool live = true;
};

struct TickRow {
  std::int64_t tick = 0;
  double t_s = 0.0;
  double j = 0.0;
  double share_5d =
      0.0;  ///< exact mode: share of 5-D cells with φ < 0.1 (column share_5d_below_0_1)
  /// The simulator's safety filter: how many drone-steps up to p_k it found unsafe (refused,
  /// or flown with safety.filter off); column unsafe_steps.
  std::int64_t unsafe_steps = 0;
  std::vector<DroneRow> drones;
};

/// Thresholds of J/J0 whose first crossing times the summary reports.
inline const std::vector<double> kJRatioThresholds = {0.5, 0.1, 0.05, 0.01, 1e-3, 1e-4, 1e-5, 1e-6};

class RunRecorder {
 public:
  /// Creates `dir` if needed and starts metrics.csv there. Throws std::runtime_error when the
  /// directory or file cannot be written.
  RunRecorder(const std::string& dir, int drones, double j0, bool share_column = false);
  /// Resumes the record of `dir` from a state SaveState returned: metrics.csv is cut back to
  /// the rows it had then and appended to. Throws std::runtime_error when the file is shorter
  /// than the state says or cannot be written, std::invalid_argument for a malformed state.
  RunRecorder(const std::string& dir, int drones, double j0, bool share_column,
              const nlohmann::json& state);

  /// Everything needed to resume this record (flushes metrics.csv first).
  nlohmann::json SaveState();

  /// Appends row k (rows must come in tick order).
  void Append(const TickRow& row);
  /// The final state after the last step: J_K, p_K and the unsafe steps up to p_K (enter the
  /// summary, not the CSV).
  void Finish(std::int64_t tick, double t_s, double j, std::span<const core::Vec2> positions,
              std::int64_t unsafe_steps);
  /// Whether the simulator's filter refuses unsafe steps (safety.filter: refuse) or only counts
  /// them (off): the summary's refused_steps is unsafe_steps, or 0.
  void SetSafetyFilter(bool refuses) { filter_refuses_ = refuses; }
  /// Writes ψ at `tick` to psi_<tick>.npy (float64, ny × nx, row y) and indexes it in
  /// snapshots.json with the drone positions.
  void Snapshot(std::int64_t tick, double t_s, const core::Grid2D& grid,
                std::span<const double> psi, std::span<const core::Vec2> positions);
  /// Records φ over every angle of the probe's points at t (the paper's Fig. 4) in
  /// angle_coverage.json, and the share of each point's angle cells below 0.1.
  void AngleRecord(double t_s, const core::AngleProbe& probe);
  /// The final share of 5-D cells with φ < 0.1 (exact mode), for the summary.
  void FinalShare(double share) { final_share_ = share; }
  /// summary.json: the recorder's own figures plus `extra` (ticks per second, wall time, ...).
  void WriteSummary(const nlohmann::json& extra);

  double j0() const { return j0_; }
  double min_separation() const { return min_sep_; }
  const std::string& dir() const { return dir_; }

 private:
  void TrackSeparation(std::span<const core::Vec2> positions);
  void TrackRatio(double t_s, double j);

  std::string dir_;
  int drones_;
  double j0_;
  std::ostringstream csv_;  // the row being built
  io::OutputFile file_;     // metrics.csv
  void EndRow();
  std::int64_t rows_ = 0;
  double min_sep_ = std::numeric_limits<double>::infinity();
  std::map<double, double> first_below_;  // threshold → time
  std::optional<double> final_j_;
  std::int64_t final_tick_ = -1;
  double final_t_ = 0.0;
  std::int64_t relaxed_steps_ = 0;
  std::int64_t unsafe_steps_ = 0;  // the last row's (Finish: p_K's)
  bool filter_refuses_ = true;
  // Per drone: path length, velocity reversals (u_k·u_{k−1} < 0), the previous row's p and u.
  std::vector<double> path_m_;
  std::vector<std::int64_t> reversals_;
  std::vector<core::Vec2> last_p_, last_u_;
  nlohmann::json snapshots_ = nlohmann::json::array();
  nlohmann::json angles_ = nlohmann::json::object();
  bool share_column_ = false;
  std::optional<double> final_share_;
};

/// Formats a double with the fewest digits that read back as the same double (std::to_chars:
/// "0.05", not "0.050000000000000003"; "0.15000000000000002" where that is another double than
/// 0.15), so a CSV is exact and as short as it can be.
std::string Exact(double v);

/// One column of a CSV the run writes: its name, its unit ("1": a count or a pure number, "-":
/// text; ψ·A: importance times a virtual-field cell's volume A, as J of Section V-A) and what it
/// holds. The CSV's header is made from the same list, and the run directory's columns.json
/// gives the list (so the two cannot disagree).
struct ColumnDoc {
  std::string name, unit, meaning;
};
/// metrics.csv of the angle-aware mission.
std::vector<ColumnDoc> MetricsColumns(int drones, bool share_5d);
/// cao_metrics.csv of the cao mission.
std::vector<ColumnDoc> CaoMetricsColumns(int robots);
/// The header line (names, comma-separated, newline) of `cols`.
std::string HeaderOf(const std::vector<ColumnDoc>& cols);
/// Writes DIR/columns.json, {"FILE": [{"name", "unit", "meaning"}, …]}, atomically.
void WriteColumns(const std::string& dir, const std::string& file,
                  const std::vector<ColumnDoc>& cols);

/// Writes `values` (row-major, grid.ny() × grid.nx(), row y) as a NumPy .npy float64 array.
/// Throws std::runtime_error when the file cannot be written.
void WriteNpy(const std::string& path, const core::Grid2D& grid, std::span<const double> values);

}  // namespace vantage::record
