// Skinning against positions worked out by hand on small rigs whose every transform the test
// chose, and on the Khronos SimpleSkin sample.
#include <cmath>
#include <cstring>

#include <tbb/global_control.h>

#include <gtest/gtest.h>

#include <pointanim/io.hpp>

#include "gltf_builder.hpp"

namespace pa::io {
namespace {

using test::GltfBuilder;
using test::json;
using test::kFloat;
using test::kUnsignedByte;
using test::kUnsignedShort;

constexpr float kTolerance = 1e-5f;

void expect_near(const Vec3& actual, const Vec3& expected, const char* what) {
  EXPECT_NEAR(actual.x, expected.x, kTolerance) << what;
  EXPECT_NEAR(actual.y, expected.y, kTolerance) << what;
  EXPECT_NEAR(actual.z, expected.z, kTolerance) << what;
}

std::vector<Vec3> skinned(const Scene& scene, std::optional<uint32_t> animation, double time) {
  std::vector<Vec3> out(scene.vertex_count);
  skin(scene, animation, time, out);
  return out;
}

// Two joints along +x: "root" at the origin, "tip" at (1,0,0). Vertices A (0.5,0,0) and
// D (0.5,0.2,0) follow the root, B (1.5,0,0) the tip, C (1.5,0.2,0) half each. The mesh node has
// its own transform (translation 10, scale 3), which skinning must ignore.
// Animation 0 "bend": the tip turns about +z, 0 / 90 / 180 degrees at t = 0 / 1 / 2 (LINEAR).
// Animation 1 "lift": the root steps up by (0,1,0) at t = 1 (STEP).
GltfBuilder two_joint_arm() {
  GltfBuilder b;
  const int positions = b.add_floats(
      {0.5f, 0.0f, 0.0f, 1.5f, 0.0f, 0.0f, 1.5f, 0.2f, 0.0f, 0.5f, 0.2f, 0.0f}, "VEC3", 3);
  const int joints =
      b.add_accessor(std::vector<uint16_t>{0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0},
                     kUnsignedShort, "VEC4", 4);
  const int weights =
      b.add_floats({1, 0, 0, 0, 1, 0, 0, 0, 0.5f, 0.5f, 0, 0, 1, 0, 0, 0}, "VEC4", 4);
  const int indices =
      b.add_accessor(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}, kUnsignedShort, "SCALAR", 6);
  const int inverse_bind = b.add_floats({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0,  0, 0, 1,  //
                                         1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -1, 0, 0, 1},
                                        "MAT4", 16);
  b.add_mesh(json::array(
      {{{"attributes", {{"POSITION", positions}, {"JOINTS_0", joints}, {"WEIGHTS_0", weights}}},
        {"indices", indices}}}));
  b.add_root(b.add_node({{"name", "arm"},
                         {"mesh", 0},
                         {"skin", 0},
                         {"translation", {10, 0, 0}},
                         {"scale", {3, 3, 3}}}));
  b.add_root(b.add_node({{"name", "root"}, {"children", {2}}}));
  b.add_node({{"name", "tip"}, {"translation", {1, 0, 0}}});
  b.doc["skins"] = json::array({{{"joints", {1, 2}}, {"inverseBindMatrices", inverse_bind}}});

