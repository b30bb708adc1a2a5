// How well tangent frames hold through an animation (issue 13): unit offsets keyed at some frames
// and replayed over all of them, measured against a reference rotation (flip), between
// consecutive frames (jump, and the part of it the reference does not explain) and across
// vertices that share a rest position (weld gap). Shared by
// `pointanim frames-report` and the frame tests (tests/deformer/fold_sweep_test.cpp,
// tests/host/real_character_frames_test.cpp); it never links the plugin or the core: frames come
// from a callback (pa_layer_frames in the host, pa::deformer::Layer::frames in tests).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include <pointanim/io.hpp>

namespace pa::host {

using Vec3 = glm::vec3;

// What issue 13 asks: an offset never turns more than 90 degrees away from its reference (aim:
// 45) and never more than 25 degrees between consecutive frames; vertices that share a rest
// position never separate by more than 1e-6 of the model size; a perturbation of the skinned
// positions by 1e-7 of the size moves no displayed position by more than 1e-5 of it.
inline constexpr double max_flip_degrees = 90.0;
inline constexpr double aim_flip_degrees = 45.0;
inline constexpr double max_jump_degrees = 25.0;
inline constexpr double max_crack_fraction = 1e-6;
inline constexpr double perturbation_fraction = 1e-7;
inline constexpr double max_continuity_fraction = 1e-5;

// A frame M = [x y z] as a layer gives it (pa_layer_frames' nine floats per vertex, or
// pa::tangent_space::Frame): tangent offset t goes to world M * t.
struct TangentFrame {
  Vec3 x{1, 0, 0};
  Vec3 y{0, 1, 0};
  Vec3 z{0, 0, 1};
};

// Fills out[v] with the frame of every vertex at this skinned pose.
using FrameSource = std::function<void(std::span<const Vec3> skinned, std::span<TangentFrame> out)>;

// The unit tangent-space offsets measured: along the frame's z (the normal), its x, and the
// diagonal (1, 1, 1) / sqrt(3).
struct OffsetDirection {
  std::string_view name;
  glm::dvec3 tangent;
};
inline constexpr size_t offset_direction_count = 3;
const std::array<OffsetDirection, offset_direction_count>& offset_directions();

// The angle between a and b in degrees, in [0, 180] (atan2 of |a x b| and a . b, so it is
// accurate near 0 and 180); 0 when either is zero.
double angle_degrees(const glm::dvec3& a, const glm::dvec3& b);

// The rotation of the polar decomposition A = R S (S symmetric positive semi-definite), by
// Higham's scaled Newton iteration; det(R) = +1 when det(A) > 0. The identity for a singular
// or non-finite A.
glm::dmat3 polar_rotation(const glm::dmat3& a);

// M * t, in double.
glm::dvec3 to_world(const TangentFrame& m, const glm::dvec3& t);
// M^T * w, in double.
glm::dvec3 to_tangent(const TangentFrame& m, const glm::dvec3& w);

// Weld groups: representative[v] is the lowest vertex whose rest position equals v's exactly
// (and, when `move_keys` is given, whose key equals v's too: vertices that share a position
// but not their skinning move apart and are not welded). representative[v] == v for a vertex
// with nothing at its position.
std::vector<uint32_t> weld_representatives(std::span<const Vec3> rest,
                                           std::span<const uint64_t> move_keys = {});
// Vertices whose representative is another vertex.
uint32_t welded_vertex_count(std::span<const uint32_t> representative);

// The diagonal of the bounding box (the model size the fractions above are of).
double bbox_diagonal(std::span<const Vec3> positions);

// A posed mesh, frames 0 .. frame_count() - 1, and the rotation an ideal deformer would give
// each vertex's directions between two of those frames.
class PoseSequence {
 public:
  virtual ~PoseSequence() = default;
  virtual uint32_t vertex_count() const = 0;
  virtual uint32_t frame_count() const = 0;
  // Skinned positions at `frame`.
  virtual void skin(uint32_t frame, std::span<Vec3> out) const = 0;
  // out[v]: the reference rotation that carries v's directions at `key` to `frame`.
  virtual void reference(uint32_t frame, uint32_t key, std::span<glm::dmat3> out) const = 0;
};

// A glTF skinned mesh over frames first..last of one animation at `fps` (sequence frame i is
// scene frame first + i, at time (first + i) / fps). The reference of vertex v is the polar
// rotation of B_v(frame) B_v(key)^-1, with B_v = sum_j w_j J_j the linear part of its blended
// skinning matrix (J_j = joint world transform x inverse bind matrix, as io::skin).
class SkinnedSequence final : public PoseSequence {
 public:
  // Throws io::InputError naming the scene when it has no skin.
  SkinnedSequence(const io::Scene& scene, std::optional<uint32_t> animation, double fps,
                  int32_t first, int32_t last);
  uint32_t vertex_count() const override { return scene_.vertex_count; }
  uint32_t frame_count() const override { return static_cast<uint32_t>(last_ - first_ + 1); }
  int32_t first_frame() const { return first_; }
  void skin(uint32_t frame, std::span<Vec3> out) const override;
  void reference(uint32_t frame, uint32_t key, std::span<glm::dmat3> out) const override;
  // B_v(frame) of every vertex (the linear part of its blended skinning matrix).
  std::vector<glm::dmat3> blended_linear(uint32_t frame) const;

