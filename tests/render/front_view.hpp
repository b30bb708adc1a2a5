// The view the overlay tests (trails, axes) draw with, so that their hand-computed pixels share
// one camera: from (0, 0, 4) looking down -Z at the origin, fov 40, up +Y.
#pragma once

#include <cstdint>

#include <pointanim/render.hpp>

namespace pa::render::test {

inline View front_view(uint32_t width, uint32_t height) {
  View view;
  view.camera.eye = {0.0, 0.0, 4.0};
  view.camera.target = {0.0, 0.0, 0.0};
  view.camera.fov_y_deg = 40.0;
  view.width = width;
  view.height = height;
  return view;
}

}  // namespace pa::render::test
