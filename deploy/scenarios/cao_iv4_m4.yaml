# The terrain of Renzaglia et al. 2012, Section IV.4 (20 m x 20 m, fifteen obstacles of uneven
# height, z_max = 2 m) with four robots, as the paper's Section IV.2 has them, and the K derived
# from the terrain (cost.K: 0) instead of the paper's K = 30: at this size K = 30 makes (3.11)
# prefer seeing less from closer (docs/terrain.md, "K"). The robots start in the corner at (16, 0).
name: cao_iv4_m4
mission: cao

terrain:
  kind: uneven_boxes
  x_m: [0, 20]
  y_m: [0, 20]
  cell_m: 0.2            # 100 x 100 cells: the visibility cost stays ~linear in M
  obstacles: 15
  height_m: 2.0
  min_size_m: 0.8
  max_size_m: 2.5
  seed: 1

robots:
  start:
    - [16.20, 0.20, 0.4]
    - [16.50, 0.20, 0.4]
    - [16.80, 0.20, 0.4]
    - [17.10, 0.20, 0.4]

constraints:
  z_max_m: 2.0
  d_m: 0.1
  d_r_m: 0.1

sensor:
  range_m: 0             # 0 = unlimited, as in the paper

cost:
  K: 0                   # 0: derived from the terrain, 10·ħ_max (docs/terrain.md)
  noise_std: 0           # std of Gaussian noise on each measured cost (2.2)

optimizer:
  kind: cao              # cao | spsa | hybrid | random
  alpha: 0.3         # the paper tries 0.3, 0.5 and 1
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
