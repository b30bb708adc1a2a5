// Basic mesh types shared by every module: topology, CSR adjacency, the surface point
// (a ray hit or a tangent-frame anchor), and area-weighted vertex normals.
// Pure data and pure functions: no I/O, no globals.
#pragma once

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace pa::mesh {

using Vec3 = glm::vec3;

// A polygon mesh's connectivity, as the host gives it, plus its fan triangulation.
// Triangles are the unit every other module speaks in: surface points and the picker's
// BVH both index `triangles`.
struct Topology {
  uint32_t vertex_count = 0;
  std::vector<uint32_t> polygon_offsets;   // polygon p has corners [offsets[p], offsets[p+1])
  std::vector<uint32_t> polygon_indices;   // corner -> vertex
  std::vector<glm::uvec3> triangles;       // fan triangulation of every polygon, polygon order
  std::vector<uint32_t> triangle_polygon;  // triangle -> polygon it came from

  uint32_t polygon_count() const {
    return polygon_offsets.empty() ? 0u : static_cast<uint32_t>(polygon_offsets.size() - 1);
  }
};

// Builds a Topology from polygon sizes and corner indices; throws std::invalid_argument
// naming the polygon when a size is < 3 or an index is >= vertex_count (or when the sizes do
// not add up to the number of indices). A polygon may repeat a vertex: it is kept (its zero-area
// fan triangles are handled as degenerate geometry downstream).
Topology make_topology(uint32_t vertex_count, std::span<const uint32_t> polygon_sizes,
                       std::span<const uint32_t> polygon_indices);

// Convenience: a Topology from a triangle list (three indices per triangle).
Topology make_triangle_topology(uint32_t vertex_count, std::span<const uint32_t> triangle_indices);

// 64-bit FNV-1a fingerprint of vertex count, polygon sizes and indices (in that order, each as
// 4 little-endian bytes): equal topologies have equal fingerprints; used to refuse a layer saved
// on another mesh.
uint64_t topology_fingerprint(const Topology& topology);

// Compressed-sparse-row adjacency, built once at bind (with OpenMesh) and read per frame.
struct Adjacency {
  // 1-ring vertex neighbours of v: neighbours[neighbour_offsets[v] .. neighbour_offsets[v+1]),
  // each neighbour once, in ascending index order (deterministic sums).
  std::vector<uint32_t> neighbour_offsets;
  std::vector<uint32_t> neighbours;
  // Triangles incident to v, ascending: vertex_triangles[triangle_offsets[v] .. [v+1]).
  std::vector<uint32_t> triangle_offsets;
  std::vector<uint32_t> vertex_triangles;
  // Per vertex: 1 when it lies on a boundary or is non-manifold (OpenMesh's view), is a corner
  // of a refused face, or has no polygon at all.
  std::vector<uint8_t> irregular;
  uint32_t boundary_vertex_count = 0;  // vertices on a boundary of the faces OpenMesh accepted
  uint32_t non_manifold_count = 0;     // faces OpenMesh refused (complex edges), kept in CSR anyway

  std::span<const uint32_t> ring(uint32_t v) const {
    return {neighbours.data() + neighbour_offsets[v], neighbours.data() + neighbour_offsets[v + 1]};
  }
  std::span<const uint32_t> incident_triangles(uint32_t v) const {
    return {vertex_triangles.data() + triangle_offsets[v],
            vertex_triangles.data() + triangle_offsets[v + 1]};
  }
};

// Builds the CSR adjacency of `topology` (OpenMesh for the half-edge view; faces it cannot
// insert, such as non-manifold fans, still contribute their edges to the CSR arrays).
Adjacency build_adjacency(const Topology& topology);

// A point on the surface: triangle index and barycentric coordinates (u, v) in Embree's
// convention: p = (1-u-v) * A + u * B + v * C for triangle (A, B, C).
struct SurfacePoint {
  uint32_t triangle = 0;
  float u = 0.0f;
  float v = 0.0f;
};

// SurfacePoint::triangle of "no point" (e.g. the anchor of a vertex without triangles).
inline constexpr uint32_t no_triangle = 0xFFFFFFFFu;

// Interpolates per-vertex positions at a surface point; throws std::out_of_range when the
// triangle or one of its vertices is out of range.
Vec3 interpolate(const Topology& topology, const SurfacePoint& point,
                 std::span<const Vec3> positions);

// The triangle corner of `point` nearest to it in `positions`.
uint32_t nearest_vertex(const Topology& topology, const SurfacePoint& point,
                        std::span<const Vec3> positions);

// Area-weighted vertex normals (sum of incident triangle cross products, normalised); a vertex
// whose sum vanishes gets (0,0,0). Returns the number of such vertices. Throws
// std::invalid_argument on mismatched sizes. Bit-identical with any thread count.
uint32_t vertex_normals(const Topology& topology, const Adjacency& adjacency,
                        std::span<const Vec3> positions, std::span<Vec3> normals);

// v / |v|, or (0,0,0) when v is zero, not finite, or too small to normalise (largest
// component below FLT_MIN). Vectors outside [2^-60, 2^60] are scaled by their largest component
// first, so tiny but normal-range vectors do not underflow. Inline: it sits in every per-vertex
// loop.
inline Vec3 normalize_or_zero(Vec3 v) {
  if (!(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z))) {
    return Vec3(0.0f);
  }
  const float largest = std::max(std::fabs(v.x), std::max(std::fabs(v.y), std::fabs(v.z)));
  if (!(largest >= FLT_MIN)) {
    return Vec3(0.0f);
  }
  constexpr float small = 0x1p-60f, large = 0x1p60f;  // squares stay in float range
  if (!(largest >= small && largest <= large)) {
    v *= 1.0f / largest;
  }
  return v * (1.0f / std::sqrt(glm::dot(v, v)));
}

// cross(B - A, C - A) of triangle (A, B, C): its normal scaled by twice its area.
inline Vec3 triangle_cross(const Topology& topology, const Vec3* positions, uint32_t triangle) {
  const glm::uvec3 tri = topology.triangles[triangle];
  return glm::cross(positions[tri.y] - positions[tri.x], positions[tri.z] - positions[tri.x]);
}

// The area-weighted normal of vertex v: the sum of its incident triangles' crosses in
// ascending triangle order, normalised with normalize_or_zero. vertex_normals and the
// per-frame code both use it, so they agree bit for bit.
inline Vec3 vertex_normal(const Topology& topology, const Adjacency& adjacency,
                          const Vec3* positions, uint32_t v) {
  Vec3 sum(0.0f);
  for (uint32_t k = adjacency.triangle_offsets[v]; k < adjacency.triangle_offsets[v + 1]; ++k) {
    sum += triangle_cross(topology, positions, adjacency.vertex_triangles[k]);
  }
  return normalize_or_zero(sum);
}

}  // namespace pa::mesh
