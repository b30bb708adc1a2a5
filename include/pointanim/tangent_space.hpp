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
  uint32_t iterations = 10;
  float strength = 0.5f;  // each pass moves a vertex this fraction toward its 1-ring mean, [0,1]
};

// An anchor evaluated as weights[0]*P[vertices[0]] + weights[1]*P[vertices[1]] + weights[2]*P[vertices[2]]
// (the flat form of a mesh::SurfacePoint, so per-frame code needs no triangle lookup).
struct Anchor {
  uint32_t vertices[3] = {0, 0, 0};
  float weights[3] = {1.0f, 0.0f, 0.0f};
};

// Why a vertex fell back to a defined frame instead of the anchor construction.
enum class Fallback : uint8_t {
  none = 0,
  no_triangles = 1,       // isolated vertex: frame is the world axes
  degenerate_ring = 2,    // zero-area 1-ring at bind: anchors replaced by a neighbour edge
};

// Everything bound once per topology + rest pose.
struct BindData {
  uint32_t vertex_count = 0;
  mesh::Adjacency adjacency;
  std::vector<Anchor> anchor_positive;  // closest point to the end of the longest flattened axis
  std::vector<Anchor> anchor_negative;  // closest point to the end of its negation
  std::vector<mesh::SurfacePoint> anchor_positive_points;  // the same, as surface points
  std::vector<mesh::SurfacePoint> anchor_negative_points;
  std::vector<Fallback> fallback;
  uint32_t fallback_count = 0;  // vertices whose fallback != none
};

// Binds the rest mesh: builds the adjacency and both anchors per vertex. Throws
// std::invalid_argument when positions.size() != topology.vertex_count or a position is not finite.
BindData bind(const mesh::Topology& topology, std::span<const Vec3> rest_positions);

// An orthonormal right-handed frame; M = [x y z] maps tangent-space offsets to world space.
struct Frame {
  Vec3 x{1, 0, 0};
  Vec3 y{0, 1, 0};
  Vec3 z{0, 0, 1};
};

// Counts of what fell back while building one frame's frames (never NaN).
struct FrameStats {
  uint32_t zero_normal = 0;      // relaxed and unrelaxed normals both vanished: z from bind data
  uint32_t degenerate_x = 0;     // anchor difference parallel to z: x from a neighbour edge / axis
};

// Reusable buffers for compute_frames (one per thread evaluating at once).
struct Scratch {
  std::vector<Vec3> relaxed;
  std::vector<Vec3> relaxed_next;
  std::vector<Vec3> normals;
};

// Builds the frame of every vertex from the deformed positions: relax a copy, area-weighted
// normals of it, anchors evaluated on it, x orthogonalised against z, y = z x x.
// Deterministic (no order-dependent sums across vertices), safe to call concurrently with
// distinct scratch buffers.
FrameStats compute_frames(const mesh::Topology& topology, const BindData& bind_data,
                          const RelaxSettings& relax, std::span<const Vec3> deformed,
                          std::span<Frame> frames, Scratch& scratch);

}  // namespace pa::tangent_space
