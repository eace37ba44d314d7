# Three robots over an elevation model read from a file: two hills on 10 m x 10 m, an ESRI
# ASCII grid of 40 x 40 cells of 0.25 m (a path relative to this file), seen by a sensor of
# 3 m range. The terrain's extent and cells come from the file (terrain.x_m, y_m and cell_m,
# if given, must match it); a GeoTIFF or any raster GDAL reads works the same way.
name: example_terrain_file
mission: cao
terrain:
  kind: file
  file: terrain/two_hills.asc
robots:
  start: [[0.5, 0.5, 2.0], [0.9, 0.5, 2.0], [0.5, 0.9, 2.0]]
constraints:
  z_max_m: 2.5
  d_m: 0.2
sensor:
  range_m: 3.0
run:
  iterations: 300
