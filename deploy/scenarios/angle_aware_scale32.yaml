# A scaled angle-aware mission: 32 drones over an 8 m × 8 m field photographing a 6 m × 6 m ×
# 0.5 m target box, with the paper's physics (altitude, speed limit, σ, δ, barriers, d_ca and
# every angle of Section VI). For the scale figures in docs/speed.md (deploy/run_scale.sh runs it
# with the first 3, 8, 16 and 32 drones). Every value not set here is the paper's.
name: angle_aware_scale32
mission: angle_aware
field: compressed
controller: angle_aware

dds:
  domain: 44

time:
  mode: lockstep
  dt_s: 0.05
  duration_s: 60

drones:
  count: 32
  altitude_m: 1.0
  speed_limit_mps: 0.5
  start:                 # an 8 × 4 grid, 1 m apart
    - [-3.5, -1.5]
    - [-2.5, -1.5]
    - [-1.5, -1.5]
    - [-0.5, -1.5]
    - [0.5, -1.5]
    - [1.5, -1.5]
    - [2.5, -1.5]
    - [3.5, -1.5]
    - [-3.5, -0.5]
    - [-2.5, -0.5]
    - [-1.5, -0.5]
    - [-0.5, -0.5]
    - [0.5, -0.5]
    - [1.5, -0.5]
    - [2.5, -0.5]
    - [3.5, -0.5]
    - [-3.5, 0.5]
    - [-2.5, 0.5]
    - [-1.5, 0.5]
    - [-0.5, 0.5]
    - [0.5, 0.5]
    - [1.5, 0.5]
    - [2.5, 0.5]
    - [3.5, 0.5]
    - [-3.5, 1.5]
    - [-2.5, 1.5]
    - [-1.5, 1.5]
    - [-0.5, 1.5]
    - [0.5, 1.5]
    - [1.5, 1.5]
    - [2.5, 1.5]
    - [3.5, 1.5]

drone_field:             # 7.8 m × 7.8 m: 260 × 260 squares of 0.03 m
  x_m: [-3.9, 3.9]
  y_m: [-3.9, 3.9]
  cell_m: 0.03

target:                  # m = 300·300·5·60·5 = 1.35·10^8 cells of the paper's size
  x_m: [-3.0, 3.0]
  y_m: [-3.0, 3.0]
  z_m: [0.0, 0.5]
  theta_h_rad: [-pi, pi]
  theta_v_rad: [pi/3, pi/2]
  cell_x_m: 0.02
  cell_y_m: 0.02
  cell_z_m: 0.1
  cell_theta_h_rad: pi/30
  cell_theta_v_rad: pi/30

output:
  snapshot_times_s: [0, 60]
  angle_points_xy: [[0.0, 0.0]]
  angle_times_s: [30]

run:
  startup_timeout_s: 60  # 35 processes take a while to discover each other on 2 cores
  stall_timeout_s: 60
