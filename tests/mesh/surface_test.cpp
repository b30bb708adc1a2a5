// Surface points, normalize_or_zero and area-weighted vertex normals against hand values.
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <pointanim/mesh.hpp>

#include "test_meshes.hpp"

namespace pa::mesh {
namespace {

void expect_near(Vec3 actual, Vec3 expected, float tolerance = 1e-6f) {
  EXPECT_NEAR(actual.x, expected.x, tolerance);
  EXPECT_NEAR(actual.y, expected.y, tolerance);
  EXPECT_NEAR(actual.z, expected.z, tolerance);
}

TEST(SurfacePoint, InterpolatesInEmbreeConvention) {
  const Topology topology = make_triangle_topology(3, std::vector<uint32_t>{0, 1, 2});
  const std::vector<Vec3> positions = {{0, 0, 0}, {2, 0, 0}, {0, 4, 0}};
  // (1 - u - v) A + u B + v C = 0.25 (2, 0, 0) + 0.5 (0, 4, 0).
  expect_near(interpolate(topology, {0, 0.25f, 0.5f}, positions), {0.5f, 2.0f, 0.0f});
  expect_near(interpolate(topology, {0, 0.0f, 0.0f}, positions), positions[0]);
  expect_near(interpolate(topology, {0, 0.0f, 1.0f}, positions), positions[2]);
}

TEST(SurfacePoint, NearestVertexIsTheClosestCorner) {
  const Topology topology = make_triangle_topology(4, std::vector<uint32_t>{3, 1, 2});
  const std::vector<Vec3> positions = {{9, 9, 9}, {2, 0, 0}, {0, 4, 0}, {0, 0, 0}};
  EXPECT_EQ(nearest_vertex(topology, {0, 0.1f, 0.1f}, positions), 3u);
  EXPECT_EQ(nearest_vertex(topology, {0, 0.7f, 0.1f}, positions), 1u);
  // (0.9, 0.8, 0) is 1.20 from corner 3 and 1.36 from corner 1, although corner 1 has the
  // largest barycentric weight (0.45): distance decides, not weight.
  EXPECT_EQ(nearest_vertex(topology, {0, 0.45f, 0.2f}, positions), 3u);
  EXPECT_EQ(nearest_vertex(topology, {0, 0.1f, 0.8f}, positions), 2u);
}

TEST(SurfacePoint, OutOfRangeTriangleThrows) {
  const Topology topology = make_triangle_topology(3, std::vector<uint32_t>{0, 1, 2});
  const std::vector<Vec3> positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(interpolate(topology, {1, 0.0f, 0.0f}, positions), std::out_of_range);
  EXPECT_THROW(interpolate(topology, {no_triangle, 0.0f, 0.0f}, positions), std::out_of_range);
  EXPECT_THROW(nearest_vertex(topology, {0, 0.0f, 0.0f}, std::span(positions).first(2)),
               std::out_of_range);
}

TEST(NormalizeOrZero, HandlesTinyHugeAndInvalidVectors) {
  expect_near(normalize_or_zero({3, 0, 4}), {0.6f, 0.0f, 0.8f});
  // 1e-30 squared underflows; scaling by the largest component first keeps it.
  expect_near(normalize_or_zero({1e-30f, 0, 1e-30f}), {std::sqrt(0.5f), 0.0f, std::sqrt(0.5f)});
  expect_near(normalize_or_zero({3e38f, -3e38f, 0}), {std::sqrt(0.5f), -std::sqrt(0.5f), 0.0f});
  EXPECT_EQ(normalize_or_zero({0, 0, 0}), Vec3(0.0f));
  EXPECT_EQ(normalize_or_zero({1e-40f, 0, 0}), Vec3(0.0f));  // subnormal: no direction
  EXPECT_EQ(normalize_or_zero({std::numeric_limits<float>::quiet_NaN(), 1, 0}), Vec3(0.0f));
  EXPECT_EQ(normalize_or_zero({1, std::numeric_limits<float>::infinity(), 0}), Vec3(0.0f));
}

TEST(VertexNormals, FlatGridPointsUp) {
  const test::TestMesh grid = test::make_grid(4, 3, 0.5f);
  const Adjacency adjacency = build_adjacency(grid.topology);
  std::vector<Vec3> normals(grid.positions.size());
  EXPECT_EQ(vertex_normals(grid.topology, adjacency, grid.positions, normals), 0u);
  for (const Vec3 n : normals) {
    EXPECT_EQ(n, Vec3(0, 0, 1));
  }
}

TEST(VertexNormals, AreaWeightedSumOfTwoHingedTriangles) {
  // T0 = (0, 1, 2): cross((1,0,0), (0,1,0)) = (0, 0, 1);
  // T1 = (1, 0, 3): cross((-1,0,0), (-1,-2,2)) = (0, 2, 2), twice as large.
  const Topology topology = make_triangle_topology(4, std::vector<uint32_t>{0, 1, 2, 1, 0, 3});
  const std::vector<Vec3> positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -2, 2}};
  const Adjacency adjacency = build_adjacency(topology);
  std::vector<Vec3> normals(4);
  EXPECT_EQ(vertex_normals(topology, adjacency, positions, normals), 0u);
  const float r13 = 1.0f / std::sqrt(13.0f);
  expect_near(normals[0], {0.0f, 2.0f * r13, 3.0f * r13});
  expect_near(normals[1], {0.0f, 2.0f * r13, 3.0f * r13});
  expect_near(normals[2], {0.0f, 0.0f, 1.0f});
  expect_near(normals[3], {0.0f, std::sqrt(0.5f), std::sqrt(0.5f)});
}

