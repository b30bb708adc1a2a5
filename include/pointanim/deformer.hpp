// The point-animation deformer of one mesh (class Layer, the C ABI's pa_layer): topology, bind
// data, relax settings, a stack of named layers (StackLayer: keys, interpolation, weight track,
// mask, mute, solo, driver) and one undo history for the stack. Evaluates
// `displayed = skinned + M(frame) * sum over active layers of W(frame) * mask * interpolate(keys)`
// with one set of frames for the whole stack (a time layer interpolates its keys by frame, a pose
// layer by the pose its caller gives: docs/poses.md), and turns world-space edits at a frame into
// keys of the current layer so that the displayed mesh is what the brush produced
// (docs/layer-stacks.md). Knows nothing of Embree, cameras, hosts, skeletons or files.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include <pointanim/mesh.hpp>
#include <pointanim/spline.hpp>
#include <pointanim/tangent_space.hpp>

namespace pa::deformer {

using Vec3 = glm::vec3;
// A joint's rotation relative to its rest (glm's order: w first in the constructor).
using Quat = glm::quat;

// Thrown for input the layer refuses (wrong sizes, non-finite numbers, unknown key, wrong
// topology, malformed layer file). The C ABI turns it into a status code and message.
class LayerError : public std::runtime_error {
 public:
  // inactive_layer: an edit, key deletion, weight key or mask stroke on a layer that is muted or
  // not solo while another is (hosts ignore it with a warning; nothing changed).
  enum class Kind {
    invalid_argument,
    not_bound,
    not_found,
    topology_mismatch,
    parse,
    inactive_layer
  };
  LayerError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

// New displayed positions for some vertices at one frame: what a brush stroke produced.
struct WorldEdit {
  int32_t frame = 0;
  std::vector<uint32_t> vertices;  // strictly ascending or not, each at most once
  std::vector<Vec3> displayed;     // same length as vertices
};

// How a layer builds its frames (docs/tangent-space.md): `guarded` (welds, small pieces kept,
// the fold guard: the default) or `thesis` (the thesis's relaxed two-anchor frames alone, what
// layer files of version 1 were made with).
enum class FrameMethod : uint8_t { guarded, thesis };
// "guarded" / "thesis"; nullopt for anything else.
std::optional<FrameMethod> parse_frame_method(std::string_view name);
const char* frame_method_name(FrameMethod method);

// What drives a layer's keys: `time` (keys by frame) or `pose` (keys at poses of its driver
// joints, interpolated by a Gaussian radial basis function: docs/poses.md).
enum class Driver : uint8_t { time, pose };

// The RBF radius sigma of a new pose layer, in radians.
inline constexpr double default_pose_radius = 0.5;
// A stroke edits the pose key within this distance (radians) of its pose, else makes one.
inline constexpr double pose_match_distance = 1e-4;
// A pose's rotations are unit quaternions to within this (| |q| - 1 | at most).
inline constexpr double unit_quaternion_tolerance = 1e-3;
// Added to the RBF matrix's diagonal so that nearby key poses still solve.
inline constexpr double pose_regularisation = 1e-9;

// d(a, b) = sqrt(sum_j theta_j^2), theta_j = 2 acos(min(1, |a_j . b_j|)): the distance of two
// poses of the same drivers (radians; q and -q are the same rotation). Sizes must agree.
double pose_distance(std::span<const Quat> a, std::span<const Quat> b);

// The Gaussian RBF of a pose layer over the rest pose (a node of zero offset) and its key poses:
// phi(d) = exp(-(d / sigma)^2), Phi over the nodes, coefficients
// c = (Phi + 1e-9 I)^-1 [phi(d(p, p_0)) .. phi(d(p, p_n))] in double. Holds the factorised matrix
// (LU with partial pivoting), so a pose costs one solve of size keys + 1.
class PoseInterpolator {
 public:
  // Factorises the matrix of these key poses (key_count * drivers rotations, key after key) at
  // radius sigma > 0 (not checked here: the layer checks it).
  void rebuild(std::span<const Quat> key_poses, size_t drivers, double radius);
  size_t key_count() const { return key_count_; }
  // c_1 .. c_n (one per key, out.size() == key_count()) at `pose` (drivers rotations).
  void coefficients(std::span<const Quat> pose, std::span<double> out) const;

