// Private to src/render: the camera basis computed once per view, so every sample's ray costs
// a few multiplications (view_ray and the renderers all use it, so their rays agree bit for bit).
#pragma once

#include <pointanim/render.hpp>

namespace pa::render {

class RayGenerator {
 public:
  // The view must be valid (validate_view).
  explicit RayGenerator(const View& view);
  // The spec's ray through picture point (x, y).
  Ray operator()(double x, double y) const;

 private:
  DVec3 eye_, forward_, right_, up_;
  double scale_x_, scale_y_;  // tan(fov/2) * aspect, tan(fov/2)
  double width_, height_;
};

}  // namespace pa::render
