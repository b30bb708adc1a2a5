// pa_make_arm_scene OUT_DIR: generates the two-bone arm test scene (OUT_DIR/arm.gltf) and its
// recorded sculpting session (OUT_DIR/sessions/elbow_fix.json). pa_make_arm_scene --poses OUT_DIR:
// the same arm with clips that share elbow poses (OUT_DIR/arm_poses.gltf: "bend" 0 -> 90 degrees,
// "unbend" 90 -> 0, "hold" at 90 while the upper arm turns) and a session that fixes the elbow on
// a pose-driven layer in "bend" (OUT_DIR/sessions/elbow_pose_fix.json), for docs/poses.md.
// Deterministic: the same program writes the same bytes, so the committed files can be checked
// against a fresh run.
//
// The arm: a capped cylinder along +X (length 2, radius 0.25, a ring every 0.05), bones "upper"
// (origin) and "forearm" (x = 1); the forearm's weight ramps linearly from 0 at x = 0.8 to 1 at
// x = 1.2. Animations (2 s, a key every 1/12 s, eased with smoothstep): "bend90" and "bend180"
// bend the elbow about +Z, "turn" turns the whole arm 180 degrees about +Y while the elbow bends
// 30 degrees.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>
#include <pointanim/camera.hpp>
#include <pointanim/io.hpp>

#include "gltf_writer.hpp"

namespace {

using pa::tools::ordered_json;

constexpr double arm_length = 2.0;
constexpr double arm_radius = 0.25;
constexpr int ring_count = 41;  // x = 0, 0.05, ..., 2
constexpr int segment_count = 24;
constexpr double elbow_x = 1.0;
constexpr double blend_start = 0.8;  // forearm weight 0 here ...
constexpr double blend_end = 1.2;    // ... and 1 here
constexpr double duration = 2.0;
constexpr int keys_per_animation = 25;  // every 1/12 s

struct ArmMesh {
  std::vector<glm::dvec3> positions;
  std::vector<double> forearm_weight;
  std::vector<uint16_t> triangles;
};

uint16_t ring_vertex(int ring, int segment) {
  return static_cast<uint16_t>(ring * segment_count + (segment % segment_count));
}

double ring_x(int ring) {
  return arm_length * ring / (ring_count - 1);
}

double forearm_weight_at(double x) {
  return std::clamp((x - blend_start) / (blend_end - blend_start), 0.0, 1.0);
}

// Ring vertices first (ring-major, angle 2*pi*j/24 from +Y towards +Z), then the two cap centres.
ArmMesh make_arm_mesh() {
  ArmMesh mesh;
  for (int i = 0; i < ring_count; ++i) {
    for (int j = 0; j < segment_count; ++j) {
      const double angle = 2.0 * std::numbers::pi * j / segment_count;
      mesh.positions.push_back(
          {ring_x(i), arm_radius * std::cos(angle), arm_radius * std::sin(angle)});
      mesh.forearm_weight.push_back(forearm_weight_at(ring_x(i)));
    }
  }
  const auto start_cap = static_cast<uint16_t>(mesh.positions.size());
  mesh.positions.push_back({0.0, 0.0, 0.0});
  mesh.forearm_weight.push_back(0.0);
  const auto end_cap = static_cast<uint16_t>(mesh.positions.size());
  mesh.positions.push_back({arm_length, 0.0, 0.0});
  mesh.forearm_weight.push_back(1.0);

  // Counter-clockwise seen from outside (outward normals).
  auto triangle = [&](uint16_t a, uint16_t b, uint16_t c) {
    mesh.triangles.insert(mesh.triangles.end(), {a, b, c});
  };
  for (int i = 0; i + 1 < ring_count; ++i) {
    for (int j = 0; j < segment_count; ++j) {
      const uint16_t a = ring_vertex(i, j), b = ring_vertex(i + 1, j);
      const uint16_t c = ring_vertex(i + 1, j + 1), d = ring_vertex(i, j + 1);
      triangle(a, c, b);
      triangle(a, d, c);
    }
  }
  for (int j = 0; j < segment_count; ++j) {
    triangle(start_cap, ring_vertex(0, j + 1), ring_vertex(0, j));
    triangle(end_cap, ring_vertex(ring_count - 1, j), ring_vertex(ring_count - 1, j + 1));
  }
  return mesh;
}

double smoothstep(double s) {
  return s * s * (3.0 - 2.0 * s);
}

double key_time(int k) {
  return duration * k / (keys_per_animation - 1);
}

// The eased angle (radians) of an animation reaching `degrees` at the end.
double eased_angle(double degrees, double time) {
  return degrees * std::numbers::pi / 180.0 * smoothstep(time / duration);
}

// Quaternion (x, y, z, w) of a rotation by `angle` about a unit axis.
std::array<float, 4> quaternion(glm::dvec3 axis, double angle) {
  const double s = std::sin(angle / 2.0);
  return {static_cast<float>(axis.x * s), static_cast<float>(axis.y * s),
          static_cast<float>(axis.z * s), static_cast<float>(std::cos(angle / 2.0))};
}

std::string base64(const std::vector<uint8_t>& bytes) {
  static constexpr char alphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const size_t left = std::min<size_t>(3, bytes.size() - i);
    uint32_t group = uint32_t{bytes[i]} << 16;
    if (left > 1)
      group |= uint32_t{bytes[i + 1]} << 8;
    if (left > 2)
      group |= uint32_t{bytes[i + 2]};
    out += alphabet[(group >> 18) & 63];
    out += alphabet[(group >> 12) & 63];
    out += left > 1 ? alphabet[(group >> 6) & 63] : '=';
    out += left > 2 ? alphabet[group & 63] : '=';
  }
  return out;
}

