// Time per CAO iteration for M = 4, 10, 20, 40 robots on a 20 m × 20 m terrain of 100 × 100
// cells: the visibility of every robot (the simulator's share) and the optimiser's step (least
// squares over 2L measurements of L = 6M + 1 terms, N = 6M candidates, the coordinator's
// share), separately.
#include <benchmark/benchmark.h>
#include <gdal.h>
#include <gdal_alg.h>

#include <map>
#include <memory>
#include <random>
#include <string>

#include "common/core/cao.hpp"
#include "common/core/cao_world.hpp"
#include "common/core/visibility.hpp"

namespace vantage::core {
namespace {

HeightMap Terrain() {
  TerrainSpec t;
  t.kind = TerrainSpec::Kind::kUnevenBoxes;
  t.x = {0, 20};
  t.y = {0, 20};
  t.cell_m = 0.2;
  t.obstacles = 15;
  t.height_m = 2.0;
  t.min_size_m = 0.8;
  t.max_size_m = 2.5;
  return GenerateTerrain(t);
}

Configuration Team(int m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(1.0, 19.0), z(1.5, 2.0);
  Configuration x;
  for (int i = 0; i < m; ++i) x.emplace_back(u(rng), u(rng), z(rng));
  return x;
}

void BM_Visibility(benchmark::State& state) {
  const HeightMap t = Terrain();
  std::mt19937_64 rng(1);
  const Configuration x = Team(static_cast<int>(state.range(0)), rng);
  const auto method = state.range(1) ? VisibilityMethod::kSweep : VisibilityMethod::kExact;
  std::vector<int> cells;
  for (auto _ : state) {
    for (const Vec3& p : x) {
      VisibleCells(t, p, kUnlimitedRange, &cells, method);
      benchmark::DoNotOptimize(cells.data());
    }
  }
  state.SetLabel(std::string("all robots' line-of-sight to 10^4 cells (uneven boxes, columns), ") +
                 (method == VisibilityMethod::kSweep ? "sweep" : "exact walk"));
}
BENCHMARK(BM_Visibility)
    ->Args({4, 0})
    ->Args({10, 0})
    ->Args({20, 0})
    ->Args({40, 0})
    ->Args({4, 1})
    ->Args({10, 1})
    ->Unit(benchmark::kMillisecond);

// Real-size relief: fractal terrain of n × n cells of 0.5 m (relief 40 m over 0.5 km at n =
// 1000), the robots 10–60 m above it, read as triangles; every robot's visibility, exact walk
// or sweep.
HeightMap Relief(int n) {
  TerrainSpec t;
  t.kind = TerrainSpec::Kind::kFractal;
  t.x = {0, 0.5 * n};
  t.y = {0, 0.5 * n};
  t.cell_m = 0.5;
  t.height_m = 0.04 * n;
  t.min_size_m = 1.0;
  t.max_size_m = 0.25 * n;
  t.surface = SurfaceModel::kTriangles;
  return GenerateTerrain(t);
}

void BM_VisibilityAtScale(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), m = static_cast<int>(state.range(1));
  const auto method = state.range(2) ? VisibilityMethod::kSweep : VisibilityMethod::kExact;
  static std::map<int, HeightMap> terrains;
  auto it = terrains.find(n);
  if (it == terrains.end()) it = terrains.emplace(n, Relief(n)).first;
  const HeightMap& t = it->second;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 0.5 * n), up(0.01 * n, 0.06 * n);
  Configuration x;
  for (int i = 0; i < m; ++i) {
    const double px = u(rng), py = u(rng);
    x.emplace_back(px, py, t.SurfaceAt(px, py) + up(rng));
  }
  std::vector<int> cells;
  for (auto _ : state) {
    for (const Vec3& p : x) {
      VisibleCells(t, p, kUnlimitedRange, &cells, method);
      benchmark::DoNotOptimize(cells.data());
    }
  }
  state.SetLabel(std::to_string(m) + " robots, " + std::to_string(n * n) + " cells, " +
                 (method == VisibilityMethod::kSweep ? "sweep" : "exact"));
}
BENCHMARK(BM_VisibilityAtScale)
    ->Args({100, 4, 0})
    ->Args({100, 4, 1})
    ->Args({372, 10, 1})
    ->Args({1000, 10, 1})
    ->Unit(benchmark::kMillisecond);

// GDAL's viewshed (GDALViewshedGenerate, Wang et al.'s reference planes, as `gdal_viewshed`
// does; Debian's libgdal) beside vantage's sweep on the same relief and robots: each robot at a
// cell centre (GDAL puts its observer there), its height above the ground there, the result
// into GDAL's in-memory driver. Counters: the share of cells where GDAL and vantage's exact walk
// (n = 100) or sweep (larger n) decide differently, over every robot.
struct GdalRelief {
  GDALDatasetH ds = nullptr;
  ~GdalRelief() {
    if (ds) GDALClose(ds);
  }
};

