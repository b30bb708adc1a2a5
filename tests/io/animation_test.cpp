// Animation sampling at chosen times against hand values, node hierarchy evaluation, animation
// selection and the default frame range.
#include <cmath>

#include <gtest/gtest.h>

#include <pointanim/io.hpp>

#include "gltf_builder.hpp"

namespace pa::io {
namespace {

using test::GltfBuilder;
using test::json;

Channel make_channel(Path path, Interpolation interpolation, std::vector<float> times,
                     std::vector<float> values) {
  Channel c;
  c.path = path;
  c.interpolation = interpolation;
  c.times = std::move(times);
  c.values = std::move(values);
  return c;
}

void expect_vec(const glm::dvec4& actual, const glm::dvec4& expected, double tolerance = 1e-6) {
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(actual[i], expected[i], tolerance) << "component " << i;
}

TEST(Animation, LinearTranslationInterpolatesAndClamps) {
  const Channel c =
      make_channel(Path::translation, Interpolation::linear, {1, 3}, {0, 0, 0, 2, 4, 6});
  expect_vec(sample_channel(c, 2.0), {1, 2, 3, 0});
  expect_vec(sample_channel(c, 1.5), {0.5, 1, 1.5, 0});
  expect_vec(sample_channel(c, 0.0), {0, 0, 0, 0});   // before the first key
  expect_vec(sample_channel(c, 10.0), {2, 4, 6, 0});  // after the last key
  expect_vec(sample_channel(c, 3.0), {2, 4, 6, 0});   // exactly at the last key
}

TEST(Animation, LinearRotationSlerpsAtConstantAngularSpeed) {
  const float h = std::sqrt(0.5f);
  // identity -> 90 degrees about z
  const Channel c =
      make_channel(Path::rotation, Interpolation::linear, {0, 1}, {0, 0, 0, 1, 0, 0, h, h});
  // A quarter of the way: 22.5 degrees, i.e. quaternion half-angle 11.25 degrees (a lerp would not
  // give this angle).
  const double a = 0.25 * (M_PI / 2) / 2;
  expect_vec(sample_channel(c, 0.25), {0, 0, std::sin(a), std::cos(a)}, 1e-6);
  const double b = 0.5 * (M_PI / 2) / 2;
  expect_vec(sample_channel(c, 0.5), {0, 0, std::sin(b), std::cos(b)}, 1e-6);
}

TEST(Animation, SlerpTakesTheShortestPath) {
  const float h = std::sqrt(0.5f);
  // The second key is -q(90 degrees about z): the same rotation, written on the far hemisphere.
  const Channel c =
      make_channel(Path::rotation, Interpolation::linear, {0, 1}, {0, 0, 0, 1, 0, 0, -h, -h});
  const glm::dvec4 q = sample_channel(c, 0.5);
  // 45 degrees about z, up to sign (the long way round would be 135 degrees).
  const double angle = 2 * std::acos(std::abs(q.w));
  EXPECT_NEAR(angle, M_PI / 4, 1e-6);
  EXPECT_NEAR(std::abs(q.z), std::sin(M_PI / 8), 1e-6);
}

TEST(Animation, RotationResultsAreUnitQuaternions) {
  // Keys that are not unit length still give unit results.
  const Channel c =
      make_channel(Path::rotation, Interpolation::linear, {0, 1}, {0, 0, 0, 2, 0, 3, 0, 3});
  for (const double t : {-1.0, 0.0, 0.3, 0.77, 1.0, 5.0})
    EXPECT_NEAR(glm::length(sample_channel(c, t)), 1.0, 1e-12);
}

TEST(Animation, StepHoldsEachKeyUntilTheNext) {
  const Channel c =
      make_channel(Path::scale, Interpolation::step, {0, 1, 2}, {1, 1, 1, 2, 2, 2, 3, 3, 3});
  EXPECT_DOUBLE_EQ(sample_channel(c, 0.99).x, 1.0);
  EXPECT_DOUBLE_EQ(sample_channel(c, 1.0).x, 2.0);
  EXPECT_DOUBLE_EQ(sample_channel(c, 1.5).y, 2.0);
  EXPECT_DOUBLE_EQ(sample_channel(c, 2.0).z, 3.0);
  EXPECT_DOUBLE_EQ(sample_channel(c, 7.0).z, 3.0);
  EXPECT_DOUBLE_EQ(sample_channel(c, -1.0).x, 1.0);
}

TEST(Animation, CubicSplineIsHermiteWithTangentsScaledByTheInterval) {
  // Keys at t = 0 and 2 (interval 2); per key: in-tangent, value, out-tangent.
  // x: v0 = 0, out0 = 2, in1 = -1, v1 = 1. At s = 0.5 the Hermite basis is h00 = 0.5,
  // h10 = 0.125, h01 = 0.5, h11 = -0.125, so x = 0 + 2*0.125*2 + 0.5*1 + 2*(-0.125)*(-1) = 1.25.
  // y: both tangents 0, v0 = 4, v1 = 8: y = 6 at the middle; at s = 0.25: h00 = 0.84375, h01 =
  // 0.15625 gives 4.625.
  const Channel c = make_channel(Path::translation, Interpolation::cubic_spline, {0, 2},
                                 {/*key 0*/ 9, 9, 9, 0, 4, 0, 2, 0, 0,
                                  /*key 1*/ -1, 0, 0, 1, 8, 0, 9, 9, 9});
  expect_vec(sample_channel(c, 1.0), {1.25, 6, 0, 0});
  EXPECT_NEAR(sample_channel(c, 0.5).y, 4.625, 1e-12);
  // At and beyond the keys: the values, never the tangents (the 9s).
  expect_vec(sample_channel(c, 0.0), {0, 4, 0, 0});
  expect_vec(sample_channel(c, 2.0), {1, 8, 0, 0});
  expect_vec(sample_channel(c, -3.0), {0, 4, 0, 0});
  expect_vec(sample_channel(c, 9.0), {1, 8, 0, 0});
}

TEST(Animation, CubicSplineRotationIsNormalisedAfterwards) {
  const float h = std::sqrt(0.5f);
  // identity -> 90 degrees about z, zero tangents: the Hermite blend at s = 0.5 is the plain
  // average (0, 0, h/2, (1+h)/2), then normalised.
  const Channel c =
      make_channel(Path::rotation, Interpolation::cubic_spline, {0, 1},
                   {0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, /**/ 0, 0, 0, 0, 0, 0, h, h, 0, 0, 0, 0});
  const glm::dvec4 q = sample_channel(c, 0.5);
  const glm::dvec4 raw(0, 0, h / 2.0, (1.0 + h) / 2.0);
  expect_vec(q, raw / glm::length(raw));
  EXPECT_NEAR(glm::length(q), 1.0, 1e-12);
}

TEST(Animation, WorldTransformsComposeParentsBeforeChildren) {
  Scene scene;
  scene.nodes.resize(3);
  scene.nodes[0].children = {1};
  scene.nodes[0].translation = {1, 0, 0};
  scene.nodes[1].parent = 0;
  scene.nodes[1].children = {2};
  scene.nodes[1].rotation = glm::angleAxis(static_cast<float>(M_PI / 2), Vec3(0, 0, 1));
  scene.nodes[2].parent = 1;
  scene.nodes[2].translation = {2, 0, 0};
  scene.nodes[2].scale = {3, 3, 3};
  const auto world = node_world_transforms(scene, std::nullopt, 0.0);
  // Node 2's origin: (1,0,0) + R90 (2,0,0) = (1, 2, 0); its x axis: R90 * 3 (1,0,0) = (0, 3, 0).
  EXPECT_NEAR(world[2][3].x, 1.0f, 1e-6f);
  EXPECT_NEAR(world[2][3].y, 2.0f, 1e-6f);
  EXPECT_NEAR(world[2][0].x, 0.0f, 1e-6f);
  EXPECT_NEAR(world[2][0].y, 3.0f, 1e-6f);
}

TEST(Animation, ChannelsOverrideTheNodesOwnProperty) {
  Scene scene;
  scene.nodes.resize(1);
  scene.nodes[0].translation = {5, 5, 5};
  scene.nodes[0].scale = {2, 2, 2};
  Animation animation;
  animation.channels.push_back(
      make_channel(Path::translation, Interpolation::linear, {0, 1}, {0, 0, 0, 1, 0, 0}));
  animation.end_time = 1;
  scene.animations.push_back(animation);
  const auto world = node_world_transforms(scene, 0, 0.5);
  EXPECT_FLOAT_EQ(world[0][3].x, 0.5f);  // animated translation replaces (5,5,5)
  EXPECT_FLOAT_EQ(world[0][3].y, 0.0f);
  EXPECT_FLOAT_EQ(world[0][0].x, 2.0f);  // the unanimated scale stays
  EXPECT_THROW(node_world_transforms(scene, 1, 0.0), std::out_of_range);
}

// A pose layer's driver rotation: q_rest^-1 q, with q sampled (or the static rotation when no
// channel drives the node) and q_rest the node's static rotation.
TEST(Animation, RotationFromRestIsTheRestInverseTimesTheRotation) {
  Scene scene;
  scene.nodes.resize(2);
  scene.nodes[0].name = "shoulder";
  scene.nodes[1].name = "elbow";
  scene.nodes[1].rotation = glm::angleAxis(static_cast<float>(M_PI / 6), Vec3(1, 0, 0));  // rest
  scene.skin = Skin{{0, 1}, {glm::mat4(1.0f), glm::mat4(1.0f)}};
  const float h = std::sqrt(0.5f);
  Animation animation;
  Channel bend = make_channel(Path::rotation, Interpolation::linear, {0, 1},
                              {0, 0, 0, 1, 0, 0, h, h});  // identity -> 90 degrees about z
  bend.node = 1;
  animation.channels.push_back(bend);
  animation.end_time = 1;
  scene.animations.push_back(animation);
  // Without the clip, and on a node no channel drives: at rest.
  expect_vec(rotation_from_rest(scene, 1, std::nullopt, 0.5), {0, 0, 0, 1});
  expect_vec(rotation_from_rest(scene, 0, 0, 0.5), {0, 0, 0, 1});
  // At t = 1: r = rest^-1 * (90 about z), checked against glm's product written out here.
  const glm::dquat rest = glm::angleAxis(M_PI / 6, glm::dvec3(1, 0, 0));
  const glm::dquat now = glm::angleAxis(M_PI / 2, glm::dvec3(0, 0, 1));
  const glm::dquat want = glm::conjugate(rest) * now;
  expect_vec(rotation_from_rest(scene, 1, 0, 1.0), {want.x, want.y, want.z, want.w});
  // Joints are found by node name among the skin's joints only.
  EXPECT_EQ(find_skin_joint(scene, "elbow"), 1u);
  EXPECT_EQ(find_skin_joint(scene, "wrist"), std::nullopt);
  scene.skin.reset();
  EXPECT_EQ(find_skin_joint(scene, "elbow"), std::nullopt);
  EXPECT_THROW(rotation_from_rest(scene, 2, std::nullopt, 0.0), std::out_of_range);
}

TEST(Animation, LoadedCubicAndStepSamplersSampleAsTheyWereWritten) {
  GltfBuilder b;
  const int positions = b.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", 3);
  b.add_mesh(json::array({{{"attributes", {{"POSITION", positions}}}}}));
  b.add_root(b.add_node({{"mesh", 0}}));
  const int times = b.add_floats({0.5f, 2.5f}, "SCALAR", 1);
  const int cubic =
      b.add_floats({0, 0, 0, 0, 0, 0, 2, 0, 0, /**/ -1, 0, 0, 1, 0, 0, 0, 0, 0}, "VEC3", 3);
  const int step = b.add_floats({1, 1, 1, 4, 4, 4}, "VEC3", 3);
  b.doc["animations"] = json::array(
      {{{"name", "moves"},
        {"channels",
         json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}},
                      {{"sampler", 1}, {"target", {{"node", 0}, {"path", "scale"}}}},
                      {{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}})},
        {"samplers",
         json::array({{{"input", times}, {"output", cubic}, {"interpolation", "CUBICSPLINE"}},
                      {{"input", times}, {"output", step}, {"interpolation", "STEP"}}})}}});
  const auto path = test::scratch_dir("anim_loaded") / "moves.gltf";
  b.write_gltf(path);
  const Scene scene = load_scene(path);
  ASSERT_EQ(scene.animations.size(), 1u);
  const Animation& animation = scene.animations[0];
  ASSERT_EQ(animation.channels.size(), 2u);  // the weights channel is ignored...
  EXPECT_FALSE(scene.notes.empty());         // ...with a note
  EXPECT_EQ(animation.channels[0].interpolation, Interpolation::cubic_spline);
  EXPECT_EQ(animation.channels[0].values.size(), 18u);
  EXPECT_FLOAT_EQ(animation.start_time, 0.5f);
  EXPECT_FLOAT_EQ(animation.end_time, 2.5f);
  // Same numbers as the hand-computed Hermite above: 1.25 at the middle (t = 1.5).
  EXPECT_NEAR(sample_channel(animation.channels[0], 1.5).x, 1.25, 1e-6);
  EXPECT_DOUBLE_EQ(sample_channel(animation.channels[1], 2.0).x, 1.0);
  const auto world = node_world_transforms(scene, 0, 1.5);
  EXPECT_NEAR(world[0][3].x, 1.25f, 1e-6f);
  EXPECT_FLOAT_EQ(world[0][0].x, 1.0f);
}

