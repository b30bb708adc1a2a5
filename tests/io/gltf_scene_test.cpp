// glTF loading: the sample characters, primitive merging, the checked accessor reader (sparse,
// strides, ranges) and malformed files, each of which must throw InputError with a message that
// names the file and the place.
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>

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

const std::filesystem::path kSamples = std::filesystem::path(PA_SOURCE_DIR) / "sample_scenes";

struct Character {
  const char* path;
  uint32_t vertices, triangles, joints, animations;
};

// Counts from the data set's README (parsed from the files by an independent script).
const Character kCharacters[] = {
    {"SimpleSkin/SimpleSkin.gltf", 10, 8, 2, 1},
    {"RiggedSimple_blender_reexport/RiggedSimple.glb", 960, 892, 4, 1},
    {"Fox/Fox.glb", 1728, 576, 24, 3},
    {"CesiumMan/CesiumMan.glb", 3273, 4672, 19, 1},
};

GltfBuilder triangle() {
  GltfBuilder b;
  const int positions = b.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", 3);
  const int indices = b.add_accessor(std::vector<uint16_t>{0, 1, 2}, kUnsignedShort, "SCALAR", 3);
  b.add_mesh(json::array({{{"attributes", {{"POSITION", positions}}}, {"indices", indices}}}));
  b.add_root(b.add_node({{"mesh", 0}}));
  return b;
}

// Loads `path` and expects an InputError whose message names the file and contains `expected`.
void expect_input_error(const std::filesystem::path& path, const std::string& expected) {
  try {
    load_scene(path);
    ADD_FAILURE() << path << " loaded, expected an error containing \"" << expected << "\"";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_NE(message.find(expected), std::string::npos)
        << "expected \"" << expected << "\" in: " << message;
  }
}

TEST(GltfScene, SampleCharactersLoadWithTheirCountsAndSkinToFinitePositions) {
  for (const Character& c : kCharacters) {
    SCOPED_TRACE(c.path);
    const Scene scene = load_scene(kSamples / c.path);
    EXPECT_EQ(scene.vertex_count, c.vertices);
    EXPECT_EQ(scene.rest_positions.size(), c.vertices);
    EXPECT_EQ(scene.triangle_count, c.triangles);
    EXPECT_EQ(scene.polygon_indices.size(), 3u * c.triangles);
    ASSERT_TRUE(scene.skin.has_value());
    EXPECT_EQ(scene.skin->joints.size(), c.joints);
    EXPECT_EQ(scene.animations.size(), c.animations);
    EXPECT_EQ(scene.influences, 4u);
    EXPECT_EQ(scene.unweighted_vertices, 0u);
    for (size_t v = 0; v < scene.vertex_count; ++v) {
      float sum = 0;
      for (uint32_t i = 0; i < scene.influences; ++i)
        sum += scene.joint_weights[v * scene.influences + i];
      ASSERT_NEAR(sum, 1.0f, 1e-5f) << "vertex " << v;
    }
    for (uint32_t a = 0; a < scene.animations.size(); ++a) {
      const Animation& animation = scene.animations[a];
      for (const double t :
           {0.0, 0.5 * animation.end_time, static_cast<double>(animation.end_time), 100.0}) {
        std::vector<Vec3> out(scene.vertex_count);
        skin(scene, a, t, out);
        for (const Vec3& p : out)
          ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
      }
    }
  }
}

TEST(GltfScene, SampleCharactersAnimationFacts) {
  const Scene fox = load_scene(kSamples / "Fox/Fox.glb");
  EXPECT_EQ(find_animation(fox, "Walk"), 1u);
  EXPECT_NEAR(fox.animations[0].end_time, 3.4166, 1e-3);  // Survey
  // Fox is not indexed: triangles are consecutive vertex triples.
  EXPECT_EQ(fox.polygon_indices[5], 5u);
  const Scene man = load_scene(kSamples / "CesiumMan/CesiumMan.glb");
  EXPECT_NEAR(man.animations[0].start_time, 0.0417, 1e-3);
  EXPECT_NEAR(man.animations[0].end_time, 2.0, 1e-6);
  EXPECT_EQ(last_frame(man, 0, 24.0), 48);
}

