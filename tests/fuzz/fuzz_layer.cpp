// libFuzzer target: the layer-file reader (pa::deformer::Layer::load_json) on arbitrary bytes,
// twice per input: as given, and, when the input is a JSON object, with its vertex count,
// topology fingerprint and checksum replaced by the right ones for the fuzzer's mesh, so that
// mutations reach the key validation behind the checksum. A stack that loads is then evaluated
// at a few frames (pose layers at rest and turned), with every layer alone (solo) and muted, and
// must give finite positions; its layers are then removed down to one and undo must find nothing to
// walk back.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>
#include <pointanim/deformer.hpp>
#include <pointanim/mesh.hpp>

namespace {

using pa::deformer::Layer;
using pa::deformer::LayerError;
using Vec3 = glm::vec3;

// The 3 x 2 quad grid of docs/layer-file.md's example (12 vertices, fingerprint
// 2a48aa91c5456ef9), so that the example is a valid seed.
struct Grid {
  pa::mesh::Topology topology;
  std::vector<Vec3> rest;
  Grid() {
    std::vector<uint32_t> sizes, indices;
    for (uint32_t j = 0; j < 2; ++j) {
      for (uint32_t i = 0; i < 3; ++i) {
        const uint32_t a = j * 4 + i;
        indices.insert(indices.end(), {a, a + 1, a + 5, a + 4});
        sizes.push_back(4);
      }
    }
    for (uint32_t j = 0; j <= 2; ++j)
      for (uint32_t i = 0; i <= 3; ++i)
        rest.emplace_back(static_cast<float>(i), static_cast<float>(j), 0.0f);
    topology = pa::mesh::make_topology(12, sizes, indices);
  }
};

const Grid& grid() {
  static const Grid g;
  return g;
}

uint64_t fnv1a64(std::string_view bytes) {
  uint64_t hash = 0xcbf29ce484222325ull;
  for (char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ull;
  }
  return hash;
}

std::string hex16(uint64_t value) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
  return text;
}

// The input with the right header and checksum (docs/layer-file.md "Checksum"), or "" when it
// is not a JSON object the harness can patch.
std::string patched(std::string_view text) {
  using nlohmann::json;
  json document;
  try {
    const json::parser_callback_t shallow = [](int depth, json::parse_event_t, json&) {
      if (depth > 32)
        throw std::runtime_error("deep");
      return true;
    };
    document = json::parse(text, shallow);
  } catch (const std::exception&) {
    return {};
  }
  if (!document.is_object())
    return {};
  document.erase("checksum");
  document["vertex_count"] = 12;
  document["topology_fingerprint"] = hex16(pa::mesh::topology_fingerprint(grid().topology));
  document["checksum"] = hex16(fnv1a64(document.dump()));
  return document.dump();
}

void load_and_evaluate(std::string_view text) {
  Layer layer(grid().topology);
  layer.bind(grid().rest);
  try {
    layer.load_json(text, "fuzz.json");
  } catch (const LayerError& e) {
    if (e.kind() != LayerError::Kind::parse && e.kind() != LayerError::Kind::topology_mismatch)
      __builtin_trap();  // a file is refused as malformed or as another mesh's, nothing else
    return;
  }
  std::vector<Vec3> displayed(12);
  const auto evaluate_finite = [&] {
    // Pose layers at rest and with every driver turned a quarter about z.
    const std::vector<pa::deformer::Quat> rest(layer.pose_size(),
                                               pa::deformer::Quat(1.0f, 0.0f, 0.0f, 0.0f));
    const std::vector<pa::deformer::Quat> turned(
        layer.pose_size(), pa::deformer::Quat(0.70710678f, 0.0f, 0.0f, 0.70710678f));
    for (const auto* pose : {&rest, &turned}) {
      for (double frame : {-1.0, 0.0, 8.5, 30.0}) {
        layer.evaluate(frame, grid().rest, displayed, *pose);
        for (const Vec3& p : displayed)
          if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
            __builtin_trap();
      }
    }
  };
  evaluate_finite();
  // What loaded saves and loads back to the same file.
  const std::string saved = layer.to_json();
  for (size_t l = 0; l < layer.layer_count() && l < 8; ++l) {
    const bool solo = layer.stack_layer(l).solo;
    const bool mute = layer.stack_layer(l).mute;
    layer.set_solo(l, !solo);
    evaluate_finite();
    layer.set_mute(l, !mute);
    evaluate_finite();
    layer.set_solo(l, solo);
    layer.set_mute(l, mute);
  }
  if (layer.to_json() != saved)
    __builtin_trap();  // flags put back: the same stack
  Layer again(grid().topology);
  again.load_json(saved, "resaved.json");
  if (again.to_json() != saved)
    __builtin_trap();
  while (layer.layer_count() > 1)
    layer.remove_layer(layer.layer_count() - 1);
  evaluate_finite();
  if (layer.undo())
    __builtin_trap();  // a loaded stack has no history
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  load_and_evaluate(text);
  if (const std::string fixed = patched(text); !fixed.empty())
    load_and_evaluate(fixed);
  return 0;
}
