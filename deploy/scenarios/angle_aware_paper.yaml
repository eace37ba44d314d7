# Shimizu et al. 2022, Section VI: three drones photograph a 2 m × 2 m × 0.5 m target box from
# every viewing angle. Every value is the paper's unless a comment says the paper leaves it
# open. Override any key on the command line: vantage-launch FILE --set coverage.sigma_m=0.2
name: angle_aware_paper
mission: angle_aware
field: compressed        # compressed (Section V) | exact (Sections III–IV, angle_aware_exact.yaml)
controller: angle_aware  # angle_aware | angle_blind (the baseline, angle_blind_paper.yaml)

dds:
  domain: 42             # any free DDS domain; vantage-launch --domain overrides it

time:
  mode: lockstep         # deterministic: every tick waits for every live agent
  # Open in the paper (it runs on ROS at an unstated rate). 0.05 s = 20 Hz, a common drone
  # velocity-command rate; one step moves a drone at most 0.035 m, about one field cell.
  dt_s: 0.05
  duration_s: 200        # the paper's Fig. 3 spans 200 s

drones:
  count: 3
  altitude_m: 1.0        # z_c
  speed_limit_mps: 0.5   # U = [-0.5, 0.5] m/s × [-0.5, 0.5] m/s
  start:
    - [1.0, 0.2]
    - [-1.0, -0.2]
    - [0.0, 0.5]

drone_field:             # the drone field P: 3 m × 3 m, l = 100 × 100 = 10^4 squares of 0.03 m
  x_m: [-1.5, 1.5]
  y_m: [-1.5, 1.5]
  cell_m: 0.03

target:                  # the target field B and the viewing angles: m = 100·100·5·60·5 = 1.5·10^7
  x_m: [-1.0, 1.0]
  y_m: [-1.0, 1.0]
  z_m: [0.0, 0.5]
  theta_h_rad: [-pi, pi]
  theta_v_rad: [pi/3, pi/2]
  cell_x_m: 0.02
  cell_y_m: 0.02
  cell_z_m: 0.1
  cell_theta_h_rad: pi/30
  cell_theta_v_rad: pi/30  # A = 4π²/9·10⁻⁷ m³rad²

coverage:
  sigma_m: 0.1
  epsilon: 1.0e-4
  gamma: 0.1
  delta: 5
  a: 5                   # alpha(b) = a·b for the coverage barrier
  # Open in the paper: the sums of (7) run over cells within 6σ of the drone, where
  # h = e^-18 ≈ 1.5·10^-8; tests/unit/coverage_test.cpp bounds the error (< 10^-6 of I).
  truncation_sigmas: 6

safety:
  d_ca_m: 0.5
  # Open in the paper: beta(b) = collision_gain·b, linear like alpha, with the paper's a = 5.
  collision_gain: 5
  # The paper constrains only the nearest drone ("nearest"); that let two drones come within
  # about 0.40 m here, so the default constrains every drone within collision_range_m.
  collision_mode: all_in_range
  collision_range_m: 1.5
  # Not in the paper: a linear barrier keeps each drone inside P (without it a drone drifts a
  # few centimetres out). boundary_gain·dt ≤ 1 makes it hold exactly between steps.
  boundary: true
  boundary_gain: 5

output:
  snapshot_times_s: [0, 10, 25, 50, 100, 200]   # psi maps for the Fig. 2 panels
  # Fig. 4: φ over every (θh, θv) cell at these target points (z = 0) and times.
  angle_points_xy: [[-0.5, -0.2], [0.0, 0.0], [0.7, 0.7]]
  angle_times_s: [40]
  map_period_s: 1.0      # importance_map publication period (simulated seconds)

run:
  startup_timeout_s: 30  # all processes up and matched within this
  stall_timeout_s: 60    # no tick for this long ends the run as hung; a shorter pause or cut is outlived
  checkpoint_period_s: 5 # the coordinator's snapshot period (wall time; see docs/faults.md)