// One animation: per animated node, its rotation axis and final angle in degrees (eased from
// `from_degrees`).
struct RotationTrack {
  int node;
  glm::dvec3 axis;
  double degrees;
  double from_degrees = 0.0;
};
struct AnimationSpec {
  const char* name;
  std::vector<RotationTrack> tracks;
};

const std::vector<AnimationSpec>& animation_specs() {
  static const std::vector<AnimationSpec> specs = {
      {"bend90", {{2, {0, 0, 1}, 90.0}}},
      {"bend180", {{2, {0, 0, 1}, 180.0}}},
      {"turn", {{1, {0, 1, 0}, 180.0}, {2, {0, 0, 1}, 30.0}}},
  };
  return specs;
}

// The clips of arm_poses.gltf: the elbow (node 2) reaches, leaves and holds 90 degrees; in "hold"
// the upper arm (node 1) turns about +Y meanwhile, so the skinned mesh moves but the elbow's pose
// stays.
const std::vector<AnimationSpec>& pose_animation_specs() {
  static const std::vector<AnimationSpec> specs = {
      {"bend", {{2, {0, 0, 1}, 90.0}}},
      {"unbend", {{2, {0, 0, 1}, 0.0, 90.0}}},
      {"hold", {{1, {0, 1, 0}, 60.0}, {2, {0, 0, 1}, 90.0, 90.0}}},
  };
  return specs;
}

std::string make_gltf(const ArmMesh& mesh, const std::vector<AnimationSpec>& specs) {
  pa::tools::BufferBuilder buffer;
  std::vector<float> positions;
  std::vector<uint16_t> joints;
  std::vector<float> weights;
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    positions.insert(positions.end(), {static_cast<float>(mesh.positions[v].x),
                                       static_cast<float>(mesh.positions[v].y),
                                       static_cast<float>(mesh.positions[v].z)});
    joints.insert(joints.end(), {0, 1, 0, 0});
    const auto forearm = static_cast<float>(mesh.forearm_weight[v]);
    weights.insert(weights.end(), {1.0f - forearm, forearm, 0.0f, 0.0f});
  }
  const pa::tools::SkinnedMeshAccessors mesh_accessors =
      pa::tools::add_skinned_mesh(buffer, positions, joints, weights, mesh.triangles);

  // Column-major inverse bind matrices: the upper arm binds at the origin, the forearm at x = 1.
  std::vector<float> inverse_bind(32, 0.0f);
  for (int m = 0; m < 2; ++m) {
    for (int d = 0; d < 4; ++d)
      inverse_bind[static_cast<size_t>(m * 16 + d * 5)] = 1.0f;
  }
  inverse_bind[16 + 12] = -static_cast<float>(elbow_x);
  const int inverse_bind_accessor = buffer.add_floats(inverse_bind, 16);

  std::vector<float> times;
  for (int k = 0; k < keys_per_animation; ++k)
    times.push_back(static_cast<float>(key_time(k)));
  const int time_accessor = buffer.add_floats(times, 1, std::nullopt, /*with_bounds=*/true);

  ordered_json animations = ordered_json::array();
  for (const AnimationSpec& spec : specs) {
    pa::tools::RotationAnimation animation(buffer, time_accessor);
    for (const RotationTrack& track : spec.tracks) {
      std::vector<float> rotations;
      for (int k = 0; k < keys_per_animation; ++k) {
        const double angle = track.from_degrees * std::numbers::pi / 180.0 +
                             eased_angle(track.degrees - track.from_degrees, key_time(k));
        const auto q = quaternion(track.axis, angle);
        rotations.insert(rotations.end(), q.begin(), q.end());
      }
      animation.add_track(static_cast<size_t>(track.node), rotations);
    }
    animations.push_back(animation.to_json(spec.name));
  }

  const ordered_json joint_nodes = {{{"name", "upper"}, {"children", {2}}},
                                    {{"name", "forearm"}, {"translation", {elbow_x, 0.0, 0.0}}}};
  ordered_json doc =
      pa::tools::skinned_scene_document("Point Animation pa_make_arm_scene", "arm", joint_nodes,
                                        mesh_accessors, inverse_bind_accessor);
  doc["animations"] = animations;
  pa::tools::add_buffer_tables(doc, buffer);
  doc["buffers"] = {{{"byteLength", buffer.bytes().size()},
                     {"uri", "data:application/octet-stream;base64," + base64(buffer.bytes())}}};
  return doc.dump(1) + "\n";
}

