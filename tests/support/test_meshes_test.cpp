// The test mesh generators themselves: counts, index layout, orientation, rigid helpers, bend.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "test_meshes.hpp"

namespace pa::test {
namespace {

constexpr float pi = std::numbers::pi_v<float>;

// Sum of the triangle cross products dotted with the outward direction of their centroid.
bool all_triangles_face(const TestMesh& mesh, auto outward) {
  for (const glm::uvec3 tri : mesh.topology.triangles) {
    const Vec3 a = mesh.positions[tri.x], b = mesh.positions[tri.y], c = mesh.positions[tri.z];
    if (!(glm::dot(glm::cross(b - a, c - a), outward((a + b + c) / 3.0f)) > 0.0f)) {
      return false;
    }
  }
  return true;
}

TEST(TestMeshes, GridLayoutAndOrientation) {
  const TestMesh grid = make_grid(3, 2, 0.5f);
  ASSERT_EQ(grid.positions.size(), 12u);
  EXPECT_EQ(grid.topology.polygon_count(), 6u);
  EXPECT_EQ(grid.positions[2 * 4 + 3], Vec3(1.5f, 1.0f, 0.0f));  // vertex (3, 2)
  EXPECT_TRUE(all_triangles_face(grid, [](Vec3) { return Vec3(0, 0, 1); }));
  const TestMesh triangles = make_grid(3, 2, 0.5f, Faces::triangles);
  EXPECT_EQ(triangles.topology.polygon_count(), 12u);
  EXPECT_EQ(triangles.topology.triangles[0], glm::uvec3(0, 1, 5));
  EXPECT_TRUE(all_triangles_face(triangles, [](Vec3) { return Vec3(0, 0, 1); }));
}

TEST(TestMeshes, TubeLayoutAndOutwardNormals) {
  const TestMesh tube = make_tube(5, 8, 0.5f, 2.0f);
  ASSERT_EQ(tube.positions.size(), 40u);
  EXPECT_EQ(tube.topology.polygon_count(), 32u);
  EXPECT_NEAR(tube.positions[3 * 8 + 2].x, 1.5f, 1e-6f);  // ring 3 of 5 along length 2
  EXPECT_NEAR(tube.positions[3 * 8 + 2].y, 0.0f, 1e-6f);  // segment 2 of 8: a quarter turn
  EXPECT_NEAR(tube.positions[3 * 8 + 2].z, 0.5f, 1e-6f);
  auto outward = [](Vec3 p) { return Vec3(0, p.y, p.z); };
  EXPECT_TRUE(all_triangles_face(tube, outward));
  EXPECT_TRUE(all_triangles_face(make_tube(5, 8, 0.5f, 2.0f, Faces::triangles), outward));
}

TEST(TestMeshes, TorusAndIcosphereAreClosedAndOutward) {
  const TestMesh torus = make_torus(12, 6, 2.0f, 0.5f);
  EXPECT_EQ(torus.positions.size(), 72u);
  EXPECT_TRUE(all_triangles_face(torus, [](Vec3 p) {
    const Vec3 centre = 2.0f * glm::normalize(Vec3(p.x, p.y, 0.0f));
    return p - centre;
  }));
  for (uint32_t s = 0; s < 4; ++s) {
    const TestMesh sphere = make_icosphere(s, 3.0f);
    const uint32_t expected = 10u * (1u << (2 * s)) + 2u;
    EXPECT_EQ(sphere.topology.vertex_count, expected);
    EXPECT_EQ(sphere.topology.triangles.size(), 20u * (1u << (2 * s)));
    EXPECT_TRUE(all_triangles_face(sphere, [](Vec3 p) { return p; }));
    for (const Vec3 p : sphere.positions) {
      EXPECT_NEAR(glm::length(p), 3.0f, 1e-5f);
    }
  }
}

TEST(TestMeshes, RotationIsRightHandedAndOrthonormal) {
  const glm::mat3 quarter = rotation(Vec3(0, 0, 2), pi / 2);
  const Vec3 x = quarter * Vec3(1, 0, 0);
  EXPECT_NEAR(x.x, 0.0f, 1e-7f);
  EXPECT_NEAR(x.y, 1.0f, 1e-7f);
  const glm::mat3 r = rotation(Vec3(1, 2, -0.5f), 1.1f);
  const glm::mat3 identity = glm::transpose(r) * r;
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(identity[c][k], c == k ? 1.0f : 0.0f, 1e-6f);
    }
  }
  EXPECT_NEAR(glm::determinant(r), 1.0f, 1e-6f);
  const Vec3 axis = glm::normalize(Vec3(1, 2, -0.5f));
  const Vec3 on_axis = r * axis;  // the axis is fixed
  EXPECT_NEAR(glm::length(on_axis - axis), 0.0f, 1e-6f);
  const std::vector<Vec3> moved = rigid_transform(std::vector<Vec3>{{1, 0, 0}}, quarter, {0, 0, 5});
  EXPECT_NEAR(moved[0].y, 1.0f, 1e-6f);
  EXPECT_NEAR(moved[0].z, 5.0f, 1e-6f);
}

TEST(TestMeshes, BendKeepsTheFirstBoneAndRotatesTheSecondRigidly) {
  const TestMesh tube = make_tube(41, 12, 0.5f, 4.0f);
  const Bend bend{2.0f, pi / 2, 0.8f};
  EXPECT_EQ(bend_weight(bend, 1.6f), 0.0f);
  EXPECT_NEAR(bend_weight(bend, 2.0f), 0.5f, 1e-6f);
  EXPECT_EQ(bend_weight(bend, 2.4f), 1.0f);
  const std::vector<Vec3> bent = bend_positions(tube.positions, bend);
  for (size_t v = 0; v < bent.size(); ++v) {
    const Vec3 rest = tube.positions[v];
    if (rest.x <= 1.6f) {
      EXPECT_EQ(bent[v], rest);
    } else if (rest.x >= 2.4f) {
      // A quarter turn about +Z through (2, 0, 0): (x, y, z) -> (2 - y, x - 2, z).
      EXPECT_NEAR(bent[v].x, 2.0f - rest.y, 1e-5f);
      EXPECT_NEAR(bent[v].y, rest.x - 2.0f, 1e-5f);
      EXPECT_NEAR(bent[v].z, rest.z, 1e-6f);
      const Vec3 transported = bend_rotation(bend, rest.x) * Vec3(0, 1, 0);
      EXPECT_NEAR(transported.x, -1.0f, 1e-6f);
    }
  }
  // A hard step when the zone is empty.
  EXPECT_EQ(bend_weight(Bend{2.0f, 1.0f, 0.0f}, 1.999f), 0.0f);
  EXPECT_EQ(bend_weight(Bend{2.0f, 1.0f, 0.0f}, 2.0f), 1.0f);
}

TEST(TestMeshes, GeneratesAMillionVertexGrid) {
  const TestMesh grid = make_grid(999, 999, 0.001f);
  EXPECT_EQ(grid.topology.vertex_count, 1000000u);
  EXPECT_EQ(grid.topology.triangles.size(), 2u * 999u * 999u);
}

}  // namespace
}  // namespace pa::test
