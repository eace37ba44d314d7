// What the viewer shows, as JSON events for the page (deploy/viewer/page.html), from the
// mission's own samples (live) or from a run directory (replay). No DDS and no sockets here, so
// the tests can feed it by hand.
//
// Events (each the newest value; the page redraws from them):
//   mission  {mission, name, mission_id, drones, field_x, field_y, target_x, target_y, sigma_m,
//             ticks_total, dt_s, grid {nx, ny}, psi_max (ψ's initial maximum: ψ never grows, so
//             the page's colour scale is the same whenever it opens); cao: terrain {x, y, nx, ny,
//             heights, min_height, max_height}}
//   state    {tick, t_s, j, j_ratio, ticks_per_second, live_agents, run_state,
//             drones [{id, x, y, z, live}], coverage_percent (cao), visible [cell indices] (cao)}
//   trails   {every, points: [[[x, y], …] per drone]}: positions every `every` ticks (≤
//            kTrailPoints)
//   history  {points: [[t, j_ratio], …], marks: [{drone, kind, t}, …]}: J/J0 (cao: the coverage
//            share) over time (≤ kHistoryPoints), and each time a drone left the lockstep (kind
//            "lost") or came back ("rejoined"), t on the chart's axis (s; cao: the iteration),
//            the newest kMaxMarks
//   map      {tick, t_s, nx, ny, psi [row-major, 4 significant digits]}
//   angles   angle_coverage.json as the coordinator writes it (φ over every (θh, θv) cell of the
//            angle points at output.angle_times_s, the paper's Fig. 4): live only with --run-dir
//            (the run directory, on this host), as vantage-launch --view passes it
// Replay has one more, `run`: the whole run at once (frames, snapshots, marks from every row's
// live_i) for the time slider.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/dds/convert.hpp"
#include "common/scenario.hpp"

namespace vantage::view {

inline constexpr std::size_t kTrailPoints = 600;     ///< per drone, in the trails event
inline constexpr std::size_t kHistoryPoints = 1200;  ///< in the history event
inline constexpr std::size_t kMaxMarks = 256;        ///< lost/rejoined marks kept (the newest)

/// A drone leaving the lockstep ("lost") or coming back ("rejoined") at `t` on the chart's axis.
struct Mark {
  int drone = 0;
  bool lost = true;
  double t = 0.0;
};
/// The marks as the history event and the replay document carry them.
nlohmann::json MarksJson(const std::vector<Mark>& marks);

/// A list of points at steps 0, every, 2·every, … that keeps at most `cap` of them by doubling
/// `every` when full (every other point goes), plus the newest point: a long mission is shown
/// whole, at a coarser step, and up to now.
class Decimated {
 public:
  explicit Decimated(std::size_t cap) : cap_(cap) {}
  /// Adds the point of `step` (steps increase).
  void Add(std::int64_t step, std::vector<double> point);
  /// The kept points in step order, and the newest one last.
  std::vector<std::vector<double>> points() const;
  std::int64_t every() const { return every_; }

 private:
  std::size_t cap_;
  std::int64_t every_ = 1;
  std::vector<std::int64_t> steps_;
  std::vector<std::vector<double>> points_;
  std::int64_t last_step_ = -1;
  std::vector<double> last_;
};

class ViewModel {
 public:
  /// The mission, once known (live: from the mission topic; replay: the run's scenario.yaml).
  void SetMission(const config::Scenario& s, const std::string& mission_id);
  bool has_mission() const { return mission_.has_value(); }
  const config::Scenario& scenario() const { return *mission_; }

  void OnMetrics(const dds::MetricsData& m);
  /// Drone 1's pose, which lists every drone and whether it is in the lockstep.
  void OnPose(const dds::PoseData& p);
  /// cao: one drone's observation; the cells seen at the newest iteration are shown as visible.
  void OnObservation(const dds::ObservationData& o);
  /// The importance map; false (and `why`) when it does not fit the mission's grid.
  bool OnMap(std::int64_t tick, double t_s, int nx, int ny, const std::vector<double>& psi,
             std::string* why);

  nlohmann::json MissionEvent() const;
  nlohmann::json StateEvent() const;
  nlohmann::json TrailsEvent() const;
  nlohmann::json HistoryEvent() const;
  /// Null until a map arrived. Built here, not on receipt: a map comes every map_period_s of
  /// mission time (40 a second at 800 ticks/s), a browser needs a few.
  nlohmann::json MapEvent() const;
  std::uint64_t map_version() const { return map_version_; }
  const std::vector<Mark>& marks() const { return marks_; }

 private:
  struct Drone {
    int id = 0;
    double x = 0, y = 0, z = 0;
    bool live = true;
    bool seen = false;
  };
  Drone& DroneAt(int id);
  /// Drone d's lockstep membership as a sample says it at `t`; a change (or a drone first seen
  /// out of it) is a mark.
  void SetLive(Drone& d, bool member, double t);

  std::optional<config::Scenario> mission_;
  std::string mission_id_;
  std::optional<core::HeightMap> terrain_;
  dds::MetricsData metrics_;
  bool has_metrics_ = false;
  std::vector<Drone> drones_;
  std::vector<Decimated> trails_;
  Decimated history_{kHistoryPoints};
  std::int64_t last_history_tick_ = -1;
  std::int64_t pose_tick_ = -1;
  // cao
  std::int64_t visible_iteration_ = -1;
  std::vector<std::vector<int>> visible_;  ///< per drone, at visible_iteration_
  std::int64_t map_tick_ = 0;
  double map_t_s_ = 0.0;
  int map_nx_ = 0, map_ny_ = 0;
  std::vector<double> map_psi_;
  std::uint64_t map_version_ = 0;
  double psi_max_ = 0.0;  ///< ψ's initial maximum (0: unknown)
  std::vector<Mark> marks_;
};

/// A number with 4 significant digits (the map's ψ; the page draws a log scale).
double Round4(double v);

/// The replay document of a run directory: the mission event, every frame (decimated to at most
/// `max_frames` rows of metrics.csv / cao_metrics.csv: t, J/J0 (cao: coverage share), and each
/// drone's x, y (z), live), and the ψ snapshots. Throws std::runtime_error naming the file when the
/// directory is not a vantage run.
nlohmann::json LoadRun(const std::string& dir, std::size_t max_frames = 4000);

/// A JSON file; throws std::runtime_error naming it when it cannot be read or parsed.
nlohmann::json ReadJson(const std::string& path);

/// A little-endian float64 .npy file of one or two dimensions (what the run record writes):
/// its shape and values. Throws std::runtime_error naming the file otherwise. Hand-written: the
/// one Debian library with a reader (xtensor 0.24's xnpy.hpp, libxtensor-dev + xtl-dev: 1.9 MB
/// of template headers, cnpy is not packaged) would bring an array library into the viewer for
/// 30 lines; the record writes one layout only (version 1.0, '<f8', C order), which is all this
/// reads, and the tests hold it to what numpy writes (Npy.*, the plot tools' reads).
std::vector<double> LoadNpy(const std::string& path, std::vector<std::size_t>* shape);

}  // namespace vantage::view
