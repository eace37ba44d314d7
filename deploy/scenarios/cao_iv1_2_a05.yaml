# Renzaglia et al. 2012, Section IV.1.2: as IV.1.1, two robots starting at the far corner, at 0.4 m.
# Our terrains are generated (seeded), not the paper's; alpha = 0.5.
name: cao_iv1_2_a05
mission: cao

terrain:
  kind: flat_boxes
  x_m: [0, 10]
  y_m: [0, 10]
  cell_m: 0.1
  obstacles: 7
  height_m: 1.0
  min_size_m: 0.5
  max_size_m: 1.5
  seed: 1

robots:
  start:
    - [9.18, 0.2, 0.4]
    - [9.19, 0.2, 0.4]
    - [0.2, 0.2, 0.4]
    - [0.21, 0.2, 0.4]

constraints:
  z_max_m: 1.0
  d_m: 0.1               # the paper's minimum distance from the terrain
  d_r_m: 0.1             # minimum distance between robots (the team starts closer, and only spreads)

sensor:
  range_m: 0             # 0 = unlimited, as in the paper

cost:
  K: 30                  # the paper's choice, within [10, 50]·h_max for its terrains
  noise_std: 0           # std of Gaussian noise on each measured cost (2.2)

optimizer:
  kind: cao              # cao | spsa | hybrid | random
  alpha: 0.5         # the paper tries 0.3, 0.5 and 1
  eta: 0.25              # alpha_k = alpha/(k+1)^eta, eta in (0, 0.5); open in the paper
  L: 0                   # 0: 6M + 1 (the paper)
  N: 0                   # 0: 6M (the paper)
  T_h: -1                # -1: T_h = L, a window of 2L measurements; open in the paper
  feasibility: keep_robot  # keep_robot | discard_candidate (the paper's literal rule)
  spsa_steps: 15         # hybrid: SPSA for the first steps (the paper: 10-20)
  seed: 1

run:
  iterations: 300
  ceiling_stride: 4      # viewpoints for the ceiling: every 4th cell at z_max
