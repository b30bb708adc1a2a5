// Sparse evaluation (detail::FramePath::sparse, the default): frames only where the keys have
// entries, relaxed on their region, cached per target set. It must give the dense path's bits
// for every layer shape, frame, relax setting and buffer arrangement, follow every change of
// the keys, and keep one and two threads identical. Also the layer's memory accounting.
#include <algorithm>
#include <cstring>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <pointanim/deformer.hpp>

#include "deformer/frame_path.hpp"
#include "layer_checks.hpp"
#include "test_meshes.hpp"

namespace {

using pa::deformer::Layer;
using pa::deformer::Vec3;
using pa::deformer::WorldEdit;
using pa::deformer::detail::FramePath;
using pa::deformer::detail::LayerFramePath;
using pa::spline::Interpolation;
namespace fx = pa::test;
using pa::test::same_bits;

constexpr float degree = std::numbers::pi_v<float> / 180.0f;

// Tube vertex (ring, segment) of a rings x 32 tube.
uint32_t at(uint32_t ring, uint32_t segment) {
  return ring * 32 + segment % 32;
}

struct Scene {
  fx::TestMesh mesh = fx::make_tube(60, 32, 0.5f, 6.0f);
  std::vector<Vec3> bent = fx::bend_positions(mesh.positions, {3.0f, 110 * degree, 1.0f});
  Layer layer{mesh.topology};
  Scene() { layer.bind(mesh.positions); }