TEST(GltfScene, AnimatedCharacterMovesBetweenFrames) {
  // A property, not a value: CesiumMan walks, so his vertices at t = 0.5 and t = 1.0 differ.
  const Scene man = load_scene(kSamples / "CesiumMan/CesiumMan.glb");
  std::vector<Vec3> a(man.vertex_count), b(man.vertex_count);
  skin(man, 0, 0.5, a);
  skin(man, 0, 1.0, b);
  double largest = 0;
  for (size_t v = 0; v < a.size(); ++v)
    largest = std::max(largest, static_cast<double>(glm::length(a[v] - b[v])));
  EXPECT_GT(largest, 0.05);
}

TEST(GltfScene, GlbAndGltfOfTheSameSceneAgree) {
  GltfBuilder b;
  const int positions = b.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}, "VEC3", 3);
  const int indices =
      b.add_accessor(std::vector<uint8_t>{0, 1, 2, 2, 1, 3}, kUnsignedByte, "SCALAR", 6);
  b.add_mesh(json::array({{{"attributes", {{"POSITION", positions}}}, {"indices", indices}}}));
  b.add_root(b.add_node({{"mesh", 0}}));
  const auto dir = test::scratch_dir("glb_gltf");
  b.write_gltf(dir / "quad.gltf");
  b.write_glb(dir / "quad.glb");
  const Scene text = load_scene(dir / "quad.gltf");
  const Scene binary = load_scene(dir / "quad.glb");
  EXPECT_EQ(text.rest_positions, binary.rest_positions);
  EXPECT_EQ(text.polygon_indices, binary.polygon_indices);
  EXPECT_EQ(text.polygon_indices, (std::vector<uint32_t>{0, 1, 2, 2, 1, 3}));
}

TEST(GltfScene, ExternalBufferFileIsRead) {
  GltfBuilder b;
  const int positions = b.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", 3);
  b.add_mesh(json::array({{{"attributes", {{"POSITION", positions}}}}}));
  b.add_root(b.add_node({{"mesh", 0}}));
  const auto dir = test::scratch_dir("external");
  json doc = b.doc;
  doc["buffers"] = json::array({{{"byteLength", b.bin.size()}, {"uri", "tri.bin"}}});
  test::write_text(dir / "tri.gltf", doc.dump());
  std::ofstream(dir / "tri.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(b.bin.data()),
             static_cast<std::streamsize>(b.bin.size()));
  const Scene scene = load_scene(dir / "tri.gltf");
  EXPECT_EQ(scene.vertex_count, 3u);
  EXPECT_EQ(scene.rest_positions[1], Vec3(1, 0, 0));
  // Without its buffer file the scene is an error that names the missing file.
  std::filesystem::remove(dir / "tri.bin");
  expect_input_error(dir / "tri.gltf", "tri.bin");
}

TEST(GltfScene, BinaryContentIsReadAsGlbWhateverTheExtension) {
  const auto dir = test::scratch_dir("glb_named_gltf");
  GltfBuilder b = triangle();
  b.write_glb(dir / "binary.gltf");
  EXPECT_EQ(load_scene(dir / "binary.gltf").vertex_count, 3u);
}

