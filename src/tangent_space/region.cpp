// build_region: the vertices each relax pass must compute so that the frames of some target
// vertices come out exactly as a full evaluation gives them (docs/performance.md).
#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <pointanim/tangent_space.hpp>

#include "patch_field.hpp"
#include "region_checks.hpp"
#include "runs.hpp"

namespace pa::tangent_space {

namespace {

// A pass relaxing more than this fraction of the mesh relaxes all of it: streaming every vertex
// costs less than indexing most of them.
constexpr double dense_pass_fraction = 0.6;

constexpr uint32_t unreached = 0xFFFFFFFFu;

void check_targets(const mesh::Topology& topology, std::span<const uint32_t> targets) {
  for (size_t i = 0; i < targets.size(); ++i) {
    if (targets[i] >= topology.vertex_count) {
      throw std::invalid_argument("build_region: target " + std::to_string(i) + " is vertex " +
                                  std::to_string(targets[i]) + ", the mesh has " +
                                  std::to_string(topology.vertex_count));
    }
    if (i > 0 && targets[i] <= targets[i - 1]) {
      throw std::invalid_argument("build_region: targets are not strictly ascending at " +
                                  std::to_string(i) + " (vertex " + std::to_string(targets[i]) +
                                  " after " + std::to_string(targets[i - 1]) + ")");
    }
  }
}

// The clusters the targets' frames blend (and the clusters whose sums their patches read).
void add_guard_clusters(const detail::PatchField& field, const BindData& bind_data,
                        std::span<const uint32_t> targets, Region& region) {
  std::vector<uint8_t> blended(field.cluster_count, 0), summed(field.cluster_count, 0);
  for (const uint32_t t : targets) {
    const uint32_t v = bind_data.frame_vertex(t);
    for (size_t k = size_t{detail::guard_blend_slots} * v, end = k + detail::guard_blend_slots;
         k < end; ++k)
      if (field.blend_clusters[k] != field.cluster_count)
        blended[field.blend_clusters[k]] = 1;
  }
  for (uint32_t c = 0; c < field.cluster_count; ++c) {
    if (blended[c] == 0)
      continue;
    region.guard_clusters.push_back(c);
    for (uint32_t k = field.patch_offsets[c]; k < field.patch_offsets[c + 1]; ++k)
      summed[field.patch_clusters[k]] = 1;
  }
  for (uint32_t c = 0; c < field.cluster_count; ++c)
    if (summed[c] != 0)
      region.guard_sum_clusters.push_back(c);
}

}  // namespace

uint32_t Region::pass_count() const {
  return passes ? static_cast<uint32_t>(passes->pass_dense.size()) : 0u;
}

bool Region::pass_is_dense(uint32_t pass) const {
  return pass < pass_count() && passes->pass_dense[pass] != 0;
}

std::vector<uint32_t> Region::pass_vertices(uint32_t pass) const {
  std::vector<uint32_t> vertices;
  if (pass >= pass_count()) {
    return vertices;
  }
  const detail::RegionPasses& p = *passes;
  for (uint32_t r = p.pass_offsets[pass]; r < p.pass_offsets[pass + 1]; ++r) {
    const VertexRun run = p.pass_runs[r];
    for (uint32_t i = run.begin; i < run.end; ++i) {
      vertices.push_back(run.degree == list_run ? p.pass_list[i] : i);
    }
  }
  return vertices;
}

uint64_t Region::pass_updates(uint32_t pass) const {
  if (pass >= pass_count()) {
    return 0;
  }
  const detail::RegionPasses& p = *passes;
  if (p.pass_dense[pass] != 0) {
    return vertex_count;
  }
  uint64_t total = 0;
  for (uint32_t r = p.pass_offsets[pass]; r < p.pass_offsets[pass + 1]; ++r) {
    total += p.pass_runs[r].end - p.pass_runs[r].begin;
  }
  return total;
}

uint64_t Region::relaxed_vertex_updates() const {
  uint64_t total = 0;
  for (uint32_t pass = 0; pass < pass_count(); ++pass) {
    total += pass_updates(pass);
  }
  return total;
}

size_t Region::bytes() const {
  size_t total = (guard_clusters.capacity() + guard_sum_clusters.capacity()) * sizeof(uint32_t);
  if (passes) {
    total += (passes->pass_offsets.capacity() + passes->pass_list.capacity()) * sizeof(uint32_t) +
             passes->pass_runs.capacity() * sizeof(VertexRun) +
             passes->pass_dense.capacity() * sizeof(uint8_t);
  }
  return total;
}

Region build_region(const mesh::Topology& topology, const BindData& bind_data, uint32_t iterations,
                    std::span<const uint32_t> targets) {
  detail::check_bind_data(topology, bind_data, "build_region");
  if (iterations > max_relax_iterations) {
    throw std::invalid_argument("build_region: " + std::to_string(iterations) +
                                " relax iterations (at most " +
                                std::to_string(max_relax_iterations) + ")");
  }
  check_targets(topology, targets);
  const uint32_t n = topology.vertex_count;
  const mesh::Adjacency& adjacency = bind_data.adjacency;
  const mesh::Topology& frame_topology = detail::frame_topology(topology, bind_data);

  Region region;
  region.vertex_count = n;
  region.triangle_count = static_cast<uint32_t>(topology.triangles.size());
  region.iterations = iterations;
  region.target_count = static_cast<uint32_t>(targets.size());
  region.target_checksum = detail::target_checksum(targets);
  auto passes = std::make_shared<detail::RegionPasses>();
  passes->pass_offsets.assign(1, 0u);
  if (const detail::PatchField* field = bind_data.patch_field.get()) {
    add_guard_clusters(*field, bind_data, targets, region);
  }
  if (iterations == 0) {
    region.passes = std::move(passes);
    return region;  // frames read the deformed positions themselves
  }
  if (targets.size() == n) {
    // Every vertex (strictly ascending below n: exactly 0 .. n-1): every pass is dense.
    passes->pass_dense.assign(iterations, 1);
    passes->pass_offsets.assign(size_t{iterations} + 1, 0u);
    region.passes = std::move(passes);
    return region;
  }

  // level[v]: how many relax passes before the last one still need v (0: the last pass writes
  // it); `reached` lists every vertex with a level, in the order found.
  std::vector<uint32_t> level(n, unreached);
  std::vector<uint32_t> reached;
  auto reach = [&](uint32_t v, uint32_t at) {
    if (level[v] == unreached) {
      level[v] = at;
      reached.push_back(v);
    }
  };
  // The relaxed positions frames read: the corners of the targets' incident triangles (normal,
  // anchors, first-neighbour edge) and of their neighbours' (the edge-normal fallback's sign).
  for (const uint32_t v : targets) {
    reach(bind_data.frame_vertex(v), 0);
  }
  for (int ring = 0; ring < 2; ++ring) {
    const size_t end = reached.size();
    for (size_t i = 0; i < end; ++i) {
      for (const uint32_t t : adjacency.incident_triangles(reached[i])) {
        const glm::uvec3 tri = frame_topology.triangles[t];
        reach(tri.x, 0);
        reach(tri.y, 0);
        reach(tri.z, 0);
      }
    }
  }
  // Each earlier pass also computes the edge ring the next one reads.
  size_t frontier_begin = 0;
  for (uint32_t at = 1; at < iterations; ++at) {
    const size_t frontier_end = reached.size();
    if (frontier_begin == frontier_end) {
      break;  // the region already holds its whole component
    }
    for (size_t i = frontier_begin; i < frontier_end; ++i) {
      for (const uint32_t w : adjacency.ring(reached[i])) {
        reach(w, at);
      }
    }
    frontier_begin = frontier_end;
  }
  std::sort(reached.begin(), reached.end());
  // Per reached vertex (in index order) its level and run degree, read once: every pass below
  // filters the same sequence.
  std::vector<uint32_t> reached_level(reached.size());
  std::vector<uint8_t> reached_degree(reached.size());
  std::vector<size_t> at_level(iterations, 0);
  for (size_t i = 0; i < reached.size(); ++i) {
    reached_level[i] = level[reached[i]];
    reached_degree[i] = static_cast<uint8_t>(detail::RunBuilder::run_degree(adjacency, reached[i]));
    ++at_level[reached_level[i]];
  }

  // Pass p (of k) computes the vertices of level <= k - 1 - p.
  passes->pass_dense.assign(iterations, 0);
  size_t count = reached.size();  // of level <= deepest, for the first pass every vertex
  for (uint32_t pass = 0; pass < iterations; ++pass) {
    const uint32_t deepest = iterations - 1 - pass;
    if (pass > 0) {
      count -= at_level[deepest + 1];
    }
    // (Runs or a list that would outgrow 32-bit offsets make a dense pass too.)
    if (static_cast<double>(count) > dense_pass_fraction * static_cast<double>(n) ||
        std::max(passes->pass_runs.size(), passes->pass_list.size()) + count > UINT32_MAX) {
      passes->pass_dense[pass] = 1;
    } else {
      detail::RunBuilder runs(passes->pass_runs, &passes->pass_list);
      for (size_t i = 0; i < reached.size(); ++i) {
        if (reached_level[i] <= deepest) {
          runs.append(reached[i], reached_degree[i]);
        }
      }
      runs.finish();
    }
    passes->pass_offsets.push_back(static_cast<uint32_t>(passes->pass_runs.size()));
  }
  passes->pass_runs.shrink_to_fit();
  passes->pass_list.shrink_to_fit();
  region.passes = std::move(passes);
  return region;
}

}  // namespace pa::tangent_space
