// The one camera (src/camera): perspective rays against click-session-v1's worked example and
// hand-computed directions, orthographic rays against hand-computed origins, the one rule, and
// the projection that inverts the rays (the renderer's).
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <pointanim/camera.hpp>

#include "views.hpp"

namespace pa::camera {
namespace {

// The camera of click-session-v1 examples/arm_rigid_three_keys.json (800 x 600 viewport).
View example_camera() {
  return test::perspective_view({0.8, 0.6, 4.5}, {1.0, 0.1, 0.0}, {0.0, 1.0, 0.0}, 35.0, 800, 600);
}

void expect_direction(const Ray& ray, const DVec3& expected) {
  EXPECT_NEAR(ray.direction.x, expected.x, 1e-9);
  EXPECT_NEAR(ray.direction.y, expected.y, 1e-9);
  EXPECT_NEAR(ray.direction.z, expected.z, 1e-9);
}

// Values copied from examples/arm_rigid_three_keys.expected.json, "rays".
TEST(CameraRay, MatchesTheSpecExampleDirections) {
  const View camera = example_camera();
  expect_direction(view_ray(camera, 0.0, 0.0),
                   {-0.3313451216724359, 0.17974333313263774, -0.9262303949548666});
  expect_direction(view_ray(camera, 400.0, 300.0),
                   {0.044129578164068775, -0.11032394541017197, -0.9929155086915477});
  expect_direction(view_ray(camera, 799.5, 123.25),
                   {0.4221314639408273, 0.0675282171061233, -0.9040160214540682});
}

TEST(CameraRay, OriginIsTheEyeAndDirectionIsUnit) {
  const View camera = example_camera();
  for (double x : {0.0, 13.5, 400.0, 800.0}) {
    for (double y : {0.0, 299.25, 600.0}) {
      const Ray ray = view_ray(camera, x, y);
      EXPECT_EQ(ray.origin, camera.camera.eye);
      EXPECT_NEAR(std::sqrt(ray.direction.x * ray.direction.x + ray.direction.y * ray.direction.y +
                            ray.direction.z * ray.direction.z),
                  1.0, 1e-15);
    }
  }
}

// Looking down -z with fov 90 on a square viewport: r = +x, u = +y, t = 1, so pixel (x, y)
// has direction (2x/w - 1, 1 - 2y/h, -1) normalised; the centre pixel is the view axis.
TEST(CameraRay, HandComputedTopDownCamera) {
  const View camera = test::top_view();  // eye (2, 2, 10), target (2, 2, 0), 100 x 100
  expect_direction(view_ray(camera, 50, 50), {0, 0, -1});
  const double n = std::sqrt(0.1 * 0.1 + 1.0);
  expect_direction(view_ray(camera, 55, 50), {0.1 / n, 0, -1 / n});
  // y grows downwards: a pixel below the centre looks towards -y.
  expect_direction(view_ray(camera, 50, 55), {0, -0.1 / n, -1 / n});
  // No half-pixel shift: the top-left corner of the viewport is pixel (0, 0).
  const double m = std::sqrt(3.0);
  expect_direction(view_ray(camera, 0, 0), {-1 / m, 1 / m, -1 / m});
}

TEST(CameraRay, AspectScalesOnlyTheHorizontal) {
  View camera;
  camera.camera.eye = {0, 0, 0};
  camera.camera.target = {0, 0, -1};
  camera.camera.fov_y_deg = 90.0;
  camera.width = 200;
  camera.height = 100;
  const double n = std::sqrt(2.0);
  expect_direction(view_ray(camera, 150, 50), {1 / n, 0, -1 / n});  // sx = 0.5 * 1 * 2
  expect_direction(view_ray(camera, 100, 0), {0, 1 / n, -1 / n});   // sy = 1
}

TEST(CameraRay, ForwardIsTheNormalisedViewDirection) {
  const View camera = example_camera();
  const DVec3 f = forward(camera.camera);
  const DVec3 view = camera.camera.target - camera.camera.eye;
  const double length = std::sqrt(view.x * view.x + view.y * view.y + view.z * view.z);
  EXPECT_NEAR(f.x, view.x / length, 1e-15);
  EXPECT_NEAR(f.y, view.y / length, 1e-15);
  EXPECT_NEAR(f.z, view.z / length, 1e-15);
  // The ray through the viewport centre is the forward direction.
  expect_direction(view_ray(camera, 400, 300), f);
}

TEST(ValidateCamera, RefusesUnusableCameras) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NO_THROW(validate_view(example_camera()));
  auto refused = [](auto change) {
    View camera = example_camera();
    change(camera);
    EXPECT_THROW(validate_view(camera), std::invalid_argument);
    EXPECT_THROW(view_ray(camera, 1, 1), std::invalid_argument);
  };
  refused([](View& v) { v.camera.fov_y_deg = 0.0; });
  refused([](View& v) { v.camera.fov_y_deg = 180.0; });
  refused([](View& v) { v.camera.fov_y_deg = -10.0; });
  refused([nan](View& v) { v.camera.fov_y_deg = nan; });
  refused([](View& v) { v.width = 0; });
  refused([](View& v) { v.height = 0; });
  refused([](View& v) { v.camera.target = v.camera.eye; });
  refused([](View& v) { v.camera.up = v.camera.target - v.camera.eye; });
  refused([](View& v) { v.camera.up = {0, 0, 0}; });
  refused([nan](View& v) { v.camera.eye.x = nan; });
  refused([](View& v) { v.camera.target.z = std::numeric_limits<double>::infinity(); });
  refused([nan](View& v) { v.camera.up.y = nan; });
}

TEST(CameraRay, RefusesNonFinitePixels) {
  const View camera = example_camera();
  EXPECT_THROW(view_ray(camera, std::numeric_limits<double>::quiet_NaN(), 0),
               std::invalid_argument);
  EXPECT_THROW(view_ray(camera, 0, std::numeric_limits<double>::infinity()), std::invalid_argument);
}

// ---------------------------------------------------------------- orthographic

// Looking down -z from (1, 2, 10), a view 4 units high on 200 x 100 pixels (aspect 2): r = +x,
// u = +y, sx = (2x/200 - 1) * 2 * 2, sy = (1 - 2y/100) * 2.
View ortho_view() {
  return test::orthographic_view({1, 2, 10}, {1, 2, 0}, {0, 1, 0}, 4.0, 200, 100);
}

TEST(OrthoRay, HandComputedOriginsAndOneDirection) {
  const View view = ortho_view();
  const auto expect_ray = [&](double x, double y, DVec3 origin) {
    const Ray ray = view_ray(view, x, y);
    EXPECT_NEAR(ray.origin.x, origin.x, 1e-12) << x << ", " << y;
    EXPECT_NEAR(ray.origin.y, origin.y, 1e-12) << x << ", " << y;
    EXPECT_NEAR(ray.origin.z, origin.z, 1e-12) << x << ", " << y;
    EXPECT_EQ(ray.direction, DVec3(0, 0, -1));
  };
  expect_ray(100, 50, {1, 2, 10});   // the centre: the eye itself
  expect_ray(0, 0, {-3, 4, 10});     // sx = -4, sy = 2
  expect_ray(150, 75, {3, 1, 10});   // sx = 2, sy = -1
  expect_ray(200, 100, {5, 0, 10});  // the bottom-right corner: sx = 4, sy = -2
  expect_ray(12.5, 30.25, {1 + (0.125 - 1) * 4, 2 + (1 - 0.605) * 2, 10});
}

TEST(OrthoRay, ObliqueRaysStartInTheEyePlaneAndRunAlongTheView) {
  View view = ortho_view();
  view.camera.eye = {0.8, 0.6, 4.5};
  view.camera.target = {1.0, 0.1, 0.0};
  view.camera.up = {0.0, 1.0, 0.0};
  view.camera.ortho_height = 2.5;
  const DVec3 f = forward(view.camera);
  const DVec3 r = glm::normalize(glm::cross(f, view.camera.up));
  const DVec3 u = glm::cross(r, f);
  for (const glm::dvec2 pixel : {glm::dvec2(0, 0), glm::dvec2(37.5, 90.0), glm::dvec2(200, 13)}) {
    const Ray ray = view_ray(view, pixel.x, pixel.y);
    EXPECT_EQ(ray.direction, f);
    const DVec3 offset = ray.origin - view.camera.eye;
    EXPECT_NEAR(glm::dot(offset, f), 0.0, 1e-12);
    EXPECT_NEAR(glm::dot(offset, r), (2 * pixel.x / 200 - 1) * 1.25 * 2, 1e-12);
    EXPECT_NEAR(glm::dot(offset, u), (1 - 2 * pixel.y / 100) * 1.25, 1e-12);
    // project() inverts the rays; the distance is the depth along f.
    const auto p = project(view, ray.origin + 3.0 * ray.direction);
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->pixel.x, pixel.x, 1e-9);
    EXPECT_NEAR(p->pixel.y, pixel.y, 1e-9);
    EXPECT_NEAR(p->distance, 3.0, 1e-12);
  }
  // Behind the eye's plane nothing projects.
  EXPECT_FALSE(project(view, view.camera.eye - f).has_value());
}