TEST(GltfScene, PrimitivesMergeInPrimitiveOrder) {
  GltfBuilder b;
  const int first = b.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", 3);
  const int second = b.add_floats({5, 0, 0, 6, 0, 0, 5, 1, 0, 6, 1, 0}, "VEC3", 3);
  const int quad =
      b.add_accessor(std::vector<uint16_t>{0, 1, 2, 2, 1, 3}, kUnsignedShort, "SCALAR", 6);
  const int part = b.add_accessor(std::vector<uint16_t>{1, 3, 2}, kUnsignedShort, "SCALAR", 3);
  b.add_mesh(json::array({{{"attributes", {{"POSITION", first}}}},
                          {{"attributes", {{"POSITION", second}}}, {"indices", quad}},
                          // shares the second primitive's vertices: no new vertices
                          {{"attributes", {{"POSITION", second}}}, {"indices", part}}}));
  b.add_root(b.add_node({{"mesh", 0}}));
  const auto path = test::scratch_dir("merge") / "merge.gltf";
  b.write_gltf(path);
  const Scene scene = load_scene(path);
  EXPECT_EQ(scene.vertex_count, 7u);
  EXPECT_EQ(scene.rest_positions[3], Vec3(5, 0, 0));  // primitive 1 starts after primitive 0's 3
  EXPECT_EQ(scene.triangle_count, 4u);
  EXPECT_EQ(scene.polygon_indices,
            (std::vector<uint32_t>{0, 1, 2, /**/ 3, 4, 5, 5, 4, 6, /**/ 4, 6, 5}));
  EXPECT_TRUE(scene.is_static());
}

TEST(GltfScene, StripsAndFansAreTriangulated) {
  GltfBuilder b;
  const int positions = b.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0}, "VEC3", 3);
  b.add_mesh(json::array({{{"attributes", {{"POSITION", positions}}}, {"mode", 5}},
                          {{"attributes", {{"POSITION", positions}}}, {"mode", 6}}}));
  b.add_root(b.add_node({{"mesh", 0}}));
  const auto path = test::scratch_dir("strips") / "strips.gltf";
  b.write_gltf(path);
  const Scene scene = load_scene(path);
  // Strip 0 1 2 3 4: (0 1 2) (2 1 3) (2 3 4); fan: (0 1 2) (0 2 3) (0 3 4). The fan shares the
  // strip's POSITION accessor, hence its vertices.
  EXPECT_EQ(scene.vertex_count, 5u);
  EXPECT_EQ(scene.polygon_indices,
            (std::vector<uint32_t>{0, 1, 2, 2, 1, 3, 2, 3, 4, /**/ 0, 1, 2, 0, 2, 3, 0, 3, 4}));
}

TEST(GltfScene, SparseAccessorSubstitutesItsValues) {
  GltfBuilder b;
  const int positions = b.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}, "VEC3", 3);
  const std::vector<uint8_t> sparse_indices{1, 3};
  const std::vector<float> sparse_values{7, 8, 9, -1, -2, -3};
  const int index_view = b.add_view(sparse_indices.data(), sparse_indices.size());
  const int value_view = b.add_view(sparse_values.data(), sparse_values.size() * sizeof(float));
  b.doc["accessors"][positions]["sparse"] = {
      {"count", 2},
      {"indices", {{"bufferView", index_view}, {"componentType", kUnsignedByte}}},
      {"values", {{"bufferView", value_view}}}};
  // A second, sparse-only accessor (no bufferView): zeros with the substitutions.
  b.doc["accessors"].push_back(
      {{"componentType", kFloat},
       {"count", 3},
       {"type", "VEC3"},
       {"sparse",
        {{"count", 1},
         {"indices", {{"bufferView", index_view}, {"componentType", kUnsignedByte}}},
         {"values", {{"bufferView", value_view}}}}}});
  const int zeros = static_cast<int>(b.doc["accessors"].size() - 1);
  b.add_mesh(json::array({{{"attributes", {{"POSITION", positions}}}, {"mode", 6}},
                          {{"attributes", {{"POSITION", zeros}}}}}));
  b.add_root(b.add_node({{"mesh", 0}}));
  const auto path = test::scratch_dir("sparse") / "sparse.gltf";
  b.write_gltf(path);
  const Scene scene = load_scene(path);
  ASSERT_EQ(scene.vertex_count, 7u);
  EXPECT_EQ(scene.rest_positions[0], Vec3(0, 0, 0));
  EXPECT_EQ(scene.rest_positions[1], Vec3(7, 8, 9));
  EXPECT_EQ(scene.rest_positions[2], Vec3(0, 1, 0));
  EXPECT_EQ(scene.rest_positions[3], Vec3(-1, -2, -3));
  EXPECT_EQ(scene.rest_positions[4], Vec3(0, 0, 0));
  EXPECT_EQ(scene.rest_positions[5], Vec3(7, 8, 9));
  EXPECT_EQ(scene.rest_positions[6], Vec3(0, 0, 0));
}

