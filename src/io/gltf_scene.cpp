// glTF 2.0 (.gltf / .glb) to a Scene: one skinned (or static) mesh with merged primitives, the
// node hierarchy, the skin and the node animations. tinygltf parses; everything read from
// buffers goes through the checked accessor reader.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <tuple>

#include <tiny_gltf.h>

#include <pointanim/gltf_model.hpp>

#include "gltf_accessor.hpp"
#include "json_depth.hpp"
#include "scene_loaders.hpp"

namespace pa::io::detail {
namespace {

// Real glTF documents nest a handful of levels (plus extras); anything deeper is refused before
// tinygltf converts extras recursively.
constexpr size_t max_json_depth = 200;
constexpr uint32_t max_vertices = uint32_t{1} << 31;
constexpr uint32_t glb_json_chunk = 0x4E4F534Au;
constexpr uint32_t glb_bin_chunk = 0x004E4942u;

std::string trimmed(std::string text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back())))
    text.pop_back();
  size_t start = 0;
  while (start < text.size() && std::isspace(static_cast<unsigned char>(text[start])))
    ++start;
  std::replace(text.begin(), text.end(), '\n', ';');
  return text.substr(start);
}

uint32_t load_u32_le(std::string_view bytes, size_t offset) {
  uint32_t value = 0;
  for (size_t i = 0; i < 4; ++i)
    value |= static_cast<uint32_t>(static_cast<unsigned char>(bytes[offset + i])) << (8 * i);
  return value;
}

// Checks the GLB container (header, JSON chunk, optional BIN chunk) with byte offsets in the
// messages, and returns the JSON chunk.
std::string_view glb_json(const std::string& file, std::string_view bytes) {
  const size_t size = bytes.size();
  auto fail = [&](const std::string& what) { throw InputError(file + ": " + what); };
  if (size < 12)
    fail("truncated .glb: " + std::to_string(size) + " bytes, the header needs 12");
  if (const uint32_t version = load_u32_le(bytes, 4); version != 2)
    fail("glTF binary container version " + std::to_string(version) + " (only 2 is supported)");
  const uint64_t length = load_u32_le(bytes, 8);
  if (length > size)
    fail("truncated .glb: the header at byte offset 8 says " + std::to_string(length) +
         " bytes but the file has " + std::to_string(size));
  if (length < 20)
    fail("the .glb length " + std::to_string(length) + " leaves no room for the JSON chunk header");
  const uint64_t json_length = load_u32_le(bytes, 12);
  if (load_u32_le(bytes, 16) != glb_json_chunk)
    fail("the first chunk (byte offset 12) of the .glb is not JSON");
  if (20 + json_length > length)
    fail("the JSON chunk at byte offset 20 has " + std::to_string(json_length) +
         " bytes, past the end of the " + std::to_string(length) + "-byte file (truncated?)");
  const uint64_t bin_header = 20 + json_length;
  if (bin_header < length) {
    if (bin_header + 8 > length)
      fail("truncated .glb: the chunk header at byte offset " + std::to_string(bin_header) +
           " is incomplete");
    const uint64_t bin_length = load_u32_le(bytes, bin_header);
    if (load_u32_le(bytes, bin_header + 4) == glb_bin_chunk && bin_header + 8 + bin_length > length)
      fail("the BIN chunk at byte offset " + std::to_string(bin_header) + " has " +
           std::to_string(bin_length) + " bytes, past the end of the " + std::to_string(length) +
           "-byte file (truncated?)");
  }
  return bytes.substr(20, json_length);
}

// Images are never decoded: only geometry and animation matter to a scene.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
  return true;
}

// Images are not decoded either: an image given by a URI (data or file) keeps its encoded bytes,
// so that a writer can move them into a binary chunk; images in buffer views stay there.
bool keep_encoded_image(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                        const unsigned char* bytes, int size, void*) {
  if (image->bufferView < 0 && bytes != nullptr && size > 0) {
    image->image.assign(bytes, bytes + size);
    image->as_is = true;
  }
  return true;
}

