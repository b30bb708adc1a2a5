// Topology construction (validation + fan triangulation) and its fingerprint.
#include <limits>
#include <stdexcept>
#include <string>

#include <pointanim/mesh.hpp>

namespace pa::mesh {

Topology make_topology(uint32_t vertex_count, std::span<const uint32_t> polygon_sizes,
                       std::span<const uint32_t> polygon_indices) {
  uint64_t corner_total = 0;
  uint64_t triangle_total = 0;
  for (size_t p = 0; p < polygon_sizes.size(); ++p) {
    if (polygon_sizes[p] < 3) {
      throw std::invalid_argument("polygon " + std::to_string(p) + " has " +
                                  std::to_string(polygon_sizes[p]) +
                                  " corners; a polygon needs at least 3");
    }
    corner_total += polygon_sizes[p];
    triangle_total += polygon_sizes[p] - 2;
  }
  if (corner_total != polygon_indices.size()) {
    throw std::invalid_argument("polygon sizes add up to " + std::to_string(corner_total) +
                                " corners but " + std::to_string(polygon_indices.size()) +
                                " corner indices were given");
  }
  // Offsets and triangle indices are 32-bit: refuse what they cannot address.
  constexpr uint64_t limit = std::numeric_limits<uint32_t>::max();
  if (corner_total > limit || triangle_total > limit || polygon_sizes.size() >= limit) {
    throw std::invalid_argument("mesh too large: " + std::to_string(polygon_sizes.size()) +
                                " polygons, " + std::to_string(corner_total) +
                                " corners (32-bit indices)");
  }

  Topology topology;
  topology.vertex_count = vertex_count;
  topology.polygon_offsets.resize(polygon_sizes.size() + 1);
  topology.polygon_indices.assign(polygon_indices.begin(), polygon_indices.end());
  topology.triangles.reserve(static_cast<size_t>(triangle_total));
  topology.triangle_polygon.reserve(static_cast<size_t>(triangle_total));

  uint32_t offset = 0;
  for (size_t p = 0; p < polygon_sizes.size(); ++p) {
    topology.polygon_offsets[p] = offset;
    const uint32_t size = polygon_sizes[p];
    for (uint32_t c = 0; c < size; ++c) {
      const uint32_t index = polygon_indices[offset + c];
      if (index >= vertex_count) {
        throw std::invalid_argument("polygon " + std::to_string(p) + ", corner " +
                                    std::to_string(c) + ": vertex index " + std::to_string(index) +
                                    " is out of range (vertex count " +
                                    std::to_string(vertex_count) + ")");
      }
    }
    // Fan from the first corner: (c0, c_i, c_i+1), in polygon order.
    const uint32_t first = polygon_indices[offset];
    for (uint32_t c = 1; c + 1 < size; ++c) {
      topology.triangles.emplace_back(first, polygon_indices[offset + c],
                                      polygon_indices[offset + c + 1]);
      topology.triangle_polygon.push_back(static_cast<uint32_t>(p));
    }
    offset += size;
  }
  topology.polygon_offsets[polygon_sizes.size()] = offset;
  return topology;
}

Topology make_triangle_topology(uint32_t vertex_count, std::span<const uint32_t> triangle_indices) {
  if (triangle_indices.size() % 3 != 0) {
    throw std::invalid_argument("triangle list has " + std::to_string(triangle_indices.size()) +
                                " indices, not a multiple of 3");
  }
  const std::vector<uint32_t> sizes(triangle_indices.size() / 3, 3u);
  return make_topology(vertex_count, sizes, triangle_indices);
}

namespace {

constexpr uint64_t fnv_offset_basis = 0xcbf29ce484222325ull;
constexpr uint64_t fnv_prime = 0x100000001b3ull;

// Feeds the 4 little-endian bytes of `value` (independent of the host's byte order).
uint64_t fnv1a_u32(uint64_t hash, uint32_t value) {
  for (int byte = 0; byte < 4; ++byte) {
    hash ^= (value >> (8 * byte)) & 0xFFu;
    hash *= fnv_prime;
  }
  return hash;
}

}  // namespace

uint64_t topology_fingerprint(const Topology& topology) {
  uint64_t hash = fnv1a_u32(fnv_offset_basis, topology.vertex_count);
  const uint32_t polygons = topology.polygon_count();
  for (uint32_t p = 0; p < polygons; ++p) {
    hash = fnv1a_u32(hash, topology.polygon_offsets[p + 1] - topology.polygon_offsets[p]);
  }
  for (const uint32_t index : topology.polygon_indices) {
    hash = fnv1a_u32(hash, index);
  }
  return hash;
}

}  // namespace pa::mesh
