// Picker costs on bumpy triangle grids of about 10k, 100k and 1M triangles: the first BVH
// build, a refit (what every frame change costs), one pick, one move stroke (press + release)
// and, for comparison, the scan of every vertex a stroke would need without the BVH query.
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>
#include <glm/geometric.hpp>

#include <pointanim/picker.hpp>

#include "test_meshes.hpp"
#include "views.hpp"

namespace {

using pa::picker::Vec3;

// cells x cells unit grid split into 2 * cells^2 triangles, with a gentle bump so the BVH is
// not flat.
pa::test::TestMesh bumpy_grid(uint32_t cells) {
  pa::test::TestMesh grid = pa::test::make_grid(cells, cells, 1.0f / static_cast<float>(cells),
                                                pa::test::Faces::triangles);
  for (Vec3& p : grid.positions)
    p.z = 0.05f * std::sin(9.0f * p.x) * std::cos(7.0f * p.y);
  return grid;
}

// 71 -> 10,082 triangles, 224 -> 100,352, 707 -> 999,698.
uint32_t cells_of(int64_t triangles) {
  return static_cast<uint32_t>(std::lround(std::sqrt(static_cast<double>(triangles) / 2.0)));
}

pa::camera::View top_camera() {
  return pa::test::perspective_view({0.5, 0.5, 2.0}, {0.5, 0.5, 0.0}, {0, 1, 0}, 40.0, 1000, 1000);
}

void set_labels(benchmark::State& state, const pa::test::TestMesh& grid) {
  state.counters["triangles"] = static_cast<double>(grid.topology.triangles.size());
  state.counters["vertices"] = static_cast<double>(grid.positions.size());
}

void BM_PickerBuild(benchmark::State& state) {
  const pa::test::TestMesh grid = bumpy_grid(cells_of(state.range(0)));
  for (auto _ : state) {
    state.PauseTiming();  // adjacency (OpenMesh) and the Embree device are not timed
    auto picker = std::make_unique<pa::picker::Picker>(grid.topology);
    state.ResumeTiming();
    picker->set_mesh(grid.positions, grid.positions);
    benchmark::DoNotOptimize(picker->scene_stats());
    state.PauseTiming();  // nor is the release of the scene
    picker.reset();
    state.ResumeTiming();
  }
  set_labels(state, grid);
}

void BM_PickerRefit(benchmark::State& state) {
  const pa::test::TestMesh grid = bumpy_grid(cells_of(state.range(0)));
  std::vector<Vec3> lifted = grid.positions;
  for (Vec3& p : lifted)
    p.z += 0.01f * p.x;
  pa::picker::Picker picker(grid.topology);
  picker.set_mesh(grid.positions, grid.positions);
  bool flip = false;
  for (auto _ : state) {
    picker.set_mesh(flip ? grid.positions : lifted, grid.positions);
    flip = !flip;
  }
  set_labels(state, grid);
}

void BM_PickerPick(benchmark::State& state) {
  const pa::test::TestMesh grid = bumpy_grid(cells_of(state.range(0)));
  pa::picker::Picker picker(grid.topology);
  picker.set_camera(top_camera());
  picker.set_mesh(grid.positions, grid.positions);
  uint32_t k = 0;
  for (auto _ : state) {
    const double x = 300.0 + (k * 37 % 400), y = 300.0 + (k * 53 % 400);
    benchmark::DoNotOptimize(picker.pick_pixel(x, y));
    ++k;
  }
  set_labels(state, grid);
}

// A move stroke whose brush covers about 8 cells each way (some 200 vertices) at every size.
void BM_PickerStroke(benchmark::State& state) {
  const uint32_t cells = cells_of(state.range(0));
  const pa::test::TestMesh grid = bumpy_grid(cells);
  pa::picker::Picker picker(grid.topology);
  picker.set_camera(top_camera());
  picker.set_mesh(grid.positions, grid.positions);
  picker.set_brush({pa::picker::Tool::move, 8.0 / cells, 1.0, pa::picker::Falloff::smooth});
  size_t touched = 0;
  for (auto _ : state) {
    if (!picker.press(500.0, 500.0))
      state.SkipWithError("the press missed");
    const pa::picker::StrokeResult result = picker.release(520.0, 490.0);
    touched = result.vertices.size();
    benchmark::DoNotOptimize(result.displayed.data());
  }
  set_labels(state, grid);
  state.counters["touched"] = static_cast<double>(touched);
}

// The alternative the picker avoids: the distance of every vertex to the press point.
void BM_TouchedByScan(benchmark::State& state) {
  const uint32_t cells = cells_of(state.range(0));
  const pa::test::TestMesh grid = bumpy_grid(cells);
  const glm::dvec3 centre(grid.positions[(cells / 2) * (cells + 1) + cells / 2]);
  const double radius = 8.0 / cells;
  std::vector<uint32_t> touched;
  for (auto _ : state) {
    touched.clear();
    for (uint32_t v = 0; v < grid.positions.size(); ++v) {
      if (glm::length(glm::dvec3(grid.positions[v]) - centre) < radius)
        touched.push_back(v);
    }
    benchmark::DoNotOptimize(touched.data());
  }
  set_labels(state, grid);
  state.counters["touched"] = static_cast<double>(touched.size());
}

void sizes(benchmark::internal::Benchmark* b) {
  b->Arg(10'000)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMicrosecond);
}

BENCHMARK(BM_PickerBuild)->Apply(sizes)->Iterations(5);
BENCHMARK(BM_PickerRefit)->Apply(sizes);
BENCHMARK(BM_PickerPick)->Apply(sizes);
BENCHMARK(BM_PickerStroke)->Apply(sizes);
BENCHMARK(BM_TouchedByScan)->Apply(sizes);

}  // namespace

BENCHMARK_MAIN();
