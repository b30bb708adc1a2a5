// Files: glTF scenes with skinning and animation, static OBJ and PLY scenes, PC2/MDD/OBJ caches,
// click sessions, and atomic writes (docs/scenes.md, docs/session-format.md). Used by hosts and
// tests; never by the per-frame core.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <pointanim/camera.hpp>

namespace pa::io {

using Vec3 = glm::vec3;

// Bad input: the message names the file and the place (accessor, event index, byte offset).
// Hosts turn it into exit status 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// ---------------------------------------------------------------- atomic files

// Writes `bytes` to `path` whole or not at all: a temporary file in the same folder, flushed,
// then renamed over the target. Throws std::runtime_error naming the path on failure (the
// temporary is removed; an existing file at `path` is untouched).
void write_file_atomic(const std::filesystem::path& path, std::span<const char> bytes);

// Several files replaced together: stage() writes each to a flushed temporary beside its target
// (throwing like write_file_atomic, the targets untouched), commit() renames them all; whatever
// was staged and not committed is removed when the batch goes away. A run with several outputs
// that fails on a later one then leaves every earlier one as it was.
class AtomicBatch {
 public:
  AtomicBatch() = default;
  AtomicBatch(const AtomicBatch&) = delete;
  AtomicBatch& operator=(const AtomicBatch&) = delete;
  ~AtomicBatch();
  void stage(const std::filesystem::path& path, std::span<const char> bytes);
  void commit();

