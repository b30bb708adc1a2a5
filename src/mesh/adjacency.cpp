// CSR adjacency of a Topology; OpenMesh (bind time only) classifies boundary and non-manifold
// vertices, the CSR arrays come straight from the polygons so that refused faces still count.
#include <algorithm>
#include <atomic>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <glm/vec2.hpp>

#include <pointanim/mesh.hpp>

#include "memory.hpp"

namespace pa::mesh {

namespace {

using HalfEdgeMesh = OpenMesh::PolyMesh_ArrayKernelT<>;

// The same tests PolyConnectivity::add_face makes before it inserts (complex vertex, complex
// edge), asked first so that OpenMesh does not print an error for every refused face.
bool can_add_face(const HalfEdgeMesh& half_edges,
                  const std::vector<HalfEdgeMesh::VertexHandle>& corners) {
  const size_t size = corners.size();
  for (size_t i = 0; i < size; ++i) {
    if (!half_edges.is_boundary(corners[i])) {
      return false;
    }
    for (size_t j = i + 1; j < size; ++j) {
      if (corners[i] == corners[j]) {
        return false;  // a repeated corner is no face OpenMesh can represent
      }
    }
  }
  for (size_t i = 0; i < size; ++i) {
    const auto half_edge = half_edges.find_halfedge(corners[i], corners[(i + 1) % size]);
    if (half_edge.is_valid() && !half_edges.is_boundary(half_edge)) {
      return false;
    }
  }
  return true;
}

// Builds the half-edge view and sets `irregular`, boundary_vertex_count and non_manifold_count.
void classify_vertices(const Topology& topology, Adjacency& adjacency) {
  HalfEdgeMesh half_edges;
  half_edges.reserve(topology.vertex_count, topology.polygon_indices.size(),
                     topology.polygon_count());
  for (uint32_t v = 0; v < topology.vertex_count; ++v) {
    half_edges.add_vertex(HalfEdgeMesh::Point(0.0f, 0.0f, 0.0f));
  }
  adjacency.irregular.assign(topology.vertex_count, 0);
  adjacency.non_manifold_count = 0;
  std::vector<HalfEdgeMesh::VertexHandle> corners;
  for (uint32_t p = 0; p < topology.polygon_count(); ++p) {
    corners.clear();
    for (uint32_t c = topology.polygon_offsets[p]; c < topology.polygon_offsets[p + 1]; ++c) {
      corners.emplace_back(static_cast<int>(topology.polygon_indices[c]));
    }
    const bool added = can_add_face(half_edges, corners) && half_edges.add_face(corners).is_valid();
    if (!added) {
      ++adjacency.non_manifold_count;
      for (const auto corner : corners) {
        adjacency.irregular[static_cast<uint32_t>(corner.idx())] = 1;
      }
    }
  }
  adjacency.boundary_vertex_count = 0;
  for (uint32_t v = 0; v < topology.vertex_count; ++v) {
    const HalfEdgeMesh::VertexHandle handle(static_cast<int>(v));
    if (half_edges.is_isolated(handle)) {
      // No accepted face: irregular whether it has no polygon or only refused ones.
      adjacency.irregular[v] = 1;
      continue;
    }
    if (half_edges.is_boundary(handle)) {
      ++adjacency.boundary_vertex_count;
      adjacency.irregular[v] = 1;
    }
    if (!half_edges.is_manifold(handle)) {
      adjacency.irregular[v] = 1;
    }
  }
}

// A copy of [first, last) in freshly advised storage (advise_huge_pages).
std::vector<uint32_t> advised_copy(std::vector<uint32_t>::const_iterator first,
                                   std::vector<uint32_t>::const_iterator last) {
  std::vector<uint32_t> copy;
  copy.reserve(static_cast<size_t>(last - first));
  advise_huge_pages(copy.data(), copy.capacity() * sizeof(uint32_t));
  copy.assign(first, last);
  return copy;
}

// `size` zeros in freshly advised storage.
std::vector<uint32_t> advised_zeros(size_t size) {
  std::vector<uint32_t> zeros;
  resize_advised(zeros, size);
  return zeros;
}

// The classification classify_vertices would give, without building the half-edge mesh, for
// the common case of a clean mesh: no polygon repeats a vertex, every directed edge belongs to
// one polygon at most (so an edge to two, with opposite directions), and the polygons around
// every vertex form one fan. OpenMesh then accepts every face, in any order; a vertex is
// irregular exactly when it has no polygon or its fan is open (a boundary). Returns false,
// leaving `adjacency` as it was, for any other mesh (the half-edge mesh decides then). Parallel
// over polygons and vertices: a 1M-vertex mesh in tens of milliseconds instead of seconds.
bool classify_clean(const Topology& topology, Adjacency& adjacency) {
  const uint32_t n = topology.vertex_count;
  const uint32_t polygons = topology.polygon_count();
  const uint32_t* offsets = topology.polygon_offsets.data();
  const uint32_t* corners = topology.polygon_indices.data();
  std::atomic<bool> clean{true};
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, polygons, 8192),
                    [&](const tbb::blocked_range<uint32_t>& range) {
                      for (uint32_t p = range.begin(); p != range.end(); ++p) {
                        for (uint32_t i = offsets[p]; i < offsets[p + 1]; ++i) {
                          for (uint32_t j = i + 1; j < offsets[p + 1]; ++j) {
                            if (corners[i] == corners[j])
                              clean.store(false, std::memory_order_relaxed);
                          }
                        }
                      }
                    });
  if (!clean.load())
    return false;

