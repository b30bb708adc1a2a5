// Picks through the Embree scene: watertight edges, barycentrics, refit and rebuild, and the
// stroke state machine.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include <pointanim/picker.hpp>

#include "grid_mesh.hpp"

namespace pa::picker {
namespace {

using test::GridMesh;
using test::make_grid;
using test::top_camera;

Ray ray_towards(const DVec3& origin, const DVec3& target) {
  return Ray{origin, glm::normalize(target - origin)};
}

// Points of a grid where rays are most likely to slip through: every vertex, every edge's
// midpoint and the points a third of the way along each edge and diagonal.
std::vector<DVec3> seam_points(const GridMesh& grid) {
  std::vector<DVec3> points;
  for (uint32_t j = 0; j < grid.ny; ++j) {
    for (uint32_t i = 0; i < grid.nx; ++i) {
      const DVec3 p(grid.positions[grid.index(i, j)]);
      points.push_back(p);
      if (i + 1 < grid.nx) {
        const DVec3 q(grid.positions[grid.index(i + 1, j)]);
        points.push_back(0.5 * (p + q));
        points.push_back(p + (q - p) / 3.0);
      }
      if (j + 1 < grid.ny) {
        const DVec3 q(grid.positions[grid.index(i, j + 1)]);
        points.push_back(0.5 * (p + q));
        points.push_back(p + (q - p) / 3.0);
      }
      if (i + 1 < grid.nx && j + 1 < grid.ny) {
        const DVec3 q(grid.positions[grid.index(i + 1, j + 1)]);
        points.push_back(0.5 * (p + q));
        points.push_back(p + 2.0 * (q - p) / 3.0);
      }
    }
  }
  return points;
}

// Interior seam points only (a ray aimed at the outer boundary may graze past it).
bool interior(const GridMesh& grid, const DVec3& p, double margin) {
  const DVec3 lo(grid.positions.front());
  const DVec3 hi(grid.positions.back());
  return p.x > lo.x + margin && p.x < hi.x - margin && p.y > lo.y + margin && p.y < hi.y - margin;
}

TEST(PickerSeams, RaysThroughSharedEdgesAndVerticesAlwaysHit) {
  const GridMesh grid = make_grid(21, 21, 0.1f, {-1.0f, -1.0f, 0.0f});
  Picker picker(grid.topology);
  picker.set_mesh(grid.positions, grid.positions);
  const DVec3 eyes[] = {{0.0, 0.0, 3.0}, {0.37, -0.81, 2.5}, {-2.0, 1.3, 0.9}, {5.0, 4.0, 1.0}};
  int rays = 0;
  for (const DVec3& target : seam_points(grid)) {
    if (!interior(grid, target, 1e-3))
      continue;
    // Straight down from exactly above: the ray runs exactly through the vertex or edge.
    const Ray down{DVec3(target.x, target.y, 1.0), DVec3(0, 0, -1)};
    const auto hit = picker.pick(down);
    ASSERT_TRUE(hit.has_value()) << "vertical ray at " << target.x << ", " << target.y;
    EXPECT_NEAR(hit->distance, 1.0, 1e-6);
    ++rays;
    for (const DVec3& eye : eyes) {
      const auto oblique = picker.pick(ray_towards(eye, target));
      ASSERT_TRUE(oblique.has_value())
          << "ray from " << eye.x << " to " << target.x << ", " << target.y;
      EXPECT_NEAR(oblique->position.x, target.x, 1e-5);
      EXPECT_NEAR(oblique->position.y, target.y, 1e-5);
      EXPECT_NEAR(oblique->position.z, 0.0, 1e-6);
      ++rays;
    }
  }
  EXPECT_GT(rays, 7000);
  RecordProperty("seam_recoveries", std::to_string(picker.scene_stats().seam_recoveries));
}

// The same on a grid tilted out of every axis plane, so no edge is axis aligned.
TEST(PickerSeams, TiltedGridHasNoCracks) {
  GridMesh grid = make_grid(16, 16, 0.125f, {-1.0f, -1.0f, 0.0f});
  const GridMesh flat = grid;
  const glm::dmat3 rotation = glm::dmat3(0.8, 0.36, -0.48, -0.6, 0.48, -0.64, 0.0, 0.8, 0.6);
  for (Vec3& p : grid.positions)
    p = Vec3(rotation * DVec3(p));
  Picker picker(grid.topology);
  picker.set_mesh(grid.positions, grid.positions);
  const DVec3 normal = rotation * DVec3(0, 0, 1);
  const DVec3 eyes[] = {3.0 * normal, 2.0 * normal + DVec3(0.9, -0.4, 0.2),
                        1.5 * normal - DVec3(0.3, 1.1, 0.0)};
  int rays = 0;
  for (const DVec3& flat_target : seam_points(flat)) {
    if (!interior(flat, flat_target, 1e-3))
      continue;
    const DVec3 target = rotation * flat_target;
    for (const DVec3& eye : eyes) {
      const auto hit = picker.pick(ray_towards(eye, target));
      ASSERT_TRUE(hit.has_value());
      EXPECT_NEAR(glm::length(DVec3(hit->position) - target), 0.0, 1e-5);
      ++rays;
    }
  }
  EXPECT_GT(rays, 2000);
  RecordProperty("seam_recoveries", std::to_string(picker.scene_stats().seam_recoveries));
}

TEST(PickerHits, BarycentricsReproduceTheHitPoint) {
  GridMesh grid = make_grid(30, 30, 0.1f, {-1.5f, -1.5f, 0.0f});
  test::Lcg random(11);
  for (Vec3& p : grid.positions)
    p.z = static_cast<float>(0.2 * random.next());
  Picker picker(grid.topology);
  picker.set_mesh(grid.positions, grid.positions);
  int hits = 0;
  for (int k = 0; k < 500; ++k) {
    const DVec3 eye(4.0 * random.next() - 2.0, 4.0 * random.next() - 2.0, 2.0 + random.next());
    const DVec3 target(2.6 * random.next() - 1.3, 2.6 * random.next() - 1.3, 0.1);
    const Ray ray = ray_towards(eye, target);
    const auto hit = picker.pick(ray);
    if (!hit)
      continue;
    ++hits;
    const glm::uvec3 tri = grid.topology.triangles.at(hit->point.triangle);
    const double u = hit->point.u, v = hit->point.v;
    EXPECT_GE(u, 0.0);
    EXPECT_GE(v, 0.0);
    EXPECT_LE(u + v, 1.0 + 1e-6);
    const DVec3 a(grid.positions[tri.x]), b(grid.positions[tri.y]), c(grid.positions[tri.z]);
    const DVec3 barycentric = (1 - u - v) * a + u * b + v * c;
    const DVec3 along = ray.origin + static_cast<double>(hit->distance) * ray.direction;
    EXPECT_NEAR(glm::length(barycentric - along), 0.0, 2e-5);
    EXPECT_NEAR(glm::length(DVec3(hit->position) - barycentric), 0.0, 2e-6);
    // The nearest vertex is the corner closest to the hit.
    double best = std::numeric_limits<double>::infinity();
    for (uint32_t corner : {tri.x, tri.y, tri.z}) {
      best = std::min(best, glm::length(DVec3(grid.positions[corner]) - barycentric));
    }
    EXPECT_NEAR(glm::length(DVec3(grid.positions[hit->nearest_vertex]) - barycentric), best, 1e-6);
    EXPECT_TRUE(hit->nearest_vertex == tri.x || hit->nearest_vertex == tri.y ||
                hit->nearest_vertex == tri.z);
  }
  EXPECT_GT(hits, 300);
}

TEST(PickerHits, NearestOfTwoLayersAndMisses) {
  // Two 3 x 3 grids, one at z = 0 and one at z = 1 (vertices 9..17).
  const GridMesh lower = make_grid(3, 3);
  std::vector<uint32_t> sizes(8, 4);
  std::vector<uint32_t> corners = lower.topology.polygon_indices;
  for (uint32_t c : lower.topology.polygon_indices)
    corners.push_back(c + 9);
  Picker picker(mesh::make_topology(18, sizes, corners));
  std::vector<Vec3> positions = lower.positions;
  for (Vec3 p : lower.positions)
    positions.push_back(p + Vec3(0, 0, 1));
  picker.set_mesh(positions, positions);
  const auto from_above = picker.pick(Ray{{0.7, 1.2, 5.0}, {0, 0, -1}});
  ASSERT_TRUE(from_above.has_value());
  EXPECT_NEAR(from_above->position.z, 1.0, 1e-6);
  EXPECT_NEAR(from_above->distance, 4.0, 1e-6);
  EXPECT_GE(from_above->point.triangle, 8u);  // the upper grid's triangles come second
  const auto from_below = picker.pick(Ray{{0.7, 1.2, -5.0}, {0, 0, 1}});
  ASSERT_TRUE(from_below.has_value());  // no back-face culling
  EXPECT_NEAR(from_below->position.z, 0.0, 1e-6);
  EXPECT_FALSE(picker.pick(Ray{{0.7, 1.2, 5.0}, {0, 0, 1}}).has_value());   // pointing away
  EXPECT_FALSE(picker.pick(Ray{{3.5, 1.0, 5.0}, {0, 0, -1}}).has_value());  // beside the mesh
}

TEST(PickerScene, RefitFindsTheMovedSurfaceAndNewTopologyRebuilds) {
  const GridMesh grid = make_grid(5, 5);
  Picker picker(grid.topology);
  picker.set_camera(top_camera());
  EXPECT_EQ(picker.scene_stats().builds, 0u);
  picker.set_mesh(grid.positions, grid.positions);
  EXPECT_EQ(picker.scene_stats().builds, 1u);
  EXPECT_EQ(picker.scene_stats().refits, 0u);
  auto hit = picker.pick_pixel(50, 50);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance, 10.0, 1e-5);