 private:
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> staged_;  // (temp, target)
};
// Reads a whole file; throws InputError naming the path when it cannot.
std::string read_file(const std::filesystem::path& path);

// ---------------------------------------------------------------- scenes

enum class Interpolation : uint8_t { linear, step, cubic_spline };
enum class Path : uint8_t { translation, rotation, scale };

struct Channel {
  uint32_t node = 0;
  Path path = Path::translation;
  Interpolation interpolation = Interpolation::linear;
  std::vector<float> times;  // ascending
  // 3 or 4 floats per key (x3 for cubic: in-tangent, value, out-tangent)
  std::vector<float> values;
};

struct Animation {
  std::string name;
  std::vector<Channel> channels;
  float start_time = 0.0f;  // min input time over channels
  float end_time = 0.0f;    // max input time over channels (the duration)
};

struct Node {
  std::string name;
  int32_t parent = -1;
  std::vector<uint32_t> children;
  Vec3 translation{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // w, x, y, z
  Vec3 scale{1.0f};
  std::optional<glm::mat4> matrix;  // when the node gives a matrix instead of TRS
};

struct Skin {
  std::vector<uint32_t> joints;         // node indices
  std::vector<glm::mat4> inverse_bind;  // one per joint
};

// One skinned (or static) mesh, primitives merged in primitive order, with its rig.
struct Scene {
  std::string source;  // the file it came from, for messages
  uint32_t vertex_count = 0;
  std::vector<Vec3> rest_positions;     // mesh space, as stored in POSITION
  std::vector<uint32_t> polygon_sizes;  // all 3 for glTF; OBJ and PLY keep their polygons
  std::vector<uint32_t> polygon_indices;
  uint32_t triangle_count = 0;
  // Skinning: up to 8 influences per vertex (JOINTS_0/1, WEIGHTS_0/1), weights renormalised.
  uint32_t influences = 0;              // per vertex, 0 for a static mesh
  std::vector<uint16_t> joint_indices;  // vertex_count * influences, index into skin.joints
  std::vector<float> joint_weights;     // vertex_count * influences
  std::optional<Skin> skin;
  std::vector<Node> nodes;
  std::vector<Animation> animations;
  int32_t mesh_node = -1;  // the node that instantiates the mesh
  // Vertices whose weights were all zero: bound to the skin's first joint (weight 1).
  uint32_t unweighted_vertices = 0;
  // What the loader ignored or repaired (weights channels, tinygltf warnings, ...), for hosts
  // to print; never an error.
  std::vector<std::string> notes;
  bool is_static() const { return !skin.has_value(); }
};

// Loads a .gltf/.glb (skinned or static), .obj or .ply (static). Throws InputError naming the file
// and what is wrong (accessor index, buffer range, index past the vertex count, ...). Never
// crashes.
Scene load_scene(const std::filesystem::path& path);

// The value of one channel at `time` (clamped to its key range): translation/scale as x, y, z
// (w = 0); rotation as the unit quaternion x, y, z, w (slerp on the shortest path for LINEAR,
// normalised after CUBICSPLINE's Hermite).
glm::dvec4 sample_channel(const Channel& channel, double time);

// Selects an animation by index ("0") or name; throws InputError listing the choices.
uint32_t find_animation(const Scene& scene, const std::string& index_or_name);

// Default frame range of the spec: 0 .. floor(duration * fps + 1e-6) (0..0 for no animation).
int32_t last_frame(const Scene& scene, std::optional<uint32_t> animation, double fps);

// The local rotation of `node` relative to its rest at `time` of `animation` (nullopt: rest):
// q_rest^-1 * q, with q the node's rotation then (sampled when a channel drives it, else its
// static one) and q_rest its static `rotation` (identity when absent): a pose layer's driver
// rotation (layers-and-poses.md, "Pose-driven layers"). A unit quaternion, x, y, z, w.
glm::dvec4 rotation_from_rest(const Scene& scene, uint32_t node, std::optional<uint32_t> animation,
                              double time);

// The node of the scene's skin joint named `name` (nullopt: the skin has none, or no skin).
std::optional<uint32_t> find_skin_joint(const Scene& scene, std::string_view name);

// World transforms of every node at `time` of `animation` (nullopt: rest pose).
std::vector<glm::mat4> node_world_transforms(const Scene& scene, std::optional<uint32_t> animation,
                                             double time);

// Per vertex a key saying what moves together (FNV-1a over its joints and weights, influences
// with zero weight left out, in joint order), for the layer's weld (Layer::set_weld_keys): vertices
// that share a rest position but not their skin are not welded. Empty for a static mesh.
std::vector<uint64_t> weld_keys(const Scene& scene);

// The scene's skin as a hint of what moves as one (Layer::set_skin_hint, pa_layer_set_skin_hint):
// its influences per vertex, joint indices widened to 32 bits, weights. Influences 0 and empty
// for a static mesh.
struct SkinHint {
  uint32_t influences = 0;
  std::vector<uint32_t> joints;  // vertex_count * influences
  std::vector<float> weights;    // vertex_count * influences
};
SkinHint skin_hint(const Scene& scene);

// World-space positions at `time` (glTF skinning; a static mesh gets its node's world transform
// of the rest pose). Deterministic: one pass per vertex, no cross-vertex sums.
void skin(const Scene& scene, std::optional<uint32_t> animation, double time, std::span<Vec3> out);

// Linear blend skinning from arrays, as a host's own rig gives them (Blender's Armature modifier
// with vertex groups): out[v] = sum_i w_vi M_{j_vi} rest[v] / sum_i w_vi, or `base` rest[v] where
// the weights add up to at most `unweighted_below` (Blender leaves such a vertex where its
// object puts it). `matrices`: one row-major 3x4 affine map (12 floats) per joint; `base` one
// more. Refuses (std::invalid_argument naming the item) mismatched sizes, a joint index past the
// matrices, a negative or non-finite weight and non-finite matrices or rest positions (`out` may
// then be partly written).
// Deterministic: one pass per vertex in double, in influence order.
struct BlendSkin {
  uint32_t influences = 0;
  std::span<const uint32_t> joints;  // vertex_count * influences
  std::span<const float> weights;    // vertex_count * influences
  std::span<const float> matrices;   // 12 per joint
  std::span<const float, 12> base;
  double unweighted_below = 1e-4;
};
void blend_skin(std::span<const Vec3> rest, const BlendSkin& skin, std::span<Vec3> out);

// out[v] = matrix (in[v], 1) for a row-major 3x4 affine map, in double and rounded once (a signed
// axis permutation is exact). in may be out; sizes must match and the map be finite (else
// std::invalid_argument). Parallel, one pass per point.
void transform_points(std::span<const Vec3> in, std::span<const float, 12> matrix,
                      std::span<Vec3> out);

// The linear part of each listed vertex's blended joint matrix sum_j w_j (joint world x inverse
// bind) at `time`, in double: how a displacement of the rest position moves the skinned one (glTF
// morph targets ride before skinning, so an exporter pulls offsets back through it). A static
// mesh gets its node's rest placement, as skin() places it.
void blended_skin_matrices(const Scene& scene, std::optional<uint32_t> animation, double time,
                           std::span<const uint32_t> vertices, std::span<glm::dmat3> out);

// ---------------------------------------------------------------- caches

// Point caches built in memory and written atomically.
// PC2: "POINTCACHE2\0", int32 version 1, int32 points, float32 start frame, float32 sample rate
// 1.0, int32 samples, then float32 xyz per point per sample, little-endian.
class CacheWriter {
 public:
  CacheWriter(uint32_t point_count, int32_t start_frame, double fps);
  void add_frame(std::span<const Vec3> positions);
  std::vector<char> pc2_bytes() const;
  // MDD: big-endian int32 frames, int32 points, float32 time per frame, then xyz per point per
  // frame.
  std::vector<char> mdd_bytes() const;
  uint32_t frame_count() const { return frames_; }