  // A key at `frame` moving a block of rings x segments by `amount` (world space).
  void edit_block(int32_t frame, uint32_t ring0, uint32_t rings, uint32_t segment0,
                  uint32_t segments, float amount) {
    WorldEdit edit{frame, {}, {}};
    for (uint32_t r = ring0; r < ring0 + rings; ++r) {
      for (uint32_t s = segment0; s < segment0 + segments; ++s) {
        edit.vertices.push_back(at(r, s));
        edit.displayed.push_back(bent[at(r, s)] +
                                 Vec3(amount, -0.5f * amount, 0.01f * static_cast<float>(s % 3)));
      }
    }
    layer.apply_edit(edit, bent);
  }
};

// Evaluates `frame` with both frame paths, out of place and in place; all four must agree.
void expect_paths_agree(Layer& layer, const std::vector<Vec3>& skinned, double frame,
                        const char* what) {
  std::vector<std::vector<Vec3>> results;
  for (const FramePath path : {FramePath::dense, FramePath::sparse}) {
    LayerFramePath::set(layer, path);
    std::vector<Vec3> out(skinned.size(), Vec3(99.0f));
    layer.evaluate(frame, skinned, out);
    results.push_back(out);
    std::vector<Vec3> in_place = skinned;
    layer.evaluate(frame, in_place, in_place);
    results.push_back(in_place);
  }
  LayerFramePath::set(layer, FramePath::sparse);
  for (size_t i = 1; i < results.size(); ++i) {
    EXPECT_TRUE(same_bits(results[0], results[i]))
        << what << ", frame " << frame << ", result " << i;
  }
}

TEST(SparseEvaluate, PatchLayerGivesTheDenseBitsAtEveryKindOfFrame) {
  Scene s;
  // Overlapping blocks of different vertices per key, so the frames between keys merge them.
  s.edit_block(0, 20, 6, 4, 8, 0.05f);
  s.edit_block(10, 22, 6, 6, 8, -0.04f);
  s.edit_block(20, 18, 4, 2, 5, 0.03f);
  s.edit_block(30, 40, 3, 20, 3, 0.02f);  // far away: its own small region
  for (const Interpolation mode :
       {Interpolation::catmull_rom, Interpolation::linear, Interpolation::step}) {
    s.layer.set_interpolation(mode);
    for (const double frame : {-5.0, 0.0, 3.5, 10.0, 14.25, 20.0, 27.0, 30.0, 41.0}) {
      expect_paths_agree(s.layer, s.bent, frame, "patch layer");
    }
  }
}

// A stack (overlapping and far apart layers, a weight track, a painted mask, a muted layer, and
// the stack without its current layer) gives the same bits with dense and sparse frames, out of
// place and in place: the merged offsets go through the one-layer path.
TEST(SparseEvaluate, AStackGivesTheDenseBits) {
  Scene s;
  s.edit_block(0, 20, 6, 4, 8, 0.05f);
  s.edit_block(20, 22, 6, 6, 8, -0.04f);
  s.layer.add_layer("overlapping");
  s.layer.set_interpolation(Interpolation::linear);
  s.layer.set_weight_key(0, 0.25);
  s.layer.set_weight_key(20, 1.5);
  s.edit_block(10, 24, 6, 8, 8, 0.03f);
  std::vector<float> mask(s.bent.size(), 1.0f);
  for (uint32_t v = at(25, 0); v < at(27, 0); ++v)
    mask[v] = 0.5f;
  s.layer.set_mask(mask);
  s.layer.add_layer("far");
  s.edit_block(5, 45, 3, 20, 3, 0.02f);
  s.layer.add_layer("muted");
  s.edit_block(5, 30, 3, 0, 4, 0.5f);
  s.layer.set_mute(3, true);
  for (const double frame : {-5.0, 0.0, 3.5, 10.0, 14.25, 20.0, 27.0}) {
    expect_paths_agree(s.layer, s.bent, frame, "stack");
    s.layer.select_layer(1);
    std::vector<Vec3> without(s.bent.size()), dense(s.bent.size());
    s.layer.evaluate_without_current(frame, s.bent, without);
    LayerFramePath::set(s.layer, FramePath::dense);
    s.layer.evaluate_without_current(frame, s.bent, dense);
    LayerFramePath::set(s.layer, FramePath::sparse);
    EXPECT_TRUE(same_bits(without, dense)) << "without the current layer, frame " << frame;
    s.layer.select_layer(3);
  }
}

TEST(SparseEvaluate, EveryRelaxSettingAndADenseLayerGiveTheDenseBits) {
  Scene s;
  s.edit_block(0, 10, 4, 0, 4, 0.05f);
  s.edit_block(12, 11, 4, 1, 4, 0.02f);
  for (const uint32_t iterations : {0u, 1u, 2u, 10u, 25u}) {
    s.layer.set_relax({iterations, 0.5f});
    expect_paths_agree(s.layer, s.bent, 5.5, "relax iterations");
  }
  s.layer.set_relax({});
  // Every vertex in every key: the region covers the mesh.
  s.edit_block(24, 0, 60, 0, 32, 0.01f);
  s.edit_block(36, 0, 60, 0, 32, -0.01f);
  expect_paths_agree(s.layer, s.bent, 30.5, "dense keys");
  expect_paths_agree(s.layer, s.bent, 18.0, "patch into dense");
}

// The definition, from the public API: skinned + M * interpolate(keys), M from frames().
std::vector<Vec3> reference(const Layer& layer, double frame, const std::vector<Vec3>& skinned) {
  std::vector<pa::tangent_space::Frame> frames(skinned.size());
  layer.frames(skinned, frames);
  const pa::spline::SparseOffsets offsets = layer.track().evaluate(frame, layer.interpolation());
  std::vector<Vec3> out = skinned;
  for (size_t e = 0; e < offsets.size(); ++e) {
    const uint32_t v = offsets.vertices[e];
    out[v] = skinned[v] + pa::tangent_space::offset_to_world(frames[v], offsets.values[e]);
  }
  return out;
}

TEST(SparseEvaluate, EvaluateIsSkinnedPlusFramesTimesTheInterpolatedKeys) {
  // Keys over the same vertices (summed in parallel by the layer), keys of equal size over
  // other vertices and keys of different sizes (merged), at keys and between them.
  Scene s;
  s.edit_block(0, 10, 3, 0, 3, 0.05f);
  s.edit_block(10, 10, 3, 0, 3, -0.05f);
  s.edit_block(20, 40, 3, 16, 3, 0.04f);
  s.edit_block(30, 30, 4, 8, 5, 0.03f);
  s.edit_block(40, 0, 60, 0, 32, 0.01f);
  s.edit_block(50, 0, 60, 0, 32, -0.02f);
  for (const Interpolation mode : {Interpolation::catmull_rom, Interpolation::linear}) {
    s.layer.set_interpolation(mode);
    for (const double frame : {0.0, 5.0, 10.0, 15.0, 22.5, 30.0, 35.0, 44.0, 47.5, 55.0}) {
      std::vector<Vec3> out(s.bent.size());
      s.layer.evaluate(frame, s.bent, out);
      EXPECT_TRUE(same_bits(out, reference(s.layer, frame, s.bent))) << frame;
    }
  }
}

TEST(SparseEvaluate, OnlyTheOffsetVerticesMove) {
  Scene s;
  s.edit_block(0, 20, 3, 4, 3, 0.05f);
  std::vector<Vec3> out(s.bent.size());
  s.layer.evaluate(0.0, s.bent, out);
  size_t moved = 0;
  for (uint32_t v = 0; v < out.size(); ++v) {
    const bool keyed = v / 32 >= 20 && v / 32 < 23 && v % 32 >= 4 && v % 32 < 7;
    if (keyed) {
      moved += out[v] != s.bent[v] ? 1 : 0;
    } else {
      EXPECT_EQ(std::memcmp(&out[v], &s.bent[v], sizeof(Vec3)), 0) << "vertex " << v;
    }
  }
  EXPECT_EQ(moved, 9u);
}

TEST(SparseEvaluate, FollowsEditsUndoRedoDeleteLoadAndRebind) {
  // The region cache is keyed by the offset vertices themselves: every change of the keys must
  // show at once, and cached regions of earlier states must not leak into later ones.
  Scene s;
  s.edit_block(0, 20, 3, 4, 3, 0.05f);
  s.edit_block(10, 20, 3, 4, 3, -0.05f);
  expect_paths_agree(s.layer, s.bent, 5.0, "two keys");
  s.edit_block(10, 30, 2, 10, 2, 0.05f);  // the same key gains vertices
  expect_paths_agree(s.layer, s.bent, 5.0, "grown key");
  ASSERT_TRUE(s.layer.undo());
  expect_paths_agree(s.layer, s.bent, 5.0, "undone");
  ASSERT_TRUE(s.layer.redo());
  expect_paths_agree(s.layer, s.bent, 5.0, "redone");
  s.layer.delete_key(0);
  expect_paths_agree(s.layer, s.bent, 5.0, "deleted");
  const std::string saved = s.layer.to_json();
  s.edit_block(3, 50, 2, 0, 32, 0.02f);
  expect_paths_agree(s.layer, s.bent, 5.0, "another key");
  s.layer.load_json(saved, "saved");
  expect_paths_agree(s.layer, s.bent, 5.0, "loaded");
  // Rebind on other rest positions: anchors change, regions are rebuilt.
  s.layer.bind(s.bent);
  expect_paths_agree(s.layer, s.bent, 5.0, "rebound");
  s.layer.set_relax({3, 0.25f});
  expect_paths_agree(s.layer, s.bent, 5.0, "other relax");
}

TEST(SparseEvaluate, TargetSetsOfEqualSizeElsewhereGetTheirOwnRegions) {
  // Keys of 9 vertices each at three places: frames between each pair see equally long target
  // lists that differ only in their vertices.
  Scene s;
  s.layer.set_interpolation(Interpolation::linear);
  s.edit_block(0, 10, 3, 0, 3, 0.05f);
  s.edit_block(10, 10, 3, 0, 3, -0.05f);
  s.edit_block(20, 40, 3, 16, 3, 0.05f);
  s.edit_block(30, 40, 3, 16, 3, -0.05f);
  for (int repeat = 0; repeat < 2; ++repeat) {
    expect_paths_agree(s.layer, s.bent, 5.0, "first place");
    expect_paths_agree(s.layer, s.bent, 35.0, "second place");
  }
  // The same set, moved by undo and a new edit elsewhere.
  ASSERT_TRUE(s.layer.undo());
  ASSERT_TRUE(s.layer.undo());
  s.edit_block(20, 25, 3, 8, 3, 0.05f);
  expect_paths_agree(s.layer, s.bent, 35.0, "third place");
}

TEST(SparseEvaluate, EditsThroughSparseFramesStoreTheDenseKeys) {
  Scene sparse, dense;
  LayerFramePath::set(dense.layer, FramePath::dense);
  for (Scene* s : {&sparse, &dense}) {
    s->edit_block(4, 20, 5, 4, 6, 0.05f);
    s->edit_block(9, 22, 5, 30, 6, -0.02f);
  }
  ASSERT_EQ(sparse.layer.track().keys().size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    const auto& a = sparse.layer.track().keys()[k].offsets;
    const auto& b = dense.layer.track().keys()[k].offsets;
    EXPECT_EQ(a.vertices, b.vertices);
    ASSERT_EQ(a.values.size(), b.values.size());
    EXPECT_EQ(std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(Vec3)), 0);
  }
  // And the edit is reproduced at its frame (to rounding: M^T then M).
  std::vector<Vec3> out(sparse.bent.size());
  sparse.layer.evaluate(4.0, sparse.bent, out);
  const Vec3 expected = sparse.bent[at(20, 4)] + Vec3(0.05f, -0.025f, 0.01f * 1.0f);
  EXPECT_NEAR(out[at(20, 4)].x, expected.x, 1e-6f);
  EXPECT_NEAR(out[at(20, 4)].y, expected.y, 1e-6f);
  EXPECT_NEAR(out[at(20, 4)].z, expected.z, 1e-6f);
}

