// pa_make_bench_scene: large skinned test scenes for `pointanim bench` (docs/performance.md),
// written as binary glTF (.glb). Deterministic: the same arguments write the same bytes.
//
//   pa_make_bench_scene tube --vertices N [--bones B] [--frames F] OUT.glb
//     The open quad tube of ../shared/tools/feasibility/blender_corrective_smooth_bench.py:
//     radius 0.5, height 4 along +Z, S = round(sqrt(N * 2 pi r / h)) segments (at least 8) by
//     R = round(N / S) rings (at least 2), so the same N gives the same vertex count as the
//     Blender script. Each quad is split into two triangles (glTF has no quads).
//   pa_make_bench_scene rig MESH.obj|.ply [--bones B] [--frames F] OUT.glb
//     A static mesh rigged the same way along its longest bounding-box axis (polygons fan
//     triangulated). Meshes that may not be redistributed stay outside the repository: write
//     the output to a temporary folder.
//
// The rig is the Blender script's: a chain of B bones (default 2) of equal length along the axis,
// vertex weights blending neighbouring bones with a smoothstep quantised to 1/32, bones 2..B keyed
// on every frame f = 1..F (default 50) with Euler XYZ (0.9 sin(p + i), 0.4 sin(2p), 0) in the
// bone's own axes (X across, Y along the bone), p = 2 pi (f - 1) / F. glTF frame f - 1 is Blender
// frame f (time (f - 1) / 24 s).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>
#include <pointanim/io.hpp>

#include "gltf_writer.hpp"