TEST(VertexNormals, DegenerateVerticesGetZeroAndAreCounted) {
  // Triangle 0 is fine; triangle 1 (3, 4, 5) is collinear; vertex 6 is isolated.
  const Topology topology = make_triangle_topology(7, std::vector<uint32_t>{0, 1, 2, 3, 4, 5});
  const std::vector<Vec3> positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0},
                                       {1, 1, 1}, {2, 2, 2}, {5, 5, 5}};
  const Adjacency adjacency = build_adjacency(topology);
  std::vector<Vec3> normals(7, Vec3(7.0f));
  EXPECT_EQ(vertex_normals(topology, adjacency, positions, normals), 4u);
  for (uint32_t v = 3; v < 7; ++v) {
    EXPECT_EQ(normals[v], Vec3(0.0f)) << "vertex " << v;
  }
  expect_near(normals[0], {0, 0, 1});
}

TEST(VertexNormals, SphereNormalsPointOutwardAndMatchTheRadius) {
  const test::TestMesh sphere = test::make_icosphere(3, 2.0f);
  const Adjacency adjacency = build_adjacency(sphere.topology);
  std::vector<Vec3> normals(sphere.positions.size());
  EXPECT_EQ(vertex_normals(sphere.topology, adjacency, sphere.positions, normals), 0u);
  for (size_t v = 0; v < normals.size(); ++v) {
    EXPECT_NEAR(glm::length(normals[v]), 1.0f, 1e-6f);
    EXPECT_GT(glm::dot(normals[v], sphere.positions[v] * 0.5f), 0.995f) << "vertex " << v;
  }
}

TEST(VertexNormals, BitIdenticalWithOneAndTwoThreads) {
  const test::TestMesh sphere = test::make_icosphere(5);
  const Adjacency adjacency = build_adjacency(sphere.topology);
  std::vector<Vec3> one(sphere.positions.size()), two(sphere.positions.size());
  tbb::task_arena(1).execute(
      [&] { vertex_normals(sphere.topology, adjacency, sphere.positions, one); });
  tbb::task_arena(2).execute(
      [&] { vertex_normals(sphere.topology, adjacency, sphere.positions, two); });
  EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(Vec3)), 0);
}

TEST(VertexNormals, RejectsMismatchedSizes) {
  const test::TestMesh grid = test::make_grid(2, 2);
  const Adjacency adjacency = build_adjacency(grid.topology);
  std::vector<Vec3> normals(grid.positions.size() - 1);
  EXPECT_THROW(vertex_normals(grid.topology, adjacency, grid.positions, normals),
               std::invalid_argument);
  std::vector<Vec3> right(grid.positions.size());
  EXPECT_THROW(vertex_normals(grid.topology, adjacency, std::span(grid.positions).first(3), right),
               std::invalid_argument);
}

}  // namespace
}  // namespace pa::mesh
