// The stack file (docs/layer-file.md): versioned JSON with the settings, every layer of the stack
// (keys, interpolation, weight keys, mask, mute, solo), the topology it was made on, and a
// checksum of its content. Layer files of versions 1 and 2 (one layer) load as one-layer stacks.
#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include <pointanim/deformer.hpp>

namespace pa::deformer {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "pointanim-layer";
constexpr int kVersion = 3;  // the stack
// Version 2: one layer, its settings at the top level.
constexpr int kOneLayerVersion = 2;
// Version 1 files hold offsets in the thesis's frames alone (no weld, no fold guard): they load
// with that frame method, so they show what they showed when they were saved.
constexpr int kThesisFramesVersion = 1;
constexpr int kMaxDepth = 64;  // a stack file nests 6 levels; unknown members may add a few

// 64-bit FNV-1a of a byte string.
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
  std::snprintf(text, sizeof text, "%016" PRIx64, value);
  return text;
}

// The checksum covers the document's canonical form: nlohmann's compact dump (members sorted by
// name) of everything except "checksum" itself. Layout and member order do not matter; any
// change of a value does.
std::string content_checksum(const json& document_without_checksum) {
  return hex16(fnv1a64(document_without_checksum.dump()));
}

// Reads a JSON document and reports every problem as LayerError(parse) naming the source and
// the JSON path of the offending value.
class Reader {
 public:
  explicit Reader(const std::string& source) : source_(source) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw LayerError(LayerError::Kind::parse,
                     source_ + ": " + (path.empty() ? "" : path + ": ") + what);
  }

  const json& member(const json& object, const std::string& path, const char* name) const {
    const auto it = object.find(name);
    if (it == object.end())
      fail(path, std::string("missing member \"") + name + "\"");
    return *it;
  }

  const json& object(const json& value, const std::string& path) const {
    if (!value.is_object())
      fail(path, "expected an object");
    return value;
  }

  const json& array(const json& value, const std::string& path) const {
    if (!value.is_array())
      fail(path, "expected an array");
    return value;
  }

  std::string string(const json& value, const std::string& path) const {
    if (!value.is_string())
      fail(path, "expected a string");
    return value.get<std::string>();
  }

  // An integer in [lo, hi] (JSON numbers written without fraction or exponent).
  int64_t integer(const json& value, const std::string& path, int64_t lo, int64_t hi) const {
    if (value.is_number_unsigned()) {
      const uint64_t u = value.get<uint64_t>();
      if (hi >= 0 && u <= static_cast<uint64_t>(hi) && static_cast<int64_t>(u) >= lo) {
        return static_cast<int64_t>(u);
      }
    } else if (value.is_number_integer()) {
      const int64_t i = value.get<int64_t>();
      if (i >= lo && i <= hi) {
        return i;
      }
    } else {
      fail(path, "expected an integer");
    }
    fail(path, "integer " + value.dump() + " is out of range [" + std::to_string(lo) + ", " +
                   std::to_string(hi) + "]");
  }

  // A finite number that is also a finite float.
  float number(const json& value, const std::string& path) const {
    if (!value.is_number())
      fail(path, "expected a number");
    const double d = value.get<double>();
    const auto f = static_cast<float>(d);
    if (!std::isfinite(d) || !std::isfinite(f))
      fail(path, "number out of float range");
    return f;
  }

  // A finite number, as a double (weight values).
  double real(const json& value, const std::string& path) const {
    if (!value.is_number())
      fail(path, "expected a number");
    const double d = value.get<double>();
    if (!std::isfinite(d))
      fail(path, "number is not finite");
    return d;
  }

  bool boolean(const json& value, const std::string& path) const {
    if (!value.is_boolean())
      fail(path, "expected true or false");
    return value.get<bool>();
  }

  uint64_t hex64(const json& value, const std::string& path) const {
    const std::string text = string(value, path);
    if (text.size() != 16)
      fail(path, "expected 16 hexadecimal digits");
    uint64_t result = 0;
    for (char c : text) {
      int digit = -1;
      if (c >= '0' && c <= '9')
        digit = c - '0';
      if (c >= 'a' && c <= 'f')
        digit = c - 'a' + 10;
      if (c >= 'A' && c <= 'F')
        digit = c - 'A' + 10;
      if (digit < 0)
        fail(path, "expected 16 hexadecimal digits");
      result = (result << 4) | static_cast<uint64_t>(digit);
    }
    return result;
  }

 private:
  const std::string& source_;
};

