// Views the camera, picker and brush tests share.
#pragma once

#include <pointanim/camera.hpp>

namespace pa::test {

// Looking straight down at (2, 2, 0) from (2, 2, 10): fov 90 on 100 x 100 pixels, so on the plane
// z = 0 one world unit is 5 pixels and pixel (50, 50) is (2, 2, 0) (the centre vertex of the
// picker tests' 5 x 5 unit grid).
inline camera::View top_view() {
  camera::View view;
  view.camera.eye = {2, 2, 10};
  view.camera.target = {2, 2, 0};
  view.camera.up = {0, 1, 0};
  view.camera.fov_y_deg = 90.0;
  view.width = 100;
  view.height = 100;
  return view;
}

}  // namespace pa::test
