// The stack: layers are sums in tangent space over one set of frames (weight, mask, mute, solo),
// edits make the displayed mesh what the brush produced on weighted and masked layers, and one
// undo history covers every layer.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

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
using pa::test::same_bits;

struct Scene : pa::test::BentTube {
  std::vector<Frame> frames() const {
    std::vector<Frame> out(skinned.size());
    layer.frames(skinned, out);
    return out;
  }
};

void expect_near(const Vec3& got, const Vec3& want, float tolerance, const std::string& what) {
  EXPECT_NEAR(got.x, want.x, tolerance) << what;
  EXPECT_NEAR(got.y, want.y, tolerance) << what;
  EXPECT_NEAR(got.z, want.z, tolerance) << what;
}

void expect_shows(const Scene& s, const WorldEdit& edit, double frame) {
  const std::vector<Vec3> shown = s.evaluate(frame);
  for (size_t i = 0; i < edit.vertices.size(); ++i)
    expect_near(shown[edit.vertices[i]], edit.displayed[i], 1e-5f,
                "vertex " + std::to_string(edit.vertices[i]));
}

TEST(DeformerStack, ANewDeformerHasOneLayerNamedLayer1) {
  Scene s;
  ASSERT_EQ(s.layer.layer_count(), 1u);
  EXPECT_EQ(s.layer.stack_layer(0).name, "Layer 1");
  EXPECT_EQ(s.layer.current_layer(), 0u);
  EXPECT_TRUE(s.layer.is_active(0));
  EXPECT_EQ(s.layer.stack_layer(0).weight_at(3.0), 1.0);
  EXPECT_TRUE(s.layer.stack_layer(0).mask.empty());
}

TEST(DeformerStack, NamesAreNonEmptyAndUnique) {
  Scene s;
  EXPECT_THROW(s.layer.add_layer(""), LayerError);
  EXPECT_THROW(s.layer.add_layer("Layer 1"), LayerError);
  EXPECT_EQ(s.layer.add_layer("fix"), 1u);
  EXPECT_EQ(s.layer.current_layer(), 1u);
  EXPECT_THROW(s.layer.rename_layer(1, "Layer 1"), LayerError);
  s.layer.rename_layer(1, "fix");  // its own name is fine
  s.layer.rename_layer(1, "elbow");
  EXPECT_EQ(s.layer.find_layer("elbow"), 1u);
  EXPECT_FALSE(s.layer.find_layer("fix"));
}

// The stack's offset is sum W m O in tangent space, added through the one frame of the vertex.
TEST(DeformerStack, TwoLayersAreASumThroughOneFrame) {
  Scene s;
  const WorldEdit a = s.move(5, {10, 11, 12, 20}, Vec3(0.2f, 0.1f, -0.3f));
  s.layer.apply_edit(a, s.skinned);
  s.layer.add_layer("second");
  s.layer.set_weight_key(5, 0.5);
  const WorldEdit b = s.move(5, {12, 20, 30}, Vec3(-0.1f, 0.25f, 0.05f));
  s.layer.apply_edit(b, s.skinned);
  expect_shows(s, b, 5.0);  // what you see, with the weight

  const std::vector<Frame> frames = s.frames();
  const std::vector<Vec3> shown = s.evaluate(5.0);
  for (uint32_t v = 0; v < shown.size(); ++v) {
    const Vec3 sum = s.layer.stack_layer(0).track.keys()[0].offsets.at(v) +
                     0.5f * s.layer.stack_layer(1).track.keys()[0].offsets.at(v);
    expect_near(shown[v], s.skinned[v] + pa::tangent_space::offset_to_world(frames[v], sum), 1e-6f,
                "vertex " + std::to_string(v));
  }
}

TEST(DeformerStack, AnEmptyOrZeroWeightLayerChangesNoBit) {
  Scene s;
  s.layer.apply_edit(s.move(3, {1, 2, 3, 40}, Vec3(0.1f, 0.2f, 0.3f)), s.skinned);
  s.layer.apply_edit(s.move(9, {2, 3, 50}, Vec3(-0.1f, 0.0f, 0.3f)), s.skinned);
  std::vector<std::vector<Vec3>> before;
  for (double f : {0.0, 3.0, 5.5, 9.0})
    before.push_back(s.evaluate(f));
  const auto memory = s.layer.memory_usage().key_bytes;
  s.layer.add_layer("empty");
  s.layer.add_layer("zero");
  s.layer.apply_edit(s.move(3, {1, 5, 60}, Vec3(0.5f, 0.5f, 0.5f)), s.skinned);
  s.layer.set_weight_key(0, 0.0);
  size_t i = 0;
  for (double f : {0.0, 3.0, 5.5, 9.0})
    EXPECT_TRUE(same_bits(s.evaluate(f), before[i++])) << f;
  // Empty layers hold no per-vertex memory: the keys' bytes do not grow with them.
  const auto with_keys = s.layer.memory_usage().key_bytes;
  EXPECT_GT(with_keys, memory);
  for (int k = 0; k < 20; ++k)
    s.layer.add_layer("more " + std::to_string(k));
  EXPECT_EQ(s.layer.memory_usage().key_bytes, with_keys);
}