  // Raise the mesh by 2: the refitted BVH finds it there.
  std::vector<Vec3> moved = grid.positions;
  for (Vec3& p : moved)
    p.z += 2.0f;
  picker.set_mesh(moved, grid.positions);
  EXPECT_EQ(picker.scene_stats().builds, 1u);
  EXPECT_EQ(picker.scene_stats().refits, 1u);
  hit = picker.pick_pixel(50, 50);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance, 8.0, 1e-5);
  EXPECT_NEAR(hit->position.z, 2.0, 1e-6);
  // Carry it 20 units away: the old place is empty, the new one is found.
  for (Vec3& p : moved)
    p.x -= 20.0f;
  picker.set_mesh(moved, grid.positions);
  EXPECT_EQ(picker.scene_stats().builds, 1u);
  EXPECT_EQ(picker.scene_stats().refits, 2u);
  EXPECT_FALSE(picker.pick_pixel(50, 50).has_value());
  const auto far_left = picker.pick(Ray{{-18.5, 2.5, 10.0}, {0, 0, -1}});
  ASSERT_TRUE(far_left.has_value());
  EXPECT_NEAR(far_left->position.x, -18.5, 1e-5);
  EXPECT_NEAR(far_left->position.z, 2.0, 1e-6);

  // A topology of another size: the next set_mesh rebuilds, and picks index the new triangles.
  const GridMesh small = make_grid(3, 2, 2.0f, {1.0f, 1.0f, 0.5f});
  picker.set_topology(small.topology);
  EXPECT_FALSE(picker.has_mesh());
  EXPECT_THROW(picker.pick_pixel(50, 50), std::logic_error);
  EXPECT_THROW(picker.set_mesh(moved, moved), std::invalid_argument);  // 25 positions, 6 needed
  picker.set_mesh(small.positions, small.positions);
  EXPECT_EQ(picker.scene_stats().builds, 2u);
  hit = picker.pick_pixel(50, 50);
  ASSERT_TRUE(hit.has_value());
  EXPECT_LT(hit->point.triangle, 4u);
  EXPECT_NEAR(hit->distance, 9.5, 1e-5);
  picker.set_mesh(small.positions, small.positions);
  EXPECT_EQ(picker.scene_stats().builds, 2u);
  EXPECT_EQ(picker.scene_stats().refits, 3u);
}

