// Layer bind and evaluate on generated tubes of 10k, 100k and 1M vertices: a dense layer (every
// vertex offset in every key) and a layer whose keys touch 5% of the vertices as one connected
// patch. Each evaluate is the full per-frame path: relax, normals, frames, interpolation, add.
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>

#include <pointanim/deformer.hpp>

#include "test_meshes.hpp"

namespace {

using pa::deformer::Layer;
using pa::deformer::Vec3;
using pa::deformer::WorldEdit;

// Tube shapes: rings x segments.
struct Shape {
  uint32_t rings;
  uint32_t segments;
};
Shape shape_for(int64_t vertices) {
  switch (vertices) {
    case 10'000:
      return {100, 100};
    case 100'000:
      return {400, 250};
    default:
      return {1000, 1000};
  }
}

enum class Coverage { none, dense, patch };

// A mesh, its bent pose (the "skinned" input), and layers with four keys (frames 0, 10, 20, 30).
struct Scene {
  Shape shape;
  pa::test::TestMesh mesh;
  std::vector<Vec3> skinned;
  std::unique_ptr<Layer> empty;
  std::unique_ptr<Layer> dense;
  std::unique_ptr<Layer> patch;
  uint32_t patch_vertices = 0;
};

// The vertices of a patch of about `fraction` of the tube: a block of rings x segments,
// shifted a little per key so the keys overlap but differ.
std::vector<uint32_t> patch_of(const Shape& shape, double fraction, uint32_t shift) {
  const double side = std::sqrt(fraction);
  const auto rings = static_cast<uint32_t>(std::lround(side * shape.rings));
  const auto segments = static_cast<uint32_t>(std::lround(side * shape.segments));
  const uint32_t ring0 = (shape.rings - rings) / 2 + shift;
  const uint32_t segment0 = (shape.segments - segments) / 2 + shift;
  std::vector<uint32_t> vertices;
  for (uint32_t r = ring0; r < ring0 + rings; ++r) {
    for (uint32_t s = segment0; s < segment0 + segments; ++s) {
      vertices.push_back(r * shape.segments + s);
    }
  }
  return vertices;
}

std::unique_ptr<Layer> make_layer(const Scene& scene, Coverage coverage) {
  auto layer = std::make_unique<Layer>(scene.mesh.topology);
  layer->bind(scene.mesh.positions);
  if (coverage == Coverage::none)
    return layer;
  const uint32_t n = static_cast<uint32_t>(scene.skinned.size());
  for (uint32_t k = 0; k < 4; ++k) {
    WorldEdit edit;
    edit.frame = static_cast<int32_t>(10 * k);
    if (coverage == Coverage::dense) {
      for (uint32_t v = 0; v < n; ++v)
        edit.vertices.push_back(v);
    } else {
      edit.vertices = patch_of(scene.shape, 0.05, 2 * k);
    }
    const float amount = 0.01f * static_cast<float>(k + 1);
    for (uint32_t v : edit.vertices) {
      edit.displayed.push_back(scene.skinned[v] + Vec3(amount, -0.5f * amount,
                                                       0.25f * amount * static_cast<float>(v % 3)));
    }
    layer->apply_edit(edit, scene.skinned);
  }
  return layer;
}

Scene& scene_for(int64_t vertices) {
  static std::map<int64_t, std::unique_ptr<Scene>> scenes;
  auto& slot = scenes[vertices];
  if (!slot) {
    slot = std::make_unique<Scene>();
    Scene& s = *slot;
    s.shape = shape_for(vertices);
    const float length = 8.0f;
    s.mesh = pa::test::make_tube(s.shape.rings, s.shape.segments, 1.0f, length);
    s.skinned = pa::test::bend_positions(s.mesh.positions, pa::test::Bend{length / 2, 1.2f, 2.0f});
  }
  return *slot;
}

Layer& layer_for(int64_t vertices, Coverage coverage) {
  Scene& s = scene_for(vertices);
  std::unique_ptr<Layer>& layer = coverage == Coverage::none    ? s.empty
                                  : coverage == Coverage::dense ? s.dense
                                                                : s.patch;
  if (!layer)
    layer = make_layer(s, coverage);
  return *layer;
}

void set_counters(benchmark::State& state, const Scene& scene) {
  state.counters["vertices"] = static_cast<double>(scene.skinned.size());
  state.counters["vertices/s"] = benchmark::Counter(static_cast<double>(scene.skinned.size()),
                                                    benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Bind(benchmark::State& state) {
  Scene& scene = scene_for(state.range(0));
  Layer layer(scene.mesh.topology);
  for (auto _ : state) {
    layer.bind(scene.mesh.positions);
    benchmark::DoNotOptimize(layer.bind_data().fallback_count);
  }
  set_counters(state, scene);
}

void evaluate(benchmark::State& state, Coverage coverage) {
  Scene& scene = scene_for(state.range(0));
  const Layer& layer = layer_for(state.range(0), coverage);
  std::vector<Vec3> displayed(scene.skinned.size());
  const double frame = 15.5;  // between keys 10 and 20: four Catmull-Rom terms
  for (auto _ : state) {
    layer.evaluate(frame, scene.skinned, displayed);
    benchmark::DoNotOptimize(displayed.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, scene);
  if (coverage != Coverage::none) {
    state.counters["offset vertices"] =
        static_cast<double>(layer.track().evaluate(frame, layer.interpolation()).size());
  }
}

void BM_EvaluateNoKeys(benchmark::State& state) {
  evaluate(state, Coverage::none);
}
void BM_EvaluateDense(benchmark::State& state) {
  evaluate(state, Coverage::dense);
}
void BM_EvaluatePatch5Percent(benchmark::State& state) {
  evaluate(state, Coverage::patch);
}

// The interpolation alone (no frames): what the sparse merge costs.
void BM_InterpolateDense(benchmark::State& state) {
  Scene& scene = scene_for(state.range(0));
  const Layer& layer = layer_for(state.range(0), Coverage::dense);
  for (auto _ : state) {
    auto offsets = layer.track().evaluate(15.5, layer.interpolation());
    benchmark::DoNotOptimize(offsets.values.data());
  }
  set_counters(state, scene);
}

// Issue 15's budget: a pose layer of 20 keys evaluates within 1.1x of the same 20 keys on a time
// layer (same run, same dense offsets). Both keyed through apply_edit: the time layer at frames
// 0, 10, .., 190 and evaluated between two keys (four Catmull-Rom terms), the pose layer at
// elbow angles 9, 18, .., 180 degrees (radius 0.5) and evaluated half way between two of them.
struct TwentyKeys {
  std::unique_ptr<Layer> time;
  std::unique_ptr<Layer> pose;
};

pa::deformer::Quat elbow_at(double degrees) {
  const double half = degrees * M_PI / 360.0;
  return {static_cast<float>(std::cos(half)), 0.0f, 0.0f, static_cast<float>(std::sin(half))};
}

TwentyKeys& twenty_keys(int64_t vertices) {
  static std::map<int64_t, TwentyKeys> made;
  TwentyKeys& keys = made[vertices];
  if (keys.time)
    return keys;
  Scene& scene = scene_for(vertices);
  const auto n = static_cast<uint32_t>(scene.skinned.size());
  keys.time = std::make_unique<Layer>(scene.mesh.topology);
  keys.pose = std::make_unique<Layer>(scene.mesh.topology);
  keys.time->bind(scene.mesh.positions);
  keys.pose->bind(scene.mesh.positions);
  keys.pose->set_drivers(0, {"elbow"});
  for (uint32_t k = 0; k < 20; ++k) {
    WorldEdit edit;
    edit.frame = static_cast<int32_t>(10 * k);
    const float amount = 0.002f * static_cast<float>(k + 1);
    for (uint32_t v = 0; v < n; ++v) {
      edit.vertices.push_back(v);
      edit.displayed.push_back(scene.skinned[v] + Vec3(amount, -0.5f * amount,
                                                       0.25f * amount * static_cast<float>(v % 3)));
    }
    keys.time->apply_edit(edit, scene.skinned);
    const pa::deformer::Quat pose[] = {elbow_at(9.0 * (k + 1))};
    keys.pose->apply_edit(edit, scene.skinned, pose);
  }
  return keys;
}

void BM_EvaluateTimeLayer20Keys(benchmark::State& state) {
  Scene& scene = scene_for(state.range(0));
  const Layer& layer = *twenty_keys(state.range(0)).time;
  std::vector<Vec3> displayed(scene.skinned.size());
  for (auto _ : state) {
    layer.evaluate(95.5, scene.skinned, displayed);
    benchmark::DoNotOptimize(displayed.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, scene);
}

void BM_EvaluatePoseLayer20Keys(benchmark::State& state) {
  Scene& scene = scene_for(state.range(0));
  const Layer& layer = *twenty_keys(state.range(0)).pose;
  std::vector<Vec3> displayed(scene.skinned.size());
  const pa::deformer::Quat pose[] = {elbow_at(94.5)};
  for (auto _ : state) {
    layer.evaluate(0.0, scene.skinned, displayed, pose);
    benchmark::DoNotOptimize(displayed.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, scene);
}

#define PA_SIZES \
  ->Arg(10'000)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond)->UseRealTime()
BENCHMARK(BM_Bind) PA_SIZES;
BENCHMARK(BM_EvaluateNoKeys) PA_SIZES;
BENCHMARK(BM_EvaluateDense) PA_SIZES;
BENCHMARK(BM_EvaluatePatch5Percent) PA_SIZES;
BENCHMARK(BM_InterpolateDense) PA_SIZES;
BENCHMARK(BM_EvaluateTimeLayer20Keys) PA_SIZES;
BENCHMARK(BM_EvaluatePoseLayer20Keys) PA_SIZES;

}  // namespace

BENCHMARK_MAIN();