TEST(SparseEvaluate, BitIdenticalWithOneAndTwoThreads) {
  Scene s;
  s.edit_block(0, 10, 20, 0, 16, 0.05f);
  s.edit_block(10, 12, 20, 4, 16, -0.03f);
  s.edit_block(20, 5, 50, 0, 32, 0.01f);
  for (const double frame : {4.5, 15.0, 25.0}) {
    std::vector<Vec3> one(s.bent.size()), two(s.bent.size());
    tbb::task_arena(1).execute([&] { s.layer.evaluate(frame, s.bent, one); });
    tbb::task_arena(2).execute([&] { s.layer.evaluate(frame, s.bent, two); });
    EXPECT_TRUE(same_bits(one, two)) << frame;
  }
}

TEST(SparseEvaluate, NonFiniteInputIsFoundOnLargeMeshesAndNamedByItsFirstVertex) {
  // Above 16384 vertices the check runs in parallel slices: the message must still name the
  // lowest bad vertex, whatever slice finds one first; extreme finite values pass.
  const fx::TestMesh mesh = fx::make_tube(200, 120, 0.5f, 6.0f);
  Layer layer(mesh.topology);
  layer.bind(mesh.positions);
  std::vector<Vec3> out(mesh.positions.size());
  std::vector<Vec3> extreme = mesh.positions;
  extreme[5].x = 3.4028235e38f;  // FLT_MAX
  extreme[6].y = 1e-45f;         // the smallest denormal
  extreme[7].z = -0.0f;
  EXPECT_NO_THROW(layer.evaluate(0.0, extreme, out));
  for (const float bad :
       {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
        std::numeric_limits<float>::quiet_NaN()}) {
    for (const int component : {0, 1, 2}) {
      std::vector<Vec3> input = mesh.positions;
      input[23000][component] = bad;
      input[9000][component] = bad;  // in another slice: the one to name
      try {
        layer.evaluate(0.0, input, out);
        ADD_FAILURE() << "not refused";
      } catch (const pa::deformer::LayerError& e) {
        EXPECT_NE(std::string(e.what()).find("vertex 9000 "), std::string::npos) << e.what();
      }
    }
  }
}