// ---------------------------------------------------------------- the sample session

// Linear blend skinning of `rest` at the end of animation "bend90" (elbow at 90 degrees), the
// pose the session sculpts; computed here only to aim the clicks.
glm::dvec3 bend90_skinned(const glm::dvec3& rest, double forearm_weight, double time) {
  const double angle = eased_angle(90.0, time);
  const glm::dvec3 from_elbow = rest - glm::dvec3(elbow_x, 0, 0);
  const glm::dvec3 turned(from_elbow.x * std::cos(angle) - from_elbow.y * std::sin(angle),
                          from_elbow.x * std::sin(angle) + from_elbow.y * std::cos(angle),
                          from_elbow.z);
  return (1.0 - forearm_weight) * rest + forearm_weight * (glm::dvec3(elbow_x, 0, 0) + turned);
}

// The session's camera: 960 x 540 pixels, fov 40, looking at the elbow's height from +Z.
struct SessionCamera {
  pa::camera::View view = [] {
    pa::camera::View v;
    v.camera.eye = {1.0, 0.35, 4.0};
    v.camera.target = {1.0, 0.35, 0.0};
    v.camera.up = {0.0, 1.0, 0.0};
    v.camera.fov_y_deg = 40.0;
    v.width = 960;
    v.height = 540;
    return v;
  }();

  // The pixel whose ray (click-session-v1 "Camera and rays") passes through `world`: the one
  // camera's projection (src/camera), which the picker's rays invert.
  std::array<double, 2> pixel_of(const glm::dvec3& world) const {
    const std::optional<pa::camera::Projected> p = pa::camera::project(view, world);
    if (!p)
      throw std::runtime_error("make_arm_scene: a stroke point is behind the session camera");
    return {p->pixel.x, p->pixel.y};
  }
};

ordered_json pointer(const char* type, const std::array<double, 2>& pixel) {
  return {{"type", type}, {"x", pixel[0]}, {"y", pixel[1]}};
}

// At frame 48 (elbow at 90 degrees) the blended outer elbow has lost volume: a move stroke pulls
// it back out along the elbow's diagonal. At frame 12 an erase stroke clears the fix, so that it
// fades in between frames 12 and 48 (catmull-rom) and the straight arm is untouched.
std::string make_session(const ArmMesh& mesh) {
  const SessionCamera camera;
  const pa::camera::Camera& cam = camera.view.camera;
  const int fix_frame = 48;  // t = 2 s at 24 fps
  const int clear_frame = 12;

  // The outer-front vertex of the elbow ring (x = 1, angle 135 degrees: -Y, +Z).
  const size_t elbow_vertex = ring_vertex(20, 9);
  const glm::dvec3 grab = bend90_skinned(mesh.positions[elbow_vertex],
                                         mesh.forearm_weight[elbow_vertex], fix_frame / 24.0);
  const glm::dvec3 pull = 0.1 * glm::normalize(glm::dvec3(1.0, -1.0, 0.0));
  // The front of the upper arm (x = 0.6, angle 90 degrees: +Z), which never moves in bend90.
  const glm::dvec3 clear_point = mesh.positions[ring_vertex(12, 6)];

  ordered_json events = ordered_json::array();
  events.push_back({{"type", "camera"},
                    {"eye", {cam.eye.x, cam.eye.y, cam.eye.z}},
                    {"target", {cam.target.x, cam.target.y, cam.target.z}},
                    {"up", {cam.up.x, cam.up.y, cam.up.z}},
                    {"fov_y_deg", cam.fov_y_deg}});
  events.push_back({{"type", "interpolation"}, {"mode", "catmull-rom"}});
  events.push_back({{"type", "frame"}, {"frame", fix_frame}});
  events.push_back({{"type", "tool"},
                    {"name", "move"},
                    {"radius", 0.25},
                    {"strength", 1.0},
                    {"falloff", "smooth"}});
  events.push_back(pointer("press", camera.pixel_of(grab)));
  events.push_back(pointer("drag", camera.pixel_of(grab + 0.5 * pull)));
  events.push_back(pointer("release", camera.pixel_of(grab + pull)));
  events.push_back({{"type", "frame"}, {"frame", clear_frame}});
  events.push_back({{"type", "tool"},
                    {"name", "erase"},
                    {"radius", 1.0},
                    {"strength", 1.0},
                    {"falloff", "constant"}});
  events.push_back(pointer("press", camera.pixel_of(clear_point)));
  events.push_back(pointer("release", camera.pixel_of(clear_point)));

  ordered_json doc = {{"format", "pointanim-session"},
                      {"version", 1},
                      {"viewport", {{"width", camera.view.width}, {"height", camera.view.height}}},
                      {"description",
                       "arm.gltf, animation bend90: restore the outer elbow at frame 48 and keep "
                       "frames up to 12 unchanged (generated by pa_make_arm_scene)"},
                      {"events", events}};
  return doc.dump(1) + "\n";
}

