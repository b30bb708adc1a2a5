// The test mesh generators themselves: counts, index layout, orientation, rigid helpers, bend.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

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

// The corners of polygon p as positions (what every variant below must keep).
std::vector<Vec3> corner_positions(const TestMesh& mesh, uint32_t p) {
  std::vector<Vec3> out;
  for (uint32_t c = mesh.topology.polygon_offsets[p]; c < mesh.topology.polygon_offsets[p + 1];
       ++c) {
    out.push_back(mesh.positions[mesh.topology.polygon_indices[c]]);
  }
  return out;
}

TEST(TestMeshes, PermutedVerticesKeepTheSurface) {
  const TestMesh tube = make_tube(4, 5, 0.5f, 2.0f);
  const PermutedMesh permuted = permute_vertices(tube, 7);
  ASSERT_EQ(permuted.mesh.positions.size(), 20u);
  std::vector<uint32_t> sorted = permuted.old_index;
  std::sort(sorted.begin(), sorted.end());
  for (uint32_t i = 0; i < 20; ++i) {
    EXPECT_EQ(sorted[i], i);  // a permutation
    EXPECT_EQ(permuted.mesh.positions[i], tube.positions[permuted.old_index[i]]);
  }
  EXPECT_NE(permuted.old_index, sorted);  // and not the identity
  for (uint32_t p = 0; p < tube.topology.polygon_count(); ++p) {
    EXPECT_EQ(corner_positions(permuted.mesh, p), corner_positions(tube, p)) << p;
  }
  EXPECT_EQ(permute_vertices(tube, 7).old_index, permuted.old_index);  // reproducible
}

TEST(TestMeshes, RandomDiagonalsSplitEveryQuadIntoItsTwoTriangles) {
  const TestMesh tube = make_tube(6, 8, 0.5f, 2.0f);
  const TestMesh triangles = triangulate_randomly(tube, 3);
  ASSERT_EQ(triangles.topology.polygon_count(), 2 * tube.topology.polygon_count());
  uint32_t along_first_diagonal = 0;
  for (uint32_t p = 0; p < tube.topology.polygon_count(); ++p) {
    const uint32_t* q = tube.topology.polygon_indices.data() + 4 * p;
    const glm::uvec3 a = triangles.topology.triangles[2 * p];
    const glm::uvec3 b = triangles.topology.triangles[2 * p + 1];
    if (a == glm::uvec3(q[0], q[1], q[2])) {
      EXPECT_EQ(b, glm::uvec3(q[0], q[2], q[3]));
      ++along_first_diagonal;
    } else {
      EXPECT_EQ(a, glm::uvec3(q[0], q[1], q[3]));
      EXPECT_EQ(b, glm::uvec3(q[1], q[2], q[3]));
    }
  }
  EXPECT_GT(along_first_diagonal, 0u);
  EXPECT_LT(along_first_diagonal, tube.topology.polygon_count());
  EXPECT_TRUE(all_triangles_face(triangles, [](Vec3 c) { return Vec3(0, c.y, c.z); }));
  EXPECT_THROW(triangulate_randomly(make_tube(3, 3, 1.0f, 1.0f, Faces::triangles), 1),
               std::invalid_argument);
}

TEST(TestMeshes, UnweldGivesEveryCornerItsOwnVertex) {
  const TestMesh tube = make_tube(3, 4, 0.5f, 1.0f, Faces::triangles);
  const TestMesh unwelded = unweld(tube);
  ASSERT_EQ(unwelded.positions.size(), tube.topology.polygon_indices.size());
  for (uint32_t c = 0; c < unwelded.positions.size(); ++c) {
    EXPECT_EQ(unwelded.topology.polygon_indices[c], c);
    EXPECT_EQ(unwelded.positions[c], tube.positions[tube.topology.polygon_indices[c]]);
  }
}

TEST(TestMeshes, SplitVerticesCopiesOnlyWhereTheIslandSaysSo) {
  // A 2 x 1 grid split along its middle column: the right cell uses copies of vertices 1 and 4.
  const TestMesh grid = make_grid(2, 1);
  const TestMesh split = split_vertices(grid, [](uint32_t polygon, uint32_t vertex) {
    return polygon == 1 && (vertex == 1 || vertex == 4) ? 1u : 0u;
  });
  ASSERT_EQ(split.positions.size(), 8u);
  EXPECT_EQ(split.positions[6], grid.positions[1]);
  EXPECT_EQ(split.positions[7], grid.positions[4]);
  EXPECT_EQ(corner_positions(split, 1), corner_positions(grid, 1));
  EXPECT_EQ(split.topology.polygon_indices[4], 6u);  // polygon 1 = (1, 2, 5, 4)
  EXPECT_EQ(split.topology.polygon_indices[7], 7u);
  EXPECT_EQ(split.topology.polygon_indices[1], 1u);  // polygon 0 keeps the originals
}

TEST(TestMeshes, BlendPositionsIsLinearBlendSkinning) {
  const std::vector<Vec3> rest = {Vec3(0, 1, 0), Vec3(2, 1, 0), Vec3(2, 0, 1)};
  const std::vector<float> weights = {0.0f, 1.0f, 0.5f};
  const glm::mat3 quarter = rotation(Vec3(1, 0, 0), 0.5f * pi);  // y -> z, z -> -y
  const std::vector<Vec3> posed = blend_positions(rest, weights, quarter, Vec3(1, 0, 0));
  EXPECT_EQ(posed[0], rest[0]);
  EXPECT_NEAR(glm::length(posed[1] - Vec3(2, 0, 1)), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::length(posed[2] - Vec3(2, -0.5f, 0.5f)), 0.0f, 1e-6f);  // halfway: the chord
  EXPECT_THROW(blend_positions(rest, std::vector<float>(2, 0.0f), quarter, Vec3(0)),
               std::invalid_argument);
}

TEST(TestMeshes, GeneratesAMillionVertexGrid) {
  const TestMesh grid = make_grid(999, 999, 0.001f);
  EXPECT_EQ(grid.topology.vertex_count, 1000000u);
  EXPECT_EQ(grid.topology.triangles.size(), 2u * 999u * 999u);
}

}  // namespace
}  // namespace pa::test