 private:
  size_t drivers_ = 0;
  size_t key_count_ = 0;
  double radius_ = default_pose_radius;
  std::vector<Quat> key_poses_;
  std::vector<double>
      factors_;  // (n + 1)^2, row-major: L below the diagonal (unit), U on and above
  std::vector<uint32_t> pivots_;  // row swapped into place at each step
};

// Below this |W(F) * mask| a vertex is not edited by a stroke (the division would blow it up).
inline constexpr double min_edit_factor = 1e-6;

// One layer of a stack. Read through Layer::stack_layer; changed only through Layer's calls.
struct StackLayer {
  std::string name;  // non-empty, unique in the stack
  spline::KeyTrack track;
  spline::Interpolation interpolation = spline::Interpolation::catmull_rom;
  spline::ScalarTrack weights;  // no keys: weight 1
  // Empty (every vertex 1: an unmasked layer holds no per-vertex memory), else one value per
  // vertex in [0, 1].
  std::vector<float> mask;
  bool mute = false;
  bool solo = false;
  Driver driver = Driver::time;
  // Pose layers: the driver joints' names (non-empty, unique; the host maps them to its joints),
  // the RBF radius, per key of `track` (in its order) the pose it was made at, drivers.size()
  // rotations each, and the factorised RBF of those poses. A pose key's frame is the frame of the
  // stroke that made it: its name for delete_key and the history, not where it applies.
  std::vector<std::string> drivers;
  double pose_radius = default_pose_radius;
  std::vector<Quat> key_poses;
  PoseInterpolator interpolator;
  uint32_t id = 0;  // identity for the undo history, unique within its Layer object

  bool is_pose_driven() const { return driver == Driver::pose; }
  // The pose key `key_index` (of track.keys()) was made at; empty for a time layer.
  std::span<const Quat> key_pose(size_t key_index) const;

  // W(frame): the weight keys interpolated with the layer's interpolation, 1 without keys.
  double weight_at(double frame) const { return weights.evaluate(frame, interpolation, 1.0); }
  float mask_at(uint32_t vertex) const { return mask.empty() ? 1.0f : mask[vertex]; }
  // Vertices whose mask is below 1.
  uint32_t masked_vertex_count() const;
};

namespace detail {
struct LayerFramePath;
}  // namespace detail

// The deformer of one mesh: its bind data and a stack of one or more layers, bottom to top. The
// calls of a single layer (track, interpolation, edits, delete_key) act on the current layer.
// The plane edits are mirrored across (Layer::set_mirror): none, or where the rest positions'
// x, y or z is 0 (the character's own space).
enum class MirrorAxis : uint8_t { none, x, y, z };

class Layer {
 public:
  // A deformer on this topology, not yet bound, with one empty layer named "Layer 1".
  explicit Layer(mesh::Topology topology);
  ~Layer();
  Layer(Layer&& other) noexcept;
  Layer& operator=(Layer&& other) noexcept;

  const mesh::Topology& topology() const { return topology_; }
  uint32_t vertex_count() const { return topology_.vertex_count; }
  uint64_t fingerprint() const { return fingerprint_; }

  // Binds to the rest positions (vertex_count of them): welds, adjacency, anchors and the fold
  // guard. Keys are kept. The layer keeps a copy of the rest positions for later rebinds.
  void bind(std::span<const Vec3> rest_positions);

  // What moves together (one key per vertex, e.g. a hash of its skin joints and weights; empty:
  // position alone): vertices weld where rest positions and keys are equal. Rebinds when bound.
  // Throws LayerError(invalid_argument) for a size other than 0 or vertex_count.
  void set_weld_keys(std::span<const uint64_t> keys);
  // The skin as a hint of what moves as one for the fold guard (`influences` joints and weights
  // per vertex, as glTF's JOINTS_0/WEIGHTS_0; 0 and empty spans: none). Rebinds when bound.
  // Throws LayerError(invalid_argument) for more than max_skin_influences, sizes other than
  // vertex_count * influences or a weight outside [0, 1].
  static constexpr uint32_t max_skin_influences = 64;
  void set_skin_hint(uint32_t influences, std::span<const uint32_t> joints,
                     std::span<const float> weights);
  // Chooses the frame method; rebinds when bound. Keys are kept as they are (their offsets are
  // read in the new frames).
  void set_frame_method(FrameMethod method);
  FrameMethod frame_method() const { return frame_method_; }
  // Vertices that take another vertex's frame and offsets (welded to a lower index).
  uint32_t welded_vertex_count() const { return bind_data_.welded_vertex_count; }
  bool is_bound() const { return bound_; }
  // The bind data, without the anchors' surface-point copies (anchor_*_points are empty: the
  // layer keeps only the flat anchors it evaluates).
  const tangent_space::BindData& bind_data() const { return bind_data_; }

