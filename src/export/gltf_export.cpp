// The exported .glb: the input glTF as tinygltf reads it (every node, skin, material, texture,
// animation and morph target kept), its buffers merged into the one GLB binary chunk, plus the
// fitted morph targets on the skinned mesh (sparse accessors where that is smaller) and a
// `weights` channel per exported clip covering every target of the mesh node.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <tiny_gltf.h>

#include <pointanim/exporter.hpp>
#include <pointanim/gltf_model.hpp>
#include <pointanim/io.hpp>
#include <pointanim/mesh.hpp>

#include "morph_fit.hpp"

namespace pa::exporter {
namespace {

using detail::Clip;
using detail::Target;

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  throw io::InputError(file + ": " + what);
}

// Every image reaches the file as a buffer view or its URI: nothing is re-encoded.
bool keep_image_uri(const std::string*, const std::string*, const tinygltf::Image*, bool,
                    std::string*, void*) {
  return false;
}

std::string mime_type_of(const tinygltf::Image& image) {
  if (!image.mimeType.empty())
    return image.mimeType;
  const auto& b = image.image;
  if (b.size() >= 4 && b[0] == 0x89 && b[1] == 'P' && b[2] == 'N' && b[3] == 'G')
    return "image/png";
  if (b.size() >= 2 && b[0] == 0xFF && b[1] == 0xD8)
    return "image/jpeg";
  return "application/octet-stream";
}

// Appends data to the one output buffer, 4-byte aligned, and returns a view of it.
class BinaryChunk {
 public:
  explicit BinaryChunk(tinygltf::Model& model) : model_(model) {}

  int add_view(const void* data, size_t size, int target) {
    std::vector<unsigned char>& bytes = model_.buffers[0].data;
    while (bytes.size() % 4 != 0)
      bytes.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = bytes.size();
    view.byteLength = size;
    view.target = target;
    const auto* begin = static_cast<const unsigned char*>(data);
    bytes.insert(bytes.end(), begin, begin + size);
    model_.bufferViews.push_back(view);
    return static_cast<int>(model_.bufferViews.size() - 1);
  }

  int add_accessor(tinygltf::Accessor accessor) {
    model_.accessors.push_back(std::move(accessor));
    return static_cast<int>(model_.accessors.size() - 1);
  }

