// The renderer's bounds, framing default and triangulation (camera.cpp); the camera's rays and
// projection are tests/camera's.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include <pointanim/render.hpp>

namespace pa::render {
namespace {

void expect_near(DVec3 a, DVec3 b, double tolerance = 1e-12) {
  EXPECT_NEAR(a.x, b.x, tolerance);
  EXPECT_NEAR(a.y, b.y, tolerance);
  EXPECT_NEAR(a.z, b.z, tolerance);
}

TEST(RenderBounds, BoxCentreAndHalfDiagonalIgnoringNonFinite) {
  BoundsAccumulator acc;
  EXPECT_TRUE(acc.empty());
  EXPECT_EQ(acc.sphere().radius, 0.0);
  const std::vector<Vec3> a = {{0, 0, 0}, {2, 0, 0}, {std::nanf(""), 5, 5}};
  const std::vector<Vec3> b = {{0, 4, 0}, {1, 1, -4}};
  acc.add(a);
  acc.add(b);
  EXPECT_FALSE(acc.empty());
  const Sphere s = acc.sphere();
  expect_near(s.centre, {1.0, 2.0, -2.0});
  EXPECT_NEAR(s.radius, std::sqrt(4.0 + 16.0 + 16.0) / 2.0, 1e-12);  // box 2 x 4 x 4
  // The order of the poses does not matter.
  BoundsAccumulator other;
  other.add(b);
  other.add(a);
  EXPECT_EQ(other.sphere().centre, s.centre);
  EXPECT_EQ(other.sphere().radius, s.radius);
}

TEST(RenderFraming, ThreeQuarterViewThatContainsTheSphere) {
  const Sphere sphere{{1.0, -2.0, 3.0}, 2.5};
  for (const double aspect : {16.0 / 9.0, 1.0, 0.5}) {
    View view;
    view.width = static_cast<uint32_t>(std::lround(400 * std::max(aspect, 1.0)));
    view.height = static_cast<uint32_t>(std::lround(view.width / aspect));
    view.camera = framing_camera(sphere, static_cast<double>(view.width) / view.height, 35.0);
    EXPECT_NO_THROW(validate_view(view));
    EXPECT_EQ(view.camera.target, sphere.centre);
    const DVec3 towards_eye = glm::normalize(view.camera.eye - sphere.centre);
    const double elevation = 20.0 * std::numbers::pi / 180.0;
    expect_near(towards_eye,
                {std::sin(std::numbers::pi / 4) * std::cos(elevation), std::sin(elevation),
                 std::cos(std::numbers::pi / 4) * std::cos(elevation)});
    // Every point of the sphere projects inside the picture.
    for (int i = 0; i < 200; ++i) {
      const double theta = std::acos(1.0 - 2.0 * (i + 0.5) / 200.0);
      const double phi = i * std::numbers::pi * (3.0 - std::sqrt(5.0));
      const DVec3 p =
          sphere.centre + sphere.radius * DVec3(std::sin(theta) * std::cos(phi), std::cos(theta),
                                                std::sin(theta) * std::sin(phi));
      const auto q = project(view, p);
      ASSERT_TRUE(q.has_value());
      EXPECT_GT(q->pixel.x, 0.0);
      EXPECT_LT(q->pixel.x, view.width);
      EXPECT_GT(q->pixel.y, 0.0);
      EXPECT_LT(q->pixel.y, view.height);
    }
  }
  // A point cloud of one point is framed as a unit sphere.
  const Camera c = framing_camera(Sphere{{0, 0, 0}, 0.0}, 1.0, 35.0);
  EXPECT_GT(glm::length(c.eye), 1.0);
  EXPECT_THROW(framing_camera(sphere, 0.0), std::invalid_argument);
}

TEST(RenderTriangles, FanTriangulationInPolygonOrder) {
  const std::vector<uint32_t> sizes = {4, 3, 5};
  const std::vector<uint32_t> indices = {0, 1, 2, 3, 3, 2, 4, 4, 5, 6, 7, 8};
  const auto t = fan_triangles(9, sizes, indices);
  ASSERT_EQ(t.size(), 2u + 1u + 3u);
  EXPECT_EQ(t[0], glm::uvec3(0, 1, 2));
  EXPECT_EQ(t[1], glm::uvec3(0, 2, 3));
  EXPECT_EQ(t[2], glm::uvec3(3, 2, 4));
  EXPECT_EQ(t[3], glm::uvec3(4, 5, 6));
  EXPECT_EQ(t[5], glm::uvec3(4, 7, 8));
  EXPECT_THROW(fan_triangles(8, sizes, indices), std::invalid_argument);  // index 8
  const std::vector<uint32_t> two = {2};
  EXPECT_THROW(fan_triangles(9, two, std::vector<uint32_t>{0, 1}), std::invalid_argument);
  const std::vector<uint32_t> short_sizes = {3};
  EXPECT_THROW(fan_triangles(9, short_sizes, std::vector<uint32_t>{0, 1}), std::invalid_argument);
  EXPECT_THROW(fan_triangles(9, short_sizes, std::vector<uint32_t>{0, 1, 2, 3}),
               std::invalid_argument);
}

}  // namespace
}  // namespace pa::render