 private:
  const io::Scene& scene_;
  std::optional<uint32_t> animation_;
  double fps_;
  int32_t first_;
  int32_t last_;
};

// Per vertex, the skin joint (index into skin.joints) with the largest weight; the earlier
// influence wins a tie. All 0 for a static scene.
std::vector<uint32_t> dominant_joints(const io::Scene& scene);
// The node name of skin joint `joint`, or "joint J" when the node has no name.
std::string joint_name(const io::Scene& scene, uint32_t joint);
// A key per vertex for weld_representatives: a hash of its joints and weights (vertices that
// share a position and this key move together).
std::vector<uint64_t> skin_move_keys(const io::Scene& scene);

// One worst value and where it happened.
struct Worst {
  double degrees = 0.0;
  uint32_t vertex = 0;
  uint32_t frame = 0;      // sequence frame (for a jump: the later of the two frames)
  uint32_t key = 0;        // the frame the offset was keyed at
  uint32_t direction = 0;  // index into offset_directions()
};

// What measure_frames found.
struct FrameMeasurement {
  uint32_t vertex_count = 0;
  uint32_t frame_count = 0;
  std::vector<uint32_t> key_frames;
  // Worst flip, jump and excess jump of each vertex (over keys, directions and frames).
  std::vector<Worst> vertex_flip;
  std::vector<Worst> vertex_jump;
  std::vector<Worst> vertex_excess_jump;
  Worst flip;  // the worst of all
  Worst jump;
  // The jump beyond the skeleton's: the angle between the world offset at f and the one at
  // f - 1 turned by the reference's own turn from f - 1 to f. Equal to `jump` when the reference
  // stands still; an ideal frame has none, however fast a bone turns.
  Worst excess_jump;
  // The largest turn of the reference itself between consecutive frames: an ideal frame jumps
  // this much, so a jump limit below it could not be met.
  Worst reference_turn;
  uint64_t samples = 0;                  // vertex x frame x key x direction
  uint64_t flips_over_limit = 0;         // samples with flip > max_flip_degrees
  uint64_t flips_over_aim = 0;           // samples with flip > aim_flip_degrees
  uint64_t jumps_over_limit = 0;         // consecutive pairs with jump > max_jump_degrees
  uint64_t excess_jumps_over_limit = 0;  // ... with excess jump > max_jump_degrees
  // Co-located vertices: the largest |d_v - d_rep| of the unit world offsets of a vertex and
  // its weld representative (0: they stay together whatever the offset length), and where.
  uint32_t welded_vertices = 0;
  double weld_gap = 0.0;
  uint32_t weld_gap_vertex = 0;
  uint32_t weld_gap_frame = 0;
};

// Keys, at each of `key_frames`, every unit offset of offset_directions() at every vertex, as a
// brush that treats co-located vertices as one point would: the world offset of v keyed at k is
// M_rep(k) * o (rep = representative[v]), stored as t_v = M_v(k)^T * that. Then replays every
// frame f: world offset M_v(f) * t_v, its flip (angle to the reference rotation of frame k to f
// applied to the keyed world offset), jump (angle to the world offset at f - 1) and excess jump
// (the same after undoing the reference's turn from f - 1 to f).
FrameMeasurement measure_frames(const PoseSequence& poses, const FrameSource& frames,
                                std::span<const uint32_t> representative,
                                std::span<const uint32_t> key_frames);

// The world offsets the measurement keys at a frame: length * M_rep(v) * tangent, per vertex.
std::vector<Vec3> keyed_world_offsets(std::span<const TangentFrame> frames_at_key,
                                      std::span<const uint32_t> representative,
                                      const glm::dvec3& tangent, double length);

// The largest distance between a vertex and its weld representative.
struct Separation {
  double distance = 0.0;
  uint32_t vertex = 0;
  uint32_t other = 0;
};
Separation largest_separation(std::span<const Vec3> positions,
                              std::span<const uint32_t> representative);
// The largest |a[v] - b[v]| (other = vertex).
Separation largest_difference(std::span<const Vec3> a, std::span<const Vec3> b);

// positions + amount * u, u a reproducible pseudo-random vector in [-1, 1]^3 per vertex
// (splitmix64 of seed and index; the same on every platform).
std::vector<Vec3> perturbed(std::span<const Vec3> positions, double amount, uint64_t seed);

// Worst flip, jump and excess jump per region (region_of[v] < region_count), from a measurement.
struct RegionWorst {
  uint32_t vertices = 0;
  Worst flip;
  Worst jump;
  Worst excess_jump;
};
std::vector<RegionWorst> worst_by_region(const FrameMeasurement& measurement,
                                         std::span<const uint32_t> region_of,
                                         uint32_t region_count);

}  // namespace pa::host
