// Views the camera, picker and brush tests share.
#pragma once

#include <pointanim/camera.hpp>

namespace pa::test {

// A perspective view from `eye` toward `target` (`up`, vertical field of view in degrees) on
// width x height pixels.
inline camera::View perspective_view(camera::DVec3 eye, camera::DVec3 target, camera::DVec3 up,
                                     double fov_y_deg, uint32_t width, uint32_t height) {
  camera::View view;
  view.camera.eye = eye;
  view.camera.target = target;
  view.camera.up = up;
  view.camera.fov_y_deg = fov_y_deg;
  view.width = width;
  view.height = height;
  return view;
}

// An orthographic view `view_height` world units high, otherwise as perspective_view.
inline camera::View orthographic_view(camera::DVec3 eye, camera::DVec3 target, camera::DVec3 up,
                                      double view_height, uint32_t width, uint32_t height) {
  camera::View view = perspective_view(eye, target, up, 0.0, width, height);
  view.camera.projection = camera::Projection::orthographic;
  view.camera.ortho_height = view_height;
  return view;
}

// Looking straight down at (2, 2, 0) from (2, 2, 10): fov 90 on 100 x 100 pixels, so on the plane
// z = 0 one world unit is 5 pixels and pixel (50, 50) is (2, 2, 0) (the centre vertex of the
// picker tests' 5 x 5 unit grid).
inline camera::View top_view() {
  return perspective_view({2, 2, 10}, {2, 2, 0}, {0, 1, 0}, 90.0, 100, 100);
}

}  // namespace pa::test