void BM_GdalViewshed(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), m = static_cast<int>(state.range(1));
  const bool gdal = state.range(2) != 0;
  const HeightMap t = Relief(n);
  const Grid2D& g = t.grid();
  GDALAllRegister();
  GdalRelief rel;
  rel.ds = GDALCreate(GDALGetDriverByName("MEM"), "", n, n, 1, GDT_Float64, nullptr);
  double gt[6] = {g.x().lo, g.cell_x(), 0.0, g.y().hi, 0.0, -g.cell_x()};
  GDALSetGeoTransform(rel.ds, gt);
  std::vector<double> north_first(static_cast<std::size_t>(n) * n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c)
      north_first[static_cast<std::size_t>(r) * n + c] = t.At(c, n - 1 - r);
  GDALRasterBandH band = GDALGetRasterBand(rel.ds, 1);
  if (GDALRasterIO(band, GF_Write, 0, 0, n, n, north_first.data(), n, n, GDT_Float64, 0, 0) !=
      CE_None) {
    state.SkipWithError("GDAL could not write the relief");
    return;
  }
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> cell(0, n / 2 - 1);
  std::uniform_real_distribution<double> up(0.01 * n, 0.06 * n);
  Configuration x;
  std::vector<double> above;
  for (int i = 0; i < m; ++i) {
    const int cx = cell(rng), cy = cell(rng);
    above.push_back(up(rng));
    x.emplace_back(g.CentreX(cx), g.CentreY(cy), t.At(cx, cy) + above.back());
  }
  auto viewshed = [&](int i) {
    return GDALViewshedGenerate(band, "MEM", "", nullptr, x[i].x(), x[i].y(), above[i], 0.0, 255.0,
                                0.0, 0.0, 0.0, 0.0, GVM_Edge, 0.0, nullptr, nullptr, GVOT_NORMAL,
                                nullptr);
  };
  // Agreement, once: GDAL against vantage's exact walk (10^4 cells) or sweep.
  const VisibilityMethod ours = n <= 100 ? VisibilityMethod::kExact : VisibilityMethod::kSweep;
  std::int64_t differ = 0, total = 0;
  std::vector<int> cells;
  std::vector<unsigned char> out(static_cast<std::size_t>(n) * n);
  for (int i = 0; i < m; ++i) {
    GDALDatasetH v = viewshed(i);
    if (!v || GDALGetRasterXSize(v) != n || GDALGetRasterYSize(v) != n ||
        GDALRasterIO(GDALGetRasterBand(v, 1), GF_Read, 0, 0, n, n, out.data(), n, n, GDT_Byte, 0,
                     0) != CE_None) {
      if (v) GDALClose(v);
      state.SkipWithError("GDALViewshedGenerate gave no full-size raster");
      return;
    }
    GDALClose(v);
    VisibleCells(t, x[i], kUnlimitedRange, &cells, ours);
    std::vector<unsigned char> mine(out.size(), 0);
    for (int k : cells) mine[k] = 1;
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) {
        if (c == static_cast<int>((x[i].x() - g.x().lo) / g.cell_x()) &&
            n - 1 - r == static_cast<int>((x[i].y() - g.y().lo) / g.cell_x())) {
          continue;  // the observer's own cell: GDAL marks it visible, vantage sees it from
                     // straight above
        }
        differ += (out[static_cast<std::size_t>(r) * n + c] == 255) !=
                  (mine[static_cast<std::size_t>(n - 1 - r) * n + c] != 0);
        ++total;
      }
  }
  for (auto _ : state) {
    for (int i = 0; i < m; ++i) {
      if (gdal) {
        GDALDatasetH v = viewshed(i);
        benchmark::DoNotOptimize(v);
        GDALClose(v);
      } else {
        VisibleCells(t, x[i], kUnlimitedRange, &cells, VisibilityMethod::kSweep);
        benchmark::DoNotOptimize(cells.data());
      }
    }
  }
  state.counters["differ_%"] = 100.0 * static_cast<double>(differ) / static_cast<double>(total);
  state.SetLabel(std::to_string(m) + " robots, " + std::to_string(n * n) + " cells, " +
                 (gdal ? "GDAL viewshed" : "vantage sweep") + "; differ_%: GDAL vs vantage " +
                 (ours == VisibilityMethod::kExact ? "exact" : "sweep"));
}
BENCHMARK(BM_GdalViewshed)
    ->Args({100, 4, 1})
    ->Args({100, 4, 0})
    ->Args({372, 10, 1})
    ->Args({372, 10, 0})
    ->Args({1000, 10, 1})
    ->Args({1000, 10, 0})
    ->Unit(benchmark::kMillisecond);

// The coverage ceiling before the first iteration: the paper-sized uneven boxes (z_max 1 m
// under boxes up to 2 m), and the relief with z_max 5 m below its top (the peaks are tried from
// viewpoints) at 10^4, 1.4·10^5 and 10^6 cells.
void BM_Ceiling(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const HeightMap t = n == 0 ? Terrain() : Relief(n);
  const double z_max = n == 0 ? 1.0 : t.max_height() - 5.0;
  for (auto _ : state)
    benchmark::DoNotOptimize(VisibilityCeiling(t, z_max, 0.1, kUnlimitedRange, 4));
  state.SetLabel(n == 0 ? "uneven boxes, 10^4 cells"
                        : "relief, " + std::to_string(n * n) + " cells");
}
BENCHMARK(BM_Ceiling)->Arg(0)->Arg(100)->Arg(372)->Arg(1000)->Unit(benchmark::kMillisecond);

void BM_CaoStep(benchmark::State& state) {
  const int m = static_cast<int>(state.range(0));
  OptimizerParams p;
  p.area_x = {0, 20};
  p.area_y = {0, 20};
  p.z_max = 2.0;
  auto opt = MakeOptimizer(p, m);
  std::mt19937_64 rng(2);
  Feasibility f;
  f.d_r = 0.1;
  f.move = [](int, const Vec3&, const Vec3&) { return true; };
  Configuration x = Team(m, rng);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < 2 * (6 * m + 1); ++k) {  // fill the window: 2L measurements
    opt->Observe(x, g(rng));
    x = opt->Next(x, f, rng).next;
  }
  for (auto _ : state) {
    opt->Observe(x, g(rng));
    benchmark::DoNotOptimize(opt->Next(x, f, rng));
  }
  state.SetLabel("least squares (2L x L) + N candidates");
}
BENCHMARK(BM_CaoStep)->Arg(4)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vantage::core

BENCHMARK_MAIN();
