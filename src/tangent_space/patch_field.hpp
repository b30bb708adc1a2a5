// The fold guard (private to the module): a rotation field fitted every frame on patches wider
// than a fold, and the rule that holds each vertex's frame near it (docs/tangent-space.md).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include <pointanim/tangent_space.hpp>

#include "fit_lanes.hpp"
#include "guard_lanes.hpp"

namespace pa::tangent_space::detail {

// Per cluster per frame: its own best rotation (w, x, y, z), its rigidity weight, that weight to
// the 8th power, and two unused floats (a state is 32 bytes).
inline constexpr size_t state_stride = 8;
// Per cluster per frame: its patch rotation (w, x, y, z; w = 2 when it has none).
inline constexpr size_t rotation_stride = 4;

// Entries after the last patch (zeros), so that the patch mean can read eight at a time.
inline constexpr size_t patch_padding = 8;

// Guard angles (degrees): a frame within `guard_inner_degrees` of its patch frame is kept as the
// relaxed surface gives it; beyond, it is turned back toward the patch frame, fully from
// `guard_outer_degrees` on, so that it never leaves the patch frame by more than about 6.4
// degrees (a frame that folded with the surface cannot pull the offset with it, and a frame that
// lags a fast-turning joint is carried along with the skeleton's patch).
inline constexpr float guard_inner_degrees = 3.0f;
inline constexpr float guard_outer_degrees = 20.0f;

// Bind-time data: clusters of nearby (welded) vertices, each with a patch of nearby clusters,
// and for every vertex the clusters its rotation blends and its rest frame.
struct PatchField {
  uint32_t vertex_count = 0;
  uint32_t cluster_count = 0;
  // Cluster c holds members[member_offsets[c] .. [c + 1]) ascending; member_rest[k] is the rest
  // position of members[k] relative to its cluster's rest centroid.
  std::vector<uint32_t> member_offsets;
  std::vector<uint32_t> members;
  std::vector<Vec3> member_rest;
  std::vector<double> rest_spread;  // per cluster: sum of |member_rest|^2
  // Patch of cluster c: patch_clusters[patch_offsets[c] .. [c + 1]) (c itself first), each with
  // its distance weight; both arrays end with patch_padding unused entries.
  std::vector<uint32_t> patch_offsets;
  std::vector<uint32_t> patch_clusters;
  std::vector<float> patch_weights;
  // Per vertex: guard_blend_slots clusters and weights at blend_clusters/weights[slots v ..]
  // (its own cluster first; unused slots name cluster_count, the zero rotation after the last
  // cluster's, with weight 0; all unused for a vertex that takes another's frame or has no
  // triangle) and its rest frame.
  std::vector<uint32_t> blend_clusters;
  std::vector<float> blend_weights;
  std::vector<glm::quat> rest_frame;

  size_t bytes() const;
};

// The skin a bind was given as a hint of what moves as one (BindOptions::skin_*); influences 0
// for none.
struct SkinHint {
  uint32_t influences = 0;
  std::span<const uint32_t> joints;
  std::span<const float> weights;
};
inline SkinHint skin_hint(const BindOptions& options) {
  return {options.skin_influences, options.skin_joints, options.skin_weights};
}

// Builds the field on the welded topology of a bind and its full adjacency (small pieces' rings
// not emptied) from the rest positions and the frames compute_frames gives at rest.
PatchField build_patch_field(const mesh::Topology& frame_topology, const mesh::Adjacency& adjacency,
                             const BindData& bind_data, std::span<const Vec3> rest,
                             std::span<const Frame> rest_frames, const SkinHint& skin = {});

// The topology a bind's frames are built on: its welded topology, or the caller's.
inline const mesh::Topology& frame_topology(const mesh::Topology& topology,
                                            const BindData& bind_data) {
  return bind_data.welded_topology ? *bind_data.welded_topology : topology;
}

// Per-frame: the sums of `clusters` (all when null) and then the rotations of `rotated` (all when
// null) into the scratch (sized by the caller: cluster_states state_stride per cluster,
// rotations rotation_stride).
void compute_cluster_rotations(const PatchField& field, std::span<const Vec3> deformed,
                               const std::vector<uint32_t>* sum_clusters,
                               const std::vector<uint32_t>* rotated_clusters, Scratch& scratch);

// What the guard did to one frame.
enum class GuardAction : uint8_t { kept, turned, replaced };

// Holds `frame` (the relaxed-surface frame of vertex v) near v's patch frame.
GuardAction guard_frame(const PatchField& field, const float* rotations, uint32_t v, Frame& frame);

// The arrays guard_frames8 (guard_lanes.hpp) reads, for this frame's cluster rotations.
GuardView guard_view(const PatchField& field, const float* rotations);

// The rotation (rest to deformed) of a weighted point cloud's cross-covariance
// M = sum rest_i deformed_i^T (Horn's quaternion, largest eigenvector found as QCP does); false
// when the cloud does not determine one.
bool fit_rotation(const double m[3][3], glm::dquat& out);
// The same, also giving the largest eigenvalue of Horn's matrix (the fit's score); a positive
// upper_bound of that eigenvalue (e.g. half the two clouds' centred sums of squares) speeds it.
bool fit_rotation(const double m[3][3], glm::dquat& out, double& lambda, double upper_bound = 0.0);

}  // namespace pa::tangent_space::detail
