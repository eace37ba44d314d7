#include "common/terrain_io.hpp"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal.h>
#include <ogr_srs_api.h>

#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "common/file_io.hpp"

namespace vantage::terrain_io {
namespace {
// As config::kMaxTerrainCells: a terrain of more cells is refused on load.
constexpr double kMaxCells = 16e6;

[[noreturn]] void Fail(const std::string& path, const std::string& why) {
  throw std::invalid_argument(path + ": " + why);
}

// Only a regular file of a bounded size is read (a FIFO blocks a reader forever; a link to
// /dev/zero grows it without end). 1 GiB: far above what kMaxCells takes in any format.
void RequireTerrainFile(const std::string& path) {
  try {
    io::RequireRegularFile(path, 1ull << 30, "the terrain file");
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
}

std::string Num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

// Holes marked in `hole` (row-major in vantage's order, row 0 south): refused or filled.
int SettleHoles(const std::string& path, std::vector<double>& z,
                const std::vector<std::uint8_t>& hole, int nx, int ny, Nodata nodata) {
  std::size_t count = 0;
  int first_r = -1, first_c = -1;  // the first hole in the file's reading order (row 1 at the top)
  for (int r = 0; r < ny; ++r)
    for (int c = 0; c < nx; ++c) {
      if (!hole[static_cast<std::size_t>(ny - 1 - r) * nx + c]) continue;
      if (count++ == 0) first_r = r, first_c = c;
    }
  if (count == 0) return 0;
  if (nodata == Nodata::kRefuse) {
    Fail(path, std::to_string(count) + " of " + std::to_string(hole.size()) +
                   " cells are NODATA (the first at row " + std::to_string(first_r + 1) +
                   ", column " + std::to_string(first_c + 1) +
                   " from the top left); fill the holes before using the terrain, or set "
                   "terrain.nodata: fill");
  }
  try {
    return FillNodata(z, hole, nx, ny);
  } catch (const std::invalid_argument& e) {
    Fail(path, e.what());
  }
}

}  // namespace

core::HeightMap LoadAsc(const std::string& path, Nodata nodata_policy, int* filled) {
  RequireTerrainFile(path);
  std::ifstream in(path);
  if (!in) Fail(path, "cannot open the terrain file");
  std::map<std::string, double> header;
  std::string key;
  // Header lines: "key value"; the first token that parses as a number starts the data.
  while (in >> key) {
    std::string lower;
    for (char ch : key)
      lower.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(ch))));
    if (!std::isalpha(static_cast<unsigned char>(lower[0]))) {
      in.seekg(-static_cast<std::streamoff>(key.size()), std::ios::cur);
      break;
    }
    double value;
    if (!(in >> value)) Fail(path, "header key '" + key + "' has no numeric value");
    header[lower] = value;
  }
  for (const char* k : {"ncols", "nrows", "cellsize"}) {
    if (!header.count(k)) Fail(path, std::string("header lacks ") + k);
  }
  const double nc = header["ncols"], nr = header["nrows"], cell = header["cellsize"];
  if (nc < 1 || nr < 1 || nc != std::floor(nc) || nr != std::floor(nr)) {
    Fail(path, "ncols and nrows must be positive integers");
  }
  if (nc * nr > kMaxCells) Fail(path, "ncols x nrows is more than 16,000,000 cells");
  if (!(cell > 0)) Fail(path, "cellsize must be > 0");
  double x0, y0;
  if (header.count("xllcorner"))
    x0 = header["xllcorner"];
  else if (header.count("xllcenter"))
    x0 = header["xllcenter"] - cell / 2;
  else
    Fail(path, "header lacks xllcorner or xllcenter");
  if (header.count("yllcorner"))
    y0 = header["yllcorner"];
  else if (header.count("yllcenter"))
    y0 = header["yllcenter"] - cell / 2;
  else
    Fail(path, "header lacks yllcorner or yllcenter");
  const int cols = static_cast<int>(nc), rows = static_cast<int>(nr);
  const bool has_nodata = header.count("nodata_value") > 0;
  const double nodata = has_nodata ? header["nodata_value"] : 0.0;
  const core::Grid2D grid({x0, x0 + cols * cell}, {y0, y0 + rows * cell}, cell, cell);
  std::vector<double> z(static_cast<std::size_t>(cols) * rows);
  std::vector<std::uint8_t> hole(z.size(), 0);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      std::string token;
      if (!(in >> token)) {
        Fail(path, "data ends at row " + std::to_string(r + 1) + ", column " +
                       std::to_string(c + 1) + " of " + std::to_string(rows) + " x " +
                       std::to_string(cols));
      }
      double v;
      try {
        std::size_t used = 0;
        v = std::stod(token, &used);
        if (used != token.size()) throw std::invalid_argument(token);
      } catch (const std::exception&) {
        Fail(path, "row " + std::to_string(r + 1) + ", column " + std::to_string(c + 1) + ": '" +
                       token + "' is not a number");
      }
      const std::size_t k =
          static_cast<std::size_t>(rows - 1 - r) * cols + c;  // the file's first row is the north
      if (has_nodata && v == nodata) {
        hole[k] = 1;
        continue;
      }
      if (!std::isfinite(v)) Fail(path, "row " + std::to_string(r + 1) + ": height not finite");
      z[k] = v;
    }
  }
  std::string extra;
  if (in >> extra) Fail(path, "more values than nrows x ncols (" + extra + " ...)");
  const int n = SettleHoles(path, z, hole, cols, rows, nodata_policy);
  if (filled) *filled = n;
  return core::HeightMap(grid, std::move(z));
}

