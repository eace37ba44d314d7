# A second real elevation model at its real size (issue 23): the ETOPO topography and bathymetry
# around Vancouver Island, 120 x 91 cells of 2,450 m (294 km x 223 km), heights -1,437 to
# 2,205 m, sea floor included (deploy/tools/sample_dems.py writes it from the sample data
# Debian's matplotlib ships). Ten robots start 2 km apart in the south-west corner at 2,800 m
# and fly between 100 m above the terrain and 3,000 m. K, alpha (0.1 x 223 km = 22.3 km) and
# run.iterations (361) are derived; 200 m/s with 2,000 ticks of 0.2 s reach a step of 3 alpha.
name: cao_topobathy_m10
mission: cao

terrain:
  kind: file
  file: terrain/topobathy_2450m.asc

robots:
  start:
    - [3000, 3000, 2800]
    - [5000, 3000, 2800]
    - [7000, 3000, 2800]
    - [9000, 3000, 2800]
    - [11000, 3000, 2800]
    - [3000, 5000, 2800]
    - [5000, 5000, 2800]
    - [7000, 5000, 2800]
    - [9000, 5000, 2800]
    - [11000, 5000, 2800]

constraints:
  z_max_m: 3000.0
  d_m: 100.0
  d_r_m: 500.0

sensor:
  range_m: 0             # unlimited, as in the paper

flight:
  speed_limit_mps: 200.0
  dt_s: 0.2
  collision_gain: 2.5
  max_ticks_per_iteration: 2000
