// Per-vertex tangent frames of a deformed surface (the thesis's method): anchors found once on
// the rest mesh, frames rebuilt every frame from a relaxed copy of the deformed positions.
// Pure: arrays in, arrays out; no I/O, no knowledge of keys or picking.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include <pointanim/mesh.hpp>

namespace pa::tangent_space {

using Vec3 = glm::vec3;

// Laplacian relax of the private copy the frames are built on. Defaults are documented in
// docs/tangent-space.md; iterations = 0 disables relaxing.
struct RelaxSettings {
  uint32_t iterations = 10;  // at most max_relax_iterations
  float strength = 0.5f;     // each pass moves a vertex this fraction toward its 1-ring mean, [0,1]
};

// More passes than this are refused as a settings error (a typo, not a wish).
inline constexpr uint32_t max_relax_iterations = 1000;

// An anchor evaluated as weights[0]*P[vertices[0]] + weights[1]*P[vertices[1]] +
// weights[2]*P[vertices[2]] (the flat form of a mesh::SurfacePoint, so per-frame code needs no
// triangle lookup).
struct Anchor {
  uint32_t vertices[3] = {0, 0, 0};
  float weights[3] = {1.0f, 0.0f, 0.0f};
};

// Why a vertex fell back to a defined construction instead of the plain anchor method
// (docs/tangent-space.md lists every fallback).
enum class Fallback : uint8_t {
  none = 0,
  no_triangles = 1,     // isolated vertex: frame is the world axes
  degenerate_ring = 2,  // zero-area 1-ring, or no axis gave distinct anchors: the anchors are
                        // the edge to a neighbour (or the vertex itself when it has none)
  other_axis = 3,       // the longest flattened axis gave coinciding anchors, a shorter one did not
};

namespace detail {
// The fold guard's bind-time data (clusters, patches, rest frames): private to the module
// (src/tangent_space/patch_field.hpp).
struct PatchField;
// The runs a relax pass walks, of a bind (every vertex) and of a region's passes: private to the
// module (src/tangent_space/runs.hpp).
struct RelaxRuns;
struct RegionPasses;
}  // namespace detail

// A piece (connected part of the welded mesh) with fewer vertices than this is not relaxed: ten
// passes would shrink it into rounding noise (a lone triangle by 0.25^10).
inline constexpr uint32_t small_piece_vertices = 64;

// How bind models the surface (docs/tangent-space.md, "Welds, small pieces and the fold guard").
// The defaults are the current method; legacy() is the thesis's method alone, which layer files
// of version 1 were made with.
struct BindOptions {
  bool with_surface_points = true;  // fill BindData::anchor_*_points (inspection only)
  // Vertices with bitwise equal rest positions (and equal weld keys) are one surface point.
  bool weld = true;
  // Empty, or one key per vertex saying what moves together (e.g. a hash of the skin's joints and
  // weights): only vertices with equal keys weld. Empty: position alone decides.
  std::span<const uint64_t> weld_keys;
  // Empty, or the skin as a hint of what moves as one: `skin_influences` joints per vertex
  // (skin_joints and skin_weights hold vertex_count * skin_influences). The fold guard's
  // clusters then hold one dominant joint each, and a patch weighs its clusters by the skin they
  // share with it, so that a small limb's patch is not the body's (docs/tangent-space.md).
  uint32_t skin_influences = 0;
  std::span<const uint32_t> skin_joints;
  std::span<const float> skin_weights;
  bool keep_small_pieces = true;  // pieces below small_piece_vertices are not relaxed
  // Frames are held near the rotation of a wider patch where the relaxed surface folds.
  bool fold_guard = true;
  RelaxSettings rest_relax;  // the relax the fold guard's rest frames are built with

  static BindOptions legacy() {
    BindOptions options;
    options.weld = false;
    options.keep_small_pieces = false;
    options.fold_guard = false;
    return options;
  }
};

// Everything bound once per topology + rest pose.
struct BindData {
  uint32_t vertex_count = 0;
  uint32_t triangle_count = 0;  // of the topology bound (checked by compute_frames)
  // The vertex nearest the centre of the rest mesh's bounding box: the relaxed copy is kept
  // relative to its deformed position (a local origin that moves with the mesh) for precision.
  uint32_t origin_vertex = 0;
  mesh::Adjacency adjacency;
  std::vector<Anchor> anchor_positive;  // closest point to the end of the longest flattened axis
  std::vector<Anchor> anchor_negative;  // closest point to the end of its negation
  // The same, as surface points (triangle == mesh::no_triangle for Fallback::no_triangles).
  std::vector<mesh::SurfacePoint> anchor_positive_points;
  std::vector<mesh::SurfacePoint> anchor_negative_points;
  std::vector<Fallback> fallback;
  uint32_t fallback_count = 0;  // vertices whose fallback != none
  // Every vertex as runs, ascending (what a relax pass over the whole mesh walks).
  std::shared_ptr<const detail::RelaxRuns> relax_runs;