Interpolation parse_interpolation(const std::string& name, bool& known) {
  known = true;
  if (name == "LINEAR")
    return Interpolation::linear;
  if (name == "STEP")
    return Interpolation::step;
  if (name == "CUBICSPLINE")
    return Interpolation::cubic_spline;
  known = false;
  return Interpolation::linear;
}

const std::vector<Encoding> float_only{{TINYGLTF_COMPONENT_TYPE_FLOAT, false}};

class GltfSceneBuilder {
 public:
  GltfSceneBuilder(const tinygltf::Model& model, std::string file)
      : model_(model), file_(std::move(file)) {
    scene_.source = file_;
  }

  Scene build() {
    check_extensions();
    build_nodes();
    const int node_index = pick_mesh_node();
    const tinygltf::Node& node = model_.nodes[static_cast<size_t>(node_index)];
    scene_.mesh_node = node_index;
    if (node.skin >= 0)
      build_skin(node.skin);
    build_mesh(node.mesh, node_index);
    build_animations();
    return std::move(scene_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw InputError(file_ + ": " + what); }

  AccessorData read(int accessor, AccessorRequest request) const {
    return read_accessor(model_, file_, accessor, request);
  }

  void check_extensions() {
    // These replace the accessors' data by compressed streams: reading the accessors would
    // silently give zeros.
    static const std::array<std::string_view, 2> unsupported{"KHR_draco_mesh_compression",
                                                             "EXT_meshopt_compression"};
    for (const auto* list : {&model_.extensionsRequired, &model_.extensionsUsed})
      for (const std::string& name : *list)
        if (std::find(unsupported.begin(), unsupported.end(), name) != unsupported.end())
          fail("uses the extension " + name +
               ", which is not supported (re-export without compression)");
    for (const std::string& name : model_.extensionsRequired)
      scene_.notes.push_back("required extension " + name +
                             " is ignored (geometry is read as plain glTF)");
  }

  template <size_t N>
  std::array<double, N> checked_numbers(const std::vector<double>& values, size_t node,
                                        const char* property) const {
    if (values.size() != N)
      fail("node " + std::to_string(node) + ": " + property + " has " +
           std::to_string(values.size()) + " numbers (expected " + std::to_string(N) + ")");
    std::array<double, N> out{};
    for (size_t i = 0; i < N; ++i) {
      if (!std::isfinite(values[i]))
        fail("node " + std::to_string(node) + ": " + property + " component " + std::to_string(i) +
             " is not finite");
      out[i] = values[i];
    }
    return out;
  }

  void build_nodes() {
    const size_t n = model_.nodes.size();
    if (n == 0)
      fail("has no nodes (no mesh to load)");
    scene_.nodes.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const tinygltf::Node& source = model_.nodes[i];
      Node& node = scene_.nodes[i];
      node.name = source.name;
      if (!source.translation.empty()) {
        const auto t = checked_numbers<3>(source.translation, i, "translation");
        node.translation =
            Vec3(static_cast<float>(t[0]), static_cast<float>(t[1]), static_cast<float>(t[2]));
      }
      if (!source.rotation.empty()) {
        const auto r = checked_numbers<4>(source.rotation, i, "rotation");
        const double length = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]);
        if (!(length > 1e-12))
          fail("node " + std::to_string(i) + ": rotation is a zero quaternion");
        node.rotation =
            glm::quat(static_cast<float>(r[3] / length), static_cast<float>(r[0] / length),
                      static_cast<float>(r[1] / length), static_cast<float>(r[2] / length));
      }
      if (!source.scale.empty()) {
        const auto s = checked_numbers<3>(source.scale, i, "scale");
        node.scale =
            Vec3(static_cast<float>(s[0]), static_cast<float>(s[1]), static_cast<float>(s[2]));
      }
      if (!source.matrix.empty()) {
        const auto m = checked_numbers<16>(source.matrix, i, "matrix");
        glm::mat4 matrix(1.0f);
        for (int column = 0; column < 4; ++column)
          for (int row = 0; row < 4; ++row)
            matrix[column][row] = static_cast<float>(m[static_cast<size_t>(column * 4 + row)]);
        node.matrix = matrix;
      }
      for (const int child : source.children) {
        if (child < 0 || static_cast<size_t>(child) >= n)
          fail("node " + std::to_string(i) + " has child " + std::to_string(child) +
               " but the file has " + std::to_string(n) + " nodes");
        Node& child_node = scene_.nodes[static_cast<size_t>(child)];
        if (child_node.parent >= 0)
          fail("node " + std::to_string(child) + " is a child of both node " +
               std::to_string(child_node.parent) + " and node " + std::to_string(i) +
               " (glTF nodes form a forest)");
        child_node.parent = static_cast<int32_t>(i);
        node.children.push_back(static_cast<uint32_t>(child));
      }
    }
    // A cycle leaves its nodes unreachable from the roots.
    std::vector<uint8_t> reached(n, 0);
    std::vector<uint32_t> queue;
    for (uint32_t i = 0; i < n; ++i)
      if (scene_.nodes[i].parent < 0)
        queue.push_back(i);
    for (size_t head = 0; head < queue.size(); ++head) {
      reached[queue[head]] = 1;
      for (const uint32_t child : scene_.nodes[queue[head]].children)
        queue.push_back(child);
    }
    for (size_t i = 0; i < n; ++i)
      if (!reached[i])
        fail("node " + std::to_string(i) + " is part of a cycle in the node hierarchy");
  }

  int pick_mesh_node() {
    int chosen = -1;
    size_t skinned = 0;
    for (size_t i = 0; i < model_.nodes.size(); ++i) {
      const tinygltf::Node& node = model_.nodes[i];
      if (node.mesh >= 0 && node.skin >= 0 && skinned++ == 0)
        chosen = static_cast<int>(i);
    }
    if (chosen < 0)
      for (size_t i = 0; i < model_.nodes.size() && chosen < 0; ++i)
        if (model_.nodes[i].mesh >= 0)
          chosen = static_cast<int>(i);
    if (chosen < 0)
      fail(model_.meshes.empty() ? "has no mesh" : "no node instantiates a mesh");
    const tinygltf::Node& node = model_.nodes[static_cast<size_t>(chosen)];
    if (static_cast<size_t>(node.mesh) >= model_.meshes.size())
      fail("node " + std::to_string(chosen) + " refers to mesh " + std::to_string(node.mesh) +
           " but the file has " + std::to_string(model_.meshes.size()));
    if (node.skin >= 0 && static_cast<size_t>(node.skin) >= model_.skins.size())
      fail("node " + std::to_string(chosen) + " refers to skin " + std::to_string(node.skin) +
           " but the file has " + std::to_string(model_.skins.size()));
    if (skinned > 1)
      scene_.notes.push_back(std::to_string(skinned) +
                             " nodes have a skinned mesh; using the first, node " +
                             std::to_string(chosen) + " \"" + node.name + "\"");
    return chosen;
  }

  void build_skin(int skin_index) {
    const tinygltf::Skin& source = model_.skins[static_cast<size_t>(skin_index)];
    const std::string where = "skin " + std::to_string(skin_index);
    if (source.joints.empty())
      fail(where + " has no joints");
    if (source.joints.size() > 65536)
      fail(where + " has " + std::to_string(source.joints.size()) + " joints (at most 65536)");
    Skin rig;
    for (const int joint : source.joints) {
      if (joint < 0 || static_cast<size_t>(joint) >= model_.nodes.size())
        fail(where + " has joint node " + std::to_string(joint) + " but the file has " +
             std::to_string(model_.nodes.size()) + " nodes");
      rig.joints.push_back(static_cast<uint32_t>(joint));
    }
    if (source.inverseBindMatrices >= 0) {
      const AccessorData data =
          read(source.inverseBindMatrices,
               {"inverseBindMatrices of " + where, {TINYGLTF_TYPE_MAT4}, float_only});
      if (data.count < rig.joints.size())
        fail("accessor " + std::to_string(source.inverseBindMatrices) +
             " (inverseBindMatrices of " + where + ") has " + std::to_string(data.count) +
             " matrices for " + std::to_string(rig.joints.size()) + " joints");
      for (size_t j = 0; j < rig.joints.size(); ++j) {
        glm::mat4 m(1.0f);
        for (int column = 0; column < 4; ++column)
          for (int row = 0; row < 4; ++row)
            m[column][row] =
                static_cast<float>(data.values[j * 16 + static_cast<size_t>(column * 4 + row)]);
        rig.inverse_bind.push_back(m);
      }
    } else {
      rig.inverse_bind.assign(rig.joints.size(), glm::mat4(1.0f));
      scene_.notes.push_back(where +
                             " has no inverseBindMatrices: identity matrices (the glTF default)");
    }
    scene_.skin = std::move(rig);
  }

  struct VertexSource {
    std::array<int, 5> accessors;  // POSITION, JOINTS_0, WEIGHTS_0, JOINTS_1, WEIGHTS_1
    uint32_t base;
    uint32_t count;
  };

  static int attribute(const tinygltf::Primitive& primitive, const char* name) {
    const auto found = primitive.attributes.find(name);
    return found == primitive.attributes.end() ? -1 : found->second;
  }

  void build_mesh(int mesh_index, int node_index) {
    const tinygltf::Mesh& mesh = model_.meshes[static_cast<size_t>(mesh_index)];
    const std::string mesh_name = "mesh " + std::to_string(mesh_index);
    if (mesh.primitives.empty())
      fail(mesh_name + " has no primitives");
    const bool skinned = scene_.skin.has_value();

    // Influences per vertex: 4, or 8 when any primitive has a second set.
    bool second_set = false;
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      const tinygltf::Primitive& primitive = mesh.primitives[p];
      const std::string where = mesh_name + " primitive " + std::to_string(p);
      const bool joints0 = attribute(primitive, "JOINTS_0") >= 0,
                 weights0 = attribute(primitive, "WEIGHTS_0") >= 0;
      const bool joints1 = attribute(primitive, "JOINTS_1") >= 0,
                 weights1 = attribute(primitive, "WEIGHTS_1") >= 0;
      if (skinned && !(joints0 && weights0))
        fail(where + " has no JOINTS_0/WEIGHTS_0 but node " + std::to_string(node_index) +
             " skins it");
      if (joints0 != weights0 || joints1 != weights1)
        fail(where + " has JOINTS_n without WEIGHTS_n or the reverse");
      if (joints1 && !joints0)
        fail(where + " has JOINTS_1/WEIGHTS_1 without JOINTS_0/WEIGHTS_0");
      second_set = second_set || (skinned && joints1);
      if (!primitive.targets.empty())
        scene_.notes.push_back(where + " has morph targets: ignored (the rest shape is used)");
    }
    scene_.influences = skinned ? (second_set ? 8u : 4u) : 0u;
    if (!skinned && std::any_of(mesh.primitives.begin(), mesh.primitives.end(),
                                [](const auto& p) { return attribute(p, "JOINTS_0") >= 0; }))
      scene_.notes.push_back("node " + std::to_string(node_index) +
                             " has no skin: JOINTS/WEIGHTS ignored, the mesh is static");

    std::vector<VertexSource> sources;
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      const tinygltf::Primitive& primitive = mesh.primitives[p];
      const std::string where = mesh_name + " primitive " + std::to_string(p);
      const std::array<int, 5> accessors{attribute(primitive, "POSITION"),
                                         skinned ? attribute(primitive, "JOINTS_0") : -1,
                                         skinned ? attribute(primitive, "WEIGHTS_0") : -1,
                                         skinned ? attribute(primitive, "JOINTS_1") : -1,
                                         skinned ? attribute(primitive, "WEIGHTS_1") : -1};
      if (accessors[0] < 0)
        fail(where + " has no POSITION attribute");

      // Primitives sharing their vertex accessors share their vertices (first use decides the
      // order); otherwise each primitive appends its own.
      const auto shared = std::find_if(sources.begin(), sources.end(), [&](const VertexSource& s) {
        return s.accessors == accessors;
      });
      VertexSource source = shared != sources.end() ? *shared : append_vertices(accessors, where);
      if (shared == sources.end())
        sources.push_back(source);
      append_polygons(primitive, where, source);
    }
    scene_.triangle_count = static_cast<uint32_t>(scene_.polygon_sizes.size());
    if (scene_.triangle_count == 0)
      fail(mesh_name + " has no triangles");
  }

  VertexSource append_vertices(const std::array<int, 5>& accessors, const std::string& where) {
    const AccessorData positions =
        read(accessors[0], {"POSITION of " + where, {TINYGLTF_TYPE_VEC3}, float_only});
    const uint32_t base = scene_.vertex_count;
    if (positions.count > max_vertices - base)
      fail(where + ": too many vertices");
    for (uint32_t v = 0; v < positions.count; ++v)
      scene_.rest_positions.emplace_back(static_cast<float>(positions.values[v * 3]),
                                         static_cast<float>(positions.values[v * 3 + 1]),
                                         static_cast<float>(positions.values[v * 3 + 2]));
    scene_.vertex_count += positions.count;
    if (scene_.skin)
      append_influences(accessors, where, positions.count);
    return {accessors, base, positions.count};
  }

  void append_influences(const std::array<int, 5>& accessors, const std::string& where,
                         uint32_t count) {
    const uint32_t influences = scene_.influences;
    const size_t joint_count = scene_.skin->joints.size();
    std::vector<double> joints(static_cast<size_t>(count) * influences, 0.0);
    std::vector<double> weights(static_cast<size_t>(count) * influences, 0.0);
    const std::vector<Encoding> joint_encodings{{TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, false},
                                                {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, false}};
    const std::vector<Encoding> weight_encodings{{TINYGLTF_COMPONENT_TYPE_FLOAT, false},
                                                 {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, true},
                                                 {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true}};
    for (uint32_t set = 0; set < 2; ++set) {
      const int joint_accessor = accessors[1 + 2 * set];
      const int weight_accessor = accessors[2 + 2 * set];
      if (joint_accessor < 0)
        continue;
      const std::string suffix = std::to_string(set) + " of " + where;
      const AccessorData j =
          read(joint_accessor, {"JOINTS_" + suffix, {TINYGLTF_TYPE_VEC4}, joint_encodings});
      const AccessorData w =
          read(weight_accessor, {"WEIGHTS_" + suffix, {TINYGLTF_TYPE_VEC4}, weight_encodings});
      for (const auto& [data, accessor, name] :
           {std::tuple{&j, joint_accessor, "JOINTS_"}, std::tuple{&w, weight_accessor, "WEIGHTS_"}})
        if (data->count != count)
          fail("accessor " + std::to_string(accessor) + " (" + name + suffix + ") has " +
               std::to_string(data->count) + " elements but POSITION has " + std::to_string(count));
      for (uint32_t v = 0; v < count; ++v)
        for (uint32_t c = 0; c < 4; ++c) {
          const size_t slot = static_cast<size_t>(v) * influences + set * 4 + c;
          double weight = w.values[v * 4 + c];
          const double joint = j.values[v * 4 + c];
          if (weight < 0.0) {
            if (weight < -1e-6)
              fail("accessor " + std::to_string(weight_accessor) + " (WEIGHTS_" + suffix +
                   "): element " + std::to_string(v) + " has the negative weight " +
                   std::to_string(weight));
            weight = 0.0;  // rounding noise of an exporter
          }
          if (joint >= static_cast<double>(joint_count)) {
            if (weight > 0.0)
              fail("accessor " + std::to_string(joint_accessor) + " (JOINTS_" + suffix +
                   "): element " + std::to_string(v) + " uses joint " +
                   std::to_string(static_cast<uint64_t>(joint)) + " but the skin has " +
                   std::to_string(joint_count) + " joints");
            weights[slot] = 0.0;
            joints[slot] = 0.0;  // an unused slot may hold anything; keep it in range
            continue;
          }
          joints[slot] = joint;
          weights[slot] = weight;
        }
    }

    uint32_t renormalised = 0;
    for (uint32_t v = 0; v < count; ++v) {
      const size_t first = static_cast<size_t>(v) * influences;
      double sum = 0.0;
      for (uint32_t i = 0; i < influences; ++i)
        sum += weights[first + i];
      if (!(sum > 0.0)) {
        // No influence at all: follow the skin's first joint rigidly (see docs/scenes.md).
        ++scene_.unweighted_vertices;
        joints[first] = 0.0;
        weights[first] = 1.0;
        sum = 1.0;
      } else if (std::abs(sum - 1.0) > 1e-3) {
        ++renormalised;
      }
      for (uint32_t i = 0; i < influences; ++i) {
        scene_.joint_indices.push_back(static_cast<uint16_t>(joints[first + i]));
        scene_.joint_weights.push_back(static_cast<float>(weights[first + i] / sum));
      }
    }
    if (renormalised > 0)
      scene_.notes.push_back(where + ": " + std::to_string(renormalised) +
                             " vertices had weights not summing to 1 (renormalised)");
  }

  void append_polygons(const tinygltf::Primitive& primitive, const std::string& where,
                       const VertexSource& source) {
    std::vector<uint32_t> indices;
    if (primitive.indices >= 0) {
      const AccessorData data =
          read(primitive.indices, {"indices of " + where,
                                   {TINYGLTF_TYPE_SCALAR},
                                   {{TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, false},
                                    {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, false},
                                    {TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, false}}});
      indices.reserve(data.count);
      for (uint32_t i = 0; i < data.count; ++i) {
        const double index = data.values[i];
        if (index >= source.count)
          fail("accessor " + std::to_string(primitive.indices) + " (indices of " + where +
               "): element " + std::to_string(i) + " is " +
               std::to_string(static_cast<uint64_t>(index)) + ", past the primitive's " +
               std::to_string(source.count) + " vertices");
        indices.push_back(static_cast<uint32_t>(index));
      }
    } else {
      indices.resize(source.count);
      for (uint32_t i = 0; i < source.count; ++i)
        indices[i] = i;
    }

    auto triangle = [&](uint32_t a, uint32_t b, uint32_t c) {
      scene_.polygon_sizes.push_back(3);
      scene_.polygon_indices.insert(scene_.polygon_indices.end(),
                                    {source.base + a, source.base + b, source.base + c});
    };
    const size_t n = indices.size();
    switch (primitive.mode) {
      case TINYGLTF_MODE_TRIANGLES:
        if (n % 3 != 0)
          fail(where + ": " + std::to_string(n) +
               " indices is not a multiple of 3 (mode TRIANGLES)");
        for (size_t i = 0; i < n; i += 3)
          triangle(indices[i], indices[i + 1], indices[i + 2]);
        break;
      case TINYGLTF_MODE_TRIANGLE_STRIP:
      case TINYGLTF_MODE_TRIANGLE_FAN:
        if (n < 3)
          fail(where + ": a triangle strip or fan needs at least 3 vertices");
        for (size_t i = 0; i + 2 < n; ++i) {
          const bool strip = primitive.mode == TINYGLTF_MODE_TRIANGLE_STRIP;
          // Strips alternate winding; degenerate triangles (strip joins) are dropped.
          const uint32_t a = strip ? indices[i + (i % 2)] : indices[0];
          const uint32_t b = strip ? indices[i + 1 - (i % 2)] : indices[i + 1];
          const uint32_t c = indices[i + 2];
          if (a != b && b != c && a != c)
            triangle(a, b, c);
        }
        break;
      default:
        fail(where + " has mode " + std::to_string(primitive.mode) +
             " (points or lines): only TRIANGLES (4), TRIANGLE_STRIP (5) and TRIANGLE_FAN (6) are "
             "supported");
    }
  }

  void build_animations() {
    for (size_t a = 0; a < model_.animations.size(); ++a) {
      const tinygltf::Animation& source = model_.animations[a];
      Animation animation;
      animation.name = source.name;
      size_t weights_channels = 0;
      for (size_t c = 0; c < source.channels.size(); ++c) {
        const tinygltf::AnimationChannel& channel = source.channels[c];
        const std::string where =
            "animation " + std::to_string(a) + " channel " + std::to_string(c);
        Channel out;
        if (channel.target_path == "weights") {
          ++weights_channels;
          continue;
        }
        if (channel.target_path == "translation")
          out.path = Path::translation;
        else if (channel.target_path == "rotation")
          out.path = Path::rotation;
        else if (channel.target_path == "scale")
          out.path = Path::scale;
        else {
          scene_.notes.push_back(where + " targets \"" + channel.target_path + "\": ignored");
          continue;
        }
        if (channel.target_node < 0) {
          scene_.notes.push_back(where + " has no target node: ignored");
          continue;
        }
        if (static_cast<size_t>(channel.target_node) >= model_.nodes.size())
          fail(where + " targets node " + std::to_string(channel.target_node) +
               " but the file has " + std::to_string(model_.nodes.size()) + " nodes");
        if (scene_.nodes[static_cast<size_t>(channel.target_node)].matrix)
          fail(where + " animates node " + std::to_string(channel.target_node) +
               ", which is given by a matrix (glTF allows animating TRS nodes only)");
        out.node = static_cast<uint32_t>(channel.target_node);
        if (channel.sampler < 0 || static_cast<size_t>(channel.sampler) >= source.samplers.size())
          fail(where + " uses sampler " + std::to_string(channel.sampler) +
               " but the animation has " + std::to_string(source.samplers.size()));
        const tinygltf::AnimationSampler& sampler =
            source.samplers[static_cast<size_t>(channel.sampler)];
        const std::string sampler_name =
            "animation " + std::to_string(a) + " sampler " + std::to_string(channel.sampler);
        bool known = false;
        out.interpolation = parse_interpolation(sampler.interpolation, known);
        if (!known)
          fail(sampler_name + " has the unknown interpolation \"" + sampler.interpolation + "\"");

        const AccessorData input =
            read(sampler.input, {"input of " + sampler_name, {TINYGLTF_TYPE_SCALAR}, float_only});
        for (uint32_t k = 0; k < input.count; ++k) {
          if (k > 0 && input.values[k] < input.values[k - 1])
            fail("accessor " + std::to_string(sampler.input) + " (input of " + sampler_name +
                 "): time " + std::to_string(input.values[k]) + " of key " + std::to_string(k) +
                 " is before the previous key's " + std::to_string(input.values[k - 1]));
          out.times.push_back(static_cast<float>(input.values[k]));
        }
        std::vector<Encoding> encodings = float_only;
        if (out.path == Path::rotation)
          encodings.insert(encodings.end(), {{TINYGLTF_COMPONENT_TYPE_BYTE, true},
                                             {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, true},
                                             {TINYGLTF_COMPONENT_TYPE_SHORT, true},
                                             {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true}});
        const int type = out.path == Path::rotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3;
        const AccessorData output =
            read(sampler.output, {"output of " + sampler_name, {type}, encodings});
        const uint64_t per_key = out.interpolation == Interpolation::cubic_spline ? 3 : 1;
        if (output.count != input.count * per_key)
          fail("accessor " + std::to_string(sampler.output) + " (output of " + sampler_name +
               ") has " + std::to_string(output.count) + " elements for " +
               std::to_string(input.count) + " keys" +
               (per_key == 3 ? " (CUBICSPLINE needs 3 per key)" : ""));
        out.values.reserve(output.values.size());
        for (const double v : output.values)
          out.values.push_back(static_cast<float>(v));
        animation.channels.push_back(std::move(out));
      }
      if (weights_channels > 0)
        scene_.notes.push_back("animation " + std::to_string(a) + ": " +
                               std::to_string(weights_channels) +
                               " morph-weights channels ignored");
      if (!animation.channels.empty()) {
        animation.start_time = std::numeric_limits<float>::max();
        animation.end_time = std::numeric_limits<float>::lowest();
        for (const Channel& channel : animation.channels) {
          animation.start_time = std::min(animation.start_time, channel.times.front());
          animation.end_time = std::max(animation.end_time, channel.times.back());
        }
      }
      scene_.animations.push_back(std::move(animation));
    }
  }

  const tinygltf::Model& model_;
  std::string file_;
  Scene scene_;
};

}  // namespace