  const float h = std::sqrt(0.5f);
  const int bend_times = b.add_floats({0, 1, 2}, "SCALAR", 1);
  const int bend_values = b.add_floats({0, 0, 0, 1, 0, 0, h, h, 0, 0, 1, 0}, "VEC4", 4);
  const int lift_times = b.add_floats({0, 1}, "SCALAR", 1);
  const int lift_values = b.add_floats({0, 0, 0, 0, 1, 0}, "VEC3", 3);
  b.doc["animations"] = json::array(
      {{{"name", "bend"},
        {"channels",
         json::array({{{"sampler", 0}, {"target", {{"node", 2}, {"path", "rotation"}}}}})},
        {"samplers",
         json::array(
             {{{"input", bend_times}, {"output", bend_values}, {"interpolation", "LINEAR"}}})}},
       {{"name", "lift"},
        {"channels",
         json::array({{{"sampler", 0}, {"target", {{"node", 1}, {"path", "translation"}}}}})},
        {"samplers",
         json::array(
             {{{"input", lift_times}, {"output", lift_values}, {"interpolation", "STEP"}}})}}});
  return b;
}

Scene load_built(const GltfBuilder& builder, const std::string& name) {
  const auto path = test::scratch_dir(name) / "scene.gltf";
  builder.write_gltf(path);
  return load_scene(path);
}

TEST(Skinning, TwoJointRigLoadsWithItsCounts) {
  const Scene scene = load_built(two_joint_arm(), "rig_counts");
  EXPECT_EQ(scene.vertex_count, 4u);
  EXPECT_EQ(scene.triangle_count, 2u);
  EXPECT_EQ(scene.influences, 4u);
  ASSERT_TRUE(scene.skin.has_value());
  EXPECT_EQ(scene.skin->joints, (std::vector<uint32_t>{1, 2}));
  EXPECT_EQ(scene.animations.size(), 2u);
  EXPECT_EQ(scene.mesh_node, 0);
  EXPECT_EQ(scene.unweighted_vertices, 0u);
}

TEST(Skinning, RestPoseReproducesBindPositionsAndIgnoresTheMeshNodeTransform) {
  const Scene scene = load_built(two_joint_arm(), "rig_rest");
  const auto out = skinned(scene, std::nullopt, 0.0);
  // Mesh node translation 10 / scale 3 would give x >= 11.5 if it were applied.
  for (uint32_t v = 0; v < 4; ++v)
    expect_near(out[v], scene.rest_positions[v], "rest");
}

TEST(Skinning, TipTurnedNinetyDegreesMovesItsVerticesByHand) {
  const Scene scene = load_built(two_joint_arm(), "rig_bend");
  const auto out = skinned(scene, 0, 1.0);
  // Joint matrix of the tip = T(1,0,0) R90z T(-1,0,0): (x,y) -> (1 - y, x - 1).
  expect_near(out[0], {0.5f, 0.0f, 0.0f}, "A follows the root");
  expect_near(out[1], {1.0f, 0.5f, 0.0f}, "B: (1.5,0) -> (1, 0.5)");
  // C: root keeps (1.5, 0.2), tip gives (0.8, 0.5); half each.
  expect_near(out[2], {1.15f, 0.35f, 0.0f}, "C blends");
  expect_near(out[3], {0.5f, 0.2f, 0.0f}, "D follows the root");
}

// The blended matrix is how a displacement of the rest position moves the skinned one: at the
// 90-degree bend, B turns with the tip (R90z), C blends half the identity and half R90z, and
// moving the rest positions by d moves skin() by A d (skinning is linear in the rest position).
TEST(Skinning, BlendedMatricesCarryRestDisplacementsThroughTheSkin) {
  Scene scene = load_built(two_joint_arm(), "rig_blended");
  const std::vector<uint32_t> vertices{0, 1, 2};
  std::vector<glm::dmat3> blended(3);
  blended_skin_matrices(scene, 0, 1.0, vertices, blended);
  const glm::dmat3 turn(0, 1, 0, -1, 0, 0, 0, 0, 1);  // columns: R90z
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(blended[0][c][r], c == r ? 1.0 : 0.0, 1e-6) << "A follows the root";
      EXPECT_NEAR(blended[1][c][r], turn[c][r], 1e-6) << "B follows the tip";
      EXPECT_NEAR(blended[2][c][r], 0.5 * ((c == r ? 1.0 : 0.0) + turn[c][r]), 1e-6) << "C";
    }
  const auto before = skinned(scene, 0, 1.0);
  const glm::dvec3 d(0.01, -0.02, 0.03);
  for (Vec3& p : scene.rest_positions)
    p += Vec3(d);
  const auto after = skinned(scene, 0, 1.0);
  for (uint32_t i = 0; i < 3; ++i)
    expect_near(after[i] - before[i], Vec3(blended[i] * d), "skin(rest + d) - skin(rest)");
  std::vector<glm::dmat3> too_few(2);
  EXPECT_THROW(blended_skin_matrices(scene, 0, 1.0, vertices, too_few), std::invalid_argument);
  const std::vector<uint32_t> past{4};
  std::vector<glm::dmat3> one(1);
  EXPECT_THROW(blended_skin_matrices(scene, 0, 1.0, past, one), std::invalid_argument);
}