  // Per vertex, the wedges of its polygons: (previous corner, next corner) in polygon order.
  std::vector<uint32_t> wedge_offsets = advised_zeros(size_t{n} + 1);
  for (size_t c = 0; c < topology.polygon_indices.size(); ++c)
    ++wedge_offsets[corners[c] + size_t{1}];
  for (uint32_t v = 0; v < n; ++v)
    wedge_offsets[v + 1] += wedge_offsets[v];
  // Fully written below: allocated without zeroing (a mesh-sized memset costs as much as the
  // classification).
  const auto wedges = std::make_unique_for_overwrite<glm::uvec2[]>(topology.polygon_indices.size());
  advise_huge_pages(wedges.get(), topology.polygon_indices.size() * sizeof(glm::uvec2));
  {
    std::vector<uint32_t> cursor = advised_copy(wedge_offsets.begin(), wedge_offsets.end() - 1);
    for (uint32_t p = 0; p < polygons; ++p) {
      const uint32_t begin = offsets[p], end = offsets[p + 1];
      for (uint32_t c = begin; c < end; ++c) {
        const uint32_t previous = corners[c == begin ? end - 1 : c - 1];
        const uint32_t next = corners[c + 1 == end ? begin : c + 1];
        wedges[cursor[corners[c]]++] = glm::uvec2(previous, next);
      }
    }
  }
  std::vector<uint8_t> irregular(n, 0);
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, n, 8192),
                    [&](const tbb::blocked_range<uint32_t>& range) {
                      for (uint32_t v = range.begin(); v != range.end(); ++v) {
                        const glm::uvec2* w = wedges.get() + wedge_offsets[v];
                        const uint32_t count = wedge_offsets[v + 1] - wedge_offsets[v];
                        if (count == 0) {
                          irregular[v] = 1;  // no polygon
                          continue;
                        }
                        // Each neighbour once as a previous and once as a next corner at most
                        // (directed edges used once), and the wedges chained next -> previous into
                        // one fan.
                        uint32_t starts = 0, start = 0;
                        for (uint32_t i = 0; i < count; ++i) {
                          bool has_predecessor = false;
                          for (uint32_t j = 0; j < count; ++j) {
                            if (j != i && (w[j].x == w[i].x || w[j].y == w[i].y)) {
                              clean.store(false, std::memory_order_relaxed);
                              return;
                            }
                            has_predecessor |= w[j].y == w[i].x;
                          }
                          if (!has_predecessor) {
                            ++starts;
                            start = i;
                          }
                        }
                        if (starts > 1) {
                          clean.store(false, std::memory_order_relaxed);
                          return;
                        }
                        uint32_t visited = 1;
                        for (uint32_t i = start;;) {
                          uint32_t next = count;
                          for (uint32_t j = 0; j < count; ++j) {
                            if (w[j].x == w[i].y)
                              next = j;
                          }
                          if (next == count || next == start)
                            break;
                          i = next;
                          ++visited;
                        }
                        if (visited != count) {
                          clean.store(false, std::memory_order_relaxed);
                          return;
                        }
                        irregular[v] = starts == 1 ? 1 : 0;  // an open fan lies on the boundary
                      }
                    });
  if (!clean.load())
    return false;
  uint32_t boundary = 0;
  for (uint32_t v = 0; v < n; ++v) {
    boundary += irregular[v] != 0 && wedge_offsets[v + 1] > wedge_offsets[v] ? 1 : 0;
  }
  adjacency.irregular = std::move(irregular);
  adjacency.boundary_vertex_count = boundary;
  adjacency.non_manifold_count = 0;
  return true;
}

