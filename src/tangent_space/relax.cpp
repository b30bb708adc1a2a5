// Jacobi Laplacian relax: double-buffered, every vertex reads only the previous pass, so the
// result does not depend on how the vertices are split across threads, nor on which other
// vertices a pass computes (a region's pass gives its vertices the same bits as a full pass).
#include "relax.hpp"

#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

namespace pa::tangent_space {

namespace {

constexpr uint32_t relax_grain = 8192;

// One vertex of one pass. Sums differences q - p rather than positions so that a far-away mesh
// (large coordinates) keeps the precision of its edge lengths. `origin` is subtracted on the way
// (the first pass moves into local coordinates; later passes get 0).
inline Vec3 relax_vertex(const uint32_t* __restrict offsets, const uint32_t* __restrict neighbours,
                         const Vec3* __restrict source, float strength, Vec3 origin, uint32_t v) {
  const uint32_t first = offsets[v];
  const uint32_t last = offsets[v + 1];
  const Vec3 p = source[v];
  if (first == last) {
    return p - origin;
  }
  float dx = 0.0f, dy = 0.0f, dz = 0.0f;
  for (uint32_t k = first; k < last; ++k) {
    const Vec3 q = source[neighbours[k]];
    dx += q.x - p.x;
    dy += q.y - p.y;
    dz += q.z - p.z;
  }
  const float step = strength / static_cast<float>(last - first);
  return Vec3((p.x - origin.x) + step * dx, (p.y - origin.y) + step * dy,
              (p.z - origin.z) + step * dz);
}

void relax_range(const uint32_t* __restrict offsets, const uint32_t* __restrict neighbours,
                 const Vec3* __restrict source, Vec3* __restrict target, float strength,
                 Vec3 origin, uint32_t begin, uint32_t end) {
  for (uint32_t v = begin; v < end; ++v) {
    target[v] = relax_vertex(offsets, neighbours, source, strength, origin, v);
  }
}

void relax_list(const uint32_t* __restrict offsets, const uint32_t* __restrict neighbours,
                const Vec3* __restrict source, Vec3* __restrict target, float strength, Vec3 origin,
                const uint32_t* __restrict vertices, uint32_t begin, uint32_t end) {
  for (uint32_t i = begin; i < end; ++i) {
    const uint32_t v = vertices[i];
    target[v] = relax_vertex(offsets, neighbours, source, strength, origin, v);
  }
}

Vec3 local_origin(uint32_t origin_vertex, std::span<const Vec3> deformed) {
  auto finite = [](Vec3 p) {
    return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
  };
  if (origin_vertex < deformed.size() && finite(deformed[origin_vertex])) {
    return deformed[origin_vertex];
  }
  for (const Vec3 p : deformed) {
    if (finite(p)) {
      return p;
    }
  }
  return Vec3(0.0f);
}

}  // namespace

std::span<const Vec3> relax_positions(const mesh::Adjacency& adjacency, const RelaxSettings& relax,
                                      uint32_t origin_vertex, const Region* region,
                                      std::span<const Vec3> deformed, Scratch& scratch) {
  if (relax.iterations == 0) {
    return deformed;
  }
  const auto n = static_cast<uint32_t>(deformed.size());
  Vec3 origin = local_origin(origin_vertex, deformed);
  const uint32_t* offsets = adjacency.neighbour_offsets.data();
  const uint32_t* neighbours = adjacency.neighbours.data();
  const Vec3* source = deformed.data();
  Vec3* target = scratch.relaxed.data();
  Vec3* spare = scratch.relaxed_next.data();
  const float strength = relax.strength;
  for (uint32_t pass = 0; pass < relax.iterations; ++pass) {
    if (region == nullptr || region->pass_dense[pass] != 0) {
      tbb::parallel_for(
          tbb::blocked_range<uint32_t>(0, n, relax_grain),
          [=](const tbb::blocked_range<uint32_t>& range) {
            relax_range(offsets, neighbours, source, target, strength, origin, range.begin(),
                        range.end());
          },
          tbb::static_partitioner());
    } else {
      const uint32_t* vertices = region->pass_vertices.data();
      tbb::parallel_for(
          tbb::blocked_range<uint32_t>(region->pass_offsets[pass], region->pass_offsets[pass + 1],
                                       relax_grain),
          [=](const tbb::blocked_range<uint32_t>& range) {
            relax_list(offsets, neighbours, source, target, strength, origin, vertices,
                       range.begin(), range.end());
          },
          tbb::static_partitioner());
    }
    source = target;
    std::swap(target, spare);
    origin = Vec3(0.0f);
  }
  return {source, n};
}

}  // namespace pa::tangent_space
