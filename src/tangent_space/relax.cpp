// Jacobi Laplacian relax: double-buffered, every vertex reads only the previous pass, so the
// result does not depend on how the vertices are split across threads.
#include "relax.hpp"

#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

namespace pa::tangent_space {

namespace {

constexpr uint32_t relax_grain = 8192;

// One pass over vertices [begin, end). Sums differences q - p rather than positions so that a
// far-away mesh (large coordinates) keeps the precision of its edge lengths.
// `origin` is subtracted on the way (the first pass moves into local coordinates; later
// passes get 0).
void relax_range(const uint32_t* __restrict offsets, const uint32_t* __restrict neighbours,
                 const Vec3* __restrict source, Vec3* __restrict target, float strength,
                 Vec3 origin, uint32_t begin, uint32_t end) {
  for (uint32_t v = begin; v < end; ++v) {
    const uint32_t first = offsets[v];
    const uint32_t last = offsets[v + 1];
    const Vec3 p = source[v];
    if (first == last) {
      target[v] = p - origin;
      continue;
    }
    float dx = 0.0f, dy = 0.0f, dz = 0.0f;
    for (uint32_t k = first; k < last; ++k) {
      const Vec3 q = source[neighbours[k]];
      dx += q.x - p.x;
      dy += q.y - p.y;
      dz += q.z - p.z;
    }
    const float step = strength / static_cast<float>(last - first);
    target[v] = Vec3((p.x - origin.x) + step * dx, (p.y - origin.y) + step * dy,
                     (p.z - origin.z) + step * dz);
  }
}

}  // namespace

std::span<const Vec3> relax_positions(const mesh::Adjacency& adjacency, const RelaxSettings& relax,
                                      uint32_t origin_vertex, std::span<const Vec3> deformed,
                                      Scratch& scratch) {
  if (relax.iterations == 0) {
    return deformed;
  }
  const auto n = static_cast<uint32_t>(deformed.size());
  auto finite = [](Vec3 p) {
    return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
  };
  Vec3 origin(0.0f);
  if (origin_vertex < n && finite(deformed[origin_vertex])) {
    origin = deformed[origin_vertex];
  } else {
    for (const Vec3 p : deformed) {
      if (finite(p)) {
        origin = p;
        break;
      }
    }
  }
  const uint32_t* offsets = adjacency.neighbour_offsets.data();
  const uint32_t* neighbours = adjacency.neighbours.data();
  const Vec3* source = deformed.data();
  Vec3* target = scratch.relaxed.data();
  Vec3* spare = scratch.relaxed_next.data();
  for (uint32_t pass = 0; pass < relax.iterations; ++pass) {
    tbb::parallel_for(
        tbb::blocked_range<uint32_t>(0, n, relax_grain),
        [=](const tbb::blocked_range<uint32_t>& range) {
          relax_range(offsets, neighbours, source, target, relax.strength, origin, range.begin(),
                      range.end());
        },
        tbb::static_partitioner());
    source = target;
    std::swap(target, spare);
    origin = Vec3(0.0f);
  }
  return {source, n};
}

}  // namespace pa::tangent_space