TEST(GltfScene, InterleavedAttributesHonourByteStride) {
  GltfBuilder b;
  // position xyz + 1 padding float per vertex: stride 16.
  const std::vector<float> interleaved{0, 0, 0, 99, 1, 0, 0, 99, 0, 1, 0, 99};
  const int view = b.add_view(interleaved.data(), interleaved.size() * sizeof(float), 16);
  b.doc["accessors"].push_back(
      {{"bufferView", view}, {"componentType", kFloat}, {"count", 3}, {"type", "VEC3"}});
  b.add_mesh(json::array({{{"attributes", {{"POSITION", 0}}}}}));
  b.add_root(b.add_node({{"mesh", 0}}));
  const auto path = test::scratch_dir("stride") / "stride.gltf";
  b.write_gltf(path);
  const Scene scene = load_scene(path);
  EXPECT_EQ(scene.rest_positions, (std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}));
}

// ---------------------------------------------------------------- malformed scenes

void expect_gltf_error(const std::string& name, const std::function<void(GltfBuilder&)>& damage,
                       const std::string& expected) {
  SCOPED_TRACE(name);
  GltfBuilder b = triangle();
  damage(b);
  const auto path = test::scratch_dir("bad_" + name) / (name + ".gltf");
  b.write_gltf(path);
  expect_input_error(path, expected);
}

TEST(GltfSceneErrors, TruncatedGlb) {
  const auto dir = test::scratch_dir("truncated");
  std::vector<char> bytes = triangle().glb_bytes();
  for (const size_t keep : {size_t{0}, size_t{7}, size_t{19}, bytes.size() / 2, bytes.size() - 4}) {
    SCOPED_TRACE(keep);
    const auto path = dir / ("cut" + std::to_string(keep) + ".glb");
    std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(keep));
    expect_input_error(path, keep < 4 ? "glTF" : "truncated");
  }
  // A real character cut short.
  const std::string fox = read_file(kSamples / "Fox/Fox.glb");
  const auto path = dir / "fox_cut.glb";
  std::ofstream(path, std::ios::binary)
      .write(fox.data(), static_cast<std::streamsize>(fox.size() - 1000));
  expect_input_error(path, "truncated");
}

TEST(GltfSceneErrors, GarbageBytesAndWrongFileKinds) {
  const auto dir = test::scratch_dir("garbage");
  std::string garbage;
  uint32_t state = 12345;
  for (int i = 0; i < 4096; ++i) {
    state = state * 1664525u + 1013904223u;
    garbage += static_cast<char>(state >> 24);
  }
  test::write_text(dir / "garbage.glb", garbage);
  expect_input_error(dir / "garbage.glb", "not a binary glTF");
  test::write_text(dir / "garbage.gltf", garbage);
  expect_input_error(dir / "garbage.gltf", "not a glTF JSON document");
  test::write_text(dir / "broken.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [");
  expect_input_error(dir / "broken.gltf", "not a valid glTF file");
  test::write_text(dir / "scene.fbx", "Kaydara FBX Binary");
  expect_input_error(dir / "scene.fbx", "unsupported scene kind");
  // A PC2 cache named like a scene.
  CacheWriter cache(1, 0, 24);
  cache.add_frame(std::vector<Vec3>{{1, 2, 3}});
  const auto pc2 = cache.pc2_bytes();
  std::ofstream(dir / "cache.glb", std::ios::binary)
      .write(pc2.data(), static_cast<std::streamsize>(pc2.size()));
  expect_input_error(dir / "cache.glb", "glTF");
  expect_input_error(dir / "missing.gltf", "cannot open");
  // JSON glTF without any mesh.
  test::write_text(dir / "empty.gltf",
                   R"({"asset": {"version": "2.0"}, "nodes": [{"name": "lonely"}]})");
  expect_input_error(dir / "empty.gltf", "has no mesh");
}