TEST(PickerScene, RefusesBadPositionsAndTopology) {
  const GridMesh grid = make_grid(3, 3);
  Picker picker(grid.topology);
  EXPECT_THROW(picker.pick(Ray{}), std::logic_error);  // no mesh yet
  std::vector<Vec3> short_list(grid.positions.begin(), grid.positions.end() - 1);
  EXPECT_THROW(picker.set_mesh(short_list, grid.positions), std::invalid_argument);
  EXPECT_THROW(picker.set_mesh(grid.positions, short_list), std::invalid_argument);
  std::vector<Vec3> bad = grid.positions;
  bad[4].y = std::numeric_limits<float>::quiet_NaN();
  try {
    picker.set_mesh(grid.positions, bad);
    FAIL() << "a NaN position was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("skinned position of vertex 4"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(picker.has_mesh());
  picker.set_mesh(grid.positions, grid.positions);
  EXPECT_THROW(picker.pick(Ray{{0, 0, 1}, {0, 0, 0}}), std::invalid_argument);
  EXPECT_THROW(picker.pick(Ray{{0, std::numeric_limits<double>::infinity(), 1}, {0, 0, -1}}),
               std::invalid_argument);

  mesh::Topology broken = grid.topology;
  broken.triangles[3].y = 9;
  EXPECT_THROW(Picker{broken}, std::invalid_argument);
}

TEST(PickerStroke, PressThatMissesStartsNoStroke) {
  const GridMesh grid = make_grid(5, 5);
  Picker picker(grid.topology);
  picker.set_camera(top_camera());
  picker.set_mesh(grid.positions, grid.positions);
  EXPECT_FALSE(picker.press(1, 1).has_value());  // world (-7.8, 11.8): beside the grid
  EXPECT_FALSE(picker.in_stroke());
  EXPECT_THROW(picker.drag(50, 50), std::logic_error);
  EXPECT_THROW(picker.release(50, 50), std::logic_error);
}

TEST(PickerStroke, StateErrors) {
  const GridMesh grid = make_grid(5, 5);
  Picker picker(grid.topology);
  picker.set_camera(top_camera());
  EXPECT_THROW(picker.press(50, 50), std::logic_error);  // no mesh yet
  picker.set_mesh(grid.positions, grid.positions);
  EXPECT_THROW(picker.drag(50, 50), std::logic_error);
  EXPECT_THROW(picker.release(50, 50), std::logic_error);
  ASSERT_TRUE(picker.press(50, 50).has_value());
  EXPECT_TRUE(picker.in_stroke());
  EXPECT_THROW(picker.press(50, 50), std::logic_error);
  EXPECT_THROW(picker.set_topology(grid.topology), std::logic_error);
  EXPECT_THROW(picker.drag(std::numeric_limits<double>::quiet_NaN(), 50), std::invalid_argument);
  EXPECT_TRUE(picker.in_stroke());
  picker.release(50, 50);
  EXPECT_FALSE(picker.in_stroke());
  EXPECT_THROW(picker.release(50, 50), std::logic_error);
}

// A camera moved mid-stroke so that the release ray runs parallel to the drag plane: the
// move has no defined end point, so nothing moves and every touched vertex is counted.
TEST(PickerStroke, MoveWhoseRayMissesThePlaneFallsBack) {
  const GridMesh grid = make_grid(5, 5);
  Picker picker(grid.topology);
  picker.set_camera(top_camera());
  picker.set_mesh(grid.positions, grid.positions);
  picker.set_brush(Brush{Tool::move, 1.5, 1.0, Falloff::linear});
  ASSERT_TRUE(picker.press(50, 50).has_value());
  View side;
  side.camera.eye = {-5, 2, 0};
  side.camera.target = {0, 2, 0};
  side.camera.up = {0, 0, 1};
  side.width = side.height = 100;
  picker.set_camera(side);
  const StrokeResult result = picker.release(50, 50);  // direction (1, 0, 0), plane z = 0
  ASSERT_EQ(result.vertices.size(), 9u);
  EXPECT_EQ(result.fallback_count, 9u);
  for (size_t i = 0; i < result.vertices.size(); ++i) {
    EXPECT_EQ(result.displayed[i], grid.positions[result.vertices[i]]);
  }
}

}  // namespace
}  // namespace pa::picker