TEST(DeformerStack, WeightKeysInterpolateAndHold) {
  Scene s;
  const WorldEdit a = s.move(4, {10, 11}, Vec3(0.0f, 0.4f, 0.0f));
  s.layer.apply_edit(a, s.skinned);
  s.layer.set_interpolation(Interpolation::linear);
  s.layer.set_weight_key(0, 0.0);
  s.layer.set_weight_key(10, 2.0);
  const auto& layer = s.layer.stack_layer(0);
  EXPECT_EQ(layer.weight_at(-5.0), 0.0);
  EXPECT_EQ(layer.weight_at(5.0), 1.0);
  EXPECT_EQ(layer.weight_at(2.5), 0.5);
  EXPECT_EQ(layer.weight_at(30.0), 2.0);
  const std::vector<Frame> frames = s.frames();
  const Vec3 offset = layer.track.keys()[0].offsets.at(10);
  for (double f : {-1.0, 2.5, 5.0, 12.0}) {
    const Vec3 want =
        s.skinned[10] + pa::tangent_space::offset_to_world(
                            frames[10], static_cast<float>(layer.weight_at(f)) * offset);
    expect_near(s.evaluate(f)[10], want, 1e-6f, "frame " + std::to_string(f));
  }
  EXPECT_THROW(s.layer.set_weight_key(1, std::nan("")), LayerError);
  EXPECT_THROW(s.layer.delete_weight_key(7), LayerError);
  s.layer.delete_weight_key(0);
  EXPECT_EQ(s.layer.stack_layer(0).weight_at(-5.0), 2.0);  // one key left: held everywhere
}

// What you see at a key on a weighted layer above another layer: the displayed positions are the
// brush's, and the lower layer's keys are untouched.
TEST(DeformerStack, StrokeOnAWeightedLayerShowsWhatTheBrushMade) {
  Scene s;
  s.layer.apply_edit(s.move(6, {10, 11, 12, 13}, Vec3(0.2f, 0.0f, 0.1f)), s.skinned);
  const auto lower = s.layer.stack_layer(0).track.keys()[0].offsets;
  s.layer.add_layer("weighted");
  s.layer.set_weight_key(6, 0.25);
  const WorldEdit first = s.move(6, {11, 12, 20}, Vec3(0.0f, 0.3f, -0.1f));
  s.layer.apply_edit(first, s.skinned);
  expect_shows(s, first, 6.0);
  const WorldEdit second = s.move(6, {12, 20, 21}, Vec3(0.1f, -0.1f, 0.2f));
  s.layer.apply_edit(second, s.skinned);
  expect_shows(s, second, 6.0);
  EXPECT_EQ(s.layer.stack_layer(0).track.keys()[0].offsets.values, lower.values);
  // The weighted layer holds four times what it shows.
  const std::vector<Frame> frames = s.frames();
  const Vec3 held = s.layer.stack_layer(1).track.keys()[0].offsets.at(21);
  const Vec3 shown = s.evaluate(6.0)[21] - s.skinned[21];
  expect_near(pa::tangent_space::offset_to_world(frames[21], held), 4.0f * shown, 1e-5f, "21");
}

