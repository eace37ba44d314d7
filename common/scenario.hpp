// The scenario model: what a mission file says, validated before anything starts.
//
// A scenario is YAML (deploy/scenarios/*.yaml). Every key is optional and defaults to the
// paper's Section VI value; an unknown key, a wrong type or a value out of range is refused
// with ScenarioError, whose message names the file, the key, the value and the reason:
//   deploy/scenarios/x.yaml: coverage.sigma_m: -0.1: must be > 0
// Numbers may be written as plain numbers or as multiples of pi ("pi/3", "-pi", "2*pi/3").
// Overrides ("coverage.sigma_m=0.2") are applied to the YAML tree before validation, so
// they are checked exactly like the file.
//
// One schema: each key's type, default and range are the reading code (scenario.cpp), its unit
// and one-line meaning its KeyDoc line (scenario_schema.cpp). Reading a key without a KeyDoc
// throws std::logic_error, and a unit test requires every KeyDoc to be read by one mission's
// defaults, so the validation, `vantage-launch --print-config` and docs/scenarios.md (generated
// by `vantage-launch --scenario-reference`, compared by a test) cannot drift apart.
// Scenario::yaml is the effective scenario: every key the mission reads, in schema order, with
// its given value or its default, terrain.file absolute; loading it gives the same scenario and
// the same text again.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "common/core/angle_aware.hpp"
#include "common/core/cao_flight.hpp"
#include "common/core/cao_world.hpp"
#include "common/core/capture.hpp"
#include "common/core/scene.hpp"
#include "common/core/visibility.hpp"

namespace vantage::config {

/// Limits on what a scenario may ask for, so that a typo cannot exhaust the machine after the
/// processes started: every size a mission allocates is bounded here and checked on load.
inline constexpr double kMaxSeconds = 86400.0;        ///< any time-out or period
inline constexpr std::size_t kMaxListLength = 10000;  ///< any list in a scenario
inline constexpr std::size_t kMaxScenarioBytes =
    4u << 20;  ///< a scenario file (terrain goes in terrain.file)
inline constexpr std::int64_t kMaxVirtualFieldCells =
    200'000'000;  ///< m of the 5-D field (exact φ: 4 B each)
inline constexpr std::int64_t kMaxDroneFieldCells = 16'000'000;  ///< the compressed ψ grid
inline constexpr std::int64_t kMaxTerrainCells = 16'000'000;     ///< a cao terrain grid
inline constexpr std::int64_t kExactVisibilityCells = 20'000;    ///< sensor.visibility: auto
inline constexpr std::size_t kMaxAnglePoints = 100;              ///< output.angle_points_xy
inline constexpr std::size_t kMaxNameLength = 100;               ///< name (a run directory name)

/// Bad scenario input. what() is "SOURCE: KEY: VALUE: reason".
class ScenarioError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

enum class TimeMode { kLockstep, kRealTime };

/// `mission`: the angle-aware coverage of Shimizu et al. 2022, or CAO over unknown terrain
/// (Renzaglia et al. 2012).
enum class Mission { kAngleAware, kCao };
/// "angle_aware" or "cao", as a scenario spells it.
const char* ToString(Mission m);

/// One key of the schema: its unit ("" for counts, names and choices) and meaning. `default_note`
/// says how a derived default is derived ("len(drones.start)"); empty when it is a plain value.
struct KeyDoc {
  std::string_view key;
  std::string_view unit;
  std::string_view meaning;
  std::string_view default_note;
};

/// Every key, in the order the effective scenario lists them.
std::span<const KeyDoc> ScenarioSchema();
/// The key's line of the schema, or nullptr.
const KeyDoc* FindKeyDoc(std::string_view key);

/// A key as one load read it: its value and its default, as YAML flow text.
struct KeyValue {
  std::string key;
  std::string value;          ///< what the mission uses (given, else the default)
  std::string default_value;  ///< the default in this scenario
  bool given = false;         ///< the file or an override set it
};

/// A fault that vantage-launch injects (scenario `faults:` or its command line):
///   faults:
///     - {at_s: 30, kill: agent 2}      # SIGKILL agent 2 at 30 s of mission time
///     - {at_s: 45, restart: agent 2}   # start vantage-agent --id 2 again: it rejoins
///     - {at_s: 60, kill: coordinator}  # SIGKILL it; the launcher restarts it from its checkpoint
/// Only agents can be restarted on request: a killed coordinator or simulator is always
/// restarted by the launcher at once (it resumes from its checkpoint and write-ahead log).
struct FaultSpec {
  enum class Action { kKill, kRestart };
  Action action = Action::kKill;
  std::string process;  ///< "agent", "coordinator" or "simulator"
  int drone = 0;        ///< agent: 1..drones
  double at_s = 0.0;    ///< mission time (s); in the cao mission the CAO iteration (at_iteration)
  /// A kill of the coordinator or the simulator: its log loses its last `lose_records` whole
  /// records before the restart, `torn_bytes` of the first of them left as a torn tail — what a
  /// power cut does with run.wal_sync: process (wal::LoseTail).
  int lose_records = 0;
  int torn_bytes = 0;