  void set_relax(tangent_space::RelaxSettings relax);
  const tangent_space::RelaxSettings& relax() const { return relax_; }
  // The current layer's interpolation (a setting, not an undo step).
  void set_interpolation(spline::Interpolation mode) { current().interpolation = mode; }
  spline::Interpolation interpolation() const { return current().interpolation; }

  // ---- the stack (settings, not undo steps; indices bottom to top)

  size_t layer_count() const { return layers_.size(); }
  const StackLayer& stack_layer(size_t index) const;  // LayerError(invalid_argument) past the end
  size_t current_layer() const { return current_; }
  // The index of the layer named `name`, or nullopt.
  std::optional<size_t> find_layer(std::string_view name) const;
  // A new empty layer on top (weight 1, mask 1, catmull-rom, time-driven), made current; returns
  // its index. LayerError(invalid_argument) for an empty name or one the stack already has.
  size_t add_layer(std::string name);
  void select_layer(size_t index);
  void rename_layer(size_t index, std::string name);  // the same name rules as add_layer
  // Removes a layer and its steps of the undo history. LayerError(invalid_argument) for the last
  // remaining layer (a stack always has one). The current layer stays current (the one below
  // when it is removed).
  void remove_layer(size_t index);
  // Moves the layer at `from` to position `to` (the others keep their order).
  void move_layer(size_t from, size_t to);
  void set_mute(size_t index, bool mute);
  void set_solo(size_t index, bool solo);
  // Not muted and, when any layer is solo, solo.
  bool is_active(size_t index) const;

  // ---- pose-driven layers (settings, not undo steps)
  //
  // The calls that evaluate or edit take the stack's pose: for every pose layer, bottom to top,
  // one rotation per driver (its local rotation relative to rest), pose_size() in all; a stack
  // without pose layers takes an empty pose. A pose of the wrong size, or with a rotation that is
  // not finite or not a unit quaternion, is refused with LayerError(invalid_argument).

  // Makes layer `index` pose-driven by these joints (non-empty, unique, non-empty names).
  // LayerError(invalid_argument) when it has keys. Its key steps leave the undo history (they
  // describe keys of the old drivers); weights and mask stay.
  void set_drivers(size_t index, std::vector<std::string> joints);
  // The RBF radius of pose layer `index`; LayerError(invalid_argument) for a radius that is not
  // finite and > 0, or a time-driven layer.
  void set_pose_radius(size_t index, double radius);
  // Rotations in a pose of this stack: the drivers of every pose layer.
  size_t pose_size() const;
  // Where layer `index`'s rotations start in a pose of this stack.
  size_t pose_offset(size_t index) const;
  // Throws LayerError(invalid_argument) unless `pose` is a pose of this stack (see pose_size).
  void require_pose(std::span<const Quat> pose) const;

  // ---- the current layer's weight track and mask (undo steps)

  // Sets or replaces the weight key at `frame`; LayerError(invalid_argument) for a non-finite
  // value, LayerError(inactive_layer) when the current layer is not active.
  void set_weight_key(int32_t frame, double value);
  // LayerError(not_found) when there is no weight key at `frame`; inactive_layer as above.
  void delete_weight_key(int32_t frame);
  // Replaces the whole mask (vertex_count values in [0, 1]; empty: 1 everywhere).
  void set_mask(std::span<const float> mask);
  // A mask stroke: per vertex its brush weight w; `mask`: m <- m (1 - w), unmask:
  // m <- m + (1 - m) w, clamped to [0, 1]. LayerError(inactive_layer) as above.
  void paint_mask(std::span<const uint32_t> vertices, std::span<const float> weights, bool unmask);

  // displayed = skinned + M(frame) * sum of W * mask * offset over the active layers, for every
  // vertex, with one set of frames for the stack. Const and safe to call from several threads at
  // once (each call uses its own scratch). Only the vertices with an entry in the influencing
  // keys get frames, relaxed on their region (tangent_space::Region, cached per set of those
  // vertices); the rest is a copy. A non-finite skinned position is an error found during that
  // copy: `displayed` may then hold part of it.
  // Pose layers interpolate their keys at `pose` (see pose_size).
  void evaluate(double frame, std::span<const Vec3> skinned, std::span<Vec3> displayed,
                std::span<const Quat> pose = {}) const;
  // The same without the current layer: what `erase` scales the displayed mesh toward (so that
  // it scales the current layer's offset by 1 - w). For a stack whose only active layer is the
  // current one, a copy of `skinned`.
  void evaluate_without_current(double frame, std::span<const Vec3> skinned,
                                std::span<Vec3> displayed, std::span<const Quat> pose = {}) const;
  // The current layer's interpolated tangent-space offsets at `frame` and `pose`, without weight
  // or mask (what its key at that frame or pose is created holding).
  spline::SparseOffsets current_offsets(double frame, std::span<const Quat> pose = {}) const;

