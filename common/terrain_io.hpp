// Height maps from files a user already has: ESRI ASCII grids (.asc), 16-bit PGM height maps
// (.pgm), and anything GDAL reads (GeoTIFF above all: .tif, .tiff, .img, .vrt, ...). Files store
// the northernmost row first; vantage's row 0 is the southernmost.
//
// Georeferencing (GDAL): the geotransform gives the origin and the cell size; a rotated or
// sheared raster, cells that are not square, and a geographic CRS (degrees, not metres) are
// refused with the gdalwarp command that fixes them. A projected CRS's linear unit converts
// coordinates to metres (feet: × 0.3048; US survey feet: × 1200/3937); the band's unit type
// converts heights the same way ("", m, metre: metres), and its scale and offset apply.
//
// NODATA (a hole in a survey): refused by default, naming the count and the first hole; with
// Nodata::kFill each hole takes the mean of its known 8-neighbours, ring by ring inward from
// the edge of the hole (every hole cell of one ring from the values of the rings before, so the
// result does not depend on the order of the cells). A file of holes only is refused.
//
// A malformed file is refused with std::invalid_argument naming the file, where and why.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/core/terrain.hpp"

namespace vantage::terrain_io {

enum class Nodata { kRefuse, kFill };

/// What a terrain file held, beyond its heights.
struct TerrainFile {
  core::HeightMap map;
  std::string format;     ///< "ESRI ASCII grid", "16-bit PGM", or GDAL's driver name
  int nodata_filled = 0;  ///< holes filled (Nodata::kFill)
  std::string notes;  ///< conversions and assumptions made (units, CRS), for the log; may be empty
};

struct FileOptions {
  Nodata nodata = Nodata::kRefuse;
  double pgm_metres_per_unit = 0.001;  ///< PGM: metres per grey level
  double pgm_cell_m = 0.1;             ///< PGM: cell size (a PGM has no georeferencing)
  double pgm_x0 = 0.0;                 ///< PGM: the south-west corner
  double pgm_y0 = 0.0;
};

/// ESRI ASCII grid: header keys ncols, nrows, xllcorner|xllcenter, yllcorner|yllcenter,
/// cellsize, optional NODATA_value, then nrows × ncols heights.
core::HeightMap LoadAsc(const std::string& path, Nodata nodata = Nodata::kRefuse,
                        int* filled = nullptr);

/// Binary PGM (P5) with maxval > 255 (16-bit, big-endian): grey level × metres_per_unit is the
/// height; cells of `cell_m` from (x0, y0).
core::HeightMap LoadPgm16(const std::string& path, double metres_per_unit, double cell_m, double x0,
                          double y0);

/// Band 1 of any raster GDAL opens, georeferenced as the header comment says.
TerrainFile LoadGdal(const std::string& path, Nodata nodata = Nodata::kRefuse);

/// How a terrain file is read, by its ending (any case): .asc and .pgm by vantage's readers,
/// anything else through GDAL.
enum class FileFormat { kAsc, kPgm, kGdal };
FileFormat FormatOf(const std::string& path);

/// By FormatOf.
TerrainFile LoadTerrainFile(const std::string& path, const FileOptions& options);

/// Fills the cells marked in `hole` (row-major, nx × ny) as the header comment says; returns
/// how many were filled. Throws std::invalid_argument when every cell is a hole.
int FillNodata(std::vector<double>& z, const std::vector<std::uint8_t>& hole, int nx, int ny);

}  // namespace vantage::terrain_io