TEST(GltfSceneErrors, DeeplyNestedJsonIsRefused) {
  const auto dir = test::scratch_dir("deep");
  const std::string deep = R"({"asset": {"version": "2.0"}, "extras": )" +
                           std::string(100000, '[') + std::string(100000, ']') + "}";
  test::write_text(dir / "deep.gltf", deep);
  expect_input_error(dir / "deep.gltf", "nested deeper");
}

TEST(GltfSceneErrors, AccessorRanges) {
  expect_gltf_error(
      "view_past_buffer", [](GltfBuilder& b) { b.doc["bufferViews"][0]["byteLength"] = 1000; },
      "bufferView 0 range 0..1000 exceeds buffer 0 of");
  expect_gltf_error(
      "count_past_view", [](GltfBuilder& b) { b.doc["accessors"][0]["count"] = 4; },
      "accessor 0 (POSITION of mesh 0 primitive 0): the accessor needs bytes 0..48");
  expect_gltf_error(
      "offset_past_view", [](GltfBuilder& b) { b.doc["accessors"][0]["byteOffset"] = 1u << 30; },
      "accessor 0 (POSITION");
  expect_gltf_error(
      "huge_count", [](GltfBuilder& b) { b.doc["accessors"][0]["count"] = 4000000000u; },
      "too large");
  expect_gltf_error(
      "missing_accessor",
      [](GltfBuilder& b) { b.doc["meshes"][0]["primitives"][0]["indices"] = 9; },
      "indices accessor out of bounds");  // found by tinygltf, forwarded
  expect_gltf_error(
      "missing_view", [](GltfBuilder& b) { b.doc["accessors"][0]["bufferView"] = 7; },
      "refers to bufferView 7");
  expect_gltf_error(
      "small_stride", [](GltfBuilder& b) { b.doc["bufferViews"][0]["byteStride"] = 8; },
      "byteStride 8");
  expect_gltf_error(
      "wrong_type", [](GltfBuilder& b) { b.doc["accessors"][0]["type"] = "VEC2"; },
      "type VEC2 where VEC3 is required");
  expect_gltf_error(
      "wrong_component",
      [](GltfBuilder& b) { b.doc["accessors"][0]["componentType"] = kUnsignedByte; },
      "component type UNSIGNED_BYTE is not allowed");
  expect_gltf_error(
      "normalized_float", [](GltfBuilder& b) { b.doc["accessors"][0]["normalized"] = true; },
      "normalized FLOAT");
}