core::HeightMap LoadPgm16(const std::string& path, double metres_per_unit, double cell_m, double x0,
                          double y0) {
  RequireTerrainFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open the terrain file");
  auto token = [&]() {
    std::string t;
    char ch;
    while (in.get(ch)) {
      if (ch == '#') {
        std::string rest;
        std::getline(in, rest);
        continue;
      }
      if (std::isspace(static_cast<unsigned char>(ch))) {
        if (!t.empty()) break;
        continue;
      }
      t.push_back(ch);
    }
    return t;
  };
  if (token() != "P5") Fail(path, "not a binary PGM (magic P5 expected)");
  int w = 0, h = 0, maxval = 0;
  try {
    w = std::stoi(token());
    h = std::stoi(token());
    maxval = std::stoi(token());
  } catch (const std::exception&) {
    Fail(path, "malformed PGM header (width, height, maxval)");
  }
  if (w < 1 || h < 1) Fail(path, "PGM size must be positive");
  if (static_cast<double>(w) * h > kMaxCells)
    Fail(path, "PGM width x height is more than 16,000,000 cells");
  if (maxval <= 255 || maxval > 65535) {
    Fail(path, "maxval " + std::to_string(maxval) + ": a 16-bit height map needs 256..65535");
  }
  std::vector<unsigned char> raw(static_cast<std::size_t>(w) * h * 2);
  in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size()));
  if (in.gcount() != static_cast<std::streamsize>(raw.size())) {
    Fail(path, "PGM data is " + std::to_string(in.gcount()) + " bytes, expected " +
                   std::to_string(raw.size()));
  }
  const core::Grid2D grid({x0, x0 + w * cell_m}, {y0, y0 + h * cell_m}, cell_m, cell_m);
  std::vector<double> z(static_cast<std::size_t>(w) * h);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const std::size_t k = (static_cast<std::size_t>(r) * w + c) * 2;
      const int v = (raw[k] << 8) | raw[k + 1];
      if (v > maxval) Fail(path, "row " + std::to_string(r + 1) + ": value above maxval");
      z[static_cast<std::size_t>(h - 1 - r) * w + c] = v * metres_per_unit;
    }
  return core::HeightMap(grid, std::move(z));
}

int FillNodata(std::vector<double>& z, const std::vector<std::uint8_t>& hole, int nx, int ny) {
  const std::size_t n = static_cast<std::size_t>(nx) * ny;
  if (z.size() != n || hole.size() != n)
    throw std::invalid_argument("FillNodata: sizes do not match the grid");
  std::vector<std::uint8_t> known(n);
  std::size_t holes = 0;
  for (std::size_t k = 0; k < n; ++k) {
    known[k] = !hole[k];
    holes += hole[k] != 0;
  }
  if (holes == n)
    throw std::invalid_argument("every cell is NODATA: there is no terrain to fill from");
  auto for_neighbours = [&](std::size_t k, auto&& f) {
    const int x = static_cast<int>(k % nx), y = static_cast<int>(k / nx);
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int a = x + dx, b = y + dy;
        if ((dx || dy) && a >= 0 && b >= 0 && a < nx && b < ny)
          f(static_cast<std::size_t>(b) * nx + a);
      }
  };
  // The first ring: holes beside a known cell.
  std::vector<std::size_t> ring, next;
  std::vector<std::uint8_t> queued(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    if (!hole[k]) continue;
    bool edge = false;
    for_neighbours(k, [&](std::size_t j) { edge = edge || known[j]; });
    if (edge) {
      ring.push_back(k);
      queued[k] = 1;
    }
  }
  std::vector<double> value;
  int filled = 0;
  while (!ring.empty()) {
    value.assign(ring.size(), 0.0);
    for (std::size_t i = 0; i < ring.size(); ++i) {  // from the rings before only
      double sum = 0.0;
      int count = 0;
      for_neighbours(ring[i], [&](std::size_t j) {
        if (known[j]) {
          sum += z[j];
          ++count;
        }
      });
      value[i] = sum / count;
    }
    next.clear();
    for (std::size_t i = 0; i < ring.size(); ++i) {
      z[ring[i]] = value[i];
      known[ring[i]] = 1;
      ++filled;
    }
    for (std::size_t k : ring) {
      for_neighbours(k, [&](std::size_t j) {
        if (!known[j] && !queued[j]) {
          queued[j] = 1;
          next.push_back(j);
        }
      });
    }
    ring.swap(next);
  }
  return filled;
}

