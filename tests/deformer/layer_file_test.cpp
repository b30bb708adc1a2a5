// The stack file: bit-exact round trips, version 1 and 2 layer files loaded as one-layer stacks,
// refusal of other topologies and of damaged or malformed documents, with the stack unchanged on
// every error.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <pointanim/deformer.hpp>

#include "layer_checks.hpp"
#include "stack_checksum.hpp"
#include "test_meshes.hpp"

namespace {

using nlohmann::json;
using pa::deformer::Layer;
using pa::deformer::LayerError;
using pa::deformer::Vec3;
using pa::deformer::WorldEdit;
using pa::spline::Interpolation;
using pa::spline::SparseOffsets;
namespace fx = pa::test;
using pa::test::same_bits;

using pa::test::checksum_of;

std::string resealed(json document) {
  document["checksum"] = checksum_of(document);
  return document.dump();
}

struct Saved {
  fx::TestMesh mesh = fx::make_tube(8, 8, 1.0f, 7.0f);
  Layer layer{mesh.topology};
  std::vector<Vec3> skinned = fx::bend_positions(mesh.positions, fx::Bend{3.5f, 0.9f, 2.0f});
  Saved() {
    layer.bind(mesh.positions);
    layer.set_relax({4, 0.35f});
    layer.set_interpolation(Interpolation::linear);
    // Edits through the frames give offsets with every bit of their mantissas in use.
    std::vector<Vec3> shown = skinned;
    WorldEdit a{-5, {0, 10, 11, 40}, {}};
    for (uint32_t v : a.vertices)
      a.displayed.push_back(shown[v] + Vec3(0.1f, 1.0f / 3.0f, -0.7f));
    layer.apply_edit(a, skinned);
    WorldEdit b{12, {11, 62}, {}};
    for (uint32_t v : b.vertices)
      b.displayed.push_back(shown[v] + Vec3(1e-7f, -2.5f, 1e-30f));
    layer.apply_edit(b, skinned);
  }
};

LayerError refusal(Layer& layer, const std::string& text) {
  const std::string before = layer.to_json();
  try {
    layer.load_json(text, "broken.json");
  } catch (const LayerError& e) {
    EXPECT_EQ(layer.to_json(), before) << "the layer changed on error";
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return LayerError(LayerError::Kind::invalid_argument, "");
}

TEST(DeformerLayerFile, DocumentHasTheDocumentedShape) {
  Saved s;
  const json document = json::parse(s.layer.to_json());
  EXPECT_EQ(document["format"], "pointanim-layer");
  EXPECT_EQ(document["version"], 3);
  EXPECT_EQ(document["frames"], "guarded");
  EXPECT_EQ(document["current"], 0);
  ASSERT_EQ(document["layers"].size(), 1u);
  const json& layer = document["layers"][0];
  EXPECT_EQ(layer["name"], "Layer 1");
  EXPECT_EQ(layer["driver"], "time");
  EXPECT_EQ(layer["mute"], false);
  EXPECT_EQ(layer["solo"], false);
  EXPECT_EQ(layer["weights"], json::array());
  EXPECT_TRUE(layer["mask"].is_null());
  EXPECT_EQ(document["vertex_count"], 64);
  char fingerprint[17];
  std::snprintf(fingerprint, sizeof fingerprint, "%016llx",
                static_cast<unsigned long long>(s.layer.fingerprint()));
  EXPECT_EQ(document["topology_fingerprint"], fingerprint);
  EXPECT_EQ(layer["interpolation"], "linear");
  EXPECT_EQ(document["relax"]["iterations"], 4);
  EXPECT_EQ(document["relax"]["strength"].get<double>(), static_cast<double>(0.35f));
  ASSERT_EQ(layer["keys"].size(), 2u);
  EXPECT_EQ(layer["keys"][0]["frame"], -5);
  EXPECT_EQ(layer["keys"][0]["vertices"], json::parse("[0, 10, 11, 40]"));
  EXPECT_EQ(layer["keys"][1]["frame"], 12);
  ASSERT_EQ(layer["keys"][1]["offsets"].size(), layer["keys"][1]["vertices"].size());
  EXPECT_EQ(layer["keys"][1]["offsets"][0].size(), 3u);
  EXPECT_EQ(document["checksum"], checksum_of(document));
}

TEST(DeformerLayerFile, SaveLoadRoundTripIsBitExact) {
  Saved s;
  const std::string text = s.layer.to_json();

  Layer loaded(s.mesh.topology);
  loaded.bind(s.mesh.positions);
  loaded.load_json(text, "saved.json");
  EXPECT_EQ(loaded.interpolation(), Interpolation::linear);
  EXPECT_EQ(loaded.relax().iterations, 4u);
  EXPECT_EQ(loaded.relax().strength, 0.35f);
  ASSERT_EQ(loaded.track().keys().size(), s.layer.track().keys().size());
  for (size_t k = 0; k < loaded.track().keys().size(); ++k) {
    const auto& a = s.layer.track().keys()[k];
    const auto& b = loaded.track().keys()[k];
    EXPECT_EQ(a.frame, b.frame);
    EXPECT_EQ(a.offsets.vertices, b.offsets.vertices);
    ASSERT_EQ(a.offsets.values.size(), b.offsets.values.size());
    EXPECT_EQ(std::memcmp(a.offsets.values.data(), b.offsets.values.data(),
                          a.offsets.values.size() * sizeof(Vec3)),
              0);
  }
  for (double frame : {-6.0, -5.0, 0.3, 12.0, 20.0}) {
    std::vector<Vec3> x(s.skinned.size()), y(s.skinned.size());
    s.layer.evaluate(frame, s.skinned, x);
    loaded.evaluate(frame, s.skinned, y);
    EXPECT_TRUE(same_bits(x, y)) << frame;
  }
  EXPECT_EQ(loaded.to_json(), text);
  EXPECT_FALSE(loaded.can_undo());
}

TEST(DeformerLayerFile, SpecialFloatsRoundTripBitExactly) {
  const fx::TestMesh mesh = fx::make_tube(3, 3, 1.0f, 2.0f);
  Layer layer(mesh.topology);
  const float subnormal = std::numeric_limits<float>::denorm_min();
  const float largest = std::numeric_limits<float>::max();
  const float third = 1.0f / 3.0f;
  json document = json::parse(layer.to_json());
  // A key written by hand: -0.0 must stay negative zero, and the rest exactly themselves.
  document["layers"][0]["keys"] = json::array({json{
      {"frame", 2},
      {"vertices", {1, 4, 8}},
      {"offsets",
       {{-0.0, static_cast<double>(subnormal), 1.0},
        {static_cast<double>(largest), static_cast<double>(third), -static_cast<double>(largest)},
        {static_cast<double>(0.1f), -1e-38, 7.0}}}}});
  layer.load_json(resealed(document), "special.json");
  Layer again(mesh.topology);
  again.load_json(layer.to_json(), "again.json");
  const SparseOffsets& values = again.track().find_key(2)->offsets;
  const std::vector<Vec3> expected = {Vec3(-0.0f, subnormal, 1.0f), Vec3(largest, third, -largest),
                                      Vec3(0.1f, static_cast<float>(-1e-38), 7.0f)};
  ASSERT_EQ(values.values.size(), 3u);
  EXPECT_EQ(std::memcmp(values.values.data(), expected.data(), sizeof(Vec3) * 3), 0);
  EXPECT_TRUE(std::signbit(values.values[0].x));
}

TEST(DeformerLayerFile, AnotherTopologyIsRefusedNamingBoth) {
  Saved s;
  const std::string text = s.layer.to_json();
  char saved_fingerprint[17];
  std::snprintf(saved_fingerprint, sizeof saved_fingerprint, "%016llx",
                static_cast<unsigned long long>(s.layer.fingerprint()));

  const fx::TestMesh bigger = fx::make_tube(9, 8, 1.0f, 8.0f);
  Layer other(bigger.topology);
  LayerError e = refusal(other, text);
  EXPECT_EQ(e.kind(), LayerError::Kind::topology_mismatch);
  const std::string message = e.what();
  EXPECT_NE(message.find("broken.json"), std::string::npos) << message;
  EXPECT_NE(message.find("64 vertices"), std::string::npos) << message;
  EXPECT_NE(message.find("72 vertices"), std::string::npos) << message;
  EXPECT_NE(message.find(saved_fingerprint), std::string::npos) << message;
  char other_fingerprint[17];
  std::snprintf(other_fingerprint, sizeof other_fingerprint, "%016llx",
                static_cast<unsigned long long>(other.fingerprint()));
  EXPECT_NE(message.find(other_fingerprint), std::string::npos) << message;

  // Same vertex count, other connectivity.
  const fx::TestMesh triangles = fx::make_tube(8, 8, 1.0f, 7.0f, fx::Faces::triangles);
  Layer rewired(triangles.topology);
  ASSERT_EQ(rewired.vertex_count(), s.layer.vertex_count());
  EXPECT_EQ(refusal(rewired, text).kind(), LayerError::Kind::topology_mismatch);
}

TEST(DeformerLayerFile, ADamagedFileIsRefused) {
  Saved s;
  const std::string text = s.layer.to_json();
  Layer target(s.mesh.topology);
  target.load_json(text, "good.json");  // something to keep unchanged

  // One digit of one offset changed: still valid JSON, caught by the checksum.
  std::string damaged = text;
  const size_t offsets = damaged.find("\"offsets\":[[");
  ASSERT_NE(offsets, std::string::npos);
  size_t digit = damaged.find_first_of("123456789", offsets + 12);
  damaged[digit] = damaged[digit] == '9' ? '8' : static_cast<char>(damaged[digit] + 1);
  LayerError e = refusal(target, damaged);
  EXPECT_EQ(e.kind(), LayerError::Kind::parse);
  EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("broken.json"), std::string::npos) << e.what();

  // Truncated: not JSON any more; the message names the source and the byte offset.
  e = refusal(target, text.substr(0, text.size() / 2));
  EXPECT_EQ(e.kind(), LayerError::Kind::parse);
  EXPECT_NE(std::string(e.what()).find("broken.json: not valid JSON (byte"), std::string::npos)
      << e.what();

  // A changed frame, a removed key, a changed setting: all caught.
  json document = json::parse(text);
  document["layers"][0]["keys"][1]["frame"] = 13;
  EXPECT_EQ(refusal(target, document.dump()).kind(), LayerError::Kind::parse);
  document = json::parse(text);
  document["layers"][0]["keys"].erase(0);
  EXPECT_EQ(refusal(target, document.dump()).kind(), LayerError::Kind::parse);
  document = json::parse(text);
  document["layers"][0]["interpolation"] = "step";
  EXPECT_EQ(refusal(target, document.dump()).kind(), LayerError::Kind::parse);
  document = json::parse(text);
  document.erase("checksum");
  EXPECT_EQ(refusal(target, document.dump()).kind(), LayerError::Kind::parse);

  // Absurd nesting (a hostile file) is refused, not a stack overflow.
  const std::string deep =
      "{\"format\":\"pointanim-layer\",\"version\":1,\"checksum\":\"0123456789abcdef\",\"x\":" +
      std::string(200000, '[') + std::string(200000, ']') + "}";
  e = refusal(target, deep);
  EXPECT_EQ(e.kind(), LayerError::Kind::parse);
  EXPECT_NE(std::string(e.what()).find("nesting"), std::string::npos) << e.what();

  // A number beyond double range (found by the layer fuzzer) is a damaged file, not a crash.
  std::string overflowing = text;
  const size_t first_offset = overflowing.find("\"offsets\":[[");
  ASSERT_NE(first_offset, std::string::npos);
  overflowing.insert(first_offset + 12, "0.10000e001490109536743164,");
  e = refusal(target, overflowing);
  EXPECT_EQ(e.kind(), LayerError::Kind::parse);
  EXPECT_NE(std::string(e.what()).find("broken.json: not valid JSON"), std::string::npos)
      << e.what();
  EXPECT_EQ(target.to_json(), text);

  // Reformatting alone is not damage.
  target.load_json(json::parse(text).dump(4), "reformatted.json");
  EXPECT_EQ(target.to_json(), text);
}

TEST(DeformerLayerFile, MalformedDocumentsNameTheJsonPath) {
  Saved s;
  const json good = json::parse(s.layer.to_json());
  Layer target(s.mesh.topology);
  struct Case {
    const char* what;
    std::function<void(json&)> change;
    const char* fragment;
  };
  const std::vector<Case> cases = {
      {"format", [](json& d) { d["format"] = "pointanim-session"; }, "broken.json: format"},
      {"version", [](json& d) { d["version"] = 4; }, "unsupported version 4"},
      {"frames", [](json& d) { d["frames"] = "relaxed"; }, "unknown frame method"},
      {"interpolation", [](json& d) { d["layers"][0]["interpolation"] = "cubic"; },
       "layers[0].interpolation: unknown"},
      {"relax strength", [](json& d) { d["relax"]["strength"] = 1.5; }, "relax.strength"},
      {"relax iterations", [](json& d) { d["relax"]["iterations"] = -1; }, "relax.iterations"},
      {"layers not array", [](json& d) { d["layers"] = 3; }, "layers: expected an array"},
      {"no layer", [](json& d) { d["layers"] = json::array(); }, "at least one layer"},
      {"keys not array", [](json& d) { d["layers"][0]["keys"] = 3; },
       "layers[0].keys: expected an array"},
      {"vertex range", [](json& d) { d["layers"][0]["keys"][0]["vertices"][1] = 64; },
       "layers[0].keys[0].vertices[1]"},
      {"vertex order", [](json& d) { d["layers"][0]["keys"][0]["vertices"][2] = 10; },
       "layers[0].keys[0].vertices[2]"},
      {"offset size",
       [](json& d) {
         d["layers"][0]["keys"][1]["offsets"][1] = json::array({1.0, 2.0});
       },
       "layers[0].keys[1].offsets[1]"},
      {"offset type", [](json& d) { d["layers"][0]["keys"][1]["offsets"][0][2] = "x"; },
       "layers[0].keys[1].offsets[0][2]"},
      {"offset range", [](json& d) { d["layers"][0]["keys"][1]["offsets"][0][0] = 1e300; },
       "layers[0].keys[1].offsets[0][0]"},
      {"offsets count", [](json& d) { d["layers"][0]["keys"][1]["offsets"].erase(0); },
       "layers[0].keys[1].offsets"},
      {"frame order", [](json& d) { d["layers"][0]["keys"][1]["frame"] = -5; },
       "layers[0].keys[1].frame"},
      {"frame type", [](json& d) { d["layers"][0]["keys"][0]["frame"] = 1.5; },
       "layers[0].keys[0].frame"},
      {"frame range", [](json& d) { d["layers"][0]["keys"][1]["frame"] = 3000000000ll; },
       "layers[0].keys[1].frame"},
      {"missing member", [](json& d) { d["layers"][0]["keys"][0].erase("vertices"); },
       "missing member \"vertices\""},
      {"fingerprint", [](json& d) { d["topology_fingerprint"] = "12"; }, "topology_fingerprint"},
      {"empty name", [](json& d) { d["layers"][0]["name"] = ""; }, "layers[0].name"},
      {"name type", [](json& d) { d["layers"][0]["name"] = 7; }, "layers[0].name"},
      {"same name twice", [](json& d) { d["layers"].push_back(d["layers"][0]); }, "layers[1].name"},
      {"current range", [](json& d) { d["current"] = 1; }, "current"},
      {"mute type", [](json& d) { d["layers"][0]["mute"] = 1; }, "layers[0].mute"},
      {"solo missing", [](json& d) { d["layers"][0].erase("solo"); }, "missing member \"solo\""},
      {"driver", [](json& d) { d["layers"][0]["driver"] = "bones"; }, "layers[0].driver"},
      {"weight type", [](json& d) { d["layers"][0]["weights"] = json::parse("[[1, \"x\"]]"); },
       "layers[0].weights[0][1]"},
      {"weight pair", [](json& d) { d["layers"][0]["weights"] = json::parse("[[1]]"); },
       "layers[0].weights[0]"},
      {"weight order", [](json& d) { d["layers"][0]["weights"] = json::parse("[[4, 1], [2, 0]]"); },
       "layers[0].weights[1][0]"},
      {"mask value",
       [](json& d) { d["layers"][0]["mask"] = json::parse(R"({"vertices":[3],"values":[1.5]})"); },
       "layers[0].mask.values[0]"},
      {"mask vertex",
       [](json& d) { d["layers"][0]["mask"] = json::parse(R"({"vertices":[64],"values":[0.5]})"); },
       "layers[0].mask.vertices[0]"},
      {"mask sizes",
       [](json& d) {
         d["layers"][0]["mask"] = json::parse(R"({"vertices":[1,2],"values":[0.5]})");
       },
       "layers[0].mask.values"},
      {"not an object",
       [](json& d) {
         d = json::array({1, 2});
       },
       "expected an object"},
  };
  for (const Case& c : cases) {
    json document = good;
    c.change(document);
    const std::string text = document.is_object() ? resealed(document) : document.dump();
    const LayerError e = refusal(target, text);
    EXPECT_EQ(e.kind(), LayerError::Kind::parse) << c.what;
    EXPECT_NE(std::string(e.what()).find(c.fragment), std::string::npos)
        << c.what << ": " << e.what();
  }
  EXPECT_TRUE(target.track().empty());
}

// A version 2 layer file (one layer, its settings at the top level) as the writer of issue 13
// made it: it loads as a one-layer stack named "Layer 1", showing the same bits.
TEST(DeformerLayerFile, VersionTwoLoadsAsOneLayerStack) {
  Saved s;
  const json stack = json::parse(s.layer.to_json());
  json v2{{"format", "pointanim-layer"},
          {"version", 2},
          {"vertex_count", stack["vertex_count"]},
          {"topology_fingerprint", stack["topology_fingerprint"]},
          {"interpolation", "linear"},
          {"relax", stack["relax"]},
          {"frames", "guarded"},
          {"keys", stack["layers"][0]["keys"]}};
  Layer loaded(s.mesh.topology);
  loaded.bind(s.mesh.positions);
  loaded.add_layer("extra");  // replaced by the file's one layer
  loaded.load_json(resealed(v2), "v2.json");
  ASSERT_EQ(loaded.layer_count(), 1u);
  EXPECT_EQ(loaded.stack_layer(0).name, "Layer 1");
  EXPECT_EQ(loaded.interpolation(), Interpolation::linear);
  for (double frame : {-5.0, 3.5, 12.0}) {
    std::vector<Vec3> x(s.skinned.size()), y(s.skinned.size());
    s.layer.evaluate(frame, s.skinned, x);
    loaded.evaluate(frame, s.skinned, y);
    EXPECT_TRUE(same_bits(x, y)) << frame;
  }
  EXPECT_EQ(loaded.to_json(), s.layer.to_json());
}

// Every member of every layer survives a save and a load: names, order, the current layer,
// interpolation, weight keys (doubles, bit for bit), masks, mute and solo.
TEST(DeformerLayerFile, StackRoundTripKeepsEveryLayer) {
  Saved s;
  s.layer.set_weight_key(0, 0.5);
  s.layer.set_weight_key(10, 1.0 / 3.0);
  s.layer.add_layer("second");
  s.layer.set_interpolation(Interpolation::step);
  std::vector<float> mask(s.mesh.positions.size(), 1.0f);
  mask[3] = 0.25f;
  mask[40] = 0.0f;
  s.layer.set_mask(mask);
  WorldEdit e{4, {3, 5}, {}};
  for (uint32_t v : e.vertices)
    e.displayed.push_back(s.skinned[v] + Vec3(0.0f, 0.2f, 0.0f));
  s.layer.apply_edit(e, s.skinned);
  s.layer.add_layer("muted one");
  s.layer.set_mute(2, true);
  s.layer.set_solo(1, true);
  s.layer.select_layer(1);
  const std::string text = s.layer.to_json();

  Layer loaded(s.mesh.topology);
  loaded.bind(s.mesh.positions);
  loaded.load_json(text, "stack.json");
  ASSERT_EQ(loaded.layer_count(), 3u);
  EXPECT_EQ(loaded.current_layer(), 1u);
  EXPECT_EQ(loaded.stack_layer(0).weights.size(), 2u);
  EXPECT_EQ(loaded.stack_layer(0).weights.value(1), 1.0 / 3.0);
  EXPECT_EQ(loaded.stack_layer(1).name, "second");
  EXPECT_EQ(loaded.stack_layer(1).interpolation, Interpolation::step);
  EXPECT_EQ(loaded.stack_layer(1).masked_vertex_count(), 2u);
  EXPECT_EQ(loaded.stack_layer(1).mask_at(3), 0.25f);
  EXPECT_TRUE(loaded.stack_layer(1).solo);
  EXPECT_TRUE(loaded.stack_layer(2).mute);
  EXPECT_TRUE(loaded.stack_layer(2).mask.empty());
  for (double frame : {0.0, 4.0, 7.5}) {
    std::vector<Vec3> x(s.skinned.size()), y(s.skinned.size());
    s.layer.evaluate(frame, s.skinned, x);
    loaded.evaluate(frame, s.skinned, y);
    EXPECT_TRUE(same_bits(x, y)) << frame;
  }
  EXPECT_EQ(loaded.to_json(), text);
}

// The stack file of docs/layer-file.md (also the fuzzer's seed) loads on its 3 x 2 quad grid and
// is written back byte for byte: the documented layout is the writer's.
TEST(DeformerLayerFile, TheDocumentedStackExampleIsWhatTheWriterWrites) {
  std::vector<uint32_t> sizes, indices;
  for (uint32_t j = 0; j < 2; ++j) {
    for (uint32_t i = 0; i < 3; ++i) {
      const uint32_t a = j * 4 + i;
      indices.insert(indices.end(), {a, a + 1, a + 5, a + 4});
      sizes.push_back(4);
    }
  }
  Layer layer(pa::mesh::make_topology(12, sizes, indices));
  const std::string path =
      std::string(PA_SOURCE_DIR) + "/tests/fuzz/corpus/layer/docs_stack_example.json";
  std::FILE* file = std::fopen(path.c_str(), "rb");
  ASSERT_NE(file, nullptr) << path;
  std::string text;
  char buffer[4096];
  for (size_t got; (got = std::fread(buffer, 1, sizeof buffer, file)) > 0;)
    text.append(buffer, got);
  std::fclose(file);
  layer.load_json(text, path);
  ASSERT_EQ(layer.layer_count(), 2u);
  EXPECT_EQ(layer.current_layer(), 1u);
  EXPECT_EQ(layer.stack_layer(1).weight_at(15.0), 0.5);
  EXPECT_EQ(layer.stack_layer(1).mask_at(5), 0.5f);
  EXPECT_EQ(layer.to_json(), text);
}

}  // namespace
