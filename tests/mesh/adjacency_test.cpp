// build_adjacency: CSR rings and incident triangles, boundary / non-manifold classification,
// checked against hand counts on small meshes.
#include <algorithm>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <pointanim/mesh.hpp>

#include "test_meshes.hpp"

namespace pa::mesh {
namespace {

using Indices = std::vector<uint32_t>;

Indices to_vector(std::span<const uint32_t> span) {
  return Indices(span.begin(), span.end());
}

// Properties every adjacency must have: rings ascending, unique, without v; incident
// triangles ascending and really incident.
void expect_well_formed(const Topology& topology, const Adjacency& adjacency) {
  ASSERT_EQ(adjacency.neighbour_offsets.size(), topology.vertex_count + size_t{1});
  ASSERT_EQ(adjacency.triangle_offsets.size(), topology.vertex_count + size_t{1});
  ASSERT_EQ(adjacency.irregular.size(), topology.vertex_count);
  for (uint32_t v = 0; v < topology.vertex_count; ++v) {
    const auto ring = adjacency.ring(v);
    EXPECT_TRUE(std::adjacent_find(ring.begin(), ring.end(), std::greater_equal<>()) == ring.end())
        << "ring of " << v << " not strictly ascending";
    EXPECT_TRUE(std::find(ring.begin(), ring.end(), v) == ring.end()) << v << " in its own ring";
    const auto triangles = adjacency.incident_triangles(v);
    EXPECT_TRUE(std::adjacent_find(triangles.begin(), triangles.end(), std::greater_equal<>()) ==
                triangles.end());
    for (const uint32_t t : triangles) {
      const glm::uvec3 tri = topology.triangles[t];
      EXPECT_TRUE(tri.x == v || tri.y == v || tri.z == v);
    }
  }
}

uint32_t count_irregular(const Adjacency& adjacency) {
  return static_cast<uint32_t>(
      std::count(adjacency.irregular.begin(), adjacency.irregular.end(), uint8_t{1}));
}

TEST(Adjacency, QuadGridRingsAreEdgeNeighboursNotDiagonals) {
  // 3 x 2 cells, 4 x 3 vertices: only vertices 5 and 6 are interior.
  const test::TestMesh grid = test::make_grid(3, 2);
  const Adjacency adjacency = build_adjacency(grid.topology);
  expect_well_formed(grid.topology, adjacency);
  EXPECT_EQ(adjacency.boundary_vertex_count, 10u);
  EXPECT_EQ(adjacency.non_manifold_count, 0u);
  EXPECT_EQ(count_irregular(adjacency), 10u);
  EXPECT_EQ(adjacency.irregular[5], 0);
  EXPECT_EQ(adjacency.irregular[6], 0);
  EXPECT_EQ(adjacency.irregular[0], 1);
  // Valence: corners 2, other boundary vertices 3, interior 4.
  const Indices valence = {2, 3, 3, 2, 3, 4, 4, 3, 2, 3, 3, 2};
  for (uint32_t v = 0; v < 12; ++v) {
    EXPECT_EQ(adjacency.ring(v).size(), valence[v]) << "vertex " << v;
  }
  // The fan diagonals 0-5 and 5-10 are not neighbours.
  EXPECT_EQ(to_vector(adjacency.ring(5)), (Indices{1, 4, 6, 9}));
  EXPECT_EQ(to_vector(adjacency.ring(0)), (Indices{1, 4}));
  // Cell (i, j) = polygon j*3+i gives triangles 2p (a, a+1, a+5) and 2p+1 (a, a+5, a+4).
  EXPECT_EQ(to_vector(adjacency.incident_triangles(5)), (Indices{0, 1, 3, 6, 8, 9}));
  EXPECT_EQ(to_vector(adjacency.incident_triangles(0)), (Indices{0, 1}));
  EXPECT_EQ(to_vector(adjacency.incident_triangles(3)), (Indices{4}));
}

TEST(Adjacency, TriangleGridRingsIncludeTheSplitDiagonals) {
  const test::TestMesh grid = test::make_grid(3, 2, 1.0f, test::Faces::triangles);
  const Adjacency adjacency = build_adjacency(grid.topology);
  expect_well_formed(grid.topology, adjacency);
  EXPECT_EQ(adjacency.boundary_vertex_count, 10u);
  EXPECT_EQ(to_vector(adjacency.ring(5)), (Indices{0, 1, 4, 6, 9, 10}));
  EXPECT_EQ(to_vector(adjacency.ring(3)), (Indices{2, 7}));
  EXPECT_EQ(to_vector(adjacency.ring(11)), (Indices{6, 7, 10}));
}

TEST(Adjacency, QuadTubeHasTwoBoundaryRings) {
  // 5 rings of 8: the first and last ring (16 vertices) are boundary, valence 3; the rest 4.
  const test::TestMesh tube = test::make_tube(5, 8, 1.0f, 2.0f);
  const Adjacency adjacency = build_adjacency(tube.topology);
  expect_well_formed(tube.topology, adjacency);
  EXPECT_EQ(adjacency.boundary_vertex_count, 16u);
  EXPECT_EQ(count_irregular(adjacency), 16u);
  EXPECT_EQ(adjacency.non_manifold_count, 0u);
  for (uint32_t v = 0; v < 40; ++v) {
    const bool boundary = v < 8 || v >= 32;
    EXPECT_EQ(adjacency.irregular[v], boundary ? 1 : 0) << "vertex " << v;
    EXPECT_EQ(adjacency.ring(v).size(), boundary ? 3u : 4u) << "vertex " << v;
    EXPECT_EQ(adjacency.incident_triangles(v).size(), boundary ? 3u : 6u) << "vertex " << v;
  }
  // Vertex (1, 0) = 8: along the tube 0 and 16, around it 9 and 15 (wrapping).
  EXPECT_EQ(to_vector(adjacency.ring(8)), (Indices{0, 9, 15, 16}));
}

TEST(Adjacency, ClosedMeshesHaveNoBoundary) {
  const test::TestMesh torus = test::make_torus(12, 6, 2.0f, 0.5f);
  const Adjacency torus_adjacency = build_adjacency(torus.topology);
  expect_well_formed(torus.topology, torus_adjacency);
  EXPECT_EQ(torus_adjacency.boundary_vertex_count, 0u);
  EXPECT_EQ(count_irregular(torus_adjacency), 0u);
  for (uint32_t v = 0; v < torus.topology.vertex_count; ++v) {
    EXPECT_EQ(torus_adjacency.ring(v).size(), 4u);
  }
  // Icosphere, one subdivision: 42 vertices, the 12 original ones of valence 5, others 6.
  const test::TestMesh sphere = test::make_icosphere(1);
  const Adjacency sphere_adjacency = build_adjacency(sphere.topology);
  expect_well_formed(sphere.topology, sphere_adjacency);
  ASSERT_EQ(sphere.topology.vertex_count, 42u);
  EXPECT_EQ(sphere_adjacency.boundary_vertex_count, 0u);
  EXPECT_EQ(count_irregular(sphere_adjacency), 0u);
  for (uint32_t v = 0; v < 42; ++v) {
    EXPECT_EQ(sphere_adjacency.ring(v).size(), v < 12 ? 5u : 6u) << "vertex " << v;
  }
}

TEST(Adjacency, ThirdFaceOnAnEdgeIsRefusedButKeepsItsEdges) {
  // Three triangles on edge 0-1: OpenMesh accepts two, refuses the third.
  const Indices indices = {0, 1, 2, 1, 0, 3, 0, 1, 4};
  const Topology topology = make_triangle_topology(5, indices);
  const Adjacency adjacency = build_adjacency(topology);
  expect_well_formed(topology, adjacency);
  EXPECT_EQ(adjacency.non_manifold_count, 1u);
  EXPECT_EQ(to_vector(adjacency.ring(0)), (Indices{1, 2, 3, 4}));
  EXPECT_EQ(to_vector(adjacency.ring(4)), (Indices{0, 1}));
  EXPECT_EQ(to_vector(adjacency.incident_triangles(0)), (Indices{0, 1, 2}));
  EXPECT_EQ(to_vector(adjacency.incident_triangles(4)), (Indices{2}));
  // The refused face's corners are irregular; so are the others (all on the boundary).
  EXPECT_EQ(count_irregular(adjacency), 5u);
  // Vertex 4 is only in the refused face: no boundary of the accepted faces.
  EXPECT_EQ(adjacency.boundary_vertex_count, 4u);
}

TEST(Adjacency, BowtieVertexIsNonManifold) {
  // Two triangles meeting only at vertex 0: OpenMesh accepts both, vertex 0 is non-manifold.
  const Indices indices = {0, 1, 2, 0, 3, 4};
  const Topology topology = make_triangle_topology(5, indices);
  const Adjacency adjacency = build_adjacency(topology);
  expect_well_formed(topology, adjacency);
  EXPECT_EQ(adjacency.non_manifold_count, 0u);
  EXPECT_EQ(adjacency.irregular[0], 1);
  EXPECT_EQ(to_vector(adjacency.ring(0)), (Indices{1, 2, 3, 4}));
}

TEST(Adjacency, IsolatedVertexHasEmptyRingAndIsIrregular) {
  // One quad plus an unused vertex 4.
  const Indices sizes = {4};
  const Indices indices = {0, 1, 2, 3};
  const Topology topology = make_topology(5, sizes, indices);
  const Adjacency adjacency = build_adjacency(topology);
  expect_well_formed(topology, adjacency);
  EXPECT_TRUE(adjacency.ring(4).empty());
  EXPECT_TRUE(adjacency.incident_triangles(4).empty());
  EXPECT_EQ(adjacency.irregular[4], 1);
  EXPECT_EQ(adjacency.boundary_vertex_count, 4u);
}

TEST(Adjacency, RepeatedCornerIsRefusedAndListedOnce) {
  const Indices sizes = {4};
  const Indices indices = {0, 1, 1, 2};
  const Topology topology = make_topology(3, sizes, indices);
  const Adjacency adjacency = build_adjacency(topology);
  expect_well_formed(topology, adjacency);
  EXPECT_EQ(adjacency.non_manifold_count, 1u);
  EXPECT_EQ(to_vector(adjacency.ring(1)), (Indices{0, 2}));
  // Fan (0, 1, 1), (0, 1, 2): vertex 1 is in both, each once.
  EXPECT_EQ(to_vector(adjacency.incident_triangles(1)), (Indices{0, 1}));
  EXPECT_EQ(to_vector(adjacency.incident_triangles(2)), (Indices{1}));
}

// `mesh` with its polygons in another order, and optionally a bowtie (two triangles sharing
// only a vertex) appended as a separate component.
Topology reordered(const Topology& mesh, uint32_t seed, bool with_bowtie) {
  std::vector<uint32_t> order(mesh.polygon_count());
  for (uint32_t p = 0; p < order.size(); ++p)
    order[p] = p;
  std::mt19937 random(seed);
  std::shuffle(order.begin(), order.end(), random);
  Indices sizes, indices;
  for (const uint32_t p : order) {
    sizes.push_back(mesh.polygon_offsets[p + 1] - mesh.polygon_offsets[p]);
    for (uint32_t c = mesh.polygon_offsets[p]; c < mesh.polygon_offsets[p + 1]; ++c)
      indices.push_back(mesh.polygon_indices[c]);
  }
  uint32_t n = mesh.vertex_count;
  if (with_bowtie) {
    sizes.insert(sizes.end(), {3, 3});
    indices.insert(indices.end(), {n, n + 1, n + 2, n, n + 3, n + 4});
    n += 5;
  }
  return make_topology(n, sizes, indices);
}

TEST(Adjacency, CleanMeshesClassifyAsTheHalfEdgeMeshDoesInAnyFaceOrder) {
  // A clean mesh (no repeated corner, each directed edge in one polygon, one fan per vertex) is
  // classified without OpenMesh. Appending a bowtie makes the mesh unclean, so OpenMesh
  // classifies it: on the clean part both must agree, whatever order the faces come in.
  const std::vector<test::TestMesh> meshes = {
      test::make_tube(7, 9, 1.0f, 2.0f), test::make_tube(6, 5, 1.0f, 2.0f, test::Faces::triangles),
      test::make_torus(9, 5, 2.0f, 0.5f), test::make_icosphere(2),
      test::make_grid(6, 4, 1.0f, test::Faces::triangles)};
  for (size_t m = 0; m < meshes.size(); ++m) {
    for (const uint32_t seed : {1u, 2u, 3u}) {
      const Topology clean = reordered(meshes[m].topology, seed, false);
      const Topology with_bowtie = reordered(meshes[m].topology, seed, true);
      const Adjacency fast = build_adjacency(clean);
      const Adjacency half_edge = build_adjacency(with_bowtie);
      expect_well_formed(clean, fast);
      EXPECT_EQ(fast.non_manifold_count, 0u);
      EXPECT_EQ(half_edge.non_manifold_count, 0u) << "mesh " << m << " seed " << seed;
      // The bowtie's five vertices are all on its boundary (its centre also non-manifold).
      EXPECT_EQ(fast.boundary_vertex_count + 5, half_edge.boundary_vertex_count)
          << "mesh " << m << " seed " << seed;
      for (uint32_t v = 0; v < clean.vertex_count; ++v) {
        EXPECT_EQ(fast.irregular[v], half_edge.irregular[v])
            << "mesh " << m << " seed " << seed << " vertex " << v;
      }
    }
  }
  // Hand counts: the grid's 2 (6 + 4) = 20 border vertices; the tube's two end rings.
  EXPECT_EQ(build_adjacency(reordered(meshes[4].topology, 5, false)).boundary_vertex_count, 20u);
  EXPECT_EQ(build_adjacency(reordered(meshes[0].topology, 5, false)).boundary_vertex_count, 18u);
}

TEST(Adjacency, AFlippedFaceIsNotCleanAndTheHalfEdgeMeshRefusesIt) {
  // A quad grid with one cell's orientation reversed: its edges run the same way as its
  // neighbours', so OpenMesh refuses one face (the flipped one comes last here).
  test::TestMesh grid = test::make_grid(3, 3);
  Indices sizes(9, 4);
  Indices indices = grid.topology.polygon_indices;
  std::reverse(indices.begin() + 4 * 8, indices.end());  // the last cell, (2, 2)
  const Topology topology = make_topology(16, sizes, indices);
  const Adjacency adjacency = build_adjacency(topology);
  expect_well_formed(topology, adjacency);
  EXPECT_EQ(adjacency.non_manifold_count, 1u);
  // Its corners 10, 11, 14, 15 are irregular; 15 belongs to no accepted face.
  for (const uint32_t v : {10u, 11u, 14u, 15u})
    EXPECT_EQ(adjacency.irregular[v], 1) << v;
  EXPECT_EQ(adjacency.irregular[5], 0);
}

TEST(Adjacency, RejectsHandBuiltTopologyWithBadIndex) {
  Topology topology = make_triangle_topology(3, Indices{0, 1, 2});
  topology.triangles[0].z = 7;
  EXPECT_THROW(build_adjacency(topology), std::invalid_argument);
}

}  // namespace
}  // namespace pa::mesh
