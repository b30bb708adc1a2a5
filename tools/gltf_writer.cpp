#include "gltf_writer.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace pa::tools {
namespace {

// glTF componentType constants.
constexpr int gl_unsigned_short = 5123;
constexpr int gl_unsigned_int = 5125;
constexpr int gl_float = 5126;

const char* accessor_type(int components) {
  switch (components) {
    case 1:
      return "SCALAR";
    case 3:
      return "VEC3";
    case 4:
      return "VEC4";
    case 16:
      return "MAT4";
  }
  throw std::logic_error("gltf_writer: no accessor type has " + std::to_string(components) +
                         " components");
}

template <class Index>
SkinnedMeshAccessors add_mesh(BufferBuilder& buffer, std::span<const float> positions,
                              std::span<const uint16_t> joints, std::span<const float> weights,
                              std::span<const Index> triangle_indices) {
  SkinnedMeshAccessors mesh;
  mesh.positions = buffer.add_floats(positions, 3, gl_array_buffer, true);
  mesh.joints = buffer.add_uint16s(joints, 4, gl_array_buffer);
  mesh.weights = buffer.add_floats(weights, 4, gl_array_buffer);
  if constexpr (sizeof(Index) == 2)
    mesh.indices = buffer.add_uint16s(triangle_indices, 1, gl_element_array_buffer);
  else
    mesh.indices = buffer.add_uint32s(triangle_indices, 1, gl_element_array_buffer);
  return mesh;
}

}  // namespace

int BufferBuilder::add_floats(std::span<const float> values, int components,
                              std::optional<int> target, bool with_bounds) {
  return add(values.data(), values.size_bytes(), gl_float, values.size(), components, target,
             with_bounds ? values : std::span<const float>());
}

int BufferBuilder::add_uint16s(std::span<const uint16_t> values, int components,
                               std::optional<int> target) {
  return add(values.data(), values.size_bytes(), gl_unsigned_short, values.size(), components,
             target, {});
}

int BufferBuilder::add_uint32s(std::span<const uint32_t> values, int components,
                               std::optional<int> target) {
  return add(values.data(), values.size_bytes(), gl_unsigned_int, values.size(), components, target,
             {});
}

void BufferBuilder::pad_to_four_bytes() {
  while (buffer_.size() % 4 != 0)
    buffer_.push_back(0);
}

int BufferBuilder::add(const void* data, size_t bytes, int component_type, size_t value_count,
                       int components, std::optional<int> target,
                       std::span<const float> values_for_bounds) {
  const auto width = static_cast<size_t>(components);
  if (value_count % width != 0)
    throw std::logic_error("gltf_writer: " + std::to_string(value_count) +
                           " values do not make whole elements of " + std::to_string(width));
  pad_to_four_bytes();
  ordered_json view = {{"buffer", 0}, {"byteOffset", buffer_.size()}, {"byteLength", bytes}};
  if (target)
    view["target"] = *target;
  const auto* begin = static_cast<const uint8_t*>(data);
  buffer_.insert(buffer_.end(), begin, begin + bytes);
  views_.push_back(view);

  ordered_json accessor = {{"bufferView", views_.size() - 1},
                           {"componentType", component_type},
                           {"count", value_count / width},
                           {"type", accessor_type(components)}};
  if (!values_for_bounds.empty()) {
    std::vector<float> low(width, std::numeric_limits<float>::infinity());
    std::vector<float> high(width, -std::numeric_limits<float>::infinity());
    for (size_t i = 0; i < values_for_bounds.size(); ++i) {
      low[i % width] = std::min(low[i % width], values_for_bounds[i]);
      high[i % width] = std::max(high[i % width], values_for_bounds[i]);
    }
    accessor["min"] = low;
    accessor["max"] = high;
  }
  accessors_.push_back(accessor);
  return static_cast<int>(accessors_.size() - 1);
}

SkinnedMeshAccessors add_skinned_mesh(BufferBuilder& buffer, std::span<const float> positions,
                                      std::span<const uint16_t> joints,
                                      std::span<const float> weights,
                                      std::span<const uint16_t> triangle_indices) {
  return add_mesh(buffer, positions, joints, weights, triangle_indices);
}

SkinnedMeshAccessors add_skinned_mesh(BufferBuilder& buffer, std::span<const float> positions,
                                      std::span<const uint16_t> joints,
                                      std::span<const float> weights,
                                      std::span<const uint32_t> triangle_indices) {
  return add_mesh(buffer, positions, joints, weights, triangle_indices);
}

void RotationAnimation::add_track(size_t node, std::span<const float> quaternions) {
  const int output = buffer_.add_floats(quaternions, 4);
  channels_.push_back(
      {{"sampler", samplers_.size()}, {"target", {{"node", node}, {"path", "rotation"}}}});
  samplers_.push_back({{"input", time_accessor_}, {"output", output}, {"interpolation", "LINEAR"}});
}

ordered_json RotationAnimation::to_json(const std::string& name) const {
  return {{"name", name}, {"channels", channels_}, {"samplers", samplers_}};
}

ordered_json skinned_scene_document(const std::string& generator, const std::string& name,
                                    const ordered_json& joint_nodes,
                                    const SkinnedMeshAccessors& mesh, int inverse_bind_accessor) {
  ordered_json nodes = ordered_json::array();
  nodes.push_back({{"name", name}, {"mesh", 0}, {"skin", 0}});
  std::vector<size_t> joints;
  for (const ordered_json& joint : joint_nodes) {
    joints.push_back(nodes.size());
    nodes.push_back(joint);
  }
  ordered_json doc;
  doc["asset"] = {{"version", "2.0"}, {"generator", generator}};
  doc["scene"] = 0;
  doc["scenes"] = {{{"name", name}, {"nodes", {0, 1}}}};
  doc["nodes"] = nodes;
  doc["meshes"] = {
      {{"name", name},
       {"primitives",
        {{{"attributes",
           {{"POSITION", mesh.positions}, {"JOINTS_0", mesh.joints}, {"WEIGHTS_0", mesh.weights}}},
          {"indices", mesh.indices},
          {"mode", 4}}}}}};
  doc["skins"] = {{{"name", name},
                   {"joints", joints},
                   {"inverseBindMatrices", inverse_bind_accessor},
                   {"skeleton", 1}}};
  return doc;
}

void add_buffer_tables(ordered_json& document, const BufferBuilder& buffer) {
  document["accessors"] = buffer.accessors();
  document["bufferViews"] = buffer.views();
}

}  // namespace pa::tools