TEST(OrthoRay, HeightMustBePositiveAndFovIsNotRead) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  View view = ortho_view();
  view.camera.fov_y_deg = 0.0;  // a perspective-only field
  EXPECT_NO_THROW(validate_view(view));
  for (double height : {0.0, -1.0, nan, std::numeric_limits<double>::infinity()}) {
    view.camera.ortho_height = height;
    EXPECT_THROW(validate_view(view), std::invalid_argument) << height;
    const auto problem = camera_problem(view.camera);
    ASSERT_TRUE(problem.has_value());
    EXPECT_NE(problem->find("\"height\""), std::string::npos) << *problem;
  }
  // The rest of the rule is the perspective camera's.
  view = ortho_view();
  view.camera.up = {0, 0, 1};
  EXPECT_EQ(camera_problem(view.camera), "\"up\" is parallel to the view direction");
}

// A camera 10 from its target, fov 90 on 200 x 100 pixels.
View sample_view() {
  return test::perspective_view({1.0, 2.0, 10.0}, {1.0, 2.0, 0.0}, {0.0, 1.0, 0.0}, 90.0, 200, 100);
}

TEST(CameraProject, InvertsTheRays) {
  const View view = sample_view();
  for (const glm::dvec2 pixel :
       {glm::dvec2(0.5, 0.5), glm::dvec2(123.25, 77.75), glm::dvec2(199.5, 10.0)}) {
    const Ray ray = view_ray(view, pixel.x, pixel.y);
    const auto p = project(view, ray.origin + 3.5 * ray.direction);
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->pixel.x, pixel.x, 1e-9);
    EXPECT_NEAR(p->pixel.y, pixel.y, 1e-9);
    EXPECT_NEAR(p->distance, 3.5, 1e-12);
  }
  // A point at the target is the picture's centre, 10 away.
  const auto centre = project(view, view.camera.target);
  ASSERT_TRUE(centre.has_value());
  EXPECT_NEAR(centre->pixel.x, 100.0, 1e-12);
  EXPECT_NEAR(centre->pixel.y, 50.0, 1e-12);
  EXPECT_NEAR(centre->distance, 10.0, 1e-12);
}

TEST(CameraProject, PointsBehindTheEyeDoNotProject) {
  const View view = sample_view();
  EXPECT_FALSE(project(view, {1.0, 2.0, 11.0}).has_value());
  EXPECT_FALSE(project(view, {5.0, 2.0, 10.0}).has_value());  // in the eye's plane
  EXPECT_FALSE(project(view, {std::nan(""), 0.0, 0.0}).has_value());
}

}  // namespace
}  // namespace pa::camera
