#include "common/terrain_io.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace vantage::terrain_io {
namespace {
// As config::kMaxTerrainCells: a terrain of more cells is refused on load.
constexpr double kMaxCells = 16e6;


[[noreturn]] void Fail(const std::string& path, const std::string& why) {
  throw std::invalid_argument(path + ": " + why);
}

}  // namespace

core::HeightMap LoadAsc(const std::string& path) {
  std::ifstream in(path);
  if (!in) Fail(path, "cannot open the terrain file");
  std::map<std::string, double> header;
  std::string key;
  // Header lines: "key value"; the first token that parses as a number starts the data.
  while (in >> key) {
    std::string lower;
    for (char ch : key) lower.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(ch))));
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
  if (header.count("xllcorner")) x0 = header["xllcorner"];
  else if (header.count("xllcenter")) x0 = header["xllcenter"] - cell / 2;
  else Fail(path, "header lacks xllcorner or xllcenter");
  if (header.count("yllcorner")) y0 = header["yllcorner"];
  else if (header.count("yllcenter")) y0 = header["yllcenter"] - cell / 2;
  else Fail(path, "header lacks yllcorner or yllcenter");
  const int cols = static_cast<int>(nc), rows = static_cast<int>(nr);
  const bool has_nodata = header.count("nodata_value") > 0;
  const double nodata = has_nodata ? header["nodata_value"] : 0.0;
  const core::Grid2D grid({x0, x0 + cols * cell}, {y0, y0 + rows * cell}, cell, cell);
  std::vector<double> z(static_cast<std::size_t>(cols) * rows);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      std::string token;
      if (!(in >> token)) {
        Fail(path, "data ends at row " + std::to_string(r + 1) + ", column " + std::to_string(c + 1) + " of " +
                       std::to_string(rows) + " x " + std::to_string(cols));
      }
      double v;
      try {
        std::size_t used = 0;
        v = std::stod(token, &used);
        if (used != token.size()) throw std::invalid_argument(token);
      } catch (const std::exception&) {
        Fail(path, "row " + std::to_string(r + 1) + ", column " + std::to_string(c + 1) + ": '" + token +
                       "' is not a number");
      }
      if (has_nodata && v == nodata) {
        Fail(path, "row " + std::to_string(r + 1) + ", column " + std::to_string(c + 1) +
                       " is NODATA; fill the hole before using the terrain");
      }
      if (!std::isfinite(v)) Fail(path, "row " + std::to_string(r + 1) + ": height not finite");
      z[static_cast<std::size_t>(rows - 1 - r) * cols + c] = v;  // the file's first row is the north
    }
  }
  std::string extra;
  if (in >> extra) Fail(path, "more values than nrows x ncols (" + extra + " ...)");
  return core::HeightMap(grid, std::move(z));
}

core::HeightMap LoadPgm16(const std::string& path, double metres_per_unit, double cell_m, double x0, double y0) {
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
  if (static_cast<double>(w) * h > kMaxCells) Fail(path, "PGM width x height is more than 16,000,000 cells");
  if (maxval <= 255 || maxval > 65535) {
    Fail(path, "maxval " + std::to_string(maxval) + ": a 16-bit height map needs 256..65535");
  }
  std::vector<unsigned char> raw(static_cast<std::size_t>(w) * h * 2);
  in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size()));
  if (in.gcount() != static_cast<std::streamsize>(raw.size())) {
    Fail(path, "PGM data is " + std::to_string(in.gcount()) + " bytes, expected " + std::to_string(raw.size()));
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

core::HeightMap LoadTerrainFile(const std::string& path, double metres_per_unit, double cell_m, double x0, double y0) {
  auto ends = [&](const char* suffix) {
    const std::string s(suffix);
    return path.size() >= s.size() && path.compare(path.size() - s.size(), s.size(), s) == 0;
  };
  if (ends(".asc")) return LoadAsc(path);
  if (ends(".pgm")) return LoadPgm16(path, metres_per_unit, cell_m, x0, y0);
  Fail(path, "terrain files must end in .asc (ESRI ASCII grid) or .pgm (16-bit PGM)");
}

}  // namespace vantage::terrain_io
