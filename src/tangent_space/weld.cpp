// Welds (vertices that share a rest position and move together are one surface point) and small
// pieces (left unrelaxed so that they keep a valid frame).
#include "weld.hpp"

#include <algorithm>
#include <bit>
#include <numeric>

namespace pa::tangent_space::detail {

namespace {

uint32_t bits_of(float value) {
  return value == 0.0f ? 0u : std::bit_cast<uint32_t>(value);  // +0 and -0 weld
}

}  // namespace

std::vector<uint32_t> weld_representatives(std::span<const Vec3> rest,
                                           std::span<const uint64_t> keys) {
  const auto n = static_cast<uint32_t>(rest.size());
  struct Entry {
    uint32_t x, y, z;
    uint64_t key;
    uint32_t vertex;
  };
  std::vector<Entry> entries(n);
  for (uint32_t v = 0; v < n; ++v) {
    entries[v] = Entry{bits_of(rest[v].x), bits_of(rest[v].y), bits_of(rest[v].z),
                       keys.empty() ? 0u : keys[v], v};
  }
  auto same = [](const Entry& a, const Entry& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z && a.key == b.key;
  };
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    if (a.x != b.x)
      return a.x < b.x;
    if (a.y != b.y)
      return a.y < b.y;
    if (a.z != b.z)
      return a.z < b.z;
    if (a.key != b.key)
      return a.key < b.key;
    return a.vertex < b.vertex;
  });
  std::vector<uint32_t> representative(n);
  for (uint32_t i = 0; i < n;) {
    uint32_t j = i + 1;
    while (j < n && same(entries[i], entries[j]))
      ++j;
    for (uint32_t k = i; k < j; ++k)
      representative[entries[k].vertex] = entries[i].vertex;  // the lowest index: sorted first
    i = j;
  }
  return representative;
}

mesh::Topology welded_topology(const mesh::Topology& topology,
                               std::span<const uint32_t> representative) {
  mesh::Topology welded = topology;
  for (uint32_t& corner : welded.polygon_indices)
    corner = representative[corner];
  for (glm::uvec3& tri : welded.triangles)
    tri = glm::uvec3(representative[tri.x], representative[tri.y], representative[tri.z]);
  return welded;
}

uint32_t unlink_small_pieces(mesh::Adjacency& adjacency) {
  const auto n = static_cast<uint32_t>(adjacency.neighbour_offsets.size() - 1);
  constexpr uint32_t none = 0xFFFFFFFFu;
  std::vector<uint32_t> piece(n, none);
  std::vector<uint32_t> piece_size;
  std::vector<uint32_t> queue;
  for (uint32_t v = 0; v < n; ++v) {
    if (piece[v] != none || adjacency.ring(v).empty())
      continue;
    const auto id = static_cast<uint32_t>(piece_size.size());
    queue.assign(1, v);
    piece[v] = id;
    for (size_t head = 0; head < queue.size(); ++head) {
      for (const uint32_t w : adjacency.ring(queue[head])) {
        if (piece[w] == none) {
          piece[w] = id;
          queue.push_back(w);
        }
      }
    }
    piece_size.push_back(static_cast<uint32_t>(queue.size()));
  }
  uint32_t unlinked = 0;
  std::vector<uint32_t> offsets(n + size_t{1}, 0u);
  std::vector<uint32_t> neighbours;
  neighbours.reserve(adjacency.neighbours.size());
  for (uint32_t v = 0; v < n; ++v) {
    const bool small = piece[v] != none && piece_size[piece[v]] < small_piece_vertices;
    if (small) {
      ++unlinked;
    } else {
      const auto ring = adjacency.ring(v);
      neighbours.insert(neighbours.end(), ring.begin(), ring.end());
    }
    offsets[v + 1] = static_cast<uint32_t>(neighbours.size());
  }
  if (unlinked > 0) {
    adjacency.neighbour_offsets = std::move(offsets);
    adjacency.neighbours = std::move(neighbours);
  }
  return unlinked;
}

}  // namespace pa::tangent_space::detail