TEST(DeformerStack, StrokeOnAMaskedLayerShowsWhatTheBrushMadeWhereTheMaskAllows) {
  Scene s;
  s.layer.add_layer("masked");
  std::vector<float> mask(s.skinned.size(), 1.0f);
  mask[10] = 0.5f;
  mask[11] = 0.0f;
  mask[12] = 1e-7f;
  s.layer.set_mask(mask);
  EXPECT_EQ(s.layer.stack_layer(1).masked_vertex_count(), 3u);
  const std::vector<Vec3> before = s.evaluate(2.0);
  const WorldEdit edit = s.move(2, {9, 10, 11, 12}, Vec3(0.1f, 0.2f, 0.3f));
  s.layer.apply_edit(edit, s.skinned);
  const std::vector<Vec3> after = s.evaluate(2.0);
  expect_near(after[9], edit.displayed[0], 1e-5f, "9");
  expect_near(after[10], edit.displayed[1], 1e-5f, "10");
  // Below the threshold the layer cannot show a change: the vertices stay as they were.
  EXPECT_EQ(after[11], before[11]);
  EXPECT_EQ(after[12], before[12]);
  EXPECT_EQ(s.layer.track().keys()[0].offsets.at(11), Vec3(0.0f));
  EXPECT_THROW(s.layer.set_mask(std::vector<float>(s.skinned.size(), 1.5f)), LayerError);
}

TEST(DeformerStack, MaskPaintingFollowsTheSpec) {
  Scene s;
  const std::vector<uint32_t> vertices = {3, 4, 5};
  const std::vector<float> weights = {1.0f, 0.5f, 0.25f};
  s.layer.paint_mask(vertices, weights, false);
  EXPECT_EQ(s.layer.stack_layer(0).mask_at(3), 0.0f);
  EXPECT_EQ(s.layer.stack_layer(0).mask_at(4), 0.5f);
  EXPECT_EQ(s.layer.stack_layer(0).mask_at(5), 0.75f);
  EXPECT_EQ(s.layer.stack_layer(0).mask_at(6), 1.0f);
  s.layer.paint_mask(vertices, weights, true);  // m + (1 - m) w
  EXPECT_EQ(s.layer.stack_layer(0).mask_at(3), 1.0f);
  EXPECT_EQ(s.layer.stack_layer(0).mask_at(4), 0.75f);
  EXPECT_EQ(s.layer.stack_layer(0).mask_at(5), 0.8125f);
  // A strength above 1 clamps into [0, 1].
  s.layer.paint_mask(std::vector<uint32_t>{4}, std::vector<float>{3.0f}, false);
  EXPECT_EQ(s.layer.stack_layer(0).mask_at(4), 0.0f);
  ASSERT_TRUE(s.layer.undo());
  EXPECT_EQ(s.layer.stack_layer(0).mask_at(4), 0.75f);
  EXPECT_THROW(
      s.layer.paint_mask(std::vector<uint32_t>{4, 4}, std::vector<float>{1.0f, 1.0f}, false),
      LayerError);
}

TEST(DeformerStack, MuteAndSoloChooseTheActiveLayers) {
  Scene s;
  const WorldEdit a = s.move(1, {10}, Vec3(0.3f, 0.0f, 0.0f));
  s.layer.apply_edit(a, s.skinned);
  s.layer.add_layer("b");
  const WorldEdit b = s.move(1, {20}, Vec3(0.0f, 0.3f, 0.0f));
  s.layer.apply_edit(b, s.skinned);
  const std::vector<Vec3> both = s.evaluate(1.0);
  expect_near(both[10], a.displayed[0], 1e-5f, "a");
  expect_near(both[20], b.displayed[0], 1e-5f, "b");

  s.layer.set_mute(0, true);
  EXPECT_FALSE(s.layer.is_active(0));
  std::vector<Vec3> shown = s.evaluate(1.0);
  EXPECT_EQ(shown[10], s.skinned[10]);
  expect_near(shown[20], b.displayed[0], 1e-5f, "b while a is muted");
  s.layer.set_mute(0, false);

  s.layer.set_solo(0, true);
  EXPECT_FALSE(s.layer.is_active(1));
  shown = s.evaluate(1.0);
  expect_near(shown[10], a.displayed[0], 1e-5f, "a solo");
  EXPECT_EQ(shown[20], s.skinned[20]);

  // The current layer (b) is not active: its edits, deletions and weight keys are refused and
  // change nothing.
  const std::string before = s.layer.to_json();
  try {
    s.layer.apply_edit(s.move(1, {20}, Vec3(1.0f)), s.skinned);
    ADD_FAILURE() << "an edit on an inactive layer was made";
  } catch (const LayerError& e) {
    EXPECT_EQ(e.kind(), LayerError::Kind::inactive_layer);
  }
  EXPECT_THROW(s.layer.delete_key(1), LayerError);
  EXPECT_THROW(s.layer.set_weight_key(1, 0.5), LayerError);
  EXPECT_THROW(s.layer.paint_mask(std::vector<uint32_t>{1}, std::vector<float>{1.0f}, false),
               LayerError);
  EXPECT_EQ(s.layer.to_json(), before);
  s.layer.set_solo(1, true);  // two solo layers: both show
  EXPECT_TRUE(s.layer.is_active(0));
  EXPECT_TRUE(s.layer.is_active(1));
}