TEST(SparseEvaluate, MemoryUsageCountsBindDataScratchKeysAndHistory) {
  Scene s;
  const uint32_t n = s.mesh.topology.vertex_count;
  // The fold guard's clusters, patches and rest frames come on top of the thesis's bind data.
  const size_t guarded_bytes = s.layer.memory_usage().bind_bytes;
  s.layer.set_frame_method(pa::deformer::FrameMethod::thesis);
  const Layer::MemoryUsage bound = s.layer.memory_usage();
  EXPECT_GT(guarded_bytes, bound.bind_bytes + size_t{n} * 16);  // at least a rest frame each
  // By hand: per vertex two CSR offsets (4 B each, n + 1 of them), two anchors (24 B each), a
  // fallback and an irregular flag (1 B each); per ring entry and per incident triangle 4 B. The
  // anchors' surface-point copies are not kept. A 60 x 32 quad tube: 4 neighbours per vertex
  // except on the two end rings (3); 6 incident fan triangles per vertex but at the ends.
  const auto& adjacency = s.layer.bind_data().adjacency;
  EXPECT_TRUE(s.layer.bind_data().anchor_positive_points.empty());
  EXPECT_EQ(adjacency.neighbours.size(), 4u * n - 2u * 32u);
  const size_t exact = size_t{n} * (24 + 24 + 1 + 1) + 2 * 4 * (size_t{n} + 1) +
                       4 * (adjacency.neighbours.size() + adjacency.vertex_triangles.size());
  EXPECT_GE(bound.bind_bytes, exact);
  EXPECT_LE(bound.bind_bytes, exact + exact / 4);  // vector capacities may round up a little
  EXPECT_EQ(bound.key_bytes, 0u);
  EXPECT_EQ(bound.history_bytes, 0u);

  s.edit_block(0, 20, 3, 4, 3, 0.05f);  // one key of 9 entries (4 + 12 bytes each)
  std::vector<Vec3> out(n);
  s.layer.evaluate(0.0, s.bent, out);
  const Layer::MemoryUsage edited = s.layer.memory_usage();
  EXPECT_GE(edited.key_bytes, 9u * 16u);
  EXPECT_LT(edited.key_bytes, 9u * 16u + 256u);
  EXPECT_GE(edited.history_bytes, 9u * 16u);  // the step keeps the key it created
  // Scratch: the two relax buffers of the mesh (24 B per vertex) at least, kept for reuse.
  EXPECT_GE(edited.scratch_bytes, size_t{n} * 24u);
  // Evaluating again reuses everything.
  s.layer.evaluate(0.0, s.bent, out);
  EXPECT_EQ(s.layer.memory_usage().scratch_bytes, edited.scratch_bytes);
}

}  // namespace