  // The world-space tangent frames at this skinned pose (what evaluate uses).
  tangent_space::FrameStats frames(std::span<const Vec3> skinned,
                                   std::span<tangent_space::Frame> out) const;

  // Mirrors later edits across `axis` (a setting: not history, not saved in stack files). Each
  // edited vertex's change of the stack's offset, carried into the rest pose by its frame there,
  // reflected, and carried back by its partner's rest frame, is added to its partner (the vertex
  // nearest its reflected rest position, within mirror_tolerance of the rest size; none: not
  // mirrored); a vertex that is its own partner (on the plane) takes the mean of its change and
  // that reflection. docs/picking.md, "Mirror".
  void set_mirror(MirrorAxis axis);
  MirrorAxis mirror() const { return mirror_; }
  static constexpr double mirror_tolerance = 1e-4;
  static constexpr uint32_t no_partner = 0xFFFFFFFFu;
  // Per vertex its partner across the mirror plane (no_partner: none); empty without a mirror or
  // before bind.
  const std::vector<uint32_t>& mirror_partners() const { return mirror_partner_; }

  // Commits an edit of the current layer L as one undo step: creates L's key at edit.frame if
  // missing (holding L's interpolated value there), then stores for each edited vertex the offset
  // that makes evaluate(edit.frame) show the edit: (M^T (displayed - skinned) - the other active
  // layers' W m O) / (W_L m_L), skipping vertices with |W_L m_L| < min_edit_factor. Throws
  // LayerError(inactive_layer) when L is not active (nothing changes).
  // A pose layer's stroke edits the key whose pose is within pose_match_distance of L's part of
  // `pose` (the nearest), else makes a key named edit.frame at that pose holding the interpolated
  // value; its key changes by what the stroke asks of L there. LayerError(invalid_argument) for
  // a new pose key at the rest pose (the RBF holds zero there) or at a frame that already names a
  // key of L made at another pose.
  void apply_edit(const WorldEdit& edit, std::span<const Vec3> skinned,
                  std::span<const Quat> pose = {});

  // Removes the current layer's key at `frame` (for a pose layer: the key made at that frame) as
  // one undo step; throws LayerError(not_found) when none, LayerError(inactive_layer) when the
  // layer is not active.
  void delete_key(int32_t frame);

  // Undo / redo the last committed step of the stack (edits, mask strokes, key deletions,
  // weight keys), on whichever layer it was; false when there is nothing to undo/redo.
  bool undo();
  bool redo();
  bool can_undo() const { return !undo_stack_.empty(); }
  bool can_redo() const { return !redo_stack_.empty(); }

  // The current layer's keys.
  const spline::KeyTrack& track() const { return current().track; }

  // Heap bytes the layer holds beyond its topology.
  struct MemoryUsage {
    size_t bind_bytes = 0;     // adjacency, anchors, fallbacks
    size_t scratch_bytes = 0;  // evaluation buffers and cached regions kept for reuse
    size_t key_bytes = 0;      // the keys' entries, weight keys and painted masks
    size_t history_bytes = 0;  // undo and redo steps
  };
  MemoryUsage memory_usage() const;

  // Per-layer evaluation buffers and cached regions (opaque, defined in layer.cpp; thread safe).
  struct EvaluationCache;

  // Replaces every key of the current layer at once (a layer transferred from another mesh): not
  // an undo step, and the undo history is cleared as by load_json. Throws
  // LayerError(invalid_argument) naming the key when its offsets break the SparseOffsets invariant,
  // name a vertex >= vertex_count or are not finite; on error the layer is unchanged.
  void replace_keys(spline::KeyTrack track);

  // The stack file (docs/layer-file.md): versioned, checksummed JSON with every layer, the
  // settings and a topology fingerprint; a version 1 or 2 layer file loads as a one-layer stack.
  // `load_json` refuses another topology with LayerError(topology_mismatch) and a malformed
  // document with LayerError(parse); on error the stack is unchanged.
  std::string to_json() const;
  void load_json(std::string_view text, const std::string& source_name);

