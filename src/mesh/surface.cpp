// Surface points (interpolation, nearest corner) and area-weighted vertex normals.
#include <atomic>
#include <stdexcept>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <pointanim/mesh.hpp>

namespace pa::mesh {

namespace {

glm::uvec3 checked_triangle(const Topology& topology, const SurfacePoint& point,
                            size_t position_count) {
  if (point.triangle >= topology.triangles.size()) {
    throw std::out_of_range("surface point: triangle " + std::to_string(point.triangle) +
                            " is out of range (" + std::to_string(topology.triangles.size()) +
                            " triangles)");
  }
  const glm::uvec3 tri = topology.triangles[point.triangle];
  if (tri.x >= position_count || tri.y >= position_count || tri.z >= position_count) {
    throw std::out_of_range("surface point: triangle " + std::to_string(point.triangle) +
                            " indexes past the " + std::to_string(position_count) +
                            " positions given");
  }
  return tri;
}

constexpr size_t grain = 2048;

}  // namespace

Vec3 interpolate(const Topology& topology, const SurfacePoint& point,
                 std::span<const Vec3> positions) {
  const glm::uvec3 tri = checked_triangle(topology, point, positions.size());
  return (1.0f - point.u - point.v) * positions[tri.x] + point.u * positions[tri.y] +
         point.v * positions[tri.z];
}

uint32_t nearest_vertex(const Topology& topology, const SurfacePoint& point,
                        std::span<const Vec3> positions) {
  const glm::uvec3 tri = checked_triangle(topology, point, positions.size());
  const Vec3 p = interpolate(topology, point, positions);
  uint32_t best = tri.x;
  float best_distance = glm::dot(positions[tri.x] - p, positions[tri.x] - p);
  for (const uint32_t corner : {tri.y, tri.z}) {
    const float distance = glm::dot(positions[corner] - p, positions[corner] - p);
    if (distance < best_distance) {  // ties keep the earlier corner
      best = corner;
      best_distance = distance;
    }
  }
  return best;
}

uint32_t vertex_normals(const Topology& topology, const Adjacency& adjacency,
                        std::span<const Vec3> positions, std::span<Vec3> normals) {
  if (normals.size() != topology.vertex_count ||
      adjacency.triangle_offsets.size() != size_t{topology.vertex_count} + 1) {
    throw std::invalid_argument(
        "vertex_normals: " + std::to_string(normals.size()) + " outputs and an adjacency of " +
        std::to_string(adjacency.triangle_offsets.size()) + " offsets for a mesh of " +
        std::to_string(topology.vertex_count) + " vertices");
  }
  if (positions.size() != topology.vertex_count) {
    throw std::invalid_argument("vertex_normals: " + std::to_string(positions.size()) +
                                " positions for a mesh of " +
                                std::to_string(topology.vertex_count) + " vertices");
  }
  const Vec3* p = positions.data();
  std::atomic<uint32_t> zero_count{0};
  tbb::parallel_for(
      tbb::blocked_range<uint32_t>(0, topology.vertex_count, grain),
      [&](const tbb::blocked_range<uint32_t>& range) {
        uint32_t zeros = 0;  // an integer count: the same total whatever the partition
        for (uint32_t v = range.begin(); v != range.end(); ++v) {
          normals[v] = vertex_normal(topology, adjacency, p, v);
          zeros += normals[v] == Vec3(0.0f) ? 1u : 0u;
        }
        zero_count.fetch_add(zeros, std::memory_order_relaxed);
      },
      tbb::static_partitioner());
  return zero_count.load();
}

}  // namespace pa::mesh
