// Camera rays against click-session-v1's worked example and hand-computed directions.
#include <cmath>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <pointanim/picker.hpp>

#include "grid_mesh.hpp"

namespace pa::picker {
namespace {

// The camera of click-session-v1 examples/arm_rigid_three_keys.json (800 x 600 viewport).
Camera example_camera() {
  Camera camera;
  camera.eye = {0.8, 0.6, 4.5};
  camera.target = {1.0, 0.1, 0.0};
  camera.up = {0.0, 1.0, 0.0};
  camera.fov_y_deg = 35.0;
  camera.width = 800;
  camera.height = 600;
  return camera;
}

void expect_direction(const Ray& ray, const DVec3& expected) {
  EXPECT_NEAR(ray.direction.x, expected.x, 1e-9);
  EXPECT_NEAR(ray.direction.y, expected.y, 1e-9);
  EXPECT_NEAR(ray.direction.z, expected.z, 1e-9);
}

// Values copied from examples/arm_rigid_three_keys.expected.json, "rays".
TEST(CameraRay, MatchesTheSpecExampleDirections) {
  const Camera camera = example_camera();
  expect_direction(camera_ray(camera, 0.0, 0.0),
                   {-0.3313451216724359, 0.17974333313263774, -0.9262303949548666});
  expect_direction(camera_ray(camera, 400.0, 300.0),
                   {0.044129578164068775, -0.11032394541017197, -0.9929155086915477});
  expect_direction(camera_ray(camera, 799.5, 123.25),
                   {0.4221314639408273, 0.0675282171061233, -0.9040160214540682});
}

TEST(CameraRay, OriginIsTheEyeAndDirectionIsUnit) {
  const Camera camera = example_camera();
  for (double x : {0.0, 13.5, 400.0, 800.0}) {
    for (double y : {0.0, 299.25, 600.0}) {
      const Ray ray = camera_ray(camera, x, y);
      EXPECT_EQ(ray.origin, camera.eye);
      EXPECT_NEAR(std::sqrt(ray.direction.x * ray.direction.x + ray.direction.y * ray.direction.y +
                            ray.direction.z * ray.direction.z),
                  1.0, 1e-15);
    }
  }
}

// Looking down -z with fov 90 on a square viewport: r = +x, u = +y, t = 1, so pixel (x, y)
// has direction (2x/w - 1, 1 - 2y/h, -1) normalised; the centre pixel is the view axis.
TEST(CameraRay, HandComputedTopDownCamera) {
  const Camera camera = test::top_camera();  // eye (2, 2, 10), target (2, 2, 0), 100 x 100
  expect_direction(camera_ray(camera, 50, 50), {0, 0, -1});
  const double n = std::sqrt(0.1 * 0.1 + 1.0);
  expect_direction(camera_ray(camera, 55, 50), {0.1 / n, 0, -1 / n});
  // y grows downwards: a pixel below the centre looks towards -y.
  expect_direction(camera_ray(camera, 50, 55), {0, -0.1 / n, -1 / n});
  // No half-pixel shift: the top-left corner of the viewport is pixel (0, 0).
  const double m = std::sqrt(3.0);
  expect_direction(camera_ray(camera, 0, 0), {-1 / m, 1 / m, -1 / m});
}

TEST(CameraRay, AspectScalesOnlyTheHorizontal) {
  Camera camera;
  camera.eye = {0, 0, 0};
  camera.target = {0, 0, -1};
  camera.fov_y_deg = 90.0;
  camera.width = 200;
  camera.height = 100;
  const double n = std::sqrt(2.0);
  expect_direction(camera_ray(camera, 150, 50), {1 / n, 0, -1 / n});  // sx = 0.5 * 1 * 2
  expect_direction(camera_ray(camera, 100, 0), {0, 1 / n, -1 / n});   // sy = 1
}

TEST(CameraRay, ForwardIsTheNormalisedViewDirection) {
  const Camera camera = example_camera();
  const DVec3 f = camera_forward(camera);
  const DVec3 view = camera.target - camera.eye;
  const double length = std::sqrt(view.x * view.x + view.y * view.y + view.z * view.z);
  EXPECT_NEAR(f.x, view.x / length, 1e-15);
  EXPECT_NEAR(f.y, view.y / length, 1e-15);
  EXPECT_NEAR(f.z, view.z / length, 1e-15);
  // The ray through the viewport centre is the forward direction.
  expect_direction(camera_ray(camera, 400, 300), f);
}

TEST(ValidateCamera, RefusesUnusableCameras) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NO_THROW(validate_camera(example_camera()));
  auto refused = [](auto change) {
    Camera camera = example_camera();
    change(camera);
    EXPECT_THROW(validate_camera(camera), std::invalid_argument);
    EXPECT_THROW(camera_ray(camera, 1, 1), std::invalid_argument);
  };
  refused([](Camera& c) { c.fov_y_deg = 0.0; });
  refused([](Camera& c) { c.fov_y_deg = 180.0; });
  refused([](Camera& c) { c.fov_y_deg = -10.0; });
  refused([nan](Camera& c) { c.fov_y_deg = nan; });
  refused([](Camera& c) { c.width = 0; });
  refused([](Camera& c) { c.height = 0; });
  refused([](Camera& c) { c.target = c.eye; });
  refused([](Camera& c) { c.up = c.target - c.eye; });
  refused([](Camera& c) { c.up = {0, 0, 0}; });
  refused([nan](Camera& c) { c.eye.x = nan; });
  refused([](Camera& c) { c.target.z = std::numeric_limits<double>::infinity(); });
  refused([nan](Camera& c) { c.up.y = nan; });
}

TEST(CameraRay, RefusesNonFinitePixels) {
  const Camera camera = example_camera();
  EXPECT_THROW(camera_ray(camera, std::numeric_limits<double>::quiet_NaN(), 0),
               std::invalid_argument);
  EXPECT_THROW(camera_ray(camera, 0, std::numeric_limits<double>::infinity()),
               std::invalid_argument);
}

}  // namespace
}  // namespace pa::picker