TEST(Skinning, HalfwayKeySlerpsToFortyFiveDegrees) {
  const Scene scene = load_built(two_joint_arm(), "rig_half");
  const auto out = skinned(scene, 0, 0.5);
  const float c = std::cos(0.25f * 3.14159265f);
  expect_near(out[1], {1.0f + 0.5f * c, 0.5f * c, 0.0f}, "B at 45 degrees");
}

TEST(Skinning, StepAnimationOfTheRootMovesEveryVertexAtTheKeyOnly) {
  const Scene scene = load_built(two_joint_arm(), "rig_lift");
  const auto before = skinned(scene, 1, 0.999);
  const auto after = skinned(scene, 1, 1.0);
  for (uint32_t v = 0; v < 4; ++v) {
    expect_near(before[v], scene.rest_positions[v], "before the step");
    expect_near(after[v], scene.rest_positions[v] + Vec3(0, 1, 0), "after the step");
  }
}

TEST(Skinning, MeshNodeParentOfJointsIsNotAppliedTwice) {
  // Like SimpleSkin: the mesh node is the parent of the joints, so its transform reaches the
  // vertices once, through the joints' world transforms.
  GltfBuilder b = two_joint_arm();
  b.doc["scenes"][0]["nodes"] = {0};
  b.doc["nodes"][0]["children"] = {1};
  b.doc["nodes"][0].erase("scale");  // translation (10,0,0) only
  const Scene scene = load_built(b, "rig_parent");
  const auto out = skinned(scene, std::nullopt, 0.0);
  for (uint32_t v = 0; v < 4; ++v)
    expect_near(out[v], scene.rest_positions[v] + Vec3(10, 0, 0), "moved once");
}

TEST(Skinning, MissingInverseBindMatricesAreIdentity) {
  GltfBuilder b = two_joint_arm();
  b.doc["skins"][0].erase("inverseBindMatrices");
  const Scene scene = load_built(b, "rig_no_ibm");
  ASSERT_EQ(scene.skin->inverse_bind.size(), 2u);
  EXPECT_EQ(scene.skin->inverse_bind[1], glm::mat4(1.0f));
  // Identity IBM: the tip's joint matrix is its world transform T(1,0,0), so B moves +1 in x.
  const auto out = skinned(scene, std::nullopt, 0.0);
  expect_near(out[1], {2.5f, 0.0f, 0.0f}, "B offset by the tip's translation");
  expect_near(out[2], {2.0f, 0.2f, 0.0f}, "C half offset");
}

