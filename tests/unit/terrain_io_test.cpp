// Terrain files through GDAL (GeoTIFF): georeferencing, units, NODATA, and the scenario's
// extent checked against the file. Each GeoTIFF is written here with GDAL's own writer from
// numbers the test chose, and read back through vantage's loader; the .asc reader (its own
// code) is the independent reading of the same numbers.
#include "common/terrain_io.hpp"

#include <gdal.h>
#include <gtest/gtest.h>
#include <ogr_srs_api.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "common/cao_inprocess.hpp"

namespace vantage {
namespace {

namespace fs = std::filesystem;
const std::string kScenarios = VANTAGE_SOURCE_DIR "/deploy/scenarios/";

std::string Temp(const std::string& name) {
  return (fs::temp_directory_path() / ("vantage_tio_" + std::to_string(getpid()) + "_" + name))
      .string();
}

struct Tiff {
  int nx = 4, ny = 3;
  double gt[6] = {500000.0, 2.0, 0.0, 4100000.0, 0.0, -2.0};  // north-up, 2 m cells
  int epsg = 32633;                                           // UTM 33N (metres); 0: no CRS
  std::string units = "m";
  GDALDataType type = GDT_Float64;
  std::optional<double> nodata, scale, offset;
  std::vector<double> values;  // the file's order: row 1 at the top
};

std::string WriteTiff(const std::string& name, const Tiff& t) {
  GDALAllRegister();
  const std::string path = Temp(name);
  GDALDriverH drv = GDALGetDriverByName("GTiff");
  GDALDatasetH ds = GDALCreate(drv, path.c_str(), t.nx, t.ny, 1, t.type, nullptr);
  EXPECT_NE(ds, nullptr);
  GDALSetGeoTransform(ds, const_cast<double*>(t.gt));
  if (t.epsg) {
    OGRSpatialReferenceH srs = OSRNewSpatialReference(nullptr);
    EXPECT_EQ(OSRImportFromEPSG(srs, t.epsg), OGRERR_NONE);
    GDALSetSpatialRef(ds, srs);
    OSRDestroySpatialReference(srs);
  }
  GDALRasterBandH band = GDALGetRasterBand(ds, 1);
  GDALSetRasterUnitType(band, t.units.c_str());
  if (t.nodata) GDALSetRasterNoDataValue(band, *t.nodata);
  if (t.scale) GDALSetRasterScale(band, *t.scale);
  if (t.offset) GDALSetRasterOffset(band, *t.offset);
  std::vector<double> v = t.values;
  EXPECT_EQ(GDALRasterIO(band, GF_Write, 0, 0, t.nx, t.ny, v.data(), t.nx, t.ny, GDT_Float64, 0, 0),
            CE_None);
  GDALClose(ds);
  return path;
}

std::string WriteAsc(const std::string& name, const Tiff& t) {
  const std::string path = Temp(name);
  std::ofstream f(path);
  f.precision(17);
  f << "ncols " << t.nx << "\nnrows " << t.ny << "\nxllcorner " << t.gt[0] << "\nyllcorner "
    << t.gt[3] + t.ny * t.gt[5] << "\ncellsize " << t.gt[1] << "\n";
  if (t.nodata) f << "NODATA_value " << *t.nodata << "\n";
  for (int r = 0; r < t.ny; ++r) {
    for (int c = 0; c < t.nx; ++c) f << t.values[r * t.nx + c] << (c + 1 < t.nx ? " " : "\n");
  }
  return path;
}

std::string Refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(GeoTiff, ReadsAsTheSameNumbersInAnAscGridDo) {
  Tiff t;
  t.nx = 37;
  t.ny = 23;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> h(-20.0, 400.0);
  for (int i = 0; i < t.nx * t.ny; ++i) t.values.push_back(h(rng));
  const std::string tif = WriteTiff("a.tif", t), asc = WriteAsc("a.asc", t);
  const terrain_io::TerrainFile f = terrain_io::LoadTerrainFile(tif, {});
  const core::HeightMap a = terrain_io::LoadAsc(asc);
  EXPECT_EQ(f.format, "GTiff");
  EXPECT_EQ(f.map.grid().nx(), 37);
  EXPECT_EQ(f.map.grid().ny(), 23);
  EXPECT_DOUBLE_EQ(f.map.grid().x().lo, 500000.0);
  EXPECT_DOUBLE_EQ(f.map.grid().y().lo, 4100000.0 - 23 * 2.0);  // the south-west corner
  EXPECT_DOUBLE_EQ(f.map.grid().y().hi, 4100000.0);
  EXPECT_EQ(f.map.grid().cell_x(), 2.0);
  EXPECT_EQ(f.map.heights(), a.heights());  // row by row, the south first, to the last bit
  EXPECT_EQ(f.map.At(0, 22), t.values[0]);  // the file's first value is the north-west cell
  EXPECT_NE(f.notes.find("UTM zone 33N"), std::string::npos) << f.notes;
  fs::remove(tif);
  fs::remove(asc);
}

TEST(GeoTiff, FeetBecomeMetresAndScaleAndOffsetApply) {
  Tiff t;
  t.epsg = 2263;  // NAD83 / New York Long Island (ftUS)
  t.units = "ft";
  t.values = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
  const terrain_io::TerrainFile f = terrain_io::LoadGdal(WriteTiff("ft.tif", t));
  const double us_ft = 1200.0 / 3937.0;
  EXPECT_NEAR(f.map.grid().cell_x(), 2.0 * us_ft, 1e-12);
  EXPECT_NEAR(f.map.grid().x().lo, 500000.0 * us_ft, 1e-6);
  EXPECT_NEAR(f.map.At(1, 2), 1 * 0.3048, 1e-12);  // top row, second column
  EXPECT_NEAR(f.map.At(3, 0), 11 * 0.3048, 1e-12);

  Tiff s;
  s.type = GDT_Int16;
  s.scale = 0.1;
  s.offset = -5.0;
  s.values = {100, 200, 300, 400, 0, 0, 0, 0, 1, 2, 3, 4};
  const terrain_io::TerrainFile g = terrain_io::LoadGdal(WriteTiff("scaled.tif", s));
  EXPECT_NEAR(g.map.At(0, 2), 100 * 0.1 - 5.0, 1e-12);
  EXPECT_NEAR(g.map.At(3, 0), 4 * 0.1 - 5.0, 1e-12);
  fs::remove(Temp("ft.tif"));
  fs::remove(Temp("scaled.tif"));
}

TEST(GeoTiff, RefusesWhatCannotBeReadAsMetresOnASquareGrid) {
  Tiff base;
  base.values.assign(12, 1.0);
  auto refusal = [&](Tiff t, const std::string& name) {
    const std::string p = WriteTiff(name, t);
    const std::string why = Refusal([&] { terrain_io::LoadGdal(p); });
    fs::remove(p);
    return why;
  };
  Tiff geo = base;
  geo.epsg = 4326;
  geo.gt[0] = 10.0;
  geo.gt[1] = 0.001;
  geo.gt[3] = 45.0;
  geo.gt[5] = -0.001;
  EXPECT_NE(refusal(geo, "geo.tif").find("geographic CRS (WGS 84, degrees)"), std::string::npos);
  Tiff rot = base;
  rot.gt[2] = 0.5;
  EXPECT_NE(refusal(rot, "rot.tif").find("rotated or sheared"), std::string::npos);
  Tiff rect = base;
  rect.gt[5] = -3.0;
  EXPECT_NE(refusal(rect, "rect.tif").find("cells are 2 m x 3 m: vantage needs square cells"),
            std::string::npos);
  Tiff bad_units = base;
  bad_units.units = "furlong";
  EXPECT_NE(refusal(bad_units, "u.tif").find("heights are in 'furlong'"), std::string::npos);
  const std::string junk = Temp("junk.tif");
  std::ofstream(junk) << "not a raster";
  const std::string why = Refusal([&] { terrain_io::LoadTerrainFile(junk, {}); });
  EXPECT_NE(why.find(junk + ": GDAL cannot read it as a raster"), std::string::npos) << why;
  fs::remove(junk);
}

TEST(GeoTiff, NodataIsRefusedNamingTheFirstHoleOrFilledFromItsNeighbours) {
  Tiff t;
  t.nx = 3;
  t.ny = 3;
  t.nodata = -9999;
  t.values = {1, 2,     3,  //
              4, -9999, 6, 7, 8, 10};
  const std::string p = WriteTiff("hole.tif", t);
  EXPECT_NE(Refusal([&] {
              terrain_io::LoadGdal(p);
            }).find("1 of 9 cells are NODATA (the first at row 2, column 2 from the top left)"),
            std::string::npos);
  const terrain_io::TerrainFile f = terrain_io::LoadGdal(p, terrain_io::Nodata::kFill);
  EXPECT_EQ(f.nodata_filled, 1);
  EXPECT_DOUBLE_EQ(f.map.At(1, 1),
                   (1 + 2 + 3 + 4 + 6 + 7 + 8 + 10) / 8.0);  // the mean of its 8 neighbours
  // The .asc reader settles holes the same way.
  const std::string asc = WriteAsc("hole.asc", t);
  int filled = 0;
  EXPECT_EQ(terrain_io::LoadAsc(asc, terrain_io::Nodata::kFill, &filled).heights(),
            f.map.heights());
  EXPECT_EQ(filled, 1);
  t.values.assign(9, -9999);
  const std::string all = WriteTiff("all.tif", t);
  EXPECT_NE(Refusal([&] {
              terrain_io::LoadGdal(all, terrain_io::Nodata::kFill);
            }).find("every cell is NODATA"),
            std::string::npos);
  for (const auto& f2 : {p, asc, all}) fs::remove(f2);
}

TEST(FillNodata, RingByRingFromTheKnownCellsOnly) {
  // A 5 x 5 hole in a 9 x 9 grid: the first ring takes means of known cells only, the next
  // ring means of the first ring's values (and known cells beside it).
  const int n = 9;
  std::vector<double> z(n * n);
  std::vector<std::uint8_t> hole(n * n, 0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> h(0.0, 1.0);
  for (auto& v : z) v = h(rng);
  for (int y = 2; y < 7; ++y)
    for (int x = 2; x < 7; ++x) hole[y * n + x] = 1, z[y * n + x] = 1e9;
  std::vector<double> filled = z;
  EXPECT_EQ(terrain_io::FillNodata(filled, hole, n, n), 25);
  // The corner (2, 2) of the hole: known neighbours (1,1), (2,1), (3,1), (1,2), (1,3).
  auto at = [&](const std::vector<double>& v, int x, int y) { return v[y * n + x]; };
  EXPECT_DOUBLE_EQ(at(filled, 2, 2),
                   (at(z, 1, 1) + at(z, 2, 1) + at(z, 3, 1) + at(z, 1, 2) + at(z, 1, 3)) / 5.0);
  // The centre: the mean of the eight cells of the second ring around it.
  double ring = 0.0;
  for (int y = 3; y <= 5; ++y)
    for (int x = 3; x <= 5; ++x) {
      if (x != 4 || y != 4) ring += at(filled, x, y);
    }
  EXPECT_DOUBLE_EQ(at(filled, 4, 4), ring / 8.0);
  // Every filled value lies within the known values' range (each is a mean of earlier ones).
  const double lo = *std::min_element(z.begin(), z.end()), hi = 1.0;
  for (int k = 0; k < n * n; ++k) {
    if (hole[k]) {
      EXPECT_TRUE(filled[k] >= lo && filled[k] <= hi) << k;
    }
  }
  // Order-free: the transposed grid fills to the transposed values.
  std::vector<double> zt(n * n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) zt[x * n + y] = z[y * n + x];
  std::vector<std::uint8_t> ht(n * n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) ht[x * n + y] = hole[y * n + x];
  terrain_io::FillNodata(zt, ht, n, n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) EXPECT_DOUBLE_EQ(zt[x * n + y], filled[y * n + x]);
}

// The shipped two-hills grid as a GeoTIFF: the mission flies the same, to the byte.
TEST(GeoTiff, AMissionOverAGeoTiffIsTheMissionOverTheSameAscGrid) {
  const core::HeightMap asc = terrain_io::LoadAsc(kScenarios + "terrain/two_hills.asc");
  Tiff t;
  t.nx = asc.grid().nx();
  t.ny = asc.grid().ny();
  t.epsg = 0;
  t.gt[0] = asc.grid().x().lo;
  t.gt[1] = asc.grid().cell_x();
  t.gt[3] = asc.grid().y().hi;
  t.gt[5] = -asc.grid().cell_x();
  for (int r = 0; r < t.ny; ++r)
    for (int c = 0; c < t.nx; ++c) t.values.push_back(asc.At(c, t.ny - 1 - r));
  const std::string tif = WriteTiff("two_hills.tif", t);
  auto run = [&](const std::string& file, const std::string& out) {
    const config::Scenario s = config::LoadScenarioFile(
        kScenarios + "example_terrain_file.yaml", {"run.iterations=25", "terrain.file=" + file});
    mission::RunCaoInProcess(s, out, nullptr);
    std::ifstream in(out + "/cao_metrics.csv");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  const std::string a = run(kScenarios + "terrain/two_hills.asc", Temp("run_asc"));
  const std::string b = run(tif, Temp("run_tif"));
  EXPECT_GT(a.size(), 1000u);
  EXPECT_EQ(a, b);
  fs::remove_all(Temp("run_asc"));
  fs::remove_all(Temp("run_tif"));
  fs::remove(tif);
}

TEST(TerrainFileScenario, AGivenExtentOrCellSizeMustBeTheFilesAndUnsetTakesTheFiles) {
  const std::string base = kScenarios + "example_terrain_file.yaml";
  auto load = [&](std::vector<std::string> sets) {
    const config::Scenario s = config::LoadScenarioFile(base, sets);
    return mission::CaoTerrain(s).grid();
  };
  const core::Grid2D g = load({});
  EXPECT_EQ(g.x().lo, 0.0);
  EXPECT_EQ(g.x().hi, 10.0);
  EXPECT_EQ(g.cell_x(), 0.25);
  EXPECT_EQ(load({"terrain.x_m=[0, 10]", "terrain.y_m=[0, 10]", "terrain.cell_m=0.25"}).nx(), 40);
  const std::string x = Refusal([&] { load({"terrain.x_m=[0, 12]"}); });
  EXPECT_NE(x.find("terrain.x_m: [0, 12]: the terrain file " + kScenarios +
                   "terrain/two_hills.asc covers [0, 10] m"),
            std::string::npos)
      << x;
  const std::string c = Refusal([&] { load({"terrain.cell_m=0.5"}); });
  EXPECT_NE(c.find("terrain.cell_m: 0.5: the terrain file"), std::string::npos) << c;
  EXPECT_NE(c.find("has cells of 0.25 m"), std::string::npos) << c;
  // The effective scenario leaves them unset, and reads back to itself.
  const config::Scenario s = config::LoadScenarioFile(base);
  EXPECT_NE(s.yaml.find("x_m: ~"), std::string::npos) << s.yaml;
  EXPECT_EQ(config::LoadScenarioText(s.yaml, "again.yaml").yaml, s.yaml);
  const std::string n = Refusal([&] { config::LoadScenarioFile(base, {"terrain.nodata=guess"}); });
  EXPECT_NE(n.find("terrain.nodata: guess: must be one of: refuse, fill"), std::string::npos) << n;
}

}  // namespace
}  // namespace vantage