std::string index_path(const std::string& base, size_t index) {
  return base + "[" + std::to_string(index) + "]";
}

// A layer's keys; a pose layer's keys also hold their pose: [x, y, z, w] per driver.
json keys_json(const StackLayer& layer) {
  json keys = json::array();
  const std::span<const spline::Key> track = layer.track.keys();
  for (size_t k = 0; k < track.size(); ++k) {
    const spline::Key& key = track[k];
    json offsets = json::array();
    for (const Vec3& d : key.offsets.values) {
      offsets.push_back(json::array(
          {static_cast<double>(d.x), static_cast<double>(d.y), static_cast<double>(d.z)}));
    }
    json entry{{"frame", key.frame}, {"vertices", key.offsets.vertices}, {"offsets", offsets}};
    if (layer.is_pose_driven()) {
      json pose = json::array();
      for (const Quat& q : layer.key_pose(k))
        pose.push_back(json::array({static_cast<double>(q.x), static_cast<double>(q.y),
                                    static_cast<double>(q.z), static_cast<double>(q.w)}));
      entry["pose"] = std::move(pose);
    }
    keys.push_back(std::move(entry));
  }
  return keys;
}

// A layer's members except its keys. The mask is sparse: the vertices below 1 and their values.
json layer_settings_json(const StackLayer& layer) {
  json weights = json::array();
  for (size_t k = 0; k < layer.weights.size(); ++k)
    weights.push_back(json::array({layer.weights.frame(k), layer.weights.value(k)}));
  json mask = nullptr;
  if (!layer.mask.empty()) {
    json vertices = json::array();
    json values = json::array();
    for (uint32_t v = 0; v < layer.mask.size(); ++v) {
      if (layer.mask[v] < 1.0f) {
        vertices.push_back(v);
        values.push_back(static_cast<double>(layer.mask[v]));
      }
    }
    mask = json{{"vertices", vertices}, {"values", values}};
  }
  json settings{{"name", layer.name},
                {"interpolation", std::string(spline::interpolation_name(layer.interpolation))},
                {"driver", layer.is_pose_driven() ? "pose" : "time"},
                {"mute", layer.mute},
                {"solo", layer.solo},
                {"weights", weights},
                {"mask", mask}};
  // Only pose layers carry these: a stack of time layers is the same file as before them.
  if (layer.is_pose_driven()) {
    settings["drivers"] = layer.drivers;
    settings["pose_radius"] = layer.pose_radius;
  }
  return settings;
}

spline::Interpolation read_interpolation(const Reader& read, const json& object,
                                         const std::string& base) {
  const std::string path = base.empty() ? "interpolation" : base + ".interpolation";
  const std::string mode_name = read.string(read.member(object, base, "interpolation"), path);
  const std::optional<spline::Interpolation> mode = spline::parse_interpolation(mode_name);
  if (!mode) {
    read.fail(path, "unknown mode \"" + mode_name +
                        "\" (expected \"step\", \"linear\" or \"catmull-rom\")");
  }
  return *mode;
}

