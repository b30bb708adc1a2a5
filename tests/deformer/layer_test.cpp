// Layer set-up and evaluation: displayed = skinned + M(frame) * interpolate(keys, frame).
#include <algorithm>
#include <atomic>
#include <limits>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <pointanim/deformer.hpp>

#include "layer_checks.hpp"
#include "test_meshes.hpp"

namespace {

using pa::deformer::Layer;
using pa::deformer::LayerError;
using pa::deformer::Vec3;
using pa::deformer::WorldEdit;
using pa::spline::Interpolation;
using pa::tangent_space::Frame;
namespace fx = pa::test;
using pa::test::kind_of;
using pa::test::same_bits;

struct Bound {
  fx::TestMesh mesh = fx::make_tube(8, 8, 1.0f, 7.0f);
  Layer layer{mesh.topology};
  Bound() { layer.bind(mesh.positions); }
};

TEST(DeformerLayer, ReportsTopologyAndFingerprint) {
  const fx::TestMesh mesh = fx::make_tube(3, 4, 1.0f, 2.0f);
  const Layer layer(mesh.topology);
  EXPECT_EQ(layer.vertex_count(), 12u);
  EXPECT_EQ(layer.fingerprint(), pa::mesh::topology_fingerprint(mesh.topology));
  EXPECT_FALSE(layer.is_bound());
  EXPECT_EQ(layer.interpolation(), Interpolation::catmull_rom);
  EXPECT_TRUE(layer.track().empty());
}

TEST(DeformerLayer, EmptyTrackCopiesSkinnedExactly) {
  Bound b;
  const std::vector<Vec3> skinned =
      fx::bend_positions(b.mesh.positions, fx::Bend{3.5f, 1.2f, 2.0f});
  std::vector<Vec3> displayed(skinned.size(), Vec3(42.0f));
  for (double frame : {-3.0, 0.0, 7.25}) {
    b.layer.evaluate(frame, skinned, displayed);
    EXPECT_TRUE(same_bits(displayed, skinned)) << frame;
  }
  std::vector<Vec3> in_place = skinned;
  b.layer.evaluate(1.0, in_place, in_place);
  EXPECT_TRUE(same_bits(in_place, skinned));
}

TEST(DeformerLayer, EvaluateRefusesBadInput) {
  const fx::TestMesh mesh = fx::make_tube(5, 5, 1.0f, 4.0f);
  Layer layer(mesh.topology);
  std::vector<Vec3> out(mesh.positions.size());
  EXPECT_EQ(kind_of([&] { layer.evaluate(0.0, mesh.positions, out); }),
            LayerError::Kind::not_bound);
  layer.bind(mesh.positions);
  std::vector<Vec3> short_input(mesh.positions.begin(), mesh.positions.end() - 1);
  EXPECT_EQ(kind_of([&] { layer.evaluate(0.0, short_input, out); }),
            LayerError::Kind::invalid_argument);
  std::vector<Vec3> short_output(mesh.positions.size() - 1);
  EXPECT_EQ(kind_of([&] { layer.evaluate(0.0, mesh.positions, short_output); }),
            LayerError::Kind::invalid_argument);
  std::vector<Vec3> nan_input = mesh.positions;
  nan_input[7].y = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(kind_of([&] { layer.evaluate(0.0, nan_input, out); }),
            LayerError::Kind::invalid_argument);
  try {
    layer.evaluate(0.0, nan_input, out);
  } catch (const LayerError& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 7"), std::string::npos) << e.what();
  }
  EXPECT_EQ(kind_of([&] {
              layer.evaluate(std::numeric_limits<double>::infinity(), mesh.positions, out);
            }),
            LayerError::Kind::invalid_argument);
  // Overlapping but not identical buffers.
  std::vector<Vec3> big(mesh.positions.size() + 1);
  std::copy(mesh.positions.begin(), mesh.positions.end(), big.begin());
  EXPECT_EQ(kind_of([&] {
              layer.evaluate(0.0, std::span<const Vec3>(big.data(), mesh.positions.size()),
                             std::span<Vec3>(big.data() + 1, mesh.positions.size()));
            }),
            LayerError::Kind::invalid_argument);
}

TEST(DeformerLayer, BindRefusesWrongSizeAndNonFiniteAndKeepsKeys) {
  Bound b;
  std::vector<Vec3> displayed = b.mesh.positions;
  displayed[3] += Vec3(0.0f, 0.0f, 0.5f);
  b.layer.apply_edit(WorldEdit{5, {3}, {displayed[3]}}, b.mesh.positions);
  std::vector<Vec3> bad = b.mesh.positions;
  bad[0].x = std::numeric_limits<float>::infinity();
  EXPECT_EQ(kind_of([&] { b.layer.bind(bad); }), LayerError::Kind::invalid_argument);
  bad.pop_back();
  EXPECT_EQ(kind_of([&] { b.layer.bind(bad); }), LayerError::Kind::invalid_argument);
  EXPECT_TRUE(b.layer.is_bound());
  b.layer.bind(b.mesh.positions);
  ASSERT_EQ(b.layer.track().keys().size(), 1u);
  EXPECT_EQ(b.layer.track().keys()[0].frame, 5);
}

TEST(DeformerLayer, SetRelaxRefusesStrengthOutsideUnitInterval) {
  Bound b;
  b.layer.set_relax({3, 0.25f});
  EXPECT_EQ(b.layer.relax().iterations, 3u);
  EXPECT_EQ(b.layer.relax().strength, 0.25f);
  for (float s : {-0.01f, 1.01f, std::numeric_limits<float>::quiet_NaN()}) {
    EXPECT_EQ(kind_of([&] { b.layer.set_relax({1, s}); }), LayerError::Kind::invalid_argument);
  }
  EXPECT_EQ(kind_of([&] {
              b.layer.set_relax({pa::tangent_space::max_relax_iterations + 1, 0.5f});
            }),
            LayerError::Kind::invalid_argument);
  EXPECT_EQ(b.layer.relax().strength, 0.25f);
  EXPECT_EQ(b.layer.relax().iterations, 3u);
}

TEST(DeformerLayer, FramesAreOrthonormalAndMatchWhatEvaluateUses) {
  Bound b;
  const std::vector<Vec3> skinned =
      fx::bend_positions(b.mesh.positions, fx::Bend{3.5f, 0.8f, 2.0f});
  std::vector<Frame> frames(skinned.size());
  b.layer.frames(skinned, frames);
  for (const Frame& f : frames) {
    EXPECT_NEAR(glm::length(f.x), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::length(f.y), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::length(f.z), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(f.x, f.y), 0.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(f.x, f.z), 0.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(glm::cross(f.x, f.y), f.z), 1.0f, 1e-5f);  // right-handed
  }
  // A key of unit offsets along x, y and z at three vertices: evaluate adds exactly M * d.
  std::vector<Vec3> target = skinned;
  target[10] = skinned[10] + frames[10].x;
  target[20] = skinned[20] + 2.0f * frames[20].y;
  target[30] = skinned[30] - 0.5f * frames[30].z;
  b.layer.apply_edit(WorldEdit{0, {10, 20, 30}, {target[10], target[20], target[30]}}, skinned);
  const pa::spline::Key* key = b.layer.track().find_key(0);
  ASSERT_NE(key, nullptr);
  EXPECT_NEAR(key->offsets.at(10).x, 1.0f, 1e-5f);
  EXPECT_NEAR(key->offsets.at(10).y, 0.0f, 1e-5f);
  EXPECT_NEAR(key->offsets.at(20).y, 2.0f, 1e-5f);
  EXPECT_NEAR(key->offsets.at(30).z, -0.5f, 1e-5f);
  EXPECT_NEAR(key->offsets.at(30).x, 0.0f, 1e-5f);
}

TEST(DeformerLayer, InterpolationBetweenTwoKeysFollowsTheSpline) {
  Bound b;
  const std::vector<Vec3> skinned =
      fx::bend_positions(b.mesh.positions, fx::Bend{3.5f, 0.6f, 2.0f});
  std::vector<Frame> frames(skinned.size());
  b.layer.frames(skinned, frames);
  const uint32_t v = 22;
  // Tangent-space offsets (1, 0, 2) at frame 0 and (0, -1, 4) at frame 10, on a pose that does
  // not change with the frame, so M is the same at every frame.
  const Vec3 d0(1.0f, 0.0f, 2.0f);
  const Vec3 d1(0.0f, -1.0f, 4.0f);
  const auto world = [&](Vec3 d) {
    return skinned[v] + frames[v].x * d.x + frames[v].y * d.y + frames[v].z * d.z;
  };
  b.layer.apply_edit(WorldEdit{0, {v}, {world(d0)}}, skinned);
  b.layer.apply_edit(WorldEdit{10, {v}, {world(d1)}}, skinned);
  std::vector<Vec3> displayed(skinned.size());
  struct Case {
    Interpolation mode;
    double frame;
    Vec3 expected;  // hand-computed tangent-space offset
  };
  const Case cases[] = {
      // linear, s = 0.25: 0.75 d0 + 0.25 d1 = (0.75, -0.25, 2.5)
      {Interpolation::linear, 2.5, Vec3(0.75f, -0.25f, 2.5f)},
      // catmull-rom with two keys: both tangents zero, h01(0.25) = 0.15625:
      // d0 + 0.15625 (d1 - d0) = (0.84375, -0.15625, 2.3125)
      {Interpolation::catmull_rom, 2.5, Vec3(0.84375f, -0.15625f, 2.3125f)},
      // catmull-rom, s = 0.5: the midpoint (0.5, -0.5, 3)
      {Interpolation::catmull_rom, 5.0, Vec3(0.5f, -0.5f, 3.0f)},
      // step: d0 until frame 10
      {Interpolation::step, 9.5, d0},
      // hold outside
      {Interpolation::catmull_rom, -4.0, d0},
      {Interpolation::linear, 30.0, d1},
  };
  for (const Case& c : cases) {
    b.layer.set_interpolation(c.mode);
    b.layer.evaluate(c.frame, skinned, displayed);
    const Vec3 expected = world(c.expected);
    EXPECT_NEAR(displayed[v].x, expected.x, 1e-5f) << c.frame;
    EXPECT_NEAR(displayed[v].y, expected.y, 1e-5f) << c.frame;
    EXPECT_NEAR(displayed[v].z, expected.z, 1e-5f) << c.frame;
    EXPECT_EQ(displayed[v + 1], skinned[v + 1]);
  }
}

TEST(DeformerLayer, RigidMotionRotatesTheDisplayedOffsets) {
  Bound b;
  const std::vector<Vec3>& pose_a = b.mesh.positions;
  std::vector<Vec3> target = pose_a;
  const std::vector<uint32_t> edited = {12, 13, 21, 30};
  WorldEdit edit{0, edited, {}};
  for (uint32_t v : edited) {
    target[v] += Vec3(0.1f * static_cast<float>(v % 3), 0.2f, 0.3f + 0.01f * static_cast<float>(v));
    edit.displayed.push_back(target[v]);
  }
  b.layer.apply_edit(edit, pose_a);
  std::vector<Vec3> displayed_a(pose_a.size());
  b.layer.evaluate(0.0, pose_a, displayed_a);

  const glm::mat3 r = fx::rotation(Vec3(1.0f, 2.0f, -0.5f), 2.1f);
  const Vec3 t(3.0f, -1.0f, 7.5f);
  const std::vector<Vec3> pose_b = fx::rigid_transform(pose_a, r, t);
  std::vector<Vec3> displayed_b(pose_b.size());
  b.layer.evaluate(0.0, pose_b, displayed_b);
  for (uint32_t v = 0; v < pose_a.size(); ++v) {
    const Vec3 offset_a = displayed_a[v] - pose_a[v];
    const Vec3 offset_b = displayed_b[v] - pose_b[v];
    const Vec3 rotated = r * offset_a;
    EXPECT_NEAR(offset_b.x, rotated.x, 1e-4f) << v;
    EXPECT_NEAR(offset_b.y, rotated.y, 1e-4f) << v;
    EXPECT_NEAR(offset_b.z, rotated.z, 1e-4f) << v;
  }
  // The offsets are not trivially zero.
  EXPECT_GT(glm::length(displayed_b[21] - pose_b[21]), 0.2f);
}

// `tasks` evaluations from TBB tasks at eight frames give the bits of sequential ones.
void expect_task_evaluations_match(const Layer& layer, const std::vector<Vec3>& skinned,
                                   int tasks) {
  constexpr int kFrames = 8;
  std::vector<std::vector<Vec3>> reference(kFrames, std::vector<Vec3>(skinned.size()));
  for (int f = 0; f < kFrames; ++f)
    layer.evaluate(2.5 * f, skinned, reference[f]);
  std::atomic<int> mismatches{0};
  tbb::parallel_for(0, tasks, [&](int i) {
    std::vector<Vec3> out(skinned.size());
    layer.evaluate(2.5 * (i % kFrames), skinned, out);
    if (!same_bits(out, reference[i % kFrames]))
      ++mismatches;
  });
  EXPECT_EQ(mismatches.load(), 0);
}

TEST(DeformerLayer, ConcurrentEvaluationsAgreeBitForBit) {
  Bound b;
  const std::vector<Vec3> skinned =
      fx::bend_positions(b.mesh.positions, fx::Bend{3.5f, 1.0f, 2.0f});
  std::vector<Vec3> target = skinned;
  target[17] += Vec3(0.0f, 0.0f, 0.4f);
  b.layer.apply_edit(WorldEdit{3, {17}, {target[17]}}, skinned);
  target[40] += Vec3(0.2f, 0.0f, 0.0f);
  b.layer.apply_edit(WorldEdit{9, {40}, {target[40]}}, skinned);
  std::vector<Vec3> reference(skinned.size());
  b.layer.evaluate(6.5, skinned, reference);
  std::vector<std::vector<Vec3>> results(4, std::vector<Vec3>(skinned.size()));
  std::vector<std::thread> threads;
  for (auto& result : results) {
    threads.emplace_back([&b, &skinned, &result] {
      for (int repeat = 0; repeat < 20; ++repeat)
        b.layer.evaluate(6.5, skinned, result);
    });
  }
  for (std::thread& t : threads)
    t.join();
  for (const auto& result : results)
    EXPECT_TRUE(same_bits(result, reference));
}

TEST(DeformerLayer, EvaluationsInsideTbbTasksDoNotShareBuffers) {
  // A host may evaluate from its own TBB tasks; a thread waiting inside one evaluation can pick
  // up another. Each must still get its own result (different frames, so mixing shows).
  const fx::TestMesh mesh = fx::make_tube(200, 120, 1.0f, 8.0f);
  Layer layer(mesh.topology);
  layer.bind(mesh.positions);
  const std::vector<Vec3> skinned = fx::bend_positions(mesh.positions, fx::Bend{4.0f, 1.0f, 2.0f});
  for (int32_t key = 0; key < 3; ++key) {
    WorldEdit edit{10 * key, {}, {}};
    for (uint32_t v = 0; v < skinned.size(); v += 2) {
      edit.vertices.push_back(v);
      edit.displayed.push_back(skinned[v] + Vec3(0.05f * static_cast<float>(key + 1), 0.0f, 0.0f));
    }
    layer.apply_edit(edit, skinned);
  }
  expect_task_evaluations_match(layer, skinned, 64);
}

// The same with a stack: each evaluation's per-layer buffers and merged offsets are its own.
TEST(DeformerLayer, StackEvaluationsInsideTbbTasksDoNotShareBuffers) {
  const fx::TestMesh mesh = fx::make_tube(120, 80, 1.0f, 8.0f);
  Layer layer(mesh.topology);
  layer.bind(mesh.positions);
  const std::vector<Vec3> skinned = fx::bend_positions(mesh.positions, fx::Bend{4.0f, 1.0f, 2.0f});
  for (int l = 0; l < 3; ++l) {
    if (l > 0)
      layer.add_layer("layer " + std::to_string(l));
    layer.set_weight_key(0, 0.5 + l);
    layer.set_weight_key(20, 1.0 - 0.25 * l);
    for (int32_t key = 0; key < 3; ++key) {
      WorldEdit edit{10 * key, {}, {}};
      for (uint32_t v = static_cast<uint32_t>(l); v < skinned.size(); v += 3 + l) {
        edit.vertices.push_back(v);
        edit.displayed.push_back(skinned[v] +
                                 Vec3(0.0f, 0.02f * static_cast<float>(key + l + 1), 0.0f));
      }
      layer.apply_edit(edit, skinned);
    }
  }
  expect_task_evaluations_match(layer, skinned, 48);
}

}  // namespace
