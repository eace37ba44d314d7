// Speed of the angle-aware core on the paper's set-up (l = 10⁴ cells, three drones).
// Figures go in docs/speed.md; nothing here is asserted.
#include <benchmark/benchmark.h>

#include <random>

#include "common/core/angle_aware.hpp"
#include "common/core/capture.hpp"
#include "common/core/exact_field.hpp"
#include "tests/unit/paper_setup.hpp"

namespace vantage::core {
namespace {

// ψ after 40 s of the paper's run would need the whole mission; a field decayed under a few
// fixed cameras has the same cost profile (every cell non-zero, smooth holes).
CompressedImportance MidMissionField(const AngleAwareSetup& s) {
  CompressedImportance psi = MakeInitialImportance(s);
  for (int k = 0; k < 200; ++k) psi.Fold(s.starts, 0.1, 5.0, 0.05);
  return psi;
}

void BM_AgentStep(benchmark::State& state) {
  const AngleAwareSetup s = vantage::testing::PaperSetup();
  const CompressedImportance psi = MidMissionField(s);
  AngleAwareAgentCore agent(s, 1);
  const std::vector<Peer> peers = {{2, s.starts[1]}, {3, s.starts[2]}};
  const std::vector<Vec2> obstacles = {s.starts[1], s.starts[2]};
  const PsiPatch patch = psi.Cut(psi.grid().WindowAround(s.starts[0], PatchRadius(s)));
  Vec2 p = s.starts[0] + Vec2(0.05, 0.03);
  for (auto _ : state) {
    const ControlResult r = agent.Step(p, peers, obstacles, patch.view());
    benchmark::DoNotOptimize(r);
  }
  state.SetLabel("xi terms over ~1,250 cells + QP (8)");
}
BENCHMARK(BM_AgentStep);

void BM_SmallQpSolve(benchmark::State& state) {
  SmallQp qp;
  qp.weight = Vec3(1e-4, 1e-4, 1.0);
  qp.Add(Vec3(0.8, -0.3, -1.0), 0.2, 0);  // binding coverage row
  qp.Add(Vec3(1, 0, 0), -0.5, 1);
  qp.Add(Vec3(-1, 0, 0), -0.5, 1);
  qp.Add(Vec3(0, 1, 0), -0.5, 1);
  qp.Add(Vec3(0, -1, 0), -0.5, 1);
  qp.Add(Vec3(1.2, 0.4, 0), -0.1, 2);
  qp.Add(Vec3(-0.6, 1.0, 0), -0.3, 2);
  for (auto _ : state) benchmark::DoNotOptimize(SolveSmallQp(qp));
}
BENCHMARK(BM_SmallQpSolve);

void BM_CoordinatorFold(benchmark::State& state) {
  const AngleAwareSetup s = vantage::testing::PaperSetup();
  CompressedImportance psi = MakeInitialImportance(s);
  std::vector<Vec2> cams = s.starts;
  for (auto _ : state) {
    psi.Fold(cams, 0.1, 5.0, 0.05);
    benchmark::DoNotOptimize(psi.psi().data());
  }
  state.SetLabel("psi update, l = 10^4, 3 drones, windowed (exact)");
}
BENCHMARK(BM_CoordinatorFold);

void BM_CoordinatorFoldEveryCell(benchmark::State& state) {
  const AngleAwareSetup s = vantage::testing::PaperSetup();
  CompressedImportance psi = MakeInitialImportance(s);
  for (auto _ : state) {
    psi.FoldEveryCell(s.starts, 0.1, 5.0, 0.05);
    benchmark::DoNotOptimize(psi.psi().data());
  }
  state.SetLabel("the same by a sweep of every cell");
}
BENCHMARK(BM_CoordinatorFoldEveryCell);

void BM_CoordinatorTick(benchmark::State& state) {
  // Everything the coordinator does per tick: J, J_near ×3, fold, three patches.
  const AngleAwareSetup s = vantage::testing::PaperSetup();
  AngleAwareCoordinatorCore c(s);
  const std::vector<Peer> live = {{1, s.starts[0]}, {2, s.starts[1]}, {3, s.starts[2]}};
  CoordinatorTick out;
  for (auto _ : state) {
    double j = c.J();
    c.Tick(live, &out);
    for (const Vec2& p : s.starts) benchmark::DoNotOptimize(c.PatchAround(p));
    benchmark::DoNotOptimize(j);
  }
}
BENCHMARK(BM_CoordinatorTick);

void BM_InitialCompression(benchmark::State& state) {
  const AngleAwareSetup s = vantage::testing::PaperSetup();
  for (auto _ : state) benchmark::DoNotOptimize(MakeInitialImportance(s));
  state.SetLabel("psi(0) of (6) over m = 1.5*10^7 cells");
}
BENCHMARK(BM_InitialCompression)->Unit(benchmark::kMillisecond);

void BM_ExactFieldTick(benchmark::State& state) {
  // Exact mode: terms of (5) for three drones and the fold of φ over m = 1.5·10⁷ cells.
  const AngleAwareSetup s = vantage::testing::PaperSetup();
  const VirtualField f(s.target, s.altitude_m);
  ExactImportance phi(f, 1.0f);
  std::vector<Peer> drones = {{1, s.starts[0]}, {2, s.starts[1]}, {3, s.starts[2]}};
  std::vector<CoverageTerms> terms;
  int k = 0;
  for (auto _ : state) {
    // Drift the drones a little each tick, as in flight.
    for (auto& d : drones) d.p += Vec2(0.01 * std::sin(0.1 * k), 0.01 * std::cos(0.1 * k));
    phi.Step(drones, s.controller.coverage, s.dt_s, &terms);
    benchmark::DoNotOptimize(terms.data());
    ++k;
  }
  state.counters["cells_per_tick"] =
      static_cast<double>(terms[0].cells + terms[1].cells + terms[2].cells);
  state.counters["MB"] = phi.memory_bytes() / 1e6;
  state.SetLabel("phi over m = 1.5*10^7 cells, 3 drones");
}
BENCHMARK(BM_ExactFieldTick)->Unit(benchmark::kMillisecond);

// One camera image of the paper's target (the default scene: relief and four blocks, 2 m × 2 m ×
// 0.5 m) from a drone at 1 m, nadir, 80° wide: the renderer's cost per image at 640 × 480 and at
// 1, 2 and 4 Mpixel (4:3). Argument: the image width.
void BM_RenderImage(benchmark::State& state) {
  std::mt19937_64 rng(1);
  const Scene scene(Box3{{-1, 1}, {-1, 1}, {0, 0.5}}, SceneSpec{}, rng);
  const int w = static_cast<int>(state.range(0)), h = w * 3 / 4;
  const PinholeCamera cam = PinholeCamera::FromFov(w, h, 80.0 * 3.14159265358979323846 / 180.0);
  const CameraPose pose = CameraPose::Nadir(Vec3(0.3, -0.2, 1.0));
  GreyImage img;
  for (auto _ : state) {
    Render(scene, cam, pose, RenderOptions{}, &img);
    benchmark::DoNotOptimize(img.pixels.data());
  }
  state.counters["Mpixel"] = w * h / 1e6;
}
BENCHMARK(BM_RenderImage)->Arg(640)->Arg(1155)->Arg(1633)->Arg(2309)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vantage::core

BENCHMARK_MAIN();
