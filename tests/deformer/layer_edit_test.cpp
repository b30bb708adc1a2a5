// Edits become keys through M(frame)^T; every commit is one undo step.
#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <pointanim/deformer.hpp>

#include "layer_checks.hpp"
#include "test_meshes.hpp"

namespace {

using pa::deformer::Layer;
using pa::deformer::LayerError;
using pa::deformer::Vec3;
using pa::deformer::WorldEdit;
using pa::spline::Interpolation;
namespace fx = pa::test;
using pa::test::kind_of;
using pa::test::same_bits;

using Scene = pa::test::BentTube;

TEST(DeformerEdit, EvaluateAtTheKeyFrameReproducesTheEdit) {
  Scene s;
  const WorldEdit edit = s.move(12, {5, 17, 30, 31, 62}, Vec3(0.3f, -0.2f, 0.45f));
  s.layer.apply_edit(edit, s.skinned);
  const std::vector<Vec3> shown = s.evaluate(12);
  for (size_t i = 0; i < edit.vertices.size(); ++i) {
    const Vec3 got = shown[edit.vertices[i]];
    EXPECT_NEAR(got.x, edit.displayed[i].x, 1e-5f) << edit.vertices[i];
    EXPECT_NEAR(got.y, edit.displayed[i].y, 1e-5f) << edit.vertices[i];
    EXPECT_NEAR(got.z, edit.displayed[i].z, 1e-5f) << edit.vertices[i];
  }
  // The first key holds only the edited vertices; everything else is the skinned pose.
  ASSERT_EQ(s.layer.track().keys().size(), 1u);
  EXPECT_EQ(s.layer.track().keys()[0].offsets.vertices, (std::vector<uint32_t>{5, 17, 30, 31, 62}));
  for (uint32_t v = 0; v < shown.size(); ++v) {
    if (v == 5 || v == 17 || v == 30 || v == 31 || v == 62)
      continue;
    EXPECT_EQ(shown[v], s.skinned[v]) << v;
  }
  // Out-of-order input is accepted and gives the same key.
  Scene t;
  WorldEdit reversed = edit;
  std::reverse(reversed.vertices.begin(), reversed.vertices.end());
  std::reverse(reversed.displayed.begin(), reversed.displayed.end());
  t.layer.apply_edit(reversed, t.skinned);
  EXPECT_EQ(t.layer.track().keys()[0].offsets.values, s.layer.track().keys()[0].offsets.values);
}

TEST(DeformerEdit, ANewKeyHoldsTheInterpolatedValueSoUntouchedVerticesStay) {
  Scene s;
  s.layer.apply_edit(s.move(0, {10, 11, 12, 19, 20, 21}, Vec3(0.0f, 0.0f, 0.5f)), s.skinned);
  s.layer.apply_edit(s.move(20, {11, 20, 28, 29}, Vec3(0.2f, 0.1f, -0.3f)), s.skinned);
  s.layer.apply_edit(s.move(30, {12, 21}, Vec3(-0.1f, 0.0f, 0.2f)), s.skinned);
  for (Interpolation mode :
       {Interpolation::catmull_rom, Interpolation::linear, Interpolation::step}) {
    Scene t;
    t.layer.load_json(s.layer.to_json(), "copy");
    t.layer.set_interpolation(mode);
    const std::vector<Vec3> before = t.evaluate(11);
    const pa::spline::SparseOffsets interpolated = t.layer.track().evaluate(11.0, mode);
    const WorldEdit edit = t.move(11, {20}, Vec3(0.0f, 0.25f, 0.0f));
    t.layer.apply_edit(edit, t.skinned);
    ASSERT_NE(t.layer.track().find_key(11), nullptr);
    const std::vector<Vec3> after = t.evaluate(11);
    for (uint32_t v = 0; v < after.size(); ++v) {
      if (v == 20) {
        EXPECT_NEAR(glm::length(after[v] - edit.displayed[0]), 0.0f, 1e-5f);
      } else {
        EXPECT_EQ(after[v], before[v])
            << "vertex " << v << " mode " << pa::spline::interpolation_name(mode);
      }
    }
    // The created key is the interpolated value with the edited vertex replaced.
    const pa::spline::SparseOffsets& created = t.layer.track().find_key(11)->offsets;
    EXPECT_EQ(created.vertices, interpolated.vertices);
    for (size_t e = 0; e < created.size(); ++e) {
      if (created.vertices[e] != 20) {
        EXPECT_EQ(created.values[e], interpolated.values[e]);
      }
    }
  }
}

TEST(DeformerEdit, EditingAnExistingKeyKeepsItsOtherVertices) {
  Scene s;
  s.layer.apply_edit(s.move(4, {1, 2, 3}, Vec3(0.1f, 0.0f, 0.0f)), s.skinned);
  const Vec3 kept = s.layer.track().find_key(4)->offsets.at(1);
  s.layer.apply_edit(s.move(4, {3, 9}, Vec3(0.0f, 0.2f, 0.0f)), s.skinned);
  ASSERT_EQ(s.layer.track().keys().size(), 1u);
  EXPECT_EQ(s.layer.track().find_key(4)->offsets.vertices, (std::vector<uint32_t>{1, 2, 3, 9}));
  EXPECT_EQ(s.layer.track().find_key(4)->offsets.at(1), kept);
}

TEST(DeformerEdit, UndoRedoRoundTripsBitForBit) {
  Scene s;
  std::vector<std::string> states = {s.layer.to_json()};
  std::vector<std::vector<Vec3>> shown = {s.evaluate(7.5)};
  s.layer.apply_edit(s.move(0, {10, 11}, Vec3(0.0f, 0.0f, 0.4f)), s.skinned);
  states.push_back(s.layer.to_json());
  shown.push_back(s.evaluate(7.5));
  s.layer.apply_edit(s.move(15, {11, 12, 13}, Vec3(0.3f, 0.0f, 0.1f)), s.skinned);
  states.push_back(s.layer.to_json());
  shown.push_back(s.evaluate(7.5));
  s.layer.apply_edit(s.move(0, {10, 30}, Vec3(-0.2f, 0.1f, 0.0f)), s.skinned);  // existing key
  states.push_back(s.layer.to_json());
  shown.push_back(s.evaluate(7.5));
  s.layer.delete_key(15);
  states.push_back(s.layer.to_json());
  shown.push_back(s.evaluate(7.5));

  for (size_t i = states.size() - 1; i > 0; --i) {
    ASSERT_TRUE(s.layer.can_undo());
    ASSERT_TRUE(s.layer.undo());
    EXPECT_EQ(s.layer.to_json(), states[i - 1]) << "undo to state " << i - 1;
    EXPECT_TRUE(same_bits(s.evaluate(7.5), shown[i - 1])) << "undo to state " << i - 1;
  }
  EXPECT_FALSE(s.layer.can_undo());
  EXPECT_FALSE(s.layer.undo());
  EXPECT_TRUE(s.layer.track().empty());
  for (size_t i = 1; i < states.size(); ++i) {
    ASSERT_TRUE(s.layer.redo());
    EXPECT_EQ(s.layer.to_json(), states[i]) << "redo to state " << i;
    EXPECT_TRUE(same_bits(s.evaluate(7.5), shown[i])) << "redo to state " << i;
  }
  EXPECT_FALSE(s.layer.can_redo());
  EXPECT_FALSE(s.layer.redo());
}

TEST(DeformerEdit, ANewCommitClearsRedo) {
  Scene s;
  s.layer.apply_edit(s.move(0, {10}, Vec3(0.0f, 0.0f, 0.4f)), s.skinned);
  s.layer.apply_edit(s.move(5, {10}, Vec3(0.0f, 0.0f, 0.4f)), s.skinned);
  ASSERT_TRUE(s.layer.undo());
  EXPECT_TRUE(s.layer.can_redo());
  s.layer.apply_edit(s.move(9, {11}, Vec3(0.1f, 0.0f, 0.0f)), s.skinned);
  EXPECT_FALSE(s.layer.can_redo());
  EXPECT_FALSE(s.layer.redo());
  EXPECT_EQ(s.layer.track().find_key(5), nullptr);
  ASSERT_NE(s.layer.track().find_key(9), nullptr);
}

TEST(DeformerEdit, DeleteKeyAndUndoRestoreIt) {
  Scene s;
  s.layer.apply_edit(s.move(3, {14, 15}, Vec3(0.0f, 0.3f, 0.2f)), s.skinned);
  s.layer.apply_edit(s.move(9, {15}, Vec3(0.1f, 0.0f, 0.0f)), s.skinned);
  const std::string with_both = s.layer.to_json();
  const std::vector<Vec3> shown_at_3 = s.evaluate(3);
  s.layer.delete_key(3);
  EXPECT_EQ(s.layer.track().find_key(3), nullptr);
  ASSERT_EQ(s.layer.track().keys().size(), 1u);
  // With only the key at 9 left, frame 3 holds that key's value.
  EXPECT_TRUE(same_bits(s.evaluate(3), s.evaluate(9)));
  EXPECT_EQ(kind_of([&] { s.layer.delete_key(3); }), LayerError::Kind::not_found);
  EXPECT_EQ(kind_of([&] { s.layer.delete_key(100); }), LayerError::Kind::not_found);
  ASSERT_TRUE(s.layer.undo());
  EXPECT_EQ(s.layer.to_json(), with_both);
  EXPECT_TRUE(same_bits(s.evaluate(3), shown_at_3));
  ASSERT_TRUE(s.layer.redo());
  EXPECT_EQ(s.layer.track().find_key(3), nullptr);
}

TEST(DeformerEdit, BadEditsAreRefusedAndChangeNothing) {
  Scene s;
  s.layer.apply_edit(s.move(0, {10}, Vec3(0.0f, 0.0f, 0.4f)), s.skinned);
  const std::string state = s.layer.to_json();
  const auto refused = [&](const WorldEdit& edit, std::span<const Vec3> skinned,
                           const std::string& fragment) {
    try {
      s.layer.apply_edit(edit, skinned);
      ADD_FAILURE() << "accepted: " << fragment;
    } catch (const LayerError& e) {
      EXPECT_EQ(e.kind(), LayerError::Kind::invalid_argument);
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
    EXPECT_EQ(s.layer.to_json(), state);
  };
  const Vec3 p(1.0f, 2.0f, 3.0f);
  refused(WorldEdit{4, {1, 2}, {p}}, s.skinned, "2 vertices but 1 displayed");
  refused(WorldEdit{4, {1, 64}, {p, p}}, s.skinned, "vertex 64");
  refused(WorldEdit{4, {7, 3, 7}, {p, p, p}}, s.skinned, "vertex 7 is given more than once");
  refused(WorldEdit{4, {1}, {Vec3(0.0f, std::numeric_limits<float>::quiet_NaN(), 0.0f)}}, s.skinned,
          "vertex 1");
  std::vector<Vec3> bad_skinned = s.skinned;
  bad_skinned[2].z = std::numeric_limits<float>::infinity();
  refused(WorldEdit{4, {1}, {p}}, bad_skinned, "vertex 2");
  std::vector<Vec3> short_skinned(s.skinned.begin(), s.skinned.end() - 2);
  refused(WorldEdit{4, {1}, {p}}, short_skinned, "62 vertices");
  ASSERT_TRUE(s.layer.undo());
  EXPECT_FALSE(s.layer.can_undo());  // the refused edits left no history step

  Layer unbound(s.mesh.topology);
  EXPECT_EQ(kind_of([&] {
              unbound.apply_edit(WorldEdit{0, {1}, {p}}, s.skinned);
            }),
            LayerError::Kind::not_bound);
}

}  // namespace