  // Weld: weld_representative[v] is the lowest index of v's weld group (v itself when alone);
  // empty when no two vertices weld. welded_topology is the topology with every corner replaced
  // by its representative (null without welds): adjacency, anchors and frames are of it, and a
  // vertex that is not its own representative takes its representative's frame.
  std::vector<uint32_t> weld_representative;
  uint32_t welded_vertex_count = 0;  // vertices that are not their own representative
  std::shared_ptr<const mesh::Topology> welded_topology;
  uint32_t small_piece_vertex_count = 0;  // vertices of pieces left unrelaxed (their rings empty)
  // The fold guard (null when bound without it).
  std::shared_ptr<const detail::PatchField> patch_field;
  RelaxSettings rest_relax;  // what the fold guard's rest frames were built with

  // The vertex whose frame v takes (its weld representative).
  uint32_t frame_vertex(uint32_t v) const {
    return weld_representative.empty() ? v : weld_representative[v];
  }
};

// Binds the rest mesh: builds the adjacency and both anchors per vertex. Throws
// std::invalid_argument when positions.size() != topology.vertex_count or a position is not finite.
// Call it qualified (tangent_space::bind): unqualified, argument-dependent lookup prefers
// std::bind for std::vector arguments.
BindData bind(const mesh::Topology& topology, std::span<const Vec3> rest_positions);

// The same; with_surface_points = false leaves anchor_positive_points / anchor_negative_points
// empty (the per-frame code needs only the flat anchors: 24 bytes per vertex less).
BindData bind(const mesh::Topology& topology, std::span<const Vec3> rest_positions,
              bool with_surface_points);

// The same with every option (weld keys must be empty or one per vertex, else
// std::invalid_argument).
BindData bind(const mesh::Topology& topology, std::span<const Vec3> rest_positions,
              const BindOptions& options);

// An orthonormal right-handed frame; M = [x y z] maps tangent-space offsets to world space.
struct Frame {
  Vec3 x{1, 0, 0};
  Vec3 y{0, 1, 0};
  Vec3 z{0, 0, 1};
};

// Counts of what fell back while building one frame's frames (never NaN). The totals
// zero_normal and degenerate_x are split by the fallback that finally gave the axis.
struct FrameStats {
  uint32_t zero_normal = 0;           // relaxed normal vanished: z came from a fallback below
  uint32_t normal_from_deformed = 0;  //   the area-weighted normal of the unrelaxed mesh
  uint32_t normal_from_edges = 0;     //   the cross product of two neighbour edges
  uint32_t normal_from_axis = 0;      //   world +Z
  uint32_t degenerate_x = 0;          // anchor difference vanished or parallel to z:
  uint32_t x_from_edge = 0;           //   the edge to the first neighbour, made orthogonal to z
  uint32_t x_from_perpendicular = 0;  //   the world axis least aligned with z, made orthogonal
  uint32_t isolated = 0;              // vertices without triangles: the world axes
  // Fold guard (not fallbacks): frames turned toward the patch rotation because the local frame
  // left it by more than the guard's inner angle, of which `guard_replaced` by the patch frame.
  uint32_t guard_turned = 0;
  uint32_t guard_replaced = 0;