TEST(GltfSceneErrors, IndicesAndPositions) {
  expect_gltf_error(
      "index_past_vertices",
      [](GltfBuilder& b) {
        const int bad = b.add_accessor(std::vector<uint16_t>{0, 1, 3}, kUnsignedShort, "SCALAR", 3);
        b.doc["meshes"][0]["primitives"][0]["indices"] = bad;
      },
      "element 2 is 3, past the primitive's 3 vertices");
  expect_gltf_error(
      "nan_position",
      [](GltfBuilder& b) {
        const float nan = std::nanf("");
        std::memcpy(b.bin.data() + 4 * 4, &nan, 4);
      },
      "element 1 component 1 is not finite");
  expect_gltf_error(
      "inf_position",
      [](GltfBuilder& b) {
        const float inf = INFINITY;
        std::memcpy(b.bin.data(), &inf, 4);
      },
      "element 0 component 0 is not finite");
  expect_gltf_error(
      "lines", [](GltfBuilder& b) { b.doc["meshes"][0]["primitives"][0]["mode"] = 1; },
      "only TRIANGLES");
  expect_gltf_error(
      "not_triples",
      [](GltfBuilder& b) {
        const int bad =
            b.add_accessor(std::vector<uint16_t>{0, 1, 2, 0}, kUnsignedShort, "SCALAR", 4);
        b.doc["meshes"][0]["primitives"][0]["indices"] = bad;
      },
      "not a multiple of 3");
  expect_gltf_error(
      "no_position",
      [](GltfBuilder& b) { b.doc["meshes"][0]["primitives"][0]["attributes"].erase("POSITION"); },
      "has no POSITION");
}

TEST(GltfSceneErrors, SparseAccessors) {
  auto with_sparse = [](int index_value, int count) {
    return [=](GltfBuilder& b) {
      const std::vector<uint8_t> indices{static_cast<uint8_t>(index_value), 0};
      const std::vector<float> values(6, 1.0f);
      const int iv = b.add_view(indices.data(), indices.size());
      const int vv = b.add_view(values.data(), values.size() * sizeof(float));
      b.doc["accessors"][0]["sparse"] = {
          {"count", count},
          {"indices", {{"bufferView", iv}, {"componentType", kUnsignedByte}}},
          {"values", {{"bufferView", vv}}}};
    };
  };
  expect_gltf_error("sparse_index_range", with_sparse(5, 1),
                    "sparse index 0 is 5, past the accessor's count 3");
  expect_gltf_error("sparse_not_increasing", with_sparse(2, 2), "not strictly increasing");
  expect_gltf_error("sparse_count", with_sparse(0, 4), "sparse count 4");
}