 private:
  // One undo step on the layer with this id: a key (nullopt: no key at that frame), a weight key,
  // or mask values of some vertices (mask_vertices ascending).
  struct HistoryStep {
    enum class What : uint8_t { key, weight, mask } what = What::key;
    uint32_t layer_id = 0;
    int32_t frame = 0;
    std::optional<spline::SparseOffsets> before;
    std::optional<spline::SparseOffsets> after;
    std::vector<Quat> key_pose;  // the key's pose, on a pose layer
    std::optional<double> weight_before;
    std::optional<double> weight_after;
    std::vector<uint32_t> mask_vertices;
    std::vector<float> mask_before;
    std::vector<float> mask_after;
  };
  void apply_state(const HistoryStep& step, bool after);
  StackLayer& current() { return layers_[current_]; }
  const StackLayer& current() const { return layers_[current_]; }
  void require_current_active(const char* what) const;
  void check_new_name(const std::string& name, std::optional<size_t> except) const;
  // The stack's displayed positions, without the layer at `excluded` (npos: none).
  void evaluate_stack(double frame, std::span<const Vec3> skinned, std::span<Vec3> displayed,
                      size_t excluded, std::span<const Quat> pose) const;
  void rebind();
  // Partners across the mirror plane (after bind or set_mirror).
  void build_mirror();
  // Layer `index`'s part of the stack's `pose` (empty for a time layer).
  std::span<const Quat> pose_of(std::span<const Quat> pose, size_t index) const;
  // Layer `index`'s interpolated offsets at `frame` (time) or at its part of `pose` (pose).
  spline::SparseOffsets layer_offsets(size_t index, double frame, std::span<const Quat> pose) const;
  // The stack's tangent-space offsets at `frame` for `vertices` (ascending): sum of W m O.
  std::vector<Vec3> stack_offsets_at(int32_t frame, std::span<const uint32_t> vertices,
                                     std::span<const Quat> pose) const;
  // `edited` (the stack offsets an edit asks for) with the mirrored changes added.
  void mirror_edit(spline::SparseOffsets& edited, int32_t frame, std::span<const Quat> pose) const;
  // Turns the stack's offsets that `edited` asks for at `frame` into the current layer's.
  void solve_for_current(spline::SparseOffsets& edited, int32_t frame,
                         std::span<const Quat> pose) const;
  // The history step of a stroke on the current pose layer: `edited` holds what the layer must
  // show at its part of `pose`.
  HistoryStep pose_edit_step(const spline::SparseOffsets& edited, int32_t frame,
                             std::span<const Quat> pose) const;
  // Sets (or, with nullopt, removes) a key of a pose layer with its pose; refactorises the RBF
  // when the set of key poses changes.
  static void set_pose_key(StackLayer& layer, int32_t frame,
                           const std::optional<spline::SparseOffsets>& offsets,
                           std::span<const Quat> key_pose);
  // Every vertex of a weld group gets the mean of the group's edited offsets.
  void weld_offsets(spline::SparseOffsets& edited, std::span<const Vec3> skinned) const;
  void commit(HistoryStep step);
  // The frames of `vertices` (strictly ascending) at this skinned pose, into out[i].
  void frames_of(std::span<const uint32_t> vertices, std::span<const Vec3> skinned,
                 std::span<tangent_space::Frame> out) const;

  mesh::Topology topology_;
  uint64_t fingerprint_ = 0;
  bool bound_ = false;
  tangent_space::BindData bind_data_;
  std::vector<Vec3> rest_;
  std::vector<uint64_t> weld_keys_;
  uint32_t skin_influences_ = 0;
  std::vector<uint32_t> skin_joints_;
  std::vector<float> skin_weights_;
  FrameMethod frame_method_ = FrameMethod::guarded;
  MirrorAxis mirror_ = MirrorAxis::none;
  std::vector<uint32_t> mirror_partner_;
  // Weld groups of two or more vertices: group_members[group_offsets[g] .. [g + 1]), and per
  // vertex its group (no_group when alone).
  std::vector<uint32_t> group_offsets_;
  std::vector<uint32_t> group_members_;
  std::vector<uint32_t> group_of_;
  tangent_space::RelaxSettings relax_;
  std::vector<StackLayer> layers_;  // never empty
  size_t current_ = 0;
  uint32_t next_layer_id_ = 1;
  std::vector<HistoryStep> undo_stack_;
  std::vector<HistoryStep> redo_stack_;
  // Where frames come from (detail::FramePath, src/deformer/frame_path.hpp: a knob for tests).
  uint8_t frame_path_ = 0;
  friend struct detail::LayerFramePath;
  std::unique_ptr<EvaluationCache> cache_;
};

}  // namespace pa::deformer