Scene load_gltf(const std::filesystem::path& path) {
  GltfModel loaded = load_gltf_model(path, GltfImages::skip);
  Scene scene = GltfSceneBuilder(loaded.model, path.string()).build();
  for (std::string& note : loaded.notes)
    scene.notes.push_back(std::move(note));
  return scene;
}

}  // namespace pa::io::detail

namespace pa::io {

GltfModel load_gltf_model(const std::filesystem::path& path, GltfImages images) {
  using namespace detail;
  const std::string file = path.string();
  const std::string bytes = read_file(path);
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".glb" && !binary)
    throw InputError(file + ": not a binary glTF: it does not start with 'glTF'");
  if (bytes.size() > std::numeric_limits<uint32_t>::max())
    throw InputError(file + ": larger than 4 GiB");

  std::string_view json = bytes;
  if (binary) {
    json = glb_json(file, bytes);
  } else {
    const size_t first = json.find_first_not_of(" \t\r\n");
    if (first == std::string_view::npos || json[first] != '{')
      throw InputError(file + ": not a glTF JSON document (it does not start with '{')");
  }
  if (json_nesting_depth(json, max_json_depth) > max_json_depth)
    throw InputError(file + ": JSON nested deeper than " + std::to_string(max_json_depth) +
                     " levels");

  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(images == GltfImages::skip ? skip_image : keep_encoded_image, nullptr);
  GltfModel out;
  std::string error, warning;
  const std::string base_dir =
      path.parent_path().empty() ? std::string(".") : path.parent_path().string();
  const bool loaded =
      binary ? loader.LoadBinaryFromMemory(&out.model, &error, &warning,
                                           reinterpret_cast<const unsigned char*>(bytes.data()),
                                           static_cast<unsigned int>(bytes.size()), base_dir)
             : loader.LoadASCIIFromString(&out.model, &error, &warning, bytes.data(),
                                          static_cast<unsigned int>(bytes.size()), base_dir);
  if (!loaded) {
    std::string message =
        file + ": not a valid glTF file: " + (error.empty() ? "tinygltf failed" : trimmed(error));
    if (!trimmed(warning).empty())
      message += " (tinygltf warnings: " + trimmed(warning) + ")";
    throw InputError(message);
  }
  if (!trimmed(error).empty())
    out.notes.push_back("tinygltf: " + trimmed(error));
  if (!trimmed(warning).empty())
    out.notes.push_back("tinygltf: " + trimmed(warning));
  return out;
}

}  // namespace pa::io