namespace {

// Metres per unit of a unit's name (a CRS's linear unit or a band's unit type); 0 when unknown.
double MetresPer(std::string unit) {
  for (char& ch : unit) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (unit.empty() || unit == "m" || unit == "metre" || unit == "meter" || unit == "metres" ||
      unit == "meters")
    return 1.0;
  if (unit == "ft" || unit == "foot" || unit == "feet" || unit == "international foot")
    return 0.3048;
  if (unit == "us survey foot" || unit == "us-ft" || unit == "ftus" || unit == "foot_us" ||
      unit == "us_survey_foot") {
    return 1200.0 / 3937.0;
  }
  if (unit == "km" || unit == "kilometre" || unit == "kilometer") return 1000.0;
  return 0.0;
}

struct DatasetCloser {
  void operator()(void* ds) const { GDALClose(static_cast<GDALDatasetH>(ds)); }
};

// GDAL's errors of the calls made under it are collected (not printed) for our message.
class QuietGdal {
 public:
  QuietGdal() {
    static std::once_flag once;
    std::call_once(once, [] { GDALAllRegister(); });
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
  }
  ~QuietGdal() { CPLPopErrorHandler(); }
  QuietGdal(const QuietGdal&) = delete;
  QuietGdal& operator=(const QuietGdal&) = delete;
  static std::string Last() {
    const char* m = CPLGetLastErrorMsg();
    return m && *m ? std::string(m) : std::string("no reason given");
  }
};

}  // namespace