// Exclusive prefix sum of counts[0..n) into offsets[0..n] (offsets[n] = total).
void prefix_sum(const std::vector<uint32_t>& counts, std::vector<uint32_t>& offsets) {
  resize_advised(offsets, counts.size() + 1);
  uint64_t total = 0;
  for (size_t i = 0; i < counts.size(); ++i) {
    offsets[i] = static_cast<uint32_t>(total);
    total += counts[i];
  }
  if (total > 0xFFFFFFFFull) {
    throw std::invalid_argument("adjacency too large for 32-bit offsets: " + std::to_string(total) +
                                " entries");
  }
  offsets[counts.size()] = static_cast<uint32_t>(total);
}

// 1-ring = both ends of every polygon edge (consecutive corners, wrapping), never the fan
// diagonals; sorted and made unique per vertex.
void build_neighbours(const Topology& topology, Adjacency& adjacency) {
  const uint32_t n = topology.vertex_count;
  std::vector<uint32_t> counts = advised_zeros(n);
  auto for_each_edge = [&topology](auto&& visit) {
    for (uint32_t p = 0; p < topology.polygon_count(); ++p) {
      const uint32_t begin = topology.polygon_offsets[p];
      const uint32_t end = topology.polygon_offsets[p + 1];
      for (uint32_t c = begin; c < end; ++c) {
        const uint32_t a = topology.polygon_indices[c];
        const uint32_t b = topology.polygon_indices[c + 1 < end ? c + 1 : begin];
        if (a != b) {
          visit(a, b);
        }
      }
    }
  };
  for_each_edge([&counts](uint32_t a, uint32_t b) {
    ++counts[a];
    ++counts[b];
  });
  std::vector<uint32_t> raw_offsets;
  prefix_sum(counts, raw_offsets);
  const auto raw = std::make_unique_for_overwrite<uint32_t[]>(raw_offsets[n]);  // fully written
  advise_huge_pages(raw.get(), size_t{raw_offsets[n]} * sizeof(uint32_t));
  std::vector<uint32_t> cursor = advised_copy(raw_offsets.begin(), raw_offsets.end() - 1);
  for_each_edge([&raw, &cursor](uint32_t a, uint32_t b) {
    raw[cursor[a]++] = b;
    raw[cursor[b]++] = a;
  });
  // Sort + unique each vertex's segment in place; counts[v] becomes its unique count.
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, n, 4096),
                    [&](const tbb::blocked_range<uint32_t>& range) {
                      for (uint32_t v = range.begin(); v != range.end(); ++v) {
                        uint32_t* const first = raw.get() + raw_offsets[v];
                        uint32_t* const last = raw.get() + raw_offsets[v + 1];
                        std::sort(first, last);
                        counts[v] = static_cast<uint32_t>(std::unique(first, last) - first);
                      }
                    });
  prefix_sum(counts, adjacency.neighbour_offsets);
  resize_advised(adjacency.neighbours, adjacency.neighbour_offsets[n]);
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, n, 4096),
                    [&](const tbb::blocked_range<uint32_t>& range) {
                      for (uint32_t v = range.begin(); v != range.end(); ++v) {
                        std::copy_n(raw.get() + raw_offsets[v], counts[v],
                                    adjacency.neighbours.begin() + adjacency.neighbour_offsets[v]);
                      }
                    });
}