namespace {

using pa::tools::ordered_json;

constexpr double fps = 24.0;

// A mesh to rig: positions, triangles, and the rig's axis (0 = x, 1 = y, 2 = z) and extent.
struct Mesh {
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> triangles;
  int axis = 2;
  double axis_low = 0.0;
  double axis_high = 1.0;
};

Mesh make_tube(int64_t target_vertices) {
  constexpr double radius = 0.5;
  constexpr double height = 4.0;
  const auto segments = static_cast<uint32_t>(
      std::max<double>(8.0, std::round(std::sqrt(static_cast<double>(target_vertices) *
                                                 (2.0 * std::numbers::pi * radius) / height))));
  const auto rings = static_cast<uint32_t>(
      std::max<double>(2.0, std::round(static_cast<double>(target_vertices) / segments)));
  Mesh mesh;
  mesh.axis = 2;
  mesh.axis_low = 0.0;
  mesh.axis_high = height;
  for (uint32_t r = 0; r < rings; ++r) {
    // numpy.linspace(0, height, R): r * height / (R - 1), the last one exactly height.
    const double z = r + 1 == rings ? height : height * r / (rings - 1);
    for (uint32_t s = 0; s < segments; ++s) {
      const double angle = s * (2.0 * std::numbers::pi / segments);
      mesh.positions.emplace_back(static_cast<float>(radius * std::cos(angle)),
                                  static_cast<float>(radius * std::sin(angle)),
                                  static_cast<float>(z));
    }
  }
  for (uint32_t r = 0; r + 1 < rings; ++r) {
    for (uint32_t s = 0; s < segments; ++s) {
      const uint32_t s1 = (s + 1) % segments;
      // The script's quad (r s, r s+1, r+1 s+1, r+1 s), fan split along its first diagonal.
      const uint32_t a = r * segments + s, b = r * segments + s1;
      const uint32_t c = (r + 1) * segments + s1, d = (r + 1) * segments + s;
      mesh.triangles.insert(mesh.triangles.end(), {a, b, c, a, c, d});
    }
  }
  return mesh;
}

Mesh load_static_mesh(const std::filesystem::path& path) {
  const pa::io::Scene scene = pa::io::load_scene(path);
  Mesh mesh;
  mesh.positions = scene.rest_positions;
  size_t corner = 0;
  for (const uint32_t size : scene.polygon_sizes) {
    for (uint32_t k = 1; k + 1 < size; ++k) {
      mesh.triangles.insert(mesh.triangles.end(),
                            {scene.polygon_indices[corner], scene.polygon_indices[corner + k],
                             scene.polygon_indices[corner + k + 1]});
    }
    corner += size;
  }
  glm::dvec3 low(INFINITY), high(-INFINITY);
  for (const glm::vec3 p : mesh.positions) {
    low = glm::min(low, glm::dvec3(p));
    high = glm::max(high, glm::dvec3(p));
  }
  const glm::dvec3 extent = high - low;
  mesh.axis = 0;
  for (int k = 1; k < 3; ++k) {
    if (extent[k] > extent[mesh.axis])
      mesh.axis = k;
  }
  mesh.axis_low = low[mesh.axis];
  mesh.axis_high = high[mesh.axis];
  return mesh;
}

// The rig's frame: Y along the chain (the mesh axis), X across it, Z = X x Y (Blender's bone
// axes for a bone pointing along the axis with no roll).
struct RigAxes {
  glm::dvec3 along, across, third;
};
RigAxes rig_axes(int axis) {
  RigAxes axes;
  axes.along = glm::dvec3(0.0);
  axes.along[axis] = 1.0;
  axes.across = glm::dvec3(0.0);
  axes.across[(axis + 1) % 3] = 1.0;
  axes.third = glm::cross(axes.across, axes.along);
  return axes;
}

// Per vertex: bone i0 with weight w0 and bone i0 + 1 with w1 (the script's assign_weights).
void bone_weights(const Mesh& mesh, uint32_t bones, std::vector<uint16_t>& joints,
                  std::vector<float>& weights) {
  const double length = (mesh.axis_high - mesh.axis_low) / bones;
  for (const glm::vec3 p : mesh.positions) {
    uint16_t j[4] = {0, 0, 0, 0};
    float w[4] = {1.0f, 0.0f, 0.0f, 0.0f};
    if (bones > 1) {
      const double along = (static_cast<double>(p[mesh.axis]) - mesh.axis_low) / length;
      const double t = std::clamp(along - 0.5, 0.0, static_cast<double>(bones) - 1.0);
      const auto i0 = static_cast<uint16_t>(std::min<double>(std::floor(t), bones - 2.0));
      const double f = t - i0;
      const double w1 = std::round(f * f * (3.0 - 2.0 * f) * 32.0) / 32.0;
      j[0] = i0;
      j[1] = static_cast<uint16_t>(i0 + 1);
      w[0] = static_cast<float>(1.0 - w1);
      w[1] = static_cast<float>(w1);
    }
    joints.insert(joints.end(), j, j + 4);
    weights.insert(weights.end(), w, w + 4);
  }
}

// Euler XYZ (x first, then y, then z, each about the bone's own axes) as a world-space
// quaternion (x, y, z, w) for the glTF joint, whose rest orientation is the identity.
std::array<float, 4> bone_rotation(const RigAxes& axes, double x, double y, double z) {
  const glm::dmat3 basis(axes.across, axes.along, axes.third);  // bone X, Y, Z in world space
  const glm::dquat local = glm::angleAxis(z, glm::dvec3(0, 0, 1)) *
                           glm::angleAxis(y, glm::dvec3(0, 1, 0)) *
                           glm::angleAxis(x, glm::dvec3(1, 0, 0));
  const glm::dquat world = glm::quat_cast(basis * glm::mat3_cast(local) * glm::transpose(basis));
  const glm::dquat unit = glm::normalize(world);
  return {static_cast<float>(unit.x), static_cast<float>(unit.y), static_cast<float>(unit.z),
          static_cast<float>(unit.w)};
}

void put_u32(std::vector<char>& out, uint32_t value) {
  for (int k = 0; k < 4; ++k)
    out.push_back(static_cast<char>((value >> (8 * k)) & 0xFF));
}

// The whole .glb: 12-byte header, a JSON chunk (padded with spaces) and a BIN chunk (zeros).
std::vector<char> make_glb(const Mesh& mesh, uint32_t bones, uint32_t frames,
                           const std::string& name) {
  pa::tools::BufferBuilder buffer;
  const size_t n = mesh.positions.size();
  std::vector<float> positions;
  positions.reserve(3 * n);
  for (const glm::vec3 p : mesh.positions)
    positions.insert(positions.end(), {p.x, p.y, p.z});
  std::vector<uint16_t> joints;
  std::vector<float> weights;
  bone_weights(mesh, bones, joints, weights);
  const pa::tools::SkinnedMeshAccessors mesh_accessors =
      pa::tools::add_skinned_mesh(buffer, positions, joints, weights, mesh.triangles);

  // Joint i rests at axis_low + i * L along the axis: its inverse bind matrix translates back.
  const RigAxes axes = rig_axes(mesh.axis);
  const double length = (mesh.axis_high - mesh.axis_low) / bones;
  std::vector<float> inverse_bind;
  for (uint32_t i = 0; i < bones; ++i) {
    const glm::dvec3 head = axes.along * (mesh.axis_low + i * length);
    const float m[16] = {1,
                         0,
                         0,
                         0,
                         0,
                         1,
                         0,
                         0,
                         0,
                         0,
                         1,
                         0,
                         static_cast<float>(-head.x),
                         static_cast<float>(-head.y),
                         static_cast<float>(-head.z),
                         1};
    inverse_bind.insert(inverse_bind.end(), m, m + 16);
  }
  const int inverse_bind_accessor = buffer.add_floats(inverse_bind, 16);

  std::vector<float> times;
  for (uint32_t f = 0; f < frames; ++f)
    times.push_back(static_cast<float>(f / fps));
  const int time_accessor = buffer.add_floats(times, 1, std::nullopt, /*with_bounds=*/true);
  pa::tools::RotationAnimation animation(buffer, time_accessor);
  for (uint32_t i = 1; i < bones; ++i) {
    std::vector<float> rotations;
    for (uint32_t f = 0; f < frames; ++f) {
      const double phase = 2.0 * std::numbers::pi * f / frames;
      const auto q =
          bone_rotation(axes, 0.9 * std::sin(phase + i), 0.4 * std::sin(2.0 * phase), 0.0);
      rotations.insert(rotations.end(), q.begin(), q.end());
    }
    animation.add_track(1 + i, rotations);
  }

  ordered_json joint_nodes = ordered_json::array();
  for (uint32_t i = 0; i < bones; ++i) {
    const glm::dvec3 offset = i == 0 ? axes.along * mesh.axis_low : axes.along * length;
    ordered_json node = {{"name", "B" + std::to_string(i)},
                         {"translation", {offset.x, offset.y, offset.z}}};
    if (i + 1 < bones)
      node["children"] = {2 + i};
    joint_nodes.push_back(node);
  }
  ordered_json doc =
      pa::tools::skinned_scene_document("Point Animation pa_make_bench_scene", name, joint_nodes,
                                        mesh_accessors, inverse_bind_accessor);
  if (!animation.empty())
    doc["animations"] = ordered_json::array({animation.to_json("bend")});
  pa::tools::add_buffer_tables(doc, buffer);
  buffer.pad_to_four_bytes();
  const std::vector<uint8_t>& bin = buffer.bytes();
  doc["buffers"] = {{{"byteLength", bin.size()}}};
  std::string text = doc.dump();
  while (text.size() % 4 != 0)
    text.push_back(' ');

  std::vector<char> glb;
  const size_t total = 12 + 8 + text.size() + 8 + bin.size();
  if (total > UINT32_MAX)
    throw std::runtime_error("the scene would exceed the 4 GiB limit of a .glb");
  glb.reserve(total);
  put_u32(glb, 0x46546C67u);  // "glTF"
  put_u32(glb, 2);
  put_u32(glb, static_cast<uint32_t>(total));
  put_u32(glb, static_cast<uint32_t>(text.size()));
  put_u32(glb, 0x4E4F534Au);  // "JSON"
  glb.insert(glb.end(), text.begin(), text.end());
  put_u32(glb, static_cast<uint32_t>(bin.size()));
  put_u32(glb, 0x004E4942u);  // "BIN\0"
  glb.insert(glb.end(), bin.begin(), bin.end());
  return glb;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pa_make_bench_scene: large skinned scenes for pointanim bench",
               "pa_make_bench_scene"};
  app.require_subcommand(1);
  int64_t vertices = 100000;
  uint32_t bones = 2;
  uint32_t frames = 50;
  std::string mesh_path, out;
  CLI::App* tube = app.add_subcommand("tube", "the open quad tube of the Blender baseline");
  tube->add_option("--vertices", vertices, "about this many vertices")
      ->check(CLI::Range(int64_t{16}, int64_t{100'000'000}));
  tube->add_option("out", out, "output .glb")->required();
  CLI::App* rig = app.add_subcommand("rig", "a static mesh (.obj/.ply) rigged along its long axis");
  rig->add_option("mesh", mesh_path, "static mesh")->required();
  rig->add_option("out", out, "output .glb")->required();
  for (CLI::App* command : {tube, rig}) {
    command->add_option("--bones", bones, "bones of the chain")->check(CLI::Range(1u, 64u));
    command->add_option("--frames", frames, "keyed frames")->check(CLI::Range(1u, 100000u));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    const Mesh mesh = tube->parsed() ? make_tube(vertices) : load_static_mesh(mesh_path);
    const std::string name = tube->parsed() ? "tube" : std::filesystem::path(mesh_path).stem();
    const std::vector<char> glb = make_glb(mesh, bones, frames, name);
    pa::io::write_file_atomic(out, glb);
    std::printf("%s: %zu vertices, %zu triangles, %u bones, %u frames\n", out.c_str(),
                mesh.positions.size(), mesh.triangles.size() / 3, bones, frames);
  } catch (const pa::io::InputError& e) {
    std::fprintf(stderr, "pa_make_bench_scene: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pa_make_bench_scene: %s\n", e.what());
    return 1;
  }
  return 0;
}
