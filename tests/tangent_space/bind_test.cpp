// bind: anchor placement on flattened 1-rings, both anchor forms, and every bind fallback.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <pointanim/tangent_space.hpp>

#include "run_checks.hpp"
#include "test_meshes.hpp"

namespace pa::tangent_space {
namespace {

// These tests pin down the thesis's frame machinery (anchors, relax, fallbacks) on small hand-made
// meshes: they bind without welds, small-piece pinning or the fold guard, which
// tests/tangent_space/guard_test.cpp covers.
tangent_space::BindOptions thesis_options(bool with_surface_points = true) {
  tangent_space::BindOptions options = tangent_space::BindOptions::legacy();
  options.with_surface_points = with_surface_points;
  return options;
}


Vec3 evaluate(const Anchor& anchor, std::span<const Vec3> positions) {
  return anchor.weights[0] * positions[anchor.vertices[0]] +
         anchor.weights[1] * positions[anchor.vertices[1]] +
         anchor.weights[2] * positions[anchor.vertices[2]];
}

// Weights are barycentric (in [0, 1], summing to 1) and both forms name the same point.
void expect_consistent_anchors(const mesh::Topology& topology, const BindData& data,
                               std::span<const Vec3> positions) {
  ASSERT_EQ(data.anchor_positive.size(), topology.vertex_count);
  for (uint32_t v = 0; v < topology.vertex_count; ++v) {
    for (const bool positive : {true, false}) {
      const Anchor& anchor = positive ? data.anchor_positive[v] : data.anchor_negative[v];
      const mesh::SurfacePoint& point =
          positive ? data.anchor_positive_points[v] : data.anchor_negative_points[v];
      float sum = 0.0f;
      for (const float w : anchor.weights) {
        EXPECT_GE(w, -1e-6f) << "vertex " << v;
        EXPECT_LE(w, 1.0f + 1e-6f) << "vertex " << v;
        sum += w;
      }
      EXPECT_NEAR(sum, 1.0f, 1e-6f) << "vertex " << v;
      if (data.fallback[v] == Fallback::no_triangles) {
        EXPECT_EQ(point.triangle, mesh::no_triangle);
        continue;
      }
      ASSERT_LT(point.triangle, topology.triangles.size());
      const glm::uvec3 tri = topology.triangles[point.triangle];
      EXPECT_TRUE(tri.x == v || tri.y == v || tri.z == v) << "anchor off the 1-ring of " << v;
      EXPECT_EQ(evaluate(anchor, positions), mesh::interpolate(topology, point, positions));
    }
  }
}

// The runs a full relax pass walks: every vertex once, ascending, as valid runs
// (run_checks.hpp); returns how many vertices are in runs of degree 4 or 6.
size_t expect_relax_runs_cover_the_mesh(const BindData& data) {
  uint32_t next = 0;
  for (const VertexRun& run : data.relax_runs->runs) {
    EXPECT_EQ(run.begin, next);
    next = run.end;
  }
  EXPECT_EQ(next, data.vertex_count);
  return test::expect_valid_runs(data.adjacency, data.relax_runs->runs);
}

TEST(Bind, RelaxRunsCoverEveryVertexWithTheirRingSize) {
  // A quad grid (inner degree 4, borders 2 and 3), a triangle tube (inner degree 6) and an
  // icosphere (degrees 5 and 6, mixed along the index order).
  const test::TestMesh grid = test::make_grid(40, 30, 0.1f);
  EXPECT_GT(expect_relax_runs_cover_the_mesh(tangent_space::bind(grid.topology, grid.positions, thesis_options())),
            39u * 29u / 2);
  const test::TestMesh tube = test::make_tube(1200, 3, 0.5f, 4.0f, test::Faces::triangles);
  const BindData tube_data = tangent_space::bind(tube.topology, tube.positions, thesis_options());
  EXPECT_GT(expect_relax_runs_cover_the_mesh(tube_data), 3000u);
  // 3600 vertices, nearly all of degree 6 and numbered ring by ring: long runs, split at the
  // maximum length.
  EXPECT_LT(tube_data.relax_runs->runs.size(), 20u);
  const test::TestMesh sphere = test::make_icosphere(3);
  expect_relax_runs_cover_the_mesh(tangent_space::bind(sphere.topology, sphere.positions, thesis_options()));
}

TEST(Bind, FlatGridAnchorsLieOppositeAlongTheLongestAxis) {
  // Normal +Z: world x and y flatten to length 1 (tie: x), so E+- = v +- L x with L = cell.
  const test::TestMesh grid = test::make_grid(6, 5, 0.5f);
  const BindData data = tangent_space::bind(grid.topology, grid.positions, thesis_options());
  expect_consistent_anchors(grid.topology, data, grid.positions);
  EXPECT_EQ(data.fallback_count, 0u);
  for (uint32_t v = 0; v < grid.topology.vertex_count; ++v) {
    const Vec3 p = grid.positions[v];
    const Vec3 plus = evaluate(data.anchor_positive[v], grid.positions) - p;
    const Vec3 minus = evaluate(data.anchor_negative[v], grid.positions) - p;
    EXPECT_NEAR(plus.y, 0.0f, 1e-6f);
    EXPECT_NEAR(minus.y, 0.0f, 1e-6f);
    EXPECT_NEAR(plus.z, 0.0f, 1e-6f);
    const bool left = p.x == 0.0f, right = p.x == 3.0f;
    // Interior columns reach the neighbour vertex; at a side the closest point is v itself.
    EXPECT_NEAR(plus.x, right ? 0.0f : 0.5f, 1e-6f) << "vertex " << v;
    EXPECT_NEAR(minus.x, left ? 0.0f : -0.5f, 1e-6f) << "vertex " << v;
  }
}

TEST(Bind, TiltedTriangleGridAnchorsFollowTheFlattenedAxis) {
  // Grid turned -30 degrees about Z: x still wins the tie but now points into the cells
  // (30 degrees above the grid's own x, inside its hexagonal 1-rings), so the anchors sit
  // inside triangles at exactly +- L along world x. L is the mean flattened edge: four edges of
  // 0.5 and two diagonals of 0.5 sqrt 2.
  const test::TestMesh flat = test::make_grid(8, 8, 0.5f, test::Faces::triangles);
  const std::vector<Vec3> tilted = test::rigid_transform(
      flat.positions, test::rotation(Vec3(0, 0, 1), -std::numbers::pi_v<float> / 6), Vec3(0.0f));
  const BindData data = tangent_space::bind(flat.topology, tilted, thesis_options());
  expect_consistent_anchors(flat.topology, data, tilted);
  EXPECT_EQ(data.fallback_count, 0u);
  const mesh::Adjacency& adjacency = data.adjacency;
  const float ring_radius = 0.5f * (4.0f + 2.0f * std::sqrt(2.0f)) / 6.0f;
  int interior = 0;
  for (uint32_t v = 0; v < flat.topology.vertex_count; ++v) {
    if (adjacency.irregular[v]) {
      continue;
    }
    ++interior;
    const Vec3 plus = evaluate(data.anchor_positive[v], tilted) - tilted[v];
    const Vec3 minus = evaluate(data.anchor_negative[v], tilted) - tilted[v];
    EXPECT_NEAR(plus.x, ring_radius, 1e-5f) << "vertex " << v;
    EXPECT_NEAR(plus.y, 0.0f, 1e-5f) << "vertex " << v;
    EXPECT_NEAR(minus.x, -ring_radius, 1e-5f) << "vertex " << v;
    EXPECT_NEAR(minus.y, 0.0f, 1e-5f) << "vertex " << v;
  }
  EXPECT_EQ(interior, 7 * 7);
}

TEST(Bind, SlopedPlaneUsesTheLongestFlattenedAxis) {
  // Normal (0, -sin a, cos a) for a plane turned by a about X: x flattens to 1, y to cos a,
  // z to sin a. With a = 60 degrees y (0.5) loses to z (0.866) but x wins both.
  const test::TestMesh flat = test::make_grid(4, 4, 1.0f);
  const std::vector<Vec3> sloped = test::rigid_transform(
      flat.positions, test::rotation(Vec3(1, 0, 0), std::numbers::pi_v<float> / 3), Vec3(0.0f));
  const BindData data = tangent_space::bind(flat.topology, sloped, thesis_options());
  const uint32_t centre = 2 * 5 + 2;
  const Vec3 plus = evaluate(data.anchor_positive[centre], sloped) - sloped[centre];
  EXPECT_NEAR(plus.x, 1.0f, 1e-6f);
  EXPECT_NEAR(glm::length(plus), 1.0f, 1e-6f);
  // Stood up as the wall (0, x, y), the normal is exactly +X: y and z tie, y wins.
  std::vector<Vec3> wall;
  for (const Vec3 p : flat.positions) {
    wall.emplace_back(0.0f, p.x, p.y);
  }
  const BindData wall_data = tangent_space::bind(flat.topology, wall, thesis_options());
  const Vec3 wall_plus = evaluate(wall_data.anchor_positive[centre], wall) - wall[centre];
  EXPECT_NEAR(wall_plus.y, 1.0f, 1e-6f);
  EXPECT_NEAR(glm::length(wall_plus), 1.0f, 1e-6f);
}

TEST(Bind, ClosedAndCurvedMeshesNeedNoFallback) {
  for (const test::TestMesh& mesh :
       {test::make_tube(12, 16, 0.5f, 3.0f),
        test::make_tube(12, 16, 0.5f, 3.0f, test::Faces::triangles),
        test::make_torus(24, 12, 2.0f, 0.5f), test::make_icosphere(3)}) {
    const BindData data = tangent_space::bind(mesh.topology, mesh.positions, thesis_options());
    expect_consistent_anchors(mesh.topology, data, mesh.positions);
    EXPECT_EQ(data.fallback_count, 0u);
    for (uint32_t v = 0; v < mesh.topology.vertex_count; ++v) {
      const Vec3 plus = evaluate(data.anchor_positive[v], mesh.positions);
      const Vec3 minus = evaluate(data.anchor_negative[v], mesh.positions);
      EXPECT_GT(glm::length(plus - minus), 1e-3f) << "vertex " << v;
    }
  }
}

TEST(Bind, IsolatedVertexFallsBackToNoTriangles) {
  const std::vector<uint32_t> sizes = {4};
  const std::vector<uint32_t> indices = {0, 1, 2, 3};
  const mesh::Topology topology = mesh::make_topology(5, sizes, indices);
  const std::vector<Vec3> positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {5, 5, 5}};
  const BindData data = tangent_space::bind(topology, positions, thesis_options());
  expect_consistent_anchors(topology, data, positions);
  EXPECT_EQ(data.fallback[4], Fallback::no_triangles);
  EXPECT_EQ(data.fallback_count, 1u);
  EXPECT_EQ(data.anchor_positive[4].vertices[0], 4u);
  EXPECT_EQ(data.anchor_negative_points[4].triangle, mesh::no_triangle);
}

TEST(Bind, ZeroAreaRingFallsBackToANeighbourEdge) {
  // Triangle (3, 4, 5) is collinear and shares nothing with the good triangle (0, 1, 2); its
  // vertices have no normal. Vertex 3's first neighbour at another position is 4.
  const mesh::Topology topology =
      mesh::make_triangle_topology(6, std::vector<uint32_t>{0, 1, 2, 3, 4, 5});
  const std::vector<Vec3> positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0},
                                       {2, 0, 0}, {3, 0, 0}, {4, 0, 0}};
  const BindData data = tangent_space::bind(topology, positions, thesis_options());
  expect_consistent_anchors(topology, data, positions);
  EXPECT_EQ(data.fallback_count, 3u);
  for (uint32_t v = 3; v < 6; ++v) {
    EXPECT_EQ(data.fallback[v], Fallback::degenerate_ring) << "vertex " << v;
  }
  EXPECT_EQ(evaluate(data.anchor_positive[3], positions), positions[4]);
  EXPECT_EQ(evaluate(data.anchor_negative[3], positions), positions[3]);
}

