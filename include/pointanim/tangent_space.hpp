// Per-vertex tangent frames of a deformed surface (the thesis's method): anchors found once on
// the rest mesh, frames rebuilt every frame from a relaxed copy of the deformed positions.
// Pure: arrays in, arrays out; no I/O, no knowledge of keys or picking.
#pragma once

#include <cstdint>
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
};

// Binds the rest mesh: builds the adjacency and both anchors per vertex. Throws
// std::invalid_argument when positions.size() != topology.vertex_count or a position is not finite.
// Call it qualified (tangent_space::bind): unqualified, argument-dependent lookup prefers
// std::bind for std::vector arguments.
BindData bind(const mesh::Topology& topology, std::span<const Vec3> rest_positions);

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

  uint32_t fallback_total() const { return zero_normal + degenerate_x + isolated; }
};

// Reusable buffers for compute_frames (one per thread evaluating at once). Sized on the first
// call; later calls on the same mesh allocate nothing.
struct Scratch {
  std::vector<Vec3> relaxed;
  std::vector<Vec3> relaxed_next;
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

}  // namespace pa::tangent_space
