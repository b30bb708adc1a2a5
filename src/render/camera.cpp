// Bounding spheres and the framing default (the camera itself is pa::camera's).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

#include <pointanim/render.hpp>

namespace pa::render {

namespace {

bool finite(const DVec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

void BoundsAccumulator::add(std::span<const Vec3> positions) {
  for (const Vec3& p : positions) {
    const DVec3 q(p);
    if (!finite(q))
      continue;
    if (!any_) {
      lower_ = upper_ = q;
      any_ = true;
    } else {
      lower_ = glm::min(lower_, q);
      upper_ = glm::max(upper_, q);
    }
  }
}

Sphere BoundsAccumulator::sphere() const {
  if (!any_)
    return {};
  return Sphere{(lower_ + upper_) / 2.0, glm::length(upper_ - lower_) / 2.0};
}

Camera framing_camera(const Sphere& sphere, double aspect, double fov_y_deg) {
  if (!(aspect > 0.0) || !std::isfinite(aspect))
    throw std::invalid_argument("framing: aspect must be positive");
  if (!(fov_y_deg > 0.0 && fov_y_deg < 180.0))
    throw std::invalid_argument("framing: fov_y_deg must be in (0, 180)");
  const double radius = sphere.radius > 0.0 && std::isfinite(sphere.radius) ? sphere.radius : 1.0;
  const double half_y = fov_y_deg * (std::numbers::pi / 180.0) / 2.0;
  const double half_x = std::atan(std::tan(half_y) * aspect);
  // The sphere touches the narrower half-angle's sides, with 8% to spare.
  const double distance = 1.08 * radius / std::sin(std::min(half_x, half_y));
  const double azimuth = std::numbers::pi / 4.0;
  const double elevation = 20.0 * std::numbers::pi / 180.0;
  const DVec3 towards_eye(std::sin(azimuth) * std::cos(elevation), std::sin(elevation),
                          std::cos(azimuth) * std::cos(elevation));
  Camera camera;
  camera.target = sphere.centre;
  camera.eye = sphere.centre + distance * towards_eye;
  camera.up = DVec3(0.0, 1.0, 0.0);
  camera.fov_y_deg = fov_y_deg;
  return camera;
}

}  // namespace pa::render