spline::KeyTrack read_keys(const Reader& read, const json& owner, const std::string& base,
                           uint32_t vertex_count) {
  spline::KeyTrack track;
  const std::string keys_path = base.empty() ? "keys" : base + ".keys";
  const json& keys = read.array(read.member(owner, base, "keys"), keys_path);
  int64_t previous_frame = std::numeric_limits<int64_t>::min();
  for (size_t k = 0; k < keys.size(); ++k) {
    const std::string key_path = index_path(keys_path, k);
    const json& key = read.object(keys[k], key_path);
    const int64_t frame =
        read.integer(read.member(key, key_path, "frame"), key_path + ".frame",
                     std::numeric_limits<int32_t>::min(), std::numeric_limits<int32_t>::max());
    if (frame <= previous_frame) {
      read.fail(key_path + ".frame", "frames must be strictly ascending (" +
                                         std::to_string(previous_frame) + " then " +
                                         std::to_string(frame) + ")");
    }
    previous_frame = frame;

    const std::string vertices_path = key_path + ".vertices";
    const std::string offsets_path = key_path + ".offsets";
    const json& vertices = read.array(read.member(key, key_path, "vertices"), vertices_path);
    const json& offsets = read.array(read.member(key, key_path, "offsets"), offsets_path);
    if (offsets.size() != vertices.size()) {
      read.fail(offsets_path, std::to_string(offsets.size()) + " offsets for " +
                                  std::to_string(vertices.size()) + " vertices");
    }
    spline::SparseOffsets sparse;
    sparse.vertices.reserve(vertices.size());
    sparse.values.reserve(vertices.size());
    for (size_t i = 0; i < vertices.size(); ++i) {
      const std::string vertex_path = index_path(vertices_path, i);
      const auto v = static_cast<uint32_t>(
          read.integer(vertices[i], vertex_path, 0, static_cast<int64_t>(vertex_count) - 1));
      if (!sparse.vertices.empty() && v <= sparse.vertices.back()) {
        read.fail(vertex_path, "vertex indices must be strictly ascending (" +
                                   std::to_string(sparse.vertices.back()) + " then " +
                                   std::to_string(v) + ")");
      }
      const std::string offset_path = index_path(offsets_path, i);
      const json& xyz = read.array(offsets[i], offset_path);
      if (xyz.size() != 3)
        read.fail(offset_path, "expected 3 numbers [x, y, z]");
      sparse.vertices.push_back(v);
      sparse.values.push_back(Vec3(read.number(xyz[0], offset_path + "[0]"),
                                   read.number(xyz[1], offset_path + "[1]"),
                                   read.number(xyz[2], offset_path + "[2]")));
    }
    track.set_key(static_cast<int32_t>(frame), std::move(sparse));
  }
  return track;
}