 private:
  uint32_t points_;
  int32_t start_frame_;
  double fps_;
  uint32_t frames_ = 0;
  std::vector<float> data_;
};

// Reads a PC2 back (for tests and tools): points, start frame, samples and data.
struct PointCache {
  uint32_t points = 0;
  float start_frame = 0;
  float sample_rate = 1;
  uint32_t samples = 0;
  std::vector<float> xyz;    // samples * points * 3
  std::vector<float> times;  // MDD only: the time of each frame in seconds (empty for PC2)
};
PointCache read_pc2(const std::filesystem::path& path);
PointCache read_mdd(const std::filesystem::path& path);

// The bytes of a Wavefront OBJ of one frame (v and f lines); std::invalid_argument as write_obj.
std::vector<char> obj_bytes(std::span<const Vec3> positions,
                            std::span<const uint32_t> polygon_sizes,
                            std::span<const uint32_t> polygon_indices);

// A Wavefront OBJ of one frame (v and f lines), written atomically.
void write_obj(const std::filesystem::path& path, std::span<const Vec3> positions,
               std::span<const uint32_t> polygon_sizes, std::span<const uint32_t> polygon_indices);

// ---------------------------------------------------------------- click sessions (v1 and its
// layer-stack events)

// A `camera` (perspective) or `ortho_camera` (orthographic) event; eye, target and up are the
// file's numbers rounded to float, as the C ABI's callers pass them.
struct CameraEvent {
  camera::Camera camera;
};
struct FrameEvent {
  int32_t frame;
};
struct ToolEvent {
  std::string name;
  double radius;
  double strength;
  std::string falloff;
  std::string mirror;  // "x", "y", "z" (names::mirrors) or empty: not mirrored
};
struct InterpolationEvent {
  std::string mode;
};
struct PointerEvent {
  enum Kind { press, drag, release } kind;
  double x, y;
};
struct DeleteKeyEvent {
  int32_t frame;
};
struct UndoEvent {};
struct RedoEvent {};
// The layer-stack events (layers-and-poses.md, "New events").
struct LayerEvent {
  std::string name;  // non-empty
};
struct WeightEvent {
  int32_t frame;
  double value;  // finite
};
struct DeleteWeightEvent {
  int32_t frame;
};
struct MuteEvent {
  bool value;
};
struct SoloEvent {
  bool value;
};
// Pose-driven layers (layers-and-poses.md, "Pose-driven layers"): the host checks the names
// against its scene's skin joints.
struct DriversEvent {
  std::vector<std::string> joints;  // non-empty, each a non-empty string
};
struct PoseRadiusEvent {
  double value;  // radians, finite, > 0
};
using Event = std::variant<CameraEvent, FrameEvent, ToolEvent, InterpolationEvent, PointerEvent,
                           DeleteKeyEvent, UndoEvent, RedoEvent, LayerEvent, WeightEvent,
                           DeleteWeightEvent, MuteEvent, SoloEvent, DriversEvent, PoseRadiusEvent>;

struct Session {
  uint32_t width = 0, height = 0;
  std::vector<Event> events;
};

// Parses and validates a click session (format, version, viewport, every event's fields and
// numbers, stroke structure). Throws InputError naming the file and the event index.
Session parse_session(std::string_view text, const std::string& source_name);
Session load_session(const std::filesystem::path& path);

}  // namespace pa::io
