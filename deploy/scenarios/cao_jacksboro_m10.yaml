# A real elevation model at its real size (issue 23): the USGS 3-arc-second DEM of the Jacksboro
# fault, Tennessee, resampled to 80 m cells: 375 x 397 = 148,875 cells over 30.0 km x 31.8 km,
# heights 239-1,072 m (deploy/tools/sample_dems.py writes it from the sample data Debian's
# matplotlib ships). Ten robots start 100 m apart in the south-west corner at 1,300 m and fly
# between 30 m above the terrain and 1,500 m. Every length of the optimiser follows the terrain:
# K (10 h_max) and alpha (0.1 x the shorter side, 3,000 m) are derived (cost.K and
# optimizer.alpha unset), and run.iterations is 300 + L = 361. The robots fly 60 m/s (the
# paper's kinematic model), so a step of 3 alpha is within one iteration's 1,000 ticks of 0.2 s.
name: cao_jacksboro_m10
mission: cao

terrain:
  kind: file
  file: terrain/jacksboro_80m.pgm
  cell_m: 80
  pgm_metres_per_unit: 0.1

robots:
  start:
    - [200, 200, 1300]
    - [300, 200, 1300]
    - [400, 200, 1300]
    - [500, 200, 1300]
    - [600, 200, 1300]
    - [200, 300, 1300]
    - [300, 300, 1300]
    - [400, 300, 1300]
    - [500, 300, 1300]
    - [600, 300, 1300]

constraints:
  z_max_m: 1500.0
  d_m: 30.0
  d_r_m: 30.0

sensor:
  range_m: 0             # unlimited, as in the paper

flight:
  speed_limit_mps: 60.0  # per axis
  dt_s: 0.2
  collision_gain: 2.5    # collision_gain x dt_s <= 0.5
  max_ticks_per_iteration: 1000
