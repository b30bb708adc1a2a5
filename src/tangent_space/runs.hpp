// Private to tangent_space: appending vertices to a list of VertexRun (bind's runs of the whole
// mesh, build_region's runs of each pass) with the same rules everywhere.
#pragma once

#include <cstdint>
#include <vector>

#include <pointanim/tangent_space.hpp>

namespace pa::tangent_space::detail {

// The run degree of v: its ring size when that is 4 or 6, else 0.
inline uint32_t run_degree(const mesh::Adjacency& adjacency, uint32_t v) {
  const uint32_t degree = adjacency.neighbour_offsets[v + 1] - adjacency.neighbour_offsets[v];
  return degree == 4 || degree == 6 ? degree : 0;
}

// Appends v (greater than every vertex already in runs[first_run..]) to runs[first_run..]: it
// extends the last run when it follows it directly with the same run degree and the run is
// shorter than max_run_length, else starts a new one.
inline void append_run_vertex(const mesh::Adjacency& adjacency, std::vector<VertexRun>& runs,
                              size_t first_run, uint32_t v) {
  const uint32_t degree = run_degree(adjacency, v);
  if (runs.size() > first_run) {
    VertexRun& last = runs.back();
    if (last.end == v && last.degree == degree && v - last.begin < max_run_length) {
      last.end = v + 1;
      return;
    }
  }
  runs.push_back(VertexRun{v, v + 1, degree});
}

}  // namespace pa::tangent_space::detail