 private:
  tinygltf::Model& model_;
};

tinygltf::Accessor float_accessor(int view, size_t count, int type) {
  tinygltf::Accessor accessor;
  accessor.bufferView = view;
  accessor.byteOffset = 0;
  accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  accessor.count = count;
  accessor.type = type;
  accessor.normalized = false;
  accessor.sparse.isSparse = false;
  accessor.sparse.count = 0;
  return accessor;
}

// Every buffer of the input becomes part of buffer 0 (the GLB binary chunk): a .gltf's external
// or data-URI buffers and a .glb's chunk alike.
void merge_buffers(tinygltf::Model& model) {
  std::vector<unsigned char> merged;
  std::vector<size_t> start(model.buffers.size());
  for (size_t b = 0; b < model.buffers.size(); ++b) {
    while (merged.size() % 16 != 0)
      merged.push_back(0);
    start[b] = merged.size();
    merged.insert(merged.end(), model.buffers[b].data.begin(), model.buffers[b].data.end());
  }
  for (tinygltf::BufferView& view : model.bufferViews) {
    view.byteOffset += start.at(static_cast<size_t>(view.buffer));
    view.buffer = 0;
  }
  tinygltf::Buffer buffer;
  if (!model.buffers.empty()) {
    buffer.name = model.buffers[0].name;
    buffer.extras = model.buffers[0].extras;
  }
  buffer.data = std::move(merged);
  model.buffers.assign(1, std::move(buffer));
}

// Images that came from a URI are stored in the binary chunk (the .glb must stand alone).
void embed_images(tinygltf::Model& model, BinaryChunk& chunk, Report& report) {
  for (size_t i = 0; i < model.images.size(); ++i) {
    tinygltf::Image& image = model.images[i];
    if (image.bufferView >= 0)
      continue;
    if (image.image.empty()) {
      report.notes.push_back("image " + std::to_string(i) + " (" + image.uri +
                             ") could not be read: its URI is kept as it was");
      continue;
    }
    image.mimeType = mime_type_of(image);
    image.bufferView = chunk.add_view(image.image.data(), image.image.size(), 0);
    image.uri.clear();
    image.image.clear();
    image.as_is = false;
  }
}

// The vertices of each primitive of the mesh in the scene's merged order.
struct PrimitiveRange {
  uint32_t base = 0;
  uint32_t count = 0;
};

std::vector<PrimitiveRange> primitive_ranges(const tinygltf::Model& model,
                                             const tinygltf::Mesh& mesh, const std::string& file,
                                             uint32_t vertex_count) {
  std::vector<PrimitiveRange> ranges;
  uint32_t base = 0;
  for (const tinygltf::Primitive& primitive : mesh.primitives) {
    const auto position = primitive.attributes.find("POSITION");
    if (position == primitive.attributes.end() || position->second < 0 ||
        static_cast<size_t>(position->second) >= model.accessors.size())
      fail(file, "a primitive of the skinned mesh has no POSITION");
    const auto count = static_cast<uint32_t>(model.accessors[position->second].count);
    ranges.push_back({base, count});
    base += count;
  }
  if (base != vertex_count)
    fail(file, "the mesh's primitives hold " + std::to_string(base) + " vertices, not " +
                   std::to_string(vertex_count));
  return ranges;
}

// One target's POSITION accessor for one primitive: absent (all zero), sparse, or dense,
// whichever the deltas need and is smallest; `sparse` says which was written.
int target_accessor(BinaryChunk& chunk, const Target& target, PrimitiveRange range, bool& sparse) {
  const auto begin = std::lower_bound(target.vertices.begin(), target.vertices.end(), range.base);
  const auto end =
      std::lower_bound(target.vertices.begin(), target.vertices.end(), range.base + range.count);
  const auto first = static_cast<size_t>(begin - target.vertices.begin());
  const size_t entries = static_cast<size_t>(end - begin);
  tinygltf::Accessor accessor = float_accessor(-1, range.count, TINYGLTF_TYPE_VEC3);
  std::vector<double> low(3, entries < range.count ? 0.0 : std::numeric_limits<double>::max());
  std::vector<double> high(3, entries < range.count ? 0.0 : std::numeric_limits<double>::lowest());
  for (size_t e = first; e < first + entries; ++e)
    for (int c = 0; c < 3; ++c) {
      low[static_cast<size_t>(c)] =
          std::min(low[static_cast<size_t>(c)], double(target.deltas[e][c]));
      high[static_cast<size_t>(c)] =
          std::max(high[static_cast<size_t>(c)], double(target.deltas[e][c]));
    }
  if (entries == 0) {
    low.assign(3, 0.0);
    high.assign(3, 0.0);
  }
  accessor.minValues = low;
  accessor.maxValues = high;
  sparse = false;
  if (entries == 0)
    return chunk.add_accessor(std::move(accessor));  // no buffer view: zeros (glTF 2.0 5.1.7)
  const int index_type = range.count <= 0xFF     ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE
                         : range.count <= 0xFFFF ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                                                 : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  const size_t index_bytes = range.count <= 0xFF ? 1 : range.count <= 0xFFFF ? 2 : 4;
  std::vector<float> values;
  values.reserve(entries * 3);
  for (size_t e = first; e < first + entries; ++e)
    values.insert(values.end(), {target.deltas[e].x, target.deltas[e].y, target.deltas[e].z});
  if (entries * (index_bytes + 12) < size_t{range.count} * 12) {
    std::vector<unsigned char> indices(entries * index_bytes);
    for (size_t e = 0; e < entries; ++e) {
      const uint32_t local = target.vertices[first + e] - range.base;
      for (size_t b = 0; b < index_bytes; ++b)
        indices[e * index_bytes + b] = static_cast<unsigned char>(local >> (8 * b));
    }
    accessor.sparse.isSparse = true;
    accessor.sparse.count = static_cast<int>(entries);
    accessor.sparse.indices.bufferView = chunk.add_view(indices.data(), indices.size(), 0);
    accessor.sparse.indices.byteOffset = 0;
    accessor.sparse.indices.componentType = index_type;
    accessor.sparse.values.bufferView =
        chunk.add_view(values.data(), values.size() * sizeof(float), 0);
    accessor.sparse.values.byteOffset = 0;
    sparse = true;
    return chunk.add_accessor(std::move(accessor));
  }
  std::vector<float> dense(size_t{range.count} * 3, 0.0f);
  for (size_t e = 0; e < entries; ++e)
    for (size_t c = 0; c < 3; ++c)
      dense[size_t{target.vertices[first + e] - range.base} * 3 + c] = values[e * 3 + c];
  accessor.bufferView =
      chunk.add_view(dense.data(), dense.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
  return chunk.add_accessor(std::move(accessor));
}

// A scalar animation curve of `width` values per key, as a sampler holds it.
struct WeightCurve {
  std::vector<float> times;
  std::vector<float> values;  // times.size() * width (x3 for CUBICSPLINE)
  std::string interpolation = "LINEAR";
  size_t width = 0;

  // The `width` values at `time` (clamped), per the glTF sampler rules.
  std::vector<double> at(double time) const {
    std::vector<double> out(width, 0.0);
    if (times.empty())
      return out;
    const bool cubic = interpolation == "CUBICSPLINE";
    const size_t stride = cubic ? 3 * width : width;
    const size_t value_offset = cubic ? width : 0;
    auto value = [&](size_t key, size_t i) {
      return double(values[key * stride + value_offset + i]);
    };
    if (time <= times.front() || times.size() == 1) {
      for (size_t i = 0; i < width; ++i)
        out[i] = value(0, i);
      return out;
    }
    if (time >= times.back()) {
      for (size_t i = 0; i < width; ++i)
        out[i] = value(times.size() - 1, i);
      return out;
    }
    const size_t k = static_cast<size_t>(
        std::upper_bound(times.begin(), times.end(), static_cast<float>(time)) - times.begin() - 1);
    const double t0 = times[k], t1 = times[k + 1], dt = t1 - t0;
    const double s = dt > 0.0 ? (time - t0) / dt : 0.0;
    for (size_t i = 0; i < width; ++i) {
      if (interpolation == "STEP") {
        out[i] = value(k, i);
      } else if (cubic) {
        const double b0 = values[k * stride + 2 * width + i] * dt;  // out-tangent of k
        const double a1 = values[(k + 1) * stride + i] * dt;        // in-tangent of k + 1
        const double s2 = s * s, s3 = s2 * s;
        out[i] = (2 * s3 - 3 * s2 + 1) * value(k, i) + (s3 - 2 * s2 + s) * b0 +
                 (-2 * s3 + 3 * s2) * value(k + 1, i) + (s3 - s2) * a1;
      } else {
        out[i] = (1.0 - s) * value(k, i) + s * value(k + 1, i);
      }
    }
    return out;
  }
};

std::vector<float> read_floats(const tinygltf::Model& model, int index, const std::string& file) {
  if (index < 0 || static_cast<size_t>(index) >= model.accessors.size())
    fail(file, "an animation sampler refers to accessor " + std::to_string(index));
  const tinygltf::Accessor& accessor = model.accessors[static_cast<size_t>(index)];
  if (accessor.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || accessor.sparse.isSparse ||
      accessor.bufferView < 0)
    fail(file, "accessor " + std::to_string(index) +
                   " of a weights channel is not plain FLOAT data (not supported by export)");
  const tinygltf::BufferView& view = model.bufferViews.at(static_cast<size_t>(accessor.bufferView));
  const auto& data = model.buffers.at(static_cast<size_t>(view.buffer)).data;
  const size_t components = accessor.type == TINYGLTF_TYPE_SCALAR ? 1 : 0;
  if (components == 0 || (view.byteStride != 0 && view.byteStride != 4))
    fail(file, "accessor " + std::to_string(index) + " of a weights channel is not SCALAR");
  const size_t offset = view.byteOffset + accessor.byteOffset;
  if (offset + accessor.count * 4 > data.size())
    fail(file, "accessor " + std::to_string(index) + " runs past its buffer");
  std::vector<float> out(accessor.count);
  std::memcpy(out.data(), data.data() + offset, accessor.count * 4);
  return out;
}

// The time of frame f as float32, rounded down: a STEP sampler played at the exact time f / fps
// (double, or float32 rounded to nearest) then shows frame f's value, not the frame before's.
float frame_time(int32_t frame, double fps) {
  const double exact = frame / fps;
  float time = static_cast<float>(exact);
  if (double(time) > exact)
    time = std::nextafter(time, -std::numeric_limits<float>::infinity());
  return time;
}

int scalar_accessor(BinaryChunk& chunk, const std::vector<float>& values, bool with_range) {
  tinygltf::Accessor accessor =
      float_accessor(chunk.add_view(values.data(), values.size() * sizeof(float), 0), values.size(),
                     TINYGLTF_TYPE_SCALAR);
  if (with_range && !values.empty()) {
    accessor.minValues = {*std::min_element(values.begin(), values.end())};
    accessor.maxValues = {*std::max_element(values.begin(), values.end())};
  }
  return chunk.add_accessor(std::move(accessor));
}

// The mesh node's default weights for the existing targets (node, then mesh, else zeros).
std::vector<double> default_weights(const tinygltf::Node& node, const tinygltf::Mesh& mesh,
                                    size_t existing) {
  std::vector<double> weights = !node.weights.empty() ? node.weights : mesh.weights;
  weights.resize(existing, 0.0);
  return weights;
}

class GlbWriter {
 public:
  GlbWriter(tinygltf::Model& model, const io::Scene& scene, const std::string& file)
      : model_(model), scene_(scene), file_(file), chunk_(model) {}

  void write(const detail::Fit& fit, const std::vector<Clip>& clips, double fps, Report& report) {
    merge_buffers(model_);
    embed_images(model_, chunk_, report);
    tinygltf::Node& node = model_.nodes.at(static_cast<size_t>(scene_.mesh_node));
    const int mesh_index = node.mesh;
    tinygltf::Mesh& mesh = model_.meshes.at(static_cast<size_t>(mesh_index));
    const std::vector<PrimitiveRange> ranges =
        primitive_ranges(model_, mesh, file_, scene_.vertex_count);
    const size_t existing = mesh.primitives.front().targets.size();
    for (const tinygltf::Primitive& primitive : mesh.primitives)
      if (primitive.targets.size() != existing)
        fail(file_, "the skinned mesh's primitives have different numbers of morph targets");
    report.existing_targets = static_cast<uint32_t>(existing);
    const std::vector<double> old_defaults = default_weights(node, mesh, existing);

    // Targets, on every primitive in the same order.
    std::vector<uint8_t> any_sparse(fit.targets.size(), 0);
    for (size_t p = 0; p < mesh.primitives.size(); ++p)
      for (size_t t = 0; t < fit.targets.size(); ++t) {
        bool sparse = false;
        const int accessor = target_accessor(chunk_, fit.targets[t], ranges[p], sparse);
        any_sparse[t] |= sparse ? 1 : 0;
        mesh.primitives[p].targets.push_back({{"POSITION", accessor}});
      }
    report.sparse_targets =
        static_cast<uint32_t>(std::count(any_sparse.begin(), any_sparse.end(), uint8_t{1}));
    const size_t total = existing + fit.targets.size();
    if (!mesh.weights.empty())
      mesh.weights.resize(total, 0.0);
    for (tinygltf::Node& other : model_.nodes)
      if (other.mesh == mesh_index && !other.weights.empty())
        other.weights.resize(total, 0.0);
    name_targets(mesh, existing, fit.targets);

    if (scene_.animations.empty()) {
      // No clip to carry a channel: the rest pose's weights become the node's defaults.
      node.weights = old_defaults;
      for (const Target& target : fit.targets)
        node.weights.push_back(target.weights[0][0]);
      return;
    }
    std::vector<uint8_t> exported(model_.animations.size(), 0);
    for (size_t c = 0; c < clips.size(); ++c) {
      exported[clips[c].animation] = 1;
      add_weights_channel(clips[c], c, fit, old_defaults, fps, report.step_weights, report);
    }
    for (size_t a = 0; a < model_.animations.size(); ++a)
      if (!exported[a])
        pad_weights_channels(model_.animations[a], existing, fit.targets.size());
  }

 private:
  // extras.targetNames, the names viewers and Blender show for targets.
  void name_targets(tinygltf::Mesh& mesh, size_t existing, const std::vector<Target>& targets) {
    if (mesh.extras.Type() != tinygltf::NULL_TYPE && !mesh.extras.IsObject())
      return;  // extras of another shape: left as they are
    tinygltf::Value::Object extras;
    if (mesh.extras.IsObject())
      extras = mesh.extras.Get<tinygltf::Value::Object>();
    tinygltf::Value::Array names;
    if (const auto found = extras.find("targetNames");
        found != extras.end() && found->second.IsArray())
      names = found->second.Get<tinygltf::Value::Array>();
    names.resize(existing, tinygltf::Value(std::string("target")));
    for (size_t i = 0; i < existing; ++i)
      if (!names[i].IsString())
        names[i] = tinygltf::Value("target " + std::to_string(i));
    for (const Target& target : targets)
      names.emplace_back(target.name);
    extras["targetNames"] = tinygltf::Value(std::move(names));
    mesh.extras = tinygltf::Value(std::move(extras));
  }

  // The clip's weights channel on the mesh node: the existing one's keys and values for the old
  // targets, extended by ours (sampled per frame), or a new channel.
  void add_weights_channel(const Clip& clip, size_t c, const detail::Fit& fit,
                           const std::vector<double>& old_defaults, double fps, bool step,
                           Report& report) {
    tinygltf::Animation& animation = model_.animations.at(clip.animation);
    const size_t existing = old_defaults.size();
    WeightCurve old;
    old.width = existing;
    int channel_index = -1;
    for (size_t i = 0; i < animation.channels.size(); ++i)
      if (animation.channels[i].target_path == "weights" &&
          animation.channels[i].target_node == scene_.mesh_node)
        channel_index = static_cast<int>(i);
    // Each key time with the frame it stands for (exact for our frames, time * fps for an old
    // key between two frames).
    std::vector<std::pair<float, double>> keys;
    for (int32_t f = 0; f <= clip.last_frame; ++f)
      keys.emplace_back(frame_time(f, fps), double(f));
    if (channel_index >= 0) {
      const tinygltf::AnimationSampler& sampler = animation.samplers.at(
          static_cast<size_t>(animation.channels[static_cast<size_t>(channel_index)].sampler));
      old.times = read_floats(model_, sampler.input, file_);
      old.values = read_floats(model_, sampler.output, file_);
      old.interpolation = sampler.interpolation;
      const size_t per_key = old.interpolation == "CUBICSPLINE" ? 3 : 1;
      if (old.values.size() != old.times.size() * per_key * existing)
        fail(file_, "animation " + std::to_string(clip.animation) +
                        ": its weights channel does not hold one value per target and key");
      if (old.interpolation != (step ? "STEP" : "LINEAR"))
        report.notes.push_back("animation " + std::to_string(clip.animation) + ": the existing " +
                               old.interpolation + " weights of the first " +
                               std::to_string(existing) +
                               " targets are resampled at its keys "
                               "and every frame as " +
                               (step ? "STEP" : "LINEAR"));
      for (const float time : old.times)
        keys.emplace_back(time, double(time) * fps);
      std::stable_sort(keys.begin(), keys.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      keys.erase(std::unique(keys.begin(), keys.end(),
                             [](const auto& a, const auto& b) { return a.first == b.first; }),
                 keys.end());
    }
    std::vector<float> times;
    for (const auto& key : keys)
      times.push_back(key.first);
    const auto& ours = fit.targets;
    std::vector<float> values;
    values.reserve(times.size() * (existing + ours.size()));
    for (const auto& [time, key_frame] : keys) {
      const std::vector<double> old_values = channel_index >= 0 ? old.at(time) : old_defaults;
      for (const double w : old_values)
        values.push_back(static_cast<float>(w));
      // Our curves are sampled at frames; between two (an old key's time) as the sampler will.
      const double frame = std::clamp(key_frame, 0.0, double(clip.last_frame));
      const auto below = static_cast<size_t>(std::floor(frame));
      const size_t above = std::min(below + 1, static_cast<size_t>(clip.last_frame));
      const double s = step ? 0.0 : std::max(0.0, frame - double(below));
      for (const Target& target : ours) {
        const auto& curve = target.weights[c];
        values.push_back(static_cast<float>((1.0 - s) * curve[std::min(below, curve.size() - 1)] +
                                            s * curve[above]));
      }
    }
    tinygltf::AnimationSampler sampler;
    sampler.input = scalar_accessor(chunk_, times, true);
    sampler.output = scalar_accessor(chunk_, values, false);
    sampler.interpolation = step ? "STEP" : "LINEAR";
    if (channel_index >= 0) {
      tinygltf::AnimationChannel& channel = animation.channels[static_cast<size_t>(channel_index)];
      animation.samplers.at(static_cast<size_t>(channel.sampler)) = sampler;
      return;
    }
    animation.samplers.push_back(sampler);
    tinygltf::AnimationChannel channel;
    channel.sampler = static_cast<int>(animation.samplers.size() - 1);
    channel.target_node = scene_.mesh_node;
    channel.target_path = "weights";
    animation.channels.push_back(channel);
  }

  // A clip not exported keeps its weights channel, widened by zeros for our targets (a weights
  // channel must cover every target of its node).
  void pad_weights_channels(tinygltf::Animation& animation, size_t existing, size_t added) {
    for (const tinygltf::AnimationChannel& channel : animation.channels) {
      if (channel.target_path != "weights" || channel.target_node != scene_.mesh_node)
        continue;
      tinygltf::AnimationSampler& sampler =
          animation.samplers.at(static_cast<size_t>(channel.sampler));
      const std::vector<float> old = read_floats(model_, sampler.output, file_);
      const size_t keys = read_floats(model_, sampler.input, file_).size();
      const size_t blocks = keys * (sampler.interpolation == "CUBICSPLINE" ? 3 : 1);
      if (old.size() != blocks * existing)
        fail(file_, "a weights channel does not hold one value per target and key");
      std::vector<float> values;
      for (size_t b = 0; b < blocks; ++b) {
        values.insert(values.end(), old.begin() + static_cast<std::ptrdiff_t>(b * existing),
                      old.begin() + static_cast<std::ptrdiff_t>((b + 1) * existing));
        values.insert(values.end(), added, 0.0f);
      }
      sampler.output = scalar_accessor(chunk_, values, false);
    }
  }

  tinygltf::Model& model_;
  const io::Scene& scene_;
  const std::string& file_;
  BinaryChunk chunk_;
};

std::vector<char> glb_bytes(tinygltf::Model& model) {
  tinygltf::TinyGLTF writer;
  writer.SetImageWriter(keep_image_uri, nullptr);
  std::ostringstream stream;
  if (!writer.WriteGltfSceneToStream(&model, stream, false, true))
    throw std::runtime_error("tinygltf could not serialise the exported model");
  const std::string text = std::move(stream).str();
  return std::vector<char>(text.begin(), text.end());
}

std::vector<Clip> chosen_clips(const io::Scene& scene, const Options& options, double fps) {
  std::vector<Clip> clips;
  if (scene.animations.empty()) {
    if (!options.animations.empty())
      fail(scene.source, "has no animations, so --animation has nothing to choose");
    clips.push_back({0, 0});
    return clips;
  }
  std::vector<uint32_t> chosen = options.animations;
  if (chosen.empty())
    for (uint32_t a = 0; a < scene.animations.size(); ++a)
      chosen.push_back(a);
  std::vector<uint8_t> seen(scene.animations.size(), 0);
  for (const uint32_t a : chosen) {
    if (a >= scene.animations.size())
      throw deformer::LayerError(deformer::LayerError::Kind::invalid_argument,
                                 scene.source + ": animation " + std::to_string(a) +
                                     " is past the scene's " +
                                     std::to_string(scene.animations.size()) + " animations");
    if (seen[a]++)
      continue;  // named twice: exported once
    clips.push_back({a, io::last_frame(scene, a, fps)});
  }
  return clips;
}

// A vertex map fits when it has one entry per scene vertex, each a layer vertex, and gives
// every layer vertex a copy (the layer is evaluated with its copies' skinned positions).
void check_vertex_map(const deformer::Layer& layer, const io::Scene& scene,
                      const std::vector<uint32_t>& layer_vertex_of) {
  const auto refuse = [&](const std::string& why) {
    throw deformer::LayerError(deformer::LayerError::Kind::invalid_argument,
                               scene.source + ": vertex map: " + why);
  };
  if (layer_vertex_of.size() != scene.vertex_count)
    refuse(std::to_string(layer_vertex_of.size()) + " entries, the scene has " +
           std::to_string(scene.vertex_count) + " vertices");
  std::vector<uint8_t> covered(layer.vertex_count(), 0);
  for (size_t v = 0; v < layer_vertex_of.size(); ++v) {
    if (layer_vertex_of[v] >= layer.vertex_count())
      refuse("scene vertex " + std::to_string(v) + " shows layer vertex " +
             std::to_string(layer_vertex_of[v]) + ", past the layer's " +
             std::to_string(layer.vertex_count()));
    covered[layer_vertex_of[v]] = 1;
  }
  const auto missing = std::find(covered.begin(), covered.end(), uint8_t{0});
  if (missing != covered.end())
    refuse("layer vertex " + std::to_string(missing - covered.begin()) +
           " has no vertex in the scene (" +
           std::to_string(std::count(covered.begin(), covered.end(), uint8_t{0})) +
           " layer vertices have none)");
}

}  // namespace

Result export_gltf(const deformer::Layer& layer, const std::filesystem::path& scene_path,
                   const Options& options) {
  const std::string file = scene_path.string();
  std::string extension = scene_path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension != ".gltf" && extension != ".glb")
    fail(file, "export needs a glTF scene (.gltf or .glb)");
  if (!(std::isfinite(options.fps) && options.fps > 0.0))
    throw io::InputError("--fps: must be a positive number");
  if (options.tolerance && !(std::isfinite(*options.tolerance) && *options.tolerance > 0.0))
    throw io::InputError("--tolerance: must be a positive finite number");
  const io::Scene scene = io::load_scene(scene_path);
  if (scene.is_static())
    fail(file, "the mesh has no skin: export writes morph targets for a skinned mesh");
  if (!options.layer_vertex_of.empty())
    check_vertex_map(layer, scene, options.layer_vertex_of);
  else if (layer.vertex_count() != scene.vertex_count ||
           layer.fingerprint() !=
               mesh::topology_fingerprint(mesh::make_topology(
                   scene.vertex_count, scene.polygon_sizes, scene.polygon_indices)))
    throw deformer::LayerError(deformer::LayerError::Kind::topology_mismatch,
                               file + ": the stack belongs to another mesh (" +
                                   std::to_string(layer.vertex_count()) +
                                   " vertices, the scene has " +
                                   std::to_string(scene.vertex_count) + " or another topology)");
  if (!layer.is_bound())
    throw deformer::LayerError(deformer::LayerError::Kind::not_bound,
                               "export: the layer must be bound to the scene's rest positions");
  const std::vector<Clip> clips = chosen_clips(scene, options, options.fps);
  detail::Fit fit = detail::fit_morph_targets(layer, scene, clips, options.fps, options.tolerance,
                                              options.layer_vertex_of);
  Result result;
  result.report = std::move(fit.report);
  // The document again, images kept encoded so that the file can embed them.
  tinygltf::Model model = io::load_gltf_model(scene_path, io::GltfImages::keep_encoded).model;
  GlbWriter(model, scene, file).write(fit, clips, options.fps, result.report);
  result.glb = glb_bytes(model);
  result.report.file_bytes = result.glb.size();
  return result;
}

}  // namespace pa::exporter
