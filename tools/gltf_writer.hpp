// Writing skinned glTF 2.0 scenes for the generators in tools/ (pa_make_arm_scene,
// pa_make_bench_scene): one packed buffer with a bufferView and an accessor per array, the
// skinned mesh with its skin, and rotation animations. Both generators promise the same bytes
// for the same arguments, so everything here is deterministic and keeps JSON members in
// insertion order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace pa::tools {

using nlohmann::ordered_json;

// glTF bufferView targets.
inline constexpr int gl_array_buffer = 34962;
inline constexpr int gl_element_array_buffer = 34963;

// The packed buffer and its "bufferViews" and "accessors" tables. Every add_* call appends one
// view (aligned to 4 bytes) and one accessor of `values.size() / components` elements (1 SCALAR,
// 3 VEC3, 4 VEC4, 16 MAT4) and returns the accessor's index.
class BufferBuilder {
 public:
  // with_bounds adds the accessor's per-component "min" and "max" (glTF requires them on
  // POSITION and on animation inputs).
  int add_floats(std::span<const float> values, int components,
                 std::optional<int> target = std::nullopt, bool with_bounds = false);
  int add_uint16s(std::span<const uint16_t> values, int components, std::optional<int> target);
  int add_uint32s(std::span<const uint32_t> values, int components, std::optional<int> target);

  // Zero bytes up to the next multiple of 4 (a .glb's BIN chunk must end aligned).
  void pad_to_four_bytes();

  const std::vector<uint8_t>& bytes() const { return buffer_; }
  const ordered_json& views() const { return views_; }
  const ordered_json& accessors() const { return accessors_; }

 private:
  int add(const void* data, size_t bytes, int component_type, size_t value_count, int components,
          std::optional<int> target, std::span<const float> values_for_bounds);

  std::vector<uint8_t> buffer_;
  ordered_json views_ = ordered_json::array();
  ordered_json accessors_ = ordered_json::array();
};

// The accessors of a skinned triangle mesh's one primitive.
struct SkinnedMeshAccessors {
  int positions = 0;
  int joints = 0;
  int weights = 0;
  int indices = 0;
};

// Adds xyz positions (with bounds), four joints and four weights per vertex and the triangle
// indices, in that order.
SkinnedMeshAccessors add_skinned_mesh(BufferBuilder& buffer, std::span<const float> positions,
                                      std::span<const uint16_t> joints,
                                      std::span<const float> weights,
                                      std::span<const uint16_t> triangle_indices);
SkinnedMeshAccessors add_skinned_mesh(BufferBuilder& buffer, std::span<const float> positions,
                                      std::span<const uint16_t> joints,
                                      std::span<const float> weights,
                                      std::span<const uint32_t> triangle_indices);

// One glTF animation whose channels all rotate nodes, sampled LINEAR at shared key times.
class RotationAnimation {
 public:
  RotationAnimation(BufferBuilder& buffer, int time_accessor)
      : buffer_(buffer), time_accessor_(time_accessor) {}

  // The node's xyzw quaternions, one per key time.
  void add_track(size_t node, std::span<const float> quaternions);
  bool empty() const { return channels_.empty(); }
  // The animation's entry of the document's "animations".
  ordered_json to_json(const std::string& name) const;

 private:
  BufferBuilder& buffer_;
  int time_accessor_;
  ordered_json channels_ = ordered_json::array();
  ordered_json samplers_ = ordered_json::array();
};

// The document's head for one skinned mesh: asset, the scene, the nodes (node 0 the mesh, then
// `joint_nodes`, whose first is the skeleton's root and which are the skin's joints in order),
// the mesh and its skin. The caller adds "animations" (if any), then the buffer's tables.
ordered_json skinned_scene_document(const std::string& generator, const std::string& name,
                                    const ordered_json& joint_nodes,
                                    const SkinnedMeshAccessors& mesh, int inverse_bind_accessor);

// Appends the buffer's "accessors" and "bufferViews" (the caller writes "buffers", which differ
// between a .gltf's data URI and a .glb's BIN chunk).
void add_buffer_tables(ordered_json& document, const BufferBuilder& buffer);

}  // namespace pa::tools