TerrainFile LoadGdal(const std::string& path, Nodata nodata_policy) {
  RequireTerrainFile(path);
  QuietGdal quiet;
  std::unique_ptr<void, DatasetCloser> ds(
      GDALOpenEx(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
  if (!ds) Fail(path, "GDAL cannot read it as a raster (" + QuietGdal::Last() + ")");
  GDALDatasetH h = static_cast<GDALDatasetH>(ds.get());
  const std::string format = GDALGetDriverShortName(GDALGetDatasetDriver(h));
  const int nx = GDALGetRasterXSize(h), ny = GDALGetRasterYSize(h);
  if (GDALGetRasterCount(h) < 1) Fail(path, "has no raster band");
  if (nx < 1 || ny < 1) Fail(path, "the raster is empty");
  if (static_cast<double>(nx) * ny > kMaxCells) {
    Fail(path, std::to_string(nx) + " x " + std::to_string(ny) +
                   " cells is more than 16,000,000 (gdal_translate -outsize or -tr to resample)");
  }
  double gt[6];
  if (GDALGetGeoTransform(h, gt) != CE_None) {
    Fail(path,
         "has no georeferencing (no geotransform): assign one (gdal_translate -a_ullr ULX ULY LRX "
         "LRY) or use a 16-bit PGM with terrain.cell_m");
  }
  if (gt[2] != 0.0 || gt[4] != 0.0) {
    Fail(path, "is rotated or sheared (geotransform terms " + Num(gt[2]) + ", " + Num(gt[4]) +
                   "): make it north-up first (gdalwarp in.tif out.tif)");
  }
  std::vector<std::string> notes;
  double unit = 1.0;
  if (OGRSpatialReferenceH srs = GDALGetSpatialRef(h)) {
    if (OSRIsGeographic(srs)) {
      Fail(path, std::string("is in a geographic CRS (") + OSRGetName(srs) +
                     ", degrees): reproject it to a projected CRS in metres, e.g. its UTM zone "
                     "(gdalwarp -t_srs EPSG:326NN in.tif out.tif)");
    }
    char* name = nullptr;
    unit = OSRGetLinearUnits(srs, &name);
    if (!(unit > 0.0) || !std::isfinite(unit)) Fail(path, "its CRS has no usable linear unit");
    if (unit != 1.0)
      notes.push_back("coordinates in " + std::string(name ? name : "?") + ", × " + Num(unit) +
                      " to metres");
    notes.push_back(std::string("CRS ") + OSRGetName(srs));
  } else {
    notes.push_back("no CRS: coordinates taken as metres");
  }
  const double cx = gt[1] * unit, cy = std::abs(gt[5]) * unit;
  if (!(cx > 0.0) || !(cy > 0.0))
    Fail(path, "cell size " + Num(gt[1]) + " x " + Num(gt[5]) + " is not usable");
  if (std::abs(cx - cy) > 1e-9 * cx) {
    Fail(path, "cells are " + Num(cx) + " m x " + Num(cy) +
                   " m: vantage needs square cells (gdalwarp -tr " + Num(cx) + " " + Num(cx) +
                   " in.tif out.tif)");
  }
  GDALRasterBandH band = GDALGetRasterBand(h, 1);
  const std::string units = GDALGetRasterUnitType(band);
  const double zunit = MetresPer(units);
  if (zunit == 0.0)
    Fail(path, "heights are in '" + units +
                   "': vantage reads metres or feet (set the band's unit, gdal_edit.py -units m)");
  if (units.empty())
    notes.push_back("heights without a unit: taken as metres");
  else if (zunit != 1.0)
    notes.push_back("heights in " + units + ", × " + Num(zunit) + " to metres");
  int has_scale = 0, has_offset = 0, has_nodata = 0;
  const double scale = GDALGetRasterScale(band, &has_scale),
               offset = GDALGetRasterOffset(band, &has_offset);
  const double nodata = GDALGetRasterNoDataValue(band, &has_nodata);
  std::vector<double> raw(static_cast<std::size_t>(nx) * ny);
  if (GDALRasterIO(band, GF_Read, 0, 0, nx, ny, raw.data(), nx, ny, GDT_Float64, 0, 0) != CE_None) {
    Fail(path, "GDAL could not read its heights (" + QuietGdal::Last() + ")");
  }
  const bool north_up = gt[5] < 0;  // row 0 at the top, as almost every raster is
  std::vector<double> z(raw.size());
  std::vector<std::uint8_t> hole(raw.size(), 0);
  for (int r = 0; r < ny; ++r) {
    const std::size_t row = static_cast<std::size_t>(north_up ? ny - 1 - r : r) * nx;
    for (int c = 0; c < nx; ++c) {
      const double v = raw[static_cast<std::size_t>(r) * nx + c];
      if ((has_nodata && (v == nodata || (std::isnan(nodata) && std::isnan(v)))) || std::isnan(v)) {
        hole[row + c] = 1;
        continue;
      }
      const double m = ((has_scale ? scale : 1.0) * v + (has_offset ? offset : 0.0)) * zunit;
      if (!std::isfinite(m)) {
        Fail(path, "row " + std::to_string(r + 1) + ", column " + std::to_string(c + 1) +
                       ": height not finite");
      }
      z[row + c] = m;
    }
  }
  const int filled = SettleHoles(path, z, hole, nx, ny, nodata_policy);
  const double x0 = gt[0] * unit;
  const double y0 = (north_up ? gt[3] + ny * gt[5] : gt[3]) * unit;
  std::string note;
  for (std::size_t i = 0; i < notes.size(); ++i) note += (i ? "; " : "") + notes[i];
  return {
      core::HeightMap(core::Grid2D({x0, x0 + nx * cx}, {y0, y0 + ny * cx}, cx, cx), std::move(z)),
      format, filled, note};
}

FileFormat FormatOf(const std::string& path) {
  std::string tail = path.size() >= 4 ? path.substr(path.size() - 4) : "";
  for (char& ch : tail) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return tail == ".asc" ? FileFormat::kAsc : tail == ".pgm" ? FileFormat::kPgm : FileFormat::kGdal;
}

TerrainFile LoadTerrainFile(const std::string& path, const FileOptions& o) {
  switch (FormatOf(path)) {
    case FileFormat::kAsc: {
      int filled = 0;
      core::HeightMap m = LoadAsc(path, o.nodata, &filled);
      return {std::move(m), "ESRI ASCII grid", filled, ""};
    }
    case FileFormat::kPgm:
      return {LoadPgm16(path, o.pgm_metres_per_unit, o.pgm_cell_m, o.pgm_x0, o.pgm_y0),
              "16-bit PGM", 0, ""};
    case FileFormat::kGdal:
      break;
  }
  return LoadGdal(path, o.nodata);
}

}  // namespace vantage::terrain_io