TEST(Skinning, NormalizedByteAndShortWeightsAreMappedToUnitRange) {
  for (const int component : {kUnsignedByte, kUnsignedShort}) {
    GltfBuilder b = two_joint_arm();
    // C gets 128/255 (or 32768/65535) on the root and the rest on the tip.
    const int weights =
        component == kUnsignedByte
            ? b.add_accessor(
                  std::vector<uint8_t>{255, 0, 0, 0, 255, 0, 0, 0, 128, 127, 0, 0, 255, 0, 0, 0},
                  kUnsignedByte, "VEC4", 4, true)
            : b.add_accessor(std::vector<uint16_t>{65535, 0, 0, 0, 65535, 0, 0, 0, 32768, 32767, 0,
                                                   0, 65535, 0, 0, 0},
                             kUnsignedShort, "VEC4", 4, true);
    b.doc["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = weights;
    const Scene scene = load_built(b, "rig_normalized_" + std::to_string(component));
    const double root = component == kUnsignedByte ? 128.0 / 255.0 : 32768.0 / 65535.0;
    EXPECT_NEAR(scene.joint_weights[2 * 4 + 0], root, 1e-7);
    EXPECT_NEAR(scene.joint_weights[2 * 4 + 1], 1.0 - root, 1e-7);
    const auto out = skinned(scene, 0, 1.0);
    const float r = static_cast<float>(root);
    expect_near(out[2], r * Vec3(1.5f, 0.2f, 0.0f) + (1.0f - r) * Vec3(0.8f, 0.5f, 0.0f),
                "C blends by the weights");
  }
}

TEST(Skinning, WeightsAreRenormalisedAndZeroWeightsBindToTheFirstJoint) {
  GltfBuilder b = two_joint_arm();
  // B: 0.25 + 0.25 (sums to 0.5, renormalised to halves); D: all zero.
  const int weights =
      b.add_floats({1, 0, 0, 0, 0.25f, 0.25f, 0, 0, 0.5f, 0.5f, 0, 0, 0, 0, 0, 0}, "VEC4", 4);
  const int joints =
      b.add_accessor(std::vector<uint16_t>{0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 1, 1, 1},
                     kUnsignedShort, "VEC4", 4);
  b.doc["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = weights;
  b.doc["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] = joints;
  const Scene scene = load_built(b, "rig_renormalise");
  EXPECT_FLOAT_EQ(scene.joint_weights[4 + 0], 0.5f);
  EXPECT_FLOAT_EQ(scene.joint_weights[4 + 1], 0.5f);
  EXPECT_EQ(scene.unweighted_vertices, 1u);
  EXPECT_EQ(scene.joint_indices[12], 0u);
  EXPECT_FLOAT_EQ(scene.joint_weights[12], 1.0f);
  EXPECT_FALSE(scene.notes.empty());
  const auto out = skinned(scene, 0, 1.0);
  expect_near(out[1], 0.5f * Vec3(1.5f, 0, 0) + 0.5f * Vec3(1.0f, 0.5f, 0),
              "B half root, half tip");
  expect_near(out[3], {0.5f, 0.2f, 0.0f}, "D rides the root (first joint)");
}

TEST(Skinning, SecondInfluenceSetGivesEightInfluences) {
  GltfBuilder b = two_joint_arm();
  // Vertex C: 0.5 on the root in set 0 and 0.5 on the tip in set 1; others keep set 1 empty.
  const int joints0 =
      b.add_accessor(std::vector<uint16_t>{0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
                     kUnsignedShort, "VEC4", 4);
  const int weights0 = b.add_floats({1, 0, 0, 0, 1, 0, 0, 0, 0.5f, 0, 0, 0, 1, 0, 0, 0}, "VEC4", 4);
  const int joints1 =
      b.add_accessor(std::vector<uint8_t>{0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0},
                     kUnsignedByte, "VEC4", 4);
  const int weights1 = b.add_floats({0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.5f, 0, 0, 0, 0}, "VEC4", 4);
  auto& attributes = b.doc["meshes"][0]["primitives"][0]["attributes"];
  attributes["JOINTS_0"] = joints0;
  attributes["WEIGHTS_0"] = weights0;
  attributes["JOINTS_1"] = joints1;
  attributes["WEIGHTS_1"] = weights1;
  const Scene scene = load_built(b, "rig_joints1");
  EXPECT_EQ(scene.influences, 8u);
  ASSERT_EQ(scene.joint_indices.size(), 32u);
  EXPECT_EQ(scene.joint_indices[2 * 8 + 7], 1u);
  EXPECT_FLOAT_EQ(scene.joint_weights[2 * 8 + 7], 0.5f);
  const auto out = skinned(scene, 0, 1.0);
  expect_near(out[2], {1.15f, 0.35f, 0.0f}, "C blends across the two sets");
  expect_near(out[1], {1.0f, 0.5f, 0.0f}, "B unchanged by an empty second set");
}

TEST(Skinning, StaticMeshIsPlacedByItsNodeWorldTransform) {
  GltfBuilder b;
  const int positions = b.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", 3);
  b.add_mesh(json::array({{{"attributes", {{"POSITION", positions}}}}}));
  // parent: scale 2; child (the mesh): translation (1, 2, 3) and 90 degrees about +z.
  const float h = std::sqrt(0.5f);
  b.add_root(b.add_node({{"children", {1}}, {"scale", {2, 2, 2}}}));
  b.add_node({{"mesh", 0}, {"translation", {1, 2, 3}}, {"rotation", {0, 0, h, h}}});
  const Scene scene = load_built(b, "static_gltf");
  EXPECT_TRUE(scene.is_static());
  EXPECT_EQ(scene.influences, 0u);
  EXPECT_EQ(scene.mesh_node, 1);
  // world = S2 * T(1,2,3) * R90z: (x,y,z) -> 2 * ((1,2,3) + (-y, x, z)).
  const auto out = skinned(scene, std::nullopt, 0.0);
  expect_near(out[0], {2.0f, 4.0f, 6.0f}, "origin");
  expect_near(out[1], {2.0f, 6.0f, 6.0f}, "x axis turns to y");
  expect_near(out[2], {0.0f, 4.0f, 6.0f}, "y axis turns to -x");
}

TEST(Skinning, SimpleSkinMatchesTheTutorialRigByHand) {
  const Scene scene =
      load_scene(std::filesystem::path(PA_SOURCE_DIR) / "sample_scenes/SimpleSkin/SimpleSkin.gltf");
  // Both inverse bind matrices translate by (-0.5, -1, 0); joint 1 sits at (0, 1, 0). At t = 0
  // joint 2 is unrotated, so every vertex is its rest position shifted by -0.5 in x.
  const auto rest = skinned(scene, 0, 0.0);
  for (uint32_t v = 0; v < scene.vertex_count; ++v)
    expect_near(rest[v], scene.rest_positions[v] - Vec3(0.5f, 0, 0), "t = 0");
  // At t = 1 joint 2 is turned 90 degrees about z: J2 = T(0,1,0) R90 T(-0.5,-1,0).
  const auto bent = skinned(scene, 0, 1.0);
  expect_near(bent[9], {-1.0f, 1.5f, 0.0f}, "vertex 9 (1,2), all joint 2");
  expect_near(bent[8], {-1.0f, 0.5f, 0.0f}, "vertex 8 (0,2), all joint 2");
  expect_near(bent[4], {-0.25f, 0.75f, 0.0f}, "vertex 4 (0,1), half each");
  expect_near(bent[0], {-0.5f, 0.0f, 0.0f}, "vertex 0 (0,0), all joint 1");
}

TEST(Skinning, ArmExampleMatchesTheSpecsIndependentValues) {
  // The spec's worked example lists displayed positions of a vertex outside every brush: with no
  // layer offset they are the skinned positions, computed independently of this code.
  const std::filesystem::path data = std::filesystem::path(PA_SOURCE_DIR) / "tests/data/io";
  const Scene scene = load_scene(data / "arm_rigid.gltf");
  const json expected = json::parse(read_file(data / "arm_rigid_three_keys.expected.json"));
  const json& untouched = expected["vertices"]["outside every brush"];
  const auto vertex = untouched["index"].get<uint32_t>();
  ASSERT_EQ(untouched["frames"].size(), 7u);
  for (const auto& [frame, position] : untouched["frames"].items()) {
    const auto out = skinned(scene, 0, std::stoi(frame) / 24.0);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(out[vertex][c], position[c].get<double>(), 1e-4) << "frame " << frame;
  }
}

TEST(Skinning, OutputSizeMustMatchTheVertexCount) {
  const Scene scene = load_built(two_joint_arm(), "rig_size");
  std::vector<Vec3> wrong(3);
  EXPECT_THROW(skin(scene, std::nullopt, 0.0, wrong), std::invalid_argument);
}

TEST(Skinning, IsBitIdenticalWithOneThreadOrMany) {
  const Scene scene =
      load_scene(std::filesystem::path(PA_SOURCE_DIR) / "sample_scenes/CesiumMan/CesiumMan.glb");
  const auto a = skinned(scene, 0, 0.73);
  std::vector<Vec3> b;
  {
    tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
    b = skinned(scene, 0, 0.73);
  }
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)));
}

}  // namespace
}  // namespace pa::io
