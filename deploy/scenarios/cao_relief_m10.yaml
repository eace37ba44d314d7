# A stand-in for a surveyed elevation model at real size (issue 12): fractal relief over
# 186 m x 186 m at 0.5 m cells (372 x 372 = 138,384 cells), 0-30 m high, read as triangles
# through the cell centres; 10 robots start 2 m apart in the south-west corner above the
# highest ground, and fly between 1 m above the terrain and 50 m. K is derived from the
# terrain (cost.K unset: 10 x the paper's h_max, core::DefaultK), and so are alpha (unset: 0.1 x
# the 186 m side, 18.6 m; issue 23) and run.iterations (unset: 300 + L); the sensors use the
# sweep (sensor.visibility: auto, above 20,000 cells).
name: cao_relief_m10
mission: cao

terrain:
  kind: fractal
  x_m: [0, 186]
  y_m: [0, 186]
  cell_m: 0.5
  height_m: 30.0         # relief: the ground spans [0, 30] m
  min_size_m: 2.0        # the smallest feature
  max_size_m: 93.0       # the largest
  seed: 1

robots:
  start:
    - [4.00, 4.00, 42.0]
    - [6.00, 4.00, 42.0]
    - [8.00, 4.00, 42.0]
    - [10.00, 4.00, 42.0]
    - [12.00, 4.00, 42.0]
    - [4.00, 6.00, 42.0]
    - [6.00, 6.00, 42.0]
    - [8.00, 6.00, 42.0]
    - [10.00, 6.00, 42.0]
    - [12.00, 6.00, 42.0]

constraints:
  z_max_m: 50.0
  d_m: 1.0
  d_r_m: 1.0

sensor:
  range_m: 0             # unlimited

flight:
  speed_limit_mps: 5.0   # per axis; 400 ticks of 0.1 s reach 200 m
  dt_s: 0.1

optimizer:
  kind: cao
  seed: 1
