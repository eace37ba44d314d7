// Height maps from files a user already has: ESRI ASCII grids (.asc) and 16-bit PGM height
// maps (.pgm). Both store the northernmost row first; vantage's row 0 is the southernmost.
// A malformed file is refused with std::invalid_argument naming the file, where and why.
#pragma once

#include <string>

#include "common/core/terrain.hpp"

namespace vantage::terrain_io {

/// ESRI ASCII grid: header keys ncols, nrows, xllcorner|xllcenter, yllcorner|yllcenter,
/// cellsize, optional NODATA_value, then nrows × ncols heights. NODATA cells are refused.
core::HeightMap LoadAsc(const std::string& path);

/// Binary PGM (P5) with maxval > 255 (16-bit, big-endian): grey level × metres_per_unit is the
/// height; cells of `cell_m` from (x0, y0).
core::HeightMap LoadPgm16(const std::string& path, double metres_per_unit, double cell_m, double x0, double y0);

/// Either, by the file's ending.
core::HeightMap LoadTerrainFile(const std::string& path, double metres_per_unit, double cell_m, double x0, double y0);

}  // namespace vantage::terrain_io