Scene scene_with_animations() {
  Scene scene;
  scene.source = "test.glb";
  for (const char* name : {"Survey", "Walk", "Run"}) {
    Animation a;
    a.name = name;
    scene.animations.push_back(a);
  }
  return scene;
}

TEST(Animation, FindAnimationByIndexOrName) {
  const Scene scene = scene_with_animations();
  EXPECT_EQ(find_animation(scene, "0"), 0u);
  EXPECT_EQ(find_animation(scene, "2"), 2u);
  EXPECT_EQ(find_animation(scene, "Walk"), 1u);
  try {
    find_animation(scene, "Jump");
    FAIL() << "no throw";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("test.glb"), std::string::npos) << message;
    EXPECT_NE(message.find("\"Jump\""), std::string::npos) << message;
    EXPECT_NE(message.find("1 \"Walk\""), std::string::npos) << message;  // lists the choices
  }
  EXPECT_THROW(find_animation(scene, "3"), InputError);
  EXPECT_THROW(find_animation(Scene{}, "0"), InputError);
}

TEST(Animation, LastFrameIsTheFlooredDurationTimesFps) {
  Scene scene = scene_with_animations();
  scene.animations[0].end_time = 2.0f;
  scene.animations[1].end_time = 0.99999994f;  // just below 1 s: 23.99999856 frames at 24 fps
  scene.animations[2].start_time = 0.5f;       // the start offset does not shorten the range
  scene.animations[2].end_time = 0.5f;
  EXPECT_EQ(last_frame(scene, 0, 24.0), 48);
  EXPECT_EQ(last_frame(scene, 1, 24.0), 23);
  EXPECT_EQ(last_frame(scene, 2, 30.0), 15);
  EXPECT_EQ(last_frame(scene, std::nullopt, 24.0), 0);
  EXPECT_THROW(last_frame(scene, 0, 0.0), InputError);
  EXPECT_THROW(last_frame(scene, 0, std::nan("")), InputError);
  EXPECT_THROW(last_frame(scene, 5, 24.0), std::out_of_range);
}

}  // namespace
}  // namespace pa::io