// One layer of a version 3 file, everything but its id.
StackLayer read_layer(const Reader& read, const json& value, const std::string& path,
                      uint32_t vertex_count) {
  const json& object = read.object(value, path);
  StackLayer layer;
  layer.name = read.string(read.member(object, path, "name"), path + ".name");
  if (layer.name.empty())
    read.fail(path + ".name", "a layer name must not be empty");
  layer.interpolation = read_interpolation(read, object, path);
  const std::string driver = read.string(read.member(object, path, "driver"), path + ".driver");
  if (driver != "time" && driver != "pose") {
    read.fail(path + ".driver",
              "unsupported driver \"" + driver + "\" (this build reads \"time\" and \"pose\")");
  }
  if (driver == "pose") {
    layer.driver = Driver::pose;
    const std::string drivers_path = path + ".drivers";
    const json& drivers = read.array(read.member(object, path, "drivers"), drivers_path);
    if (drivers.empty())
      read.fail(drivers_path, "a pose layer has at least one driver");
    for (size_t j = 0; j < drivers.size(); ++j) {
      const std::string name = read.string(drivers[j], index_path(drivers_path, j));
      if (name.empty())
        read.fail(index_path(drivers_path, j), "a driver name must not be empty");
      if (std::find(layer.drivers.begin(), layer.drivers.end(), name) != layer.drivers.end())
        read.fail(index_path(drivers_path, j), "the driver \"" + name + "\" is given twice");
      layer.drivers.push_back(name);
    }
    layer.pose_radius = read.real(read.member(object, path, "pose_radius"), path + ".pose_radius");
    if (!(layer.pose_radius > 0.0))
      read.fail(path + ".pose_radius", "the pose radius must be > 0");
  }
  layer.mute = read.boolean(read.member(object, path, "mute"), path + ".mute");
  layer.solo = read.boolean(read.member(object, path, "solo"), path + ".solo");

  const std::string weights_path = path + ".weights";
  const json& weights = read.array(read.member(object, path, "weights"), weights_path);
  int64_t previous_frame = std::numeric_limits<int64_t>::min();
  for (size_t k = 0; k < weights.size(); ++k) {
    const std::string key_path = index_path(weights_path, k);
    const json& pair = read.array(weights[k], key_path);
    if (pair.size() != 2)
      read.fail(key_path, "expected [frame, value]");
    const int64_t frame =
        read.integer(pair[0], key_path + "[0]", std::numeric_limits<int32_t>::min(),
                     std::numeric_limits<int32_t>::max());
    if (frame <= previous_frame) {
      read.fail(key_path + "[0]", "frames must be strictly ascending (" +
                                      std::to_string(previous_frame) + " then " +
                                      std::to_string(frame) + ")");
    }
    previous_frame = frame;
    layer.weights.set_key(static_cast<int32_t>(frame), read.real(pair[1], key_path + "[1]"));
  }

  const std::string mask_path = path + ".mask";
  const json& mask = read.member(object, path, "mask");
  if (!mask.is_null()) {
    read.object(mask, mask_path);
    const json& vertices =
        read.array(read.member(mask, mask_path, "vertices"), mask_path + ".vertices");
    const json& values = read.array(read.member(mask, mask_path, "values"), mask_path + ".values");
    if (values.size() != vertices.size()) {
      read.fail(mask_path + ".values", std::to_string(values.size()) + " values for " +
                                           std::to_string(vertices.size()) + " vertices");
    }
    layer.mask.assign(vertex_count, 1.0f);
    int64_t previous = -1;
    for (size_t i = 0; i < vertices.size(); ++i) {
      const std::string vertex_path = index_path(mask_path + ".vertices", i);
      const int64_t v =
          read.integer(vertices[i], vertex_path, 0, static_cast<int64_t>(vertex_count) - 1);
      if (v <= previous) {
        read.fail(vertex_path, "vertex indices must be strictly ascending (" +
                                   std::to_string(previous) + " then " + std::to_string(v) + ")");
      }
      previous = v;
      const std::string value_path = index_path(mask_path + ".values", i);
      const float m = read.number(values[i], value_path);
      if (!(m >= 0.0f && m <= 1.0f))
        read.fail(value_path, "a mask value must be in [0, 1]");
      layer.mask[static_cast<size_t>(v)] = m;
    }
  }
  layer.track = read_keys(read, object, path, vertex_count);
  if (layer.is_pose_driven()) {
    const json& keys = object.at("keys");  // read_keys checked it is an array of objects
    for (size_t k = 0; k < keys.size(); ++k) {
      const std::string key_path = index_path(path + ".keys", k);
      const std::string pose_path = key_path + ".pose";
      const json& pose = read.array(read.member(keys[k], key_path, "pose"), pose_path);
      if (pose.size() != layer.drivers.size()) {
        read.fail(pose_path, std::to_string(pose.size()) + " rotations for " +
                                 std::to_string(layer.drivers.size()) + " drivers");
      }
      for (size_t j = 0; j < pose.size(); ++j) {
        const std::string rotation_path = index_path(pose_path, j);
        const json& xyzw = read.array(pose[j], rotation_path);
        if (xyzw.size() != 4)
          read.fail(rotation_path, "expected 4 numbers [x, y, z, w]");
        const Quat q(read.number(xyzw[3], rotation_path + "[3]"),
                     read.number(xyzw[0], rotation_path + "[0]"),
                     read.number(xyzw[1], rotation_path + "[1]"),
                     read.number(xyzw[2], rotation_path + "[2]"));
        const double norm = std::sqrt(double{q.x} * q.x + double{q.y} * q.y + double{q.z} * q.z +
                                      double{q.w} * q.w);
        if (std::abs(norm - 1.0) > unit_quaternion_tolerance)
          read.fail(rotation_path, "not a unit quaternion (norm " + std::to_string(norm) + ")");
        layer.key_poses.push_back(q);
      }
    }
    layer.interpolator.rebuild(layer.key_poses, layer.drivers.size(), layer.pose_radius);
  }
  return layer;
}

}  // namespace

