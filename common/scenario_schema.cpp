// The scenario schema's documentation half: every key's unit and one-line meaning, in the order
// the effective scenario lists them. Its other half, each key's type, default and range, is
// the reading code in scenario.cpp; the two are tied by construction (scenario.hpp): reading
// a key that has no line here throws std::logic_error, and a unit test loads both missions'
// defaults and requires every line here to have been read by one of them.
#include <algorithm>

#include "common/scenario.hpp"

namespace vantage::config {
namespace {

// {key, unit, meaning, default_note}. unit "" = a count, a name or a choice; default_note, when
// given, says how a default is derived (the reference shows it instead of one mission's number).
constexpr KeyDoc kSchema[] = {
    {"name", "", "the mission's name; it names the run directory (runs/NAME-TIME)", ""},
    {"mission", "", "angle_aware (Shimizu et al. 2022) or cao (Renzaglia et al. 2012)", ""},
    {"field", "",
     "compressed: the drone-field ψ grid the paper's controller uses; exact: the 5-D φ field", ""},
    {"controller", "",
     "angle_aware (the paper's), angle_blind (the baseline that ignores viewing angles) or "
     "lawnmower (the mapping pilot's survey of parallel lanes)",
     ""},
    {"dds.domain", "", "DDS domain id of the mission (vantage-launch --domain overrides it)", ""},
    // angle_aware
    {"time.mode", "",
     "lockstep: the simulator steps when every agent has answered; real_time: every process on the "
     "wall clock (both missions)",
     ""},
    {"time.dt_s", "s", "simulation step (real time: the agents' control period)", ""},
    {"time.rate", "", "real time: simulated seconds per wall second", ""},
    {"time.physics_hz", "Hz", "real time: the simulator's integration rate", ""},
    {"time.pose_hz", "Hz", "real time: pose rate (motion capture), divides physics_hz", ""},
    {"time.patch_hz", "Hz", "real time: the coordinator's patch rate", ""},
    {"time.command_timeout_s", "s",
     "real time: a command older than this (from the pose it used) brakes the drone to a hover "
     "(cao: exceeds flight.dt_s)",
     ""},
    {"time.duration_s", "s", "mission length, a whole number of steps", ""},
    {"drone_field.x_m", "m", "[low, high] x extent where drones may fly (the grid ψ lives on)", ""},
    {"drone_field.y_m", "m", "[low, high] y extent where drones may fly", ""},
    {"drone_field.cell_m", "m", "cell size of the drone-field grid", ""},
    {"drones.altitude_m", "m", "the one altitude every drone flies at", ""},
    {"drones.speed_limit_mps", "m/s", "bound on each velocity component the QP may command", ""},
    {"dynamics.model", "",
     "single_integrator: the paper's p' = sat(u); velocity_tracker: first-order lag and "
     "acceleration limit (the angle-aware mission, both time modes)",
     ""},
    {"dynamics.tau_s", "s", "velocity_tracker: the lag's time constant", ""},
    {"dynamics.accel_limit_mps2", "m/s^2", "velocity_tracker: the acceleration limit per axis", ""},
    {"drones.start", "m", "[x, y] start of each drone; their number is the team size", ""},
    {"drones.count", "", "team size, checked against drones.start", "len(drones.start)"},
    {"target.x_m", "m", "[low, high] x extent of the target box", ""},
    {"target.y_m", "m", "[low, high] y extent of the target box", ""},
    {"target.z_m", "m", "[low, high] z extent of the target box", ""},
    {"target.theta_h_rad", "rad", "[low, high] horizontal viewing angles θh to cover", ""},
    {"target.theta_v_rad", "rad", "[low, high] vertical viewing angles θv to cover", ""},
    {"target.cell_x_m", "m", "virtual-field cell size in x", ""},
    {"target.cell_y_m", "m", "virtual-field cell size in y", ""},
    {"target.cell_z_m", "m", "virtual-field cell size in z", ""},
    {"target.cell_theta_h_rad", "rad", "virtual-field cell size in θh", ""},
    {"target.cell_theta_v_rad", "rad", "virtual-field cell size in θv", ""},
    {"coverage.sigma_m", "m", "σ of the sensing kernel h = exp(-‖p − χ‖²/(2σ²))", ""},
    {"coverage.epsilon", "", "ε of the QP (8): the cost is ε‖u‖² + w², w the coverage slack", ""},
    {"coverage.gamma", "", "γ of the coverage constraint (7): ξ̄2 = −aγ + Σ…", ""},
    {"coverage.delta", "1/s", "δ: how fast importance decays where it is seen (ψ̇ = −δhψ)", ""},
    {"coverage.a", "1/s", "a of the coverage constraint (7)", ""},
    {"coverage.truncation_sigmas", "σ",
     "the sums of (7) run over cells within this many σ of the drone", ""},
    {"safety.d_ca_m", "m", "collision-avoidance distance no two drones may come within", ""},
    {"safety.collision_gain", "1/s", "class-K gain of the collision-avoidance CBF", ""},
    {"safety.collision_mode", "",
     "all_in_range: a CBF per drone in range; nearest: the paper's nearest only", ""},
    {"safety.collision_range_m", "m", "peers beyond this distance get no collision CBF", ""},
    {"safety.boundary", "", "keep drones inside the drone field with a boundary CBF", ""},
    {"safety.boundary_gain", "1/s", "class-K gain of the boundary CBF", ""},
    {"safety.filter", "",
     "the simulator's last line of defence: refuse (a step that breaks d_ca or leaves the field "
     "hovers instead) or off (every command flown as it is, the paper's behaviour); unsafe steps "
     "are counted either way (metrics.csv unsafe_steps)",
     ""},
    {"completion.enabled", "",
     "completion mode: steer to the worth cells until J/J0 reaches the target, then stop", ""},
    {"completion.target_J_ratio", "", "completion mode: the J/J0 at which the mission is complete",
     ""},
    {"completion.worth_fraction", "",
     "completion mode: a cell is worth visiting above this share of the target level", ""},
    {"output.snapshot_times_s", "s",
     "mission times at which ψ maps are written (psi_TICK.npy and snapshots.json in the run "
     "directory); whole ticks of time.dt_s, a time past the end is the last tick",
     ""},
    {"output.angle_points_xy", "m",
     "[x, y] target points whose φ over (θh, θv) is recorded (Fig. 4); inside target.x_m, "
     "target.y_m",
     ""},
    {"output.angle_points_z", "m",
     "z of each angle point, inside target.z_m (empty: target.z_m's low end for all)", ""},
    {"output.angle_times_s", "s",
     "mission times at which the angle maps are recorded; whole ticks of time.dt_s", ""},
    {"output.map_period_s", "s", "importance_map publication period, in simulated time", ""},
    {"survey.side_overlap", "",
     "lawnmower: the share of a camera footprint (at the target's floor) that neighbouring lanes "
     "share",
     ""},
    {"camera.enabled", "",
     "a camera on every drone: the simulator renders the scene from each drone's true pose and the "
     "run record holds the image set (images/, sparse_known/, truth.ply)",
     ""},
    {"camera.width_px", "px", "image width", ""},
    {"camera.height_px", "px", "image height", ""},
    {"camera.hfov_deg", "deg",
     "horizontal field of view of the pinhole camera (square pixels, principal point at the "
     "centre)",
     ""},
    {"camera.mount", "",
     "nadir: straight down (the paper's constant attitude); oblique: pitched camera.pitch_deg "
     "below the horizon, turned toward the target's centre; look_at: aimed at the target's centre",
     ""},
    {"camera.pitch_deg", "deg",
     "oblique mount: the optical axis this far below the horizon (90: nadir)", ""},
    {"camera.rate_hz", "Hz",
     "images per simulated second per drone; 1/(rate_hz * time.dt_s) must be a whole number of "
     "ticks",
     ""},
    {"camera.min_move_m", "m",
     "an image is skipped when its drone has moved less than this since its last image", ""},
    {"camera.noise_sigma", "",
     "sensor noise, standard deviation in grey levels (0: none; seeded by scene.seed, drone and "
     "tick)",
     ""},
    {"camera.exposure", "", "gain on the shaded albedo (1: a white surface in full sun is white)",
     ""},
    {"scene.relief_m", "m", "height of the ground's hills above the target box's floor", ""},
    {"scene.ground_cells", "",
     "the ground mesh has ground_cells x ground_cells squares over the target box", ""},
    {"scene.blocks", "",
     "blocks (buildings) standing on the ground, with vertical walls only oblique views see", ""},
    {"scene.block_size_m", "m", "[min, max] side of a block's footprint", ""},
    {"scene.block_height_m", "m",
     "[min, max] height of a block's roof above the ground under it (capped at the target box's "
     "top)",
     ""},
    {"scene.block_gap_m", "m",
     "least distance between two blocks, and between a block and the target box's edge", ""},
    {"scene.texel_m", "m", "texture resolution on every surface (seeded value noise)", ""},
    {"scene.seed", "", "seed of the scene: relief, blocks, textures, sensor noise", ""},
    // cao
    {"terrain.kind", "", "flat_boxes, uneven_boxes (the paper's IV.1), hills, fractal, or file",
     ""},
    {"terrain.surface", "",
     "columns (box terrains: cells are solid columns) or triangles (relief); a file is triangles "
     "unless set: a raster of boxes (the paper's terrains written out, flat roofs) wants columns",
     "columns for boxes, else triangles"},
    {"terrain.x_m", "m",
     "[low, high] x extent of a generated terrain; of a file: ~ (the file's) or checked against it "
     "(a PGM's low end places it)",
     ""},
    {"terrain.y_m", "m", "[low, high] y extent of a generated terrain; of a file: as terrain.x_m",
     ""},
    {"terrain.cell_m", "m",
     "cell size of a generated terrain or a PGM; of a georeferenced file: ~ (the file's) or "
     "checked against it",
     ""},
    {"terrain.obstacles", "", "number of boxes (flat_boxes, uneven_boxes) or hills", ""},
    {"terrain.height_m", "m", "the tallest box or hill", ""},
    {"terrain.min_size_m", "m", "smallest box or hill footprint (fractal: smallest feature)", ""},
    {"terrain.max_size_m", "m", "largest box or hill footprint (fractal: largest feature)", ""},
    {"terrain.seed", "", "seed of the generated terrain", ""},
    {"terrain.file", "",
     "terrain.kind file: an ESRI ASCII grid (.asc), a 16-bit PGM, or a GeoTIFF (any raster GDAL "
     "reads), relative to the scenario",
     ""},
    {"terrain.nodata", "",
     "terrain.kind file: refuse a NODATA cell, or fill holes from their known neighbours", ""},
    {"terrain.pgm_metres_per_unit", "m", "PGM heights: metres per grey level", ""},
    {"robots.start", "m", "[x, y, z] start of each robot; their number is the team size", ""},
    {"constraints.z_max_m", "m", "highest a robot may fly", ""},
    {"constraints.d_m", "m", "least height above the terrain", ""},
    {"constraints.d_r_m", "m", "least distance between two robots", ""},
    {"constraints.z_max_above_ground_m", "m",
     "highest a robot may fly above the terrain under it (0: no such limit; z_max_m holds as well)",
     ""},
    {"sensor.range_m", "m", "the sensor's range (0: unlimited)", ""},
    {"sensor.visibility", "",
     "auto, exact (every cell's ray) or sweep (the radial sweep, for big terrains)", ""},
    {"cost.K", "",
     "K of the cost (2.2), weighing distance against visibility (0: derived from the terrain)", ""},
    {"cost.noise_std", "", "std of Gaussian noise added to each measured cost", ""},
    {"optimizer.kind", "", "cao (the paper's), spsa, hybrid (SPSA then CAO) or random", ""},
    {"optimizer.alpha", "m",
     "α: the candidates' perturbation size (0: derived from the terrain, 0.1 × the area's shorter "
     "side or 0.2 × sensor.range_m if smaller)",
     ""},
    {"optimizer.eta", "", "η of the step-size rule (3.12), in (0, 0.5)", ""},
    {"optimizer.L", "", "regressor terms (0: 6M + 1 for M robots)", ""},
    {"optimizer.N", "", "candidates per iteration (0: 6M)", ""},
    {"optimizer.T_h", "", "extra measurements in the least-squares window (-1: L)", ""},
    {"optimizer.explore", "",
     "CAO's random rounds before it estimates, at most L (0: L, the paper's)", ""},
    {"optimizer.feasibility", "", "keep_robot (an infeasible robot stays) or discard_candidate",
     ""},
    {"optimizer.spsa_steps", "", "hybrid: SPSA iterations before CAO takes over", ""},
    {"optimizer.seed", "", "seed of the optimiser's random draws", ""},
    {"flight.speed_limit_mps", "m/s", "robots' speed between configurations", ""},
    {"flight.dt_s", "s", "flight step", ""},
    {"flight.collision_gain", "1/s", "class-K gain of the robots' collision barrier in flight", ""},
    {"flight.max_ticks_per_iteration", "",
     "flight steps a configuration may take to reach (real time: that many flight.dt_s)", ""},
    {"flight.arrive_m", "m",
     "real time: a robot this close to its waypoint is on it (lockstep flies onto it exactly)", ""},
    {"run.iterations", "", "CAO iterations (0: 300 + CAO's exploration rounds)", ""},
    {"run.ceiling_stride", "",
     "the visibility ceiling tries every this-many-th cell as a viewpoint", ""},
    // both
    {"run.startup_timeout_s", "s", "wall time for every process to be up and matched", ""},
    {"run.cut_timeout_s", "s",
     "wall time an agent cut off from the mission (nothing arrives) waits to rejoin before it "
     "gives up (exit 3); at least run.stall_timeout_s + run.startup_timeout_s",
     ""},
    {"run.boot_wait_s", "s",
     "wall time the start waits for an agent not ready after the last one that was; then the team "
     "starts without it (it joins when it comes)",
     ""},
    {"run.stall_timeout_s", "s",
     "wall time without progress that ends the run (a pause or cut shorter than this is outlived)",
     ""},
    {"run.checkpoint_period_s", "s", "wall time between the coordinator's snapshots", ""},
    {"run.wal_sync", "",
     "process: a write-ahead record survives a killed process; power: a power cut (fdatasync)", ""},
    {"network.loss", "",
     "share of samples dropped on receipt, 0..0.5 (both missions repair their losses)", ""},
    {"network.seed", "", "seed of the loss and jitter draws", ""},
    {"network.topics", "", "topics the impairment applies to (names without vantage/; empty: all)",
     ""},
    {"network.latency_ms", "ms",
     "every sample held this long on receipt (real time: simulated ms, held latency / time.rate of "
     "wall time)",
     ""},
    {"network.jitter_ms", "ms", "plus U(0, jitter) per sample (it reorders)", ""},
    {"faults", "",
     "faults vantage-launch injects: {at_s: T, kill: agent N} (cao: at_iteration), restart; a "
     "killed coordinator or simulator may lose its log tail (lose_records: N, torn_bytes: B)",
     ""},
};

}  // namespace

std::span<const KeyDoc> ScenarioSchema() { return kSchema; }

const KeyDoc* FindKeyDoc(std::string_view key) {
  const auto it = std::find_if(std::begin(kSchema), std::end(kSchema),
                               [&](const KeyDoc& d) { return d.key == key; });
  return it == std::end(kSchema) ? nullptr : &*it;
}

}  // namespace vantage::config