TEST(Bind, CoincidentNeighbourIsSkippedForTheFallbackEdge) {
  // All three corners of triangle (0, 1, 2) share a position except 2: the first neighbour of
  // vertex 0 at a different position is 2, not 1.
  const mesh::Topology topology = mesh::make_triangle_topology(3, std::vector<uint32_t>{0, 1, 2});
  const std::vector<Vec3> positions = {{1, 1, 1}, {1, 1, 1}, {2, 1, 1}};
  const BindData data = tangent_space::bind(topology, positions, thesis_options());
  EXPECT_EQ(data.fallback_count, 3u);
  EXPECT_EQ(evaluate(data.anchor_positive[0], positions), positions[2]);
  EXPECT_EQ(evaluate(data.anchor_negative[0], positions), positions[0]);
}

TEST(Bind, SliverRingTriesTheNextAxis) {
  // One sliver triangle along +Y from the origin: along x both end points project to nearly
  // the same spot (2e-6 apart), so the anchors coincide; along y they are 1 apart.
  const mesh::Topology topology = mesh::make_triangle_topology(3, std::vector<uint32_t>{0, 1, 2});
  const std::vector<Vec3> positions = {{0, 0, 0}, {0.001f, 1, 0}, {-0.001f, 1, 0}};
  const BindData data = tangent_space::bind(topology, positions, thesis_options());
  expect_consistent_anchors(topology, data, positions);
  EXPECT_EQ(data.fallback[0], Fallback::other_axis);
  const Vec3 plus = evaluate(data.anchor_positive[0], positions);
  const Vec3 minus = evaluate(data.anchor_negative[0], positions);
  EXPECT_NEAR(plus.y - minus.y, 1.0f, 1e-5f);
}

TEST(Bind, RejectsWrongSizeAndNonFinitePositions) {
  const test::TestMesh grid = test::make_grid(2, 2);
  EXPECT_THROW(tangent_space::bind(grid.topology, std::span(grid.positions).first(8), thesis_options()),
               std::invalid_argument);
  std::vector<Vec3> broken = grid.positions;
  broken[7].y = std::nanf("");
  try {
    tangent_space::bind(grid.topology, broken, thesis_options());
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("vertex 7"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace pa::tangent_space
