// The point-animation layer: topology, bind data, key track, interpolation, relax settings and
// undo history. Evaluates `displayed = skinned + M(frame) * interpolate(keys, frame)` and turns
// world-space edits at a frame into keys. Knows nothing of Embree, cameras, hosts or files.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include <pointanim/mesh.hpp>
#include <pointanim/spline.hpp>
#include <pointanim/tangent_space.hpp>

namespace pa::deformer {

using Vec3 = glm::vec3;

// Thrown for input the layer refuses (wrong sizes, non-finite numbers, unknown key, wrong
// topology, malformed layer file). The C ABI turns it into a status code and message.
class LayerError : public std::runtime_error {
 public:
  enum class Kind { invalid_argument, not_bound, not_found, topology_mismatch, parse };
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

namespace detail {
struct LayerFramePath;
}  // namespace detail

class Layer {
 public:
  // A layer on this topology, not yet bound.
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
  void set_interpolation(spline::Interpolation mode) { interpolation_ = mode; }
  spline::Interpolation interpolation() const { return interpolation_; }

  // displayed = skinned + M(frame) * interpolated offset, for every vertex. Const and safe to
  // call from several threads at once (each call uses its own scratch). Only the vertices with
  // an entry in the influencing keys get frames, relaxed on their region (tangent_space::Region,
  // cached per set of those vertices); the rest is a copy. A non-finite skinned position is
  // an error found during that copy: `displayed` may then hold part of it.
  void evaluate(double frame, std::span<const Vec3> skinned, std::span<Vec3> displayed) const;

  // The world-space tangent frames at this skinned pose (what evaluate uses).
  tangent_space::FrameStats frames(std::span<const Vec3> skinned,
                                   std::span<tangent_space::Frame> out) const;

  // Commits an edit as one undo step: creates the key at edit.frame if missing (holding the
  // interpolated value there), then stores M(frame)^T * (displayed - skinned) for the edited
  // vertices, so that evaluate(edit.frame) reproduces the edit exactly.
  void apply_edit(const WorldEdit& edit, std::span<const Vec3> skinned);

  // Removes the key at `frame` as one undo step; throws LayerError(not_found) when none.
  void delete_key(int32_t frame);

  // Undo / redo the last committed edit or deletion; false when there is nothing to undo/redo.
  bool undo();
  bool redo();
  bool can_undo() const { return !undo_stack_.empty(); }
  bool can_redo() const { return !redo_stack_.empty(); }

  const spline::KeyTrack& track() const { return track_; }

  // Heap bytes the layer holds beyond its topology.
  struct MemoryUsage {
    size_t bind_bytes = 0;     // adjacency, anchors, fallbacks
    size_t scratch_bytes = 0;  // evaluation buffers and cached regions kept for reuse
    size_t key_bytes = 0;      // the keys' entries
    size_t history_bytes = 0;  // undo and redo steps
  };
  MemoryUsage memory_usage() const;

  // Per-layer evaluation buffers and cached regions (opaque, defined in layer.cpp; thread safe).
  struct EvaluationCache;

  // Replaces every key at once (a layer transferred from another mesh): not an undo step, and the
  // undo history is cleared as by load_json. Throws LayerError(invalid_argument) naming the key
  // when its offsets break the SparseOffsets invariant, name a vertex >= vertex_count or are not
  // finite; on error the layer is unchanged.
  void replace_keys(spline::KeyTrack track);

  // The layer file (docs/layer-file.md): versioned JSON with keys, settings and a topology
  // fingerprint. `load_json` refuses another topology with LayerError(topology_mismatch) and a
  // malformed document with LayerError(parse); on error the layer is unchanged.
  std::string to_json() const;
  void load_json(std::string_view text, const std::string& source_name);

 private:
  struct HistoryStep {
    int32_t frame;
    std::optional<spline::SparseOffsets> before;  // nullopt: no key at that frame
    std::optional<spline::SparseOffsets> after;
  };
  void apply_state(int32_t frame, const std::optional<spline::SparseOffsets>& state);
  void rebind();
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
  // Weld groups of two or more vertices: group_members[group_offsets[g] .. [g + 1]), and per
  // vertex its group (no_group when alone).
  std::vector<uint32_t> group_offsets_;
  std::vector<uint32_t> group_members_;
  std::vector<uint32_t> group_of_;
  tangent_space::RelaxSettings relax_;
  spline::Interpolation interpolation_ = spline::Interpolation::catmull_rom;
  spline::KeyTrack track_;
  std::vector<HistoryStep> undo_stack_;
  std::vector<HistoryStep> redo_stack_;
  // Where frames come from (detail::FramePath, src/deformer/frame_path.hpp: a knob for tests).
  uint8_t frame_path_ = 0;
  friend struct detail::LayerFramePath;
  std::unique_ptr<EvaluationCache> cache_;
};

}  // namespace pa::deformer