  std::string target() const {
    return process == "agent" ? "agent " + std::to_string(drone) : process;
  }
};

/// Parses a fault target, "agent N", "coordinator" or "simulator", into `f` (process, drone).
/// Returns the reason when it is not one (empty on success); `drones` bounds N.
std::string ParseFaultTarget(const std::string& text, int drones, FaultSpec* f);

/// mission: cao (Renzaglia et al. 2012).
struct CaoSetup {
  core::TerrainSpec terrain;
  std::string terrain_file;  ///< terrain.kind: file — .asc, a 16-bit .pgm, or a raster GDAL reads
  double pgm_metres_per_unit = 0.001;  ///< PGM heights: metres per grey level
  /// terrain.kind: file — the extent and cell size the scenario gives (checked against the file;
  /// for a PGM they place it); unset: the file's own.
  std::optional<core::Interval> file_x, file_y;
  std::optional<double> file_cell_m;
  bool fill_nodata = false;  ///< terrain.nodata: fill (else a NODATA cell refuses the file)
  std::vector<core::Vec3> starts;
  core::CaoConstraints constraints;
  double range_m = core::kUnlimitedRange;
  /// sensor.visibility: exact or sweep; empty = auto (VisibilityFor: exact up to
  /// kExactVisibilityCells cells, the sweep above).
  std::optional<core::VisibilityMethod> visibility;
  double K = 0.0;          ///< cost.K; 0 = derived from the terrain (core::DefaultK)
  double noise_std = 0.0;  ///< std of Gaussian noise added to each measured J̄ (2.2)
  core::OptimizerParams optimizer;
  int iterations = 300;
  int ceiling_stride = 4;
  core::FlightParams flight;          ///< how robots fly between configurations
  int max_ticks_per_iteration = 400;  ///< the deadline for reaching a configuration
  /// flight.arrive_m: in real time a robot is on its waypoint within this distance (lockstep
  /// flies onto it exactly).
  double arrive_m = 0.01;
};

/// time.mode: real_time (both missions): each process on the wall clock, nobody
/// waiting for anybody (DESIGN.md, Time; simulator/realtime_simulator.hpp).
struct RealTimeSpec {
  double rate = 1.0;                ///< time.rate: simulated seconds per wall second
  double physics_hz = 200.0;        ///< time.physics_hz: the simulator's integration rate
  double pose_hz = 50.0;            ///< time.pose_hz: pose publication rate (divides physics_hz)
  double patch_hz = 20.0;           ///< time.patch_hz: the coordinator's patch rate
  double command_timeout_s = 0.25;  ///< time.command_timeout_s: older commands: the drone hovers
  /// Physics steps per pose (physics_hz / pose_hz, a whole number).
  int steps_per_pose() const { return static_cast<int>(std::lround(physics_hz / pose_hz)); }
};

/// network: imperfect links, imposed on receipt in every process (dds/impairment.hpp).
struct NetworkSpec {
  double loss = 0.0;                ///< network.loss: the share of samples dropped, 0..0.5
  std::uint64_t seed = 1;           ///< network.seed
  std::vector<std::string> topics;  ///< network.topics: names without "vantage/"; empty = all
  double latency_ms = 0.0;          ///< network.latency_ms: every sample held this long on receipt
  double jitter_ms = 0.0;           ///< network.jitter_ms: plus U(0, jitter) each (reorders)
};

/// camera: a camera on every drone and the scene inside the target box it photographs (the
/// angle-aware mission; off by default). Choices the paper leaves open, made here: the camera
/// keeps the drone's constant attitude (the paper's assumption, Section II) and looks straight
/// down by default, with a horizontal field of view of 80° at 4:3, so that it sees the target
/// from every viewing angle θv ≥ 58° below it (the paper's Θv = [60°, 90°]); it takes an image
/// every 1/rate_hz simulated seconds, skipped when the drone has moved less than min_move_m
/// since its last one (a hovering drone adds no new view).
struct CameraSpec {
  bool enabled = false;
  int width_px = 640;
  int height_px = 480;
  double hfov_rad = 80.0 * 3.14159265358979323846 / 180.0;
  core::CameraMount mount = core::CameraMount::kNadir;
  double pitch_rad = 3.14159265358979323846 / 2;  ///< oblique: the axis this far below the horizon
  double rate_hz = 1.0;
  std::int64_t every_ticks = 20;  ///< 1/(rate_hz·dt): an image is due at ticks k % every_ticks == 0
  double min_move_m = 0.1;
  double noise_sigma = 0.0;  ///< grey levels
  double exposure = 1.0;
  core::SceneSpec scene;
  std::uint64_t scene_seed = 1;
};

struct Scenario {
  std::string source;  ///< file path, or where the text came from
  std::string yaml;    ///< the effective text (overrides applied): what `mission` carries
  std::string name;
  Mission mission = Mission::kAngleAware;
  int domain_id = 42;
  TimeMode time_mode = TimeMode::kLockstep;
  RealTimeSpec real_time;  ///< read in both modes, used in real time
  /// dynamics.model: velocity_tracker (angle-aware, lockstep or real time); none: the paper's
  /// integrator.
  std::optional<core::VelocityTracker> tracker;
  core::AngleAwareSetup angle_aware;  ///< dt, ticks, starts, controller, fields
  CaoSetup cao;                       ///< mission: cao
  std::vector<double> snapshot_times_s;
  /// Target points whose φ over every (θh, θv) cell is recorded (the paper's Fig. 4), and when.
  std::vector<Eigen::Vector3d> angle_points;
  std::vector<double> angle_times_s;
  CameraSpec camera;                ///< camera.* and scene.* (angle-aware)
  double map_period_s = 1.0;        ///< importance_map publication period (simulated time)
  double startup_timeout_s = 30.0;  ///< processes must be up and matched within this
  /// An agent not ready this long after the last one that became ready (or at the start-up
  /// time-out) is left behind: the team starts without it, and it joins when it comes.
  double boot_wait_s = 10.0;
  /// An agent that hears nothing for this long (a cut link, a paused host) gives up (exit 3);
  /// a shorter cut or pause is outlived: it rejoins when its link is back. At least
  /// stall_timeout_s + startup_timeout_s (AgentGiveUp).
  double cut_timeout_s = 120.0;
  /// How long an agent waits in silence before it gives up.
  double AgentGiveUp() const {
    return std::max(cut_timeout_s, stall_timeout_s + startup_timeout_s);
  }
  double stall_timeout_s =
      60.0;  ///< no tick for this long ends the run (a shorter pause or cut is outlived)
  double checkpoint_period_s = 5.0;  ///< wall time between the coordinator's snapshots
  /// run.wal_sync: "process" (false: a write-ahead record survives its process being killed,
  /// from the page cache) or "power" (true: each record is fdatasync'ed before what it guards
  /// is published, so it survives a power cut; ~150 µs a record here).
  bool wal_sync = false;
  NetworkSpec network;
  std::vector<FaultSpec> faults;  ///< injected by vantage-launch, in time order
  std::vector<KeyValue> keys;     ///< every key this mission reads, in schema order

  int drone_count() const { return static_cast<int>(angle_aware.starts.size()); }
  double dt_s() const { return angle_aware.dt_s; }
  std::int64_t ticks() const { return angle_aware.ticks; }
};

/// Reads, overrides and validates a scenario file. Throws ScenarioError.
Scenario LoadScenarioFile(const std::string& path, const std::vector<std::string>& overrides = {});

/// The same for scenario text (e.g. from the mission topic); `source` names it in errors.
Scenario LoadScenarioText(const std::string& text, const std::string& source,
                          const std::vector<std::string>& overrides = {});

/// The effective scenario with each key's unit, default and meaning as a comment: still a
/// scenario file (what `vantage-launch --print-config` prints and the run's scenario.yaml holds).
/// `heading` becomes the first comment line.
std::string DescribeScenario(const Scenario& s, const std::string& heading);

/// docs/scenarios.md: every key of both missions, its default, unit and meaning (Markdown).
std::string ScenarioReference();

/// Parses a number or a multiple of pi ("pi/3", "-2*pi", "0.5"). False when it is neither.
bool ParseNumberOrPi(const std::string& text, double* value);

}  // namespace vantage::config