// Incident triangles by a counting sort in triangle order, hence ascending per vertex; a
// triangle that repeats a vertex is listed once for it.
void build_incident_triangles(const Topology& topology, Adjacency& adjacency) {
  const uint32_t n = topology.vertex_count;
  const auto triangle_count = static_cast<uint32_t>(topology.triangles.size());
  std::vector<uint32_t> counts = advised_zeros(n);
  auto for_each_corner = [&topology, triangle_count](auto&& visit) {
    for (uint32_t t = 0; t < triangle_count; ++t) {
      const glm::uvec3 tri = topology.triangles[t];
      visit(tri.x, t);
      if (tri.y != tri.x) {
        visit(tri.y, t);
      }
      if (tri.z != tri.x && tri.z != tri.y) {
        visit(tri.z, t);
      }
    }
  };
  for_each_corner([&counts](uint32_t v, uint32_t) { ++counts[v]; });
  prefix_sum(counts, adjacency.triangle_offsets);
  resize_advised(adjacency.vertex_triangles, adjacency.triangle_offsets[n]);
  std::vector<uint32_t> cursor =
      advised_copy(adjacency.triangle_offsets.begin(), adjacency.triangle_offsets.end() - 1);
  for_each_corner([&](uint32_t v, uint32_t t) { adjacency.vertex_triangles[cursor[v]++] = t; });
}

void check_topology(const Topology& topology) {
  const uint32_t polygons = topology.polygon_count();
  if (topology.polygon_offsets.empty()
          ? !topology.polygon_indices.empty()
          : topology.polygon_offsets.back() != topology.polygon_indices.size()) {
    throw std::invalid_argument("topology: polygon offsets do not end at the corner count " +
                                std::to_string(topology.polygon_indices.size()));
  }
  for (uint32_t p = 0; p < polygons; ++p) {
    if (topology.polygon_offsets[p + 1] < topology.polygon_offsets[p] + 3) {
      throw std::invalid_argument("topology: polygon " + std::to_string(p) +
                                  " has fewer than 3 corners");
    }
  }
  for (size_t c = 0; c < topology.polygon_indices.size(); ++c) {
    if (topology.polygon_indices[c] >= topology.vertex_count) {
      throw std::invalid_argument("topology: corner " + std::to_string(c) + " vertex index " +
                                  std::to_string(topology.polygon_indices[c]) +
                                  " is out of range (vertex count " +
                                  std::to_string(topology.vertex_count) + ")");
    }
  }
  for (size_t t = 0; t < topology.triangles.size(); ++t) {
    const glm::uvec3 tri = topology.triangles[t];
    if (tri.x >= topology.vertex_count || tri.y >= topology.vertex_count ||
        tri.z >= topology.vertex_count) {
      throw std::invalid_argument("topology: triangle " + std::to_string(t) +
                                  " has a vertex index out of range (vertex count " +
                                  std::to_string(topology.vertex_count) + ")");
    }
  }
}

}  // namespace

Adjacency build_adjacency(const Topology& topology) {
  // A Topology is a plain struct: one built by hand must still be safe to index.
  check_topology(topology);
  Adjacency adjacency;
  build_neighbours(topology, adjacency);
  build_incident_triangles(topology, adjacency);
  if (!classify_clean(topology, adjacency))
    classify_vertices(topology, adjacency);
  return adjacency;
}

}  // namespace pa::mesh
