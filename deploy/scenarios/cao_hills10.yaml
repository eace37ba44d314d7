# Smooth relief at the paper's size: seven Gaussian hills up to 2 m over 10 m x 10 m (0.1 m
# cells), read as triangles through the cell centres (terrain.surface's default for hills);
# four robots start in the south-west corner; K is derived from the terrain (cost.K unset).
name: cao_hills10
mission: cao

terrain:
  kind: hills
  x_m: [0, 10]
  y_m: [0, 10]
  cell_m: 0.1
  obstacles: 7
  height_m: 2.0
  min_size_m: 0.5
  max_size_m: 1.5
  seed: 1

robots:
  start: [[0.5, 0.5, 2.6], [0.8, 0.5, 2.6], [0.5, 0.8, 2.6], [0.8, 0.8, 2.6]]

constraints:
  z_max_m: 3.0
  d_m: 0.1
  d_r_m: 0.1

run:
  iterations: 300
