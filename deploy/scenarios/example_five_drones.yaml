# Five drones over a long, low target (a 3 m x 1 m x 0.3 m box, say a wall's foot), on a
# 4.8 m x 3 m field; every key not given keeps its default (docs/scenarios.md).
name: example_five_drones
mission: angle_aware
drones:
  altitude_m: 1.2
  start: [[-2.0, -1.0], [-1.0, 1.0], [0.0, -1.0], [1.0, 1.0], [2.0, -1.0]]
drone_field:
  x_m: [-2.4, 2.4]
  y_m: [-1.5, 1.5]
target:
  x_m: [-1.5, 1.5]
  y_m: [-0.5, 0.5]
  z_m: [0.0, 0.3]
  theta_v_rad: [pi/3, pi/2]
time:
  duration_s: 100
output:
  snapshot_times_s: [0, 25, 50, 100]
  angle_points_xy: [[-1.0, 0.0], [0.0, 0.0], [1.0, 0.0]]
  angle_times_s: [50]