TEST(GltfSceneErrors, Skins) {
  auto skinned = [](GltfBuilder& b, std::vector<uint16_t> joints, std::vector<float> weights) {
    const int j = b.add_accessor(joints, kUnsignedShort, "VEC4", 3);
    const int w = b.add_floats(weights, "VEC4", 4);
    b.doc["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] = j;
    b.doc["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = w;
    b.doc["nodes"][0]["skin"] = 0;
    b.add_root(b.add_node({{"name", "joint"}}));
    b.doc["skins"] = json::array({{{"joints", {1}}}});
  };
  expect_gltf_error(
      "joint_past_skin",
      [&](GltfBuilder& b) {
        skinned(b, {0, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0, 0}, std::vector<float>(12, 0.25f));
      },
      "element 1 uses joint 2 but the skin has 1 joints");
  expect_gltf_error(
      "negative_weight",
      [&](GltfBuilder& b) {
        skinned(b, std::vector<uint16_t>(12, 0), {1, 0, 0, 0, -0.5f, 1, 0, 0, 1, 0, 0, 0});
      },
      "negative weight");
  expect_gltf_error(
      "no_weights",
      [&](GltfBuilder& b) {
        skinned(b, std::vector<uint16_t>(12, 0), std::vector<float>(12, 0.25f));
        b.doc["meshes"][0]["primitives"][0]["attributes"].erase("WEIGHTS_0");
      },
      "no JOINTS_0/WEIGHTS_0");
  expect_gltf_error(
      "short_inverse_bind",
      [&](GltfBuilder& b) {
        skinned(b, std::vector<uint16_t>(12, 0), std::vector<float>(12, 0.25f));
        b.doc["nodes"].push_back({{"name", "second joint"}});
        b.doc["skins"][0]["joints"] = {1, 2};
        b.doc["skins"][0]["inverseBindMatrices"] =
            b.add_floats({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, "MAT4", 16);
      },
      "has 1 matrices for 2 joints");
  expect_gltf_error(
      "weights_count",
      [&](GltfBuilder& b) {
        skinned(b, std::vector<uint16_t>(12, 0), std::vector<float>(12, 0.25f));
        b.doc["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] =
            b.add_floats(std::vector<float>(8, 0.25f), "VEC4", 4);
      },
      "(WEIGHTS_0 of mesh 0 primitive 0) has 2 elements but POSITION has 3");
  expect_gltf_error(
      "joint_node_missing",
      [&](GltfBuilder& b) {
        skinned(b, std::vector<uint16_t>(12, 0), std::vector<float>(12, 0.25f));
        b.doc["skins"][0]["joints"] = {40};
      },
      "skin 0 has joint node 40");
}

TEST(GltfSceneErrors, NodesAndAnimations) {
  expect_gltf_error(
      "cycle",
      [](GltfBuilder& b) {
        b.add_node({{"children", {2}}});
        b.add_node({{"children", {1}}});
      },
      "cycle");
  expect_gltf_error(
      "two_parents",
      [](GltfBuilder& b) {
        b.add_root(b.add_node({{"children", {0}}}));
        b.add_root(b.add_node({{"children", {0}}}));
      },
      "node 0 is a child of both node 1 and node 2");
  expect_gltf_error(
      "bad_rotation",
      [](GltfBuilder& b) {
        b.doc["nodes"][0]["rotation"] = {0, 0, 0};
      },
      "node 0: rotation has 3 numbers");
  auto animated = [](GltfBuilder& b, const char* interpolation, std::vector<float> times,
                     std::vector<float> values) {
    const int input = b.add_floats(times, "SCALAR", 1);
    const int output = b.add_floats(values, "VEC3", 3);
    b.doc["animations"] = json::array(
        {{{"channels",
           json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}})},
          {"samplers",
           json::array(
               {{{"input", input}, {"output", output}, {"interpolation", interpolation}}})}}});
  };
  expect_gltf_error(
      "times_decrease",
      [&](GltfBuilder& b) {
        animated(b, "LINEAR", {0, 2, 1}, std::vector<float>(9, 0));
      },
      "of key 2 is before the previous key");
  expect_gltf_error(
      "cubic_count",
      [&](GltfBuilder& b) {
        animated(b, "CUBICSPLINE", {0, 1}, std::vector<float>(6, 0));
      },
      "has 2 elements for 2 keys (CUBICSPLINE needs 3 per key)");
  expect_gltf_error(
      "bad_interpolation",
      [&](GltfBuilder& b) {
        animated(b, "BEZIER", {0, 1}, std::vector<float>(6, 0));
      },
      "unknown interpolation \"BEZIER\"");
  expect_gltf_error(
      "matrix_node_animated",
      [&](GltfBuilder& b) {
        animated(b, "LINEAR", {0, 1}, std::vector<float>(6, 0));
        b.doc["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
      },
      "given by a matrix");
  expect_gltf_error(
      "channel_node_missing",
      [&](GltfBuilder& b) {
        animated(b, "LINEAR", {0, 1}, std::vector<float>(6, 0));
        b.doc["animations"][0]["channels"][0]["target"]["node"] = 12;
      },
      "targets node 12");
}

TEST(GltfScene, NodeMatrixIsUsedForPlacement) {
  GltfBuilder b = triangle();
  b.doc["nodes"][0]["matrix"] = {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 5, 6, 7, 1};
  const auto path = test::scratch_dir("matrix") / "matrix.gltf";
  b.write_gltf(path);
  const Scene scene = load_scene(path);
  std::vector<Vec3> out(3);
  skin(scene, std::nullopt, 0.0, out);
  EXPECT_EQ(out[1], Vec3(7, 6, 7));  // 2 * (1,0,0) + (5,6,7)
}

}  // namespace
}  // namespace pa::io