// In clip "bend" at frame 48 (elbow at 90 degrees, the pose of bend90's last frame), a layer
// driven by the forearm's rotation gets the elbow fix of elbow_fix.json: it comes back wherever
// the elbow is at 90 degrees again ("unbend" at frame 0, all of "hold") and is gone at rest.
std::string make_pose_session(const ArmMesh& mesh) {
  const SessionCamera camera;
  const pa::camera::Camera& cam = camera.view.camera;
  const int fix_frame = 48;
  const size_t elbow_vertex = ring_vertex(20, 9);
  const glm::dvec3 grab = bend90_skinned(mesh.positions[elbow_vertex],
                                         mesh.forearm_weight[elbow_vertex], fix_frame / 24.0);
  const glm::dvec3 pull = 0.1 * glm::normalize(glm::dvec3(1.0, -1.0, 0.0));

  ordered_json events = ordered_json::array();
  events.push_back({{"type", "camera"},
                    {"eye", {cam.eye.x, cam.eye.y, cam.eye.z}},
                    {"target", {cam.target.x, cam.target.y, cam.target.z}},
                    {"up", {cam.up.x, cam.up.y, cam.up.z}},
                    {"fov_y_deg", cam.fov_y_deg}});
  events.push_back({{"type", "layer"}, {"name", "elbow corrective"}});
  events.push_back({{"type", "drivers"}, {"joints", {"forearm"}}});
  events.push_back({{"type", "pose_radius"}, {"value", 0.6}});
  events.push_back({{"type", "frame"}, {"frame", fix_frame}});
  events.push_back({{"type", "tool"},
                    {"name", "move"},
                    {"radius", 0.25},
                    {"strength", 1.0},
                    {"falloff", "smooth"}});
  events.push_back(pointer("press", camera.pixel_of(grab)));
  events.push_back(pointer("drag", camera.pixel_of(grab + 0.5 * pull)));
  events.push_back(pointer("release", camera.pixel_of(grab + pull)));

  ordered_json doc = {{"format", "pointanim-session"},
                      {"version", 1},
                      {"viewport", {{"width", camera.view.width}, {"height", camera.view.height}}},
                      {"description",
                       "arm_poses.gltf, clip bend: restore the outer elbow at frame 48 (elbow at "
                       "90 degrees) on a layer driven by the forearm, so that every clip reaching "
                       "that pose shows it (generated by pa_make_arm_scene --poses)"},
                      {"events", events}};
  return doc.dump(1) + "\n";
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  pa::io::write_file_atomic(path, std::span<const char>(text.data(), text.size()));
}

}  // namespace

int main(int argc, char** argv) {
  const bool poses = argc == 3 && std::strcmp(argv[1], "--poses") == 0;
  if (argc != 2 && !poses) {
    std::fprintf(
        stderr,
        "usage: %s OUT_DIR  (writes OUT_DIR/arm.gltf and OUT_DIR/sessions/elbow_fix.json)\n"
        "       %s --poses OUT_DIR  (writes OUT_DIR/arm_poses.gltf and "
        "OUT_DIR/sessions/elbow_pose_fix.json)\n",
        argv[0], argv[0]);
    return 2;
  }
  try {
    const std::filesystem::path out = argv[argc - 1];
    const ArmMesh mesh = make_arm_mesh();
    if (poses) {
      write_text(out / "arm_poses.gltf", make_gltf(mesh, pose_animation_specs()));
      write_text(out / "sessions" / "elbow_pose_fix.json", make_pose_session(mesh));
      return 0;
    }
    write_text(out / "arm.gltf", make_gltf(mesh, animation_specs()));
    write_text(out / "sessions" / "elbow_fix.json", make_session(mesh));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pa_make_arm_scene: %s\n", e.what());
    return 1;
  }
  return 0;
}