TEST(DeformerStack, OneHistoryAcrossLayers) {
  Scene s;
  const std::string empty = s.layer.to_json();
  s.layer.apply_edit(s.move(2, {10, 11}, Vec3(0.1f)), s.skinned);  // 1: layer 1
  s.layer.add_layer("b");
  s.layer.apply_edit(s.move(2, {11, 12}, Vec3(0.2f)), s.skinned);  // 2: b
  s.layer.select_layer(0);
  s.layer.set_weight_key(2, 0.5);  // 3
  s.layer.select_layer(1);
  s.layer.paint_mask(std::vector<uint32_t>{12}, std::vector<float>{0.5f}, false);  // 4
  s.layer.delete_key(2);                                                           // 5
  std::vector<std::string> states;
  states.push_back(s.layer.to_json());
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(s.layer.undo()) << k;
    states.push_back(s.layer.to_json());
  }
  EXPECT_FALSE(s.layer.undo());
  EXPECT_TRUE(s.layer.stack_layer(0).track.empty());
  EXPECT_TRUE(s.layer.stack_layer(1).track.empty());
  EXPECT_TRUE(s.layer.stack_layer(0).weights.empty());
  EXPECT_EQ(s.layer.stack_layer(1).masked_vertex_count(), 0u);
  for (int k = 4; k >= 0; --k) {
    ASSERT_TRUE(s.layer.redo());
    EXPECT_EQ(s.layer.to_json(), states[static_cast<size_t>(k)]) << k;
  }
  // Undo does not change the current layer (a setting).
  EXPECT_EQ(s.layer.current_layer(), 1u);
  (void)empty;
}

TEST(DeformerStack, RemovingALayerDropsItsHistoryAndKeepsTheCurrentOne) {
  Scene s;
  s.layer.apply_edit(s.move(2, {10}, Vec3(0.1f)), s.skinned);
  s.layer.add_layer("b");
  s.layer.apply_edit(s.move(2, {11}, Vec3(0.1f)), s.skinned);
  s.layer.add_layer("c");
  s.layer.select_layer(2);
  s.layer.remove_layer(1);
  EXPECT_EQ(s.layer.layer_count(), 2u);
  EXPECT_EQ(s.layer.stack_layer(s.layer.current_layer()).name, "c");
  ASSERT_TRUE(s.layer.undo());  // Layer 1's edit: b's is gone with b
  EXPECT_TRUE(s.layer.stack_layer(0).track.empty());
  EXPECT_FALSE(s.layer.undo());
  s.layer.move_layer(1, 0);
  EXPECT_EQ(s.layer.stack_layer(0).name, "c");
  EXPECT_EQ(s.layer.current_layer(), 0u);
  s.layer.remove_layer(0);
  EXPECT_EQ(s.layer.current_layer(), 0u);
  EXPECT_THROW(s.layer.remove_layer(0), LayerError);  // the last one
  EXPECT_THROW(s.layer.select_layer(1), LayerError);
}

// Erase toward the stack without the current layer scales the current layer's offset by 1 - w.
TEST(DeformerStack, EraseTowardTheOtherLayersScalesTheCurrentOffset) {
  Scene s;
  s.layer.apply_edit(s.move(3, {10, 11}, Vec3(0.3f, 0.0f, 0.0f)), s.skinned);
  s.layer.add_layer("top");
  s.layer.apply_edit(s.move(3, {10, 11}, Vec3(0.0f, 0.2f, 0.1f)), s.skinned);
  s.layer.set_weight_key(3, 0.5);
  const Vec3 offset = s.layer.track().keys()[0].offsets.at(10);
  std::vector<Vec3> base(s.skinned.size());
  s.layer.evaluate_without_current(3.0, s.skinned, base);
  const std::vector<Vec3> shown = s.evaluate(3.0);
  const double w = 0.25;
  WorldEdit erase{
      3, {10}, {Vec3(glm::dvec3(base[10]) + (1.0 - w) * glm::dvec3(shown[10] - base[10]))}};
  s.layer.apply_edit(erase, s.skinned);
  expect_near(s.layer.track().keys()[0].offsets.at(10), 0.75f * offset, 1e-5f, "erased");
}

}  // namespace