std::string Layer::to_json() const {
  json layers = json::array();
  std::vector<json> layer_keys;
  for (const StackLayer& layer : layers_) {
    json settings = layer_settings_json(layer);
    layer_keys.push_back(keys_json(layer));
    settings["keys"] = layer_keys.back();
    layers.push_back(std::move(settings));
  }
  json document{
      {"format", kFormat},
      {"version", kVersion},
      {"vertex_count", vertex_count()},
      {"topology_fingerprint", hex16(fingerprint_)},
      {"relax",
       {{"iterations", relax_.iterations}, {"strength", static_cast<double>(relax_.strength)}}},
      {"frames", std::string(frame_method_name(frame_method_))},
      {"current", current_},
      {"layers", layers}};
  const std::string checksum = content_checksum(document);

  // Written by hand in a fixed, readable order: header first, one line per layer's settings and
  // one per key. Numbers are nlohmann's shortest round-trip form of the float's (or the
  // weight's double's) exact value, so they read back bit for bit.
  std::string text = "{\n";
  for (const char* name : {"format", "version", "vertex_count", "topology_fingerprint", "relax",
                           "frames", "current"}) {
    text += "  \"" + std::string(name) + "\": " + document[name].dump() + ",\n";
  }
  text += "  \"layers\": [";
  for (size_t l = 0; l < layers_.size(); ++l) {
    std::string settings = layer_settings_json(layers_[l]).dump();
    settings.pop_back();  // the closing brace: the keys follow
    text += (l == 0 ? "\n    " : ",\n    ") + settings + ",\"keys\":[";
    const json& keys = layer_keys[l];
    for (size_t k = 0; k < keys.size(); ++k)
      text += (k == 0 ? "\n      " : ",\n      ") + keys[k].dump();
    text += keys.empty() ? "]}" : "\n    ]}";
  }
  text += layers_.empty() ? "],\n" : "\n  ],\n";
  text += "  \"checksum\": \"" + checksum + "\"\n}\n";
  return text;
}

