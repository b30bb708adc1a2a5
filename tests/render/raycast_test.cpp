// Embree ray casting and the shading of its hits (raycast.cpp, shade.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <tbb/task_arena.h>

#include <pointanim/render.hpp>

#include "test_meshes.hpp"
#include "views.hpp"

namespace pa::render {
namespace {

// A camera 2 above (0.25, 0.25, 0) looking down -Z; 65 px square, so pixel 32's centre (32.5)
// is the picture's centre and its ray is exactly -Z.
View down_view(DVec3 at = {0.25, 0.25, 0.0}) {
  return pa::test::perspective_view(at + DVec3(0.0, 0.0, 2.0), at, {0.0, 1.0, 0.0}, 40.0, 65, 65);
}

const std::vector<Vec3> triangle_positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
const std::vector<glm::uvec3> one_triangle = {{0, 1, 2}};

// A 1 x 1 grid of 8 x 8 cells (triangles) in the XY plane, as a Surface.
struct Grid {
  test::TestMesh mesh = test::make_grid(8, 8, 0.125f, test::Faces::triangles);
  Surface surface() const { return {mesh.positions, mesh.topology.triangles}; }
};

TEST(RenderRaycast, CentreRayHitsWithHandComputedBarycentrics) {
  const Raycaster raycaster;
  const View view = down_view();
  const Hits hits = raycaster.cast({triangle_positions, one_triangle}, view, 1);
  ASSERT_EQ(hits.width, 65u);
  ASSERT_EQ(hits.height, 65u);
  const size_t centre = 32 * 65 + 32;
  ASSERT_EQ(hits.triangle[centre], 0u);
  // p = (1-u-v) A + u B + v C = (0.25, 0.25, 0): u = v = 0.25, 2 below the eye.
  EXPECT_NEAR(hits.u[centre], 0.25f, 1e-6f);
  EXPECT_NEAR(hits.v[centre], 0.25f, 1e-6f);
  EXPECT_NEAR(hits.distance[centre], 2.0f, 1e-6f);
  // The corner pixel's ray passes outside the triangle (x + y > 1 there).
  const size_t corner = 0 * 65 + 64;
  EXPECT_EQ(hits.triangle[corner], no_hit);
  EXPECT_TRUE(std::isinf(hits.distance[corner]));
}

TEST(RenderRaycast, SamplesSubdivideEachPixel) {
  const Raycaster raycaster;
  const Hits hits = raycaster.cast({triangle_positions, one_triangle}, down_view(), 3);
  EXPECT_EQ(hits.width, 195u);
  EXPECT_EQ(hits.height, 195u);
  EXPECT_EQ(hits.samples, 3u);
  // Sample (97, 97) is the middle sample of pixel (32, 32): the centre ray again.
  EXPECT_NEAR(hits.u[97 * 195 + 97], 0.25f, 1e-6f);
  EXPECT_THROW(raycaster.cast({triangle_positions, one_triangle}, down_view(), 0),
               std::invalid_argument);
  EXPECT_THROW(raycaster.cast({triangle_positions, one_triangle}, down_view(), 5),
               std::invalid_argument);
}

TEST(RenderRaycast, NonFiniteVerticesHideTheirTriangles) {
  const Raycaster raycaster;
  std::vector<Vec3> positions = triangle_positions;
  positions[2].y = std::numeric_limits<float>::quiet_NaN();
  const Hits hits = raycaster.cast({positions, one_triangle}, down_view(), 1);
  for (uint32_t t : hits.triangle)
    EXPECT_EQ(t, no_hit);
}

TEST(RenderRaycast, BadIndicesAreRefused) {
  const Raycaster raycaster;
  const std::vector<glm::uvec3> bad = {{0, 1, 3}};
  EXPECT_THROW(raycaster.cast({triangle_positions, bad}, down_view(), 1), std::invalid_argument);
}

TEST(RenderShade, RenderGivesTheBytesOfShadeOfCast) {
  const Raycaster raycaster;
  const Grid grid;
  const View view = down_view({0.5, 0.5, 0.0});
  std::vector<float> heat(grid.mesh.positions.size(), 0.0f);
  heat[40] = 0.3f;
  heat[41] = 0.1f;
  for (uint32_t samples : {1u, 2u}) {
    for (bool with_heat : {false, true}) {
      SurfaceStyle style;
      style.samples = samples;
      if (with_heat) {
        style.heat = heat;
        style.heat_max = 0.3f;
      }
      const ShadedView direct = raycaster.render(grid.surface(), view, style);
      const ShadedView stored =
          shade(grid.surface(), view, raycaster.cast(grid.surface(), view, samples), style);
      EXPECT_EQ(direct.image, stored.image) << samples << " " << with_heat;
      EXPECT_EQ(direct.depth, stored.depth);
    }
  }
}

TEST(RenderShade, SameBytesWithOneThreadOrAll) {
  const Raycaster raycaster;
  const test::TestMesh sphere = test::make_icosphere(4, 0.4f);
  const Surface surface{sphere.positions, sphere.topology.triangles};
  View view = down_view({0.0, 0.0, 0.0});
  view.camera.eye = {0.7, 0.5, 1.6};
  view.width = 160;
  view.height = 90;
  const SurfaceStyle style;
  const ShadedView all = raycaster.render(surface, view, style);
  ShadedView one;
  tbb::task_arena single(1);
  single.execute([&] { one = raycaster.render(surface, view, style); });
  EXPECT_EQ(all.image, one.image);
  EXPECT_EQ(all.depth, one.depth);
  EXPECT_EQ(encode_png(all.image), encode_png(raycaster.render(surface, view, style).image));
}

TEST(RenderShade, BackgroundIsTheGradientAndDepthIsInfinite) {
  const Raycaster raycaster;
  const View view = down_view();
  const std::vector<glm::uvec3> none;
  const ShadedView empty = raycaster.render({triangle_positions, none}, view, SurfaceStyle{});
  for (uint32_t y = 0; y < view.height; ++y) {
    EXPECT_EQ(empty.image.at(7, y), background_colour(y, view.height));
    EXPECT_TRUE(std::isinf(empty.depth[y * view.width + 7]));
  }
  EXPECT_EQ(background_colour(0, 65), background_top);
  EXPECT_EQ(background_colour(64, 65), background_bottom);
}

TEST(RenderShade, DepthIsTheNearestHit) {
  const Raycaster raycaster;
  const ShadedView shaded =
      raycaster.render({triangle_positions, one_triangle}, down_view(), SurfaceStyle{});
  EXPECT_NEAR(shaded.depth[32 * 65 + 32], 2.0f, 1e-4f);
  EXPECT_NE(shaded.image.at(32, 32), background_colour(32, 65));
}

TEST(RenderShade, BackFacesLookLikeFrontFaces) {
  const Raycaster raycaster;
  const std::vector<glm::uvec3> flipped = {{0, 2, 1}};
  SurfaceStyle style;
  style.wireframe = false;
  const Image front =
      raycaster.render({triangle_positions, one_triangle}, down_view(), style).image;
  const Image back = raycaster.render({triangle_positions, flipped}, down_view(), style).image;
  EXPECT_EQ(front, back);
}

TEST(RenderShade, WireframeDarkensOnlyNearEdges) {
  const Raycaster raycaster;
  SurfaceStyle with, without;
  without.wireframe = false;
  with.samples = without.samples = 1;
  const View view = down_view();
  const Surface surface{triangle_positions, one_triangle};
  const Image a = raycaster.render(surface, view, with).image;
  const Image b = raycaster.render(surface, view, without).image;
  // The centre (0.25 from every edge, tens of pixels) is untouched.
  EXPECT_EQ(a.at(32, 32), b.at(32, 32));
  // The three edges, about 45 pixels each, get lines about a pixel wide; nothing is lighter.
  size_t darker = 0;
  for (uint32_t y = 0; y < view.height; ++y) {
    for (uint32_t x = 0; x < view.width; ++x) {
      const Rgb p = a.at(x, y), q = b.at(x, y);
      EXPECT_LE(p.r, q.r);
      darker += p.r < q.r ? 1 : 0;
    }
  }
  EXPECT_GT(darker, 20u);
  EXPECT_LT(darker, 400u);
}

TEST(RenderShade, RefusesMismatchedInputs) {
  const Raycaster raycaster;
  const Surface surface{triangle_positions, one_triangle};
  const View view = down_view();
  SurfaceStyle style;
  const std::vector<float> two = {1.0f, 2.0f};
  style.heat = two;
  style.heat_max = 1.0f;
  EXPECT_THROW(raycaster.render(surface, view, style), std::invalid_argument);
  const std::vector<float> three = {1.0f, 2.0f, 0.0f};
  style.heat = three;
  style.heat_max = 0.0f;
  EXPECT_THROW(raycaster.render(surface, view, style), std::invalid_argument);
  style = SurfaceStyle{};
  const Hits hits = raycaster.cast(surface, view, 1);
  EXPECT_THROW(shade(surface, view, hits, style), std::invalid_argument);  // 2 samples wanted
  style.samples = 1;
  const std::vector<glm::uvec3> none;
  EXPECT_THROW(shade({triangle_positions, none}, view, hits, style), std::invalid_argument);
}

TEST(RenderNormals, AreaWeightedAndZeroWhenTheyCancel) {
  const std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const std::vector<glm::uvec3> t = {{0, 1, 2}, {0, 2, 1}};
  const auto n = vertex_normals({p, t});
  EXPECT_EQ(n[0], Vec3(0.0f));  // opposite windings cancel
  EXPECT_EQ(n[3], Vec3(0.0f));  // no triangle
  const std::vector<glm::uvec3> u = {{0, 1, 2}, {0, 1, 3}};
  const auto m = vertex_normals({p, u});
  // (0,0,1) * 1 + (0,-1,0) * 1, normalised.
  EXPECT_NEAR(m[0].y, -std::sqrt(0.5f), 1e-6f);
  EXPECT_NEAR(m[0].z, std::sqrt(0.5f), 1e-6f);
  EXPECT_EQ(m[2], Vec3(0, 0, 1));
}

}  // namespace
}  // namespace pa::render