  uint32_t fallback_total() const { return zero_normal + degenerate_x + isolated; }
};

// M * offset: a tangent-space offset in world space (the arithmetic every evaluation path uses).
inline Vec3 offset_to_world(const Frame& m, Vec3 offset) {
  return m.x * offset.x + m.y * offset.y + m.z * offset.z;
}

// Reusable buffers for compute_frames (one per thread evaluating at once). Sized on the first
// call; later calls on the same mesh allocate nothing.
struct Scratch {
  std::vector<Vec3> relaxed;
  std::vector<Vec3> relaxed_next;
  std::vector<float> cluster_states;     // fold guard: per cluster its rotation and rigidity
  std::vector<float> cluster_rotations;  // fold guard: per cluster a quaternion, w = 2 if invalid
};

// Builds the frame of every vertex from the deformed positions: relax a copy, area-weighted
// normals of it, anchors evaluated on it, x orthogonalised against z, y = z x x.
// Deterministic (no order-dependent sums across vertices), bit-identical with any thread
// count, safe to call concurrently with distinct scratch buffers. Throws std::invalid_argument
// on mismatched sizes or relax settings outside their range; non-finite positions are not an
// error but end in counted fallbacks (frames stay finite).
FrameStats compute_frames(const mesh::Topology& topology, const BindData& bind_data,
                          const RelaxSettings& relax, std::span<const Vec3> deformed,
                          std::span<Frame> frames, Scratch& scratch);

// ---- Sparse evaluation: the frames of some vertices only

// What compute_frames_at needs to build the frames of a set of target vertices without relaxing
// the whole mesh. A frame reads the relaxed copy on the vertex's incident triangles (and, in the
// edge fallback, on its neighbours' incident triangles): two triangle rings around the targets.
// Each relax pass reads one edge ring more than it writes, so pass p of k relaxes those rings
// grown by k - 1 - p edge rings. A pass that would cover most of the mesh relaxes every vertex
// instead (streaming is cheaper than indexing); that changes no value. Built once per target set
// (build_region) and reused every frame; the frames are the same bits as compute_frames gives.
struct Region {
  uint32_t vertex_count = 0;    // of the mesh it was built on
  uint32_t triangle_count = 0;  //
  uint32_t iterations = 0;      // relax passes it was built for
  // The targets it was built for: their number and a checksum of their indices (compute_frames_at
  // refuses other targets).
  uint32_t target_count = 0;
  uint64_t target_checksum = 0;
  // The vertices each relax pass computes (null: no pass).
  std::shared_ptr<const detail::RegionPasses> passes;
  // Fold guard: the clusters whose rotations the targets blend, and those whose sums these
  // rotations read, ascending (empty without a guard).
  std::vector<uint32_t> guard_clusters;
  std::vector<uint32_t> guard_sum_clusters;

  // Relax passes it holds (its iterations, or 0).
  uint32_t pass_count() const;
  // Whether pass p relaxes every vertex.
  bool pass_is_dense(uint32_t pass) const;
  // The vertices pass p relaxes, ascending (empty for a dense pass): for inspection and tests.
  std::vector<uint32_t> pass_vertices(uint32_t pass) const;
  // Vertex updates of pass p (a dense pass counts every vertex).
  uint64_t pass_updates(uint32_t pass) const;
  // Vertex updates of all passes together: the relax cost.
  uint64_t relaxed_vertex_updates() const;
  // Heap bytes the region holds.
  size_t bytes() const;
};

// The region of `targets` (strictly ascending vertex indices) for `iterations` relax passes.
// Throws std::invalid_argument when the bind data does not belong to the topology, a target is
// out of range or the targets are not strictly ascending, or iterations > max_relax_iterations.
Region build_region(const mesh::Topology& topology, const BindData& bind_data, uint32_t iterations,
                    std::span<const uint32_t> targets);

// The frames of `targets` only: frames[i] is the frame of targets[i], the same bits as
// compute_frames gives it. `region` must come from build_region with these targets and
// relax.iterations (else std::invalid_argument). The counts in FrameStats cover the targets only.
// Like compute_frames: deterministic, bit-identical with any thread count, allocation-free after
// the first call with the same scratch.
FrameStats compute_frames_at(const mesh::Topology& topology, const BindData& bind_data,
                             const RelaxSettings& relax, const Region& region,
                             std::span<const uint32_t> targets, std::span<const Vec3> deformed,
                             std::span<Frame> frames, Scratch& scratch);

// displayed[targets[i]] = deformed[targets[i]] + M * offsets[i], with M the frame
// compute_frames_at would give targets[i], without storing the frames (the per-frame step of a
// point-animation layer). Other vertices of `displayed` are not touched. `displayed` must not be
// `deformed` (frames read the deformed neighbours while offsets are being added): that is
// std::invalid_argument; compute the frames first for in-place work. Otherwise the same checks
// and guarantees as compute_frames_at.
FrameStats add_offsets_at(const mesh::Topology& topology, const BindData& bind_data,
                          const RelaxSettings& relax, const Region& region,
                          std::span<const uint32_t> targets, std::span<const Vec3> offsets,
                          std::span<const Vec3> deformed, std::span<Vec3> displayed,
                          Scratch& scratch);

// Heap bytes of the bind data (adjacency, anchors, fallbacks) and of a scratch.
size_t bind_data_bytes(const BindData& bind_data);
size_t scratch_bytes(const Scratch& scratch);

}  // namespace pa::tangent_space