void Layer::load_json(std::string_view text, const std::string& source_name) {
  const Reader read(source_name);
  json document;
  try {
    // Deeper nesting than a stack file ever has is refused while parsing: the canonical dump
    // below recurses, and a hostile document must not exhaust the stack.
    const json::parser_callback_t depth_guard = [&](int depth, json::parse_event_t, json&) {
      if (depth > kMaxDepth) {
        throw LayerError(LayerError::Kind::parse, source_name + ": nesting deeper than " +
                                                      std::to_string(kMaxDepth) + " levels");
      }
      return true;
    };
    document = json::parse(text, depth_guard);
  } catch (const json::parse_error& e) {
    throw LayerError(LayerError::Kind::parse, source_name + ": not valid JSON (byte " +
                                                  std::to_string(e.byte) + "): " + e.what());
  } catch (const json::exception& e) {
    // The parser reports a number too large for a double (1e999) as out_of_range, not as a
    // parse_error; it is still a damaged file, never a reason to terminate the host.
    throw LayerError(LayerError::Kind::parse, source_name + ": not valid JSON: " + e.what());
  }
  read.object(document, "");
  if (read.string(read.member(document, "", "format"), "format") != kFormat) {
    read.fail("format", std::string("expected \"") + kFormat + "\"");
  }
  const int64_t version = read.integer(read.member(document, "", "version"), "version", 0,
                                       std::numeric_limits<int32_t>::max());
  if (version != kVersion && version != kOneLayerVersion && version != kThesisFramesVersion) {
    read.fail("version", "unsupported version " + std::to_string(version) + " (this build reads " +
                             std::to_string(kThesisFramesVersion) + ", " +
                             std::to_string(kOneLayerVersion) + " and " + std::to_string(kVersion) +
                             ")");
  }

  const std::string stored_checksum =
      hex16(read.hex64(read.member(document, "", "checksum"), "checksum"));
  document.erase("checksum");
  const std::string actual_checksum = content_checksum(document);
  if (stored_checksum != actual_checksum) {
    read.fail("checksum", "mismatch: the file says " + stored_checksum +
                              " but its content hashes to " + actual_checksum +
                              " (the file is damaged or was edited)");
  }

  const auto file_vertex_count = static_cast<uint32_t>(
      read.integer(read.member(document, "", "vertex_count"), "vertex_count", 0, UINT32_MAX));
  const uint64_t file_fingerprint =
      read.hex64(read.member(document, "", "topology_fingerprint"), "topology_fingerprint");
  if (file_vertex_count != vertex_count() || file_fingerprint != fingerprint_) {
    throw LayerError(
        LayerError::Kind::topology_mismatch,
        source_name + ": the layer was saved on a mesh with " + std::to_string(file_vertex_count) +
            " vertices and topology fingerprint " + hex16(file_fingerprint) + ", this mesh has " +
            std::to_string(vertex_count()) + " vertices and fingerprint " + hex16(fingerprint_));
  }

  const json& relax_json = read.object(read.member(document, "", "relax"), "relax");
  tangent_space::RelaxSettings relax;
  relax.iterations = static_cast<uint32_t>(
      read.integer(read.member(relax_json, "relax", "iterations"), "relax.iterations", 0,
                   tangent_space::max_relax_iterations));
  relax.strength = read.number(read.member(relax_json, "relax", "strength"), "relax.strength");
  if (!(relax.strength >= 0.0f && relax.strength <= 1.0f)) {
    read.fail("relax.strength", "must be in [0, 1]");
  }

  FrameMethod method = FrameMethod::thesis;
  if (version != kThesisFramesVersion) {
    const std::string method_name = read.string(read.member(document, "", "frames"), "frames");
    const std::optional<FrameMethod> parsed = parse_frame_method(method_name);
    if (!parsed) {
      read.fail("frames", "unknown frame method \"" + method_name +
                              "\" (expected \"guarded\" or \"thesis\")");
    }
    method = *parsed;
  }

  std::vector<StackLayer> layers;
  size_t current = 0;
  if (version == kVersion) {
    const json& list = read.array(read.member(document, "", "layers"), "layers");
    if (list.empty())
      read.fail("layers", "a stack has at least one layer");
    for (size_t l = 0; l < list.size(); ++l) {
      const std::string path = index_path("layers", l);
      layers.push_back(read_layer(read, list[l], path, vertex_count()));
      for (size_t other = 0; other + 1 < layers.size(); ++other) {
        if (layers[other].name == layers.back().name) {
          read.fail(path + ".name", "the name \"" + layers.back().name + "\" is also layer " +
                                        std::to_string(other) + "'s");
        }
      }
    }
    current = static_cast<size_t>(read.integer(read.member(document, "", "current"), "current", 0,
                                               static_cast<int64_t>(layers.size()) - 1));
  } else {
    // A layer file of version 1 or 2: one layer, its settings at the top level.
    StackLayer layer;
    layer.name = "Layer 1";
    layer.interpolation = read_interpolation(read, document, "");
    layer.track = read_keys(read, document, "", vertex_count());
    layers.push_back(std::move(layer));
  }
  for (StackLayer& layer : layers)
    layer.id = next_layer_id_++;

  // Everything read: replace the stack in one go (nothing below can throw). The undo history
  // described the keys that are now gone, so it goes with them.
  layers_ = std::move(layers);
  current_ = current;
  relax_ = relax;
  undo_stack_.clear();
  redo_stack_.clear();
  // A rebind for another frame method or relax can only fail on memory; the keys are in place.
  if (method != frame_method_ ||
      (bound_ && bind_data_.rest_relax.iterations != relax_.iterations) ||
      (bound_ && bind_data_.rest_relax.strength != relax_.strength)) {
    frame_method_ = method;
    rebind();
  }
}

}  // namespace pa::deformer
