// The session camera's rays and their inverse (click-session-v1 "Camera and rays", in double),
// bounding spheres and the framing default.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

#include <pointanim/render.hpp>

#include "rays.hpp"

namespace pa::render {

namespace {

bool finite(const DVec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

void validate_view(const View& view) {
  const Camera& c = view.camera;
  if (!finite(c.eye))
    throw std::invalid_argument("camera: eye is not finite");
  if (!finite(c.target))
    throw std::invalid_argument("camera: target is not finite");
  if (!finite(c.up))
    throw std::invalid_argument("camera: up is not finite");
  if (!(c.fov_y_deg > 0.0 && c.fov_y_deg < 180.0)) {
    throw std::invalid_argument("camera: fov_y_deg " + std::to_string(c.fov_y_deg) +
                                " is outside (0, 180)");
  }
  if (view.width == 0 || view.height == 0) {
    throw std::invalid_argument("camera: picture " + std::to_string(view.width) + "x" +
                                std::to_string(view.height) + " is empty");
  }
  const DVec3 sight = c.target - c.eye;
  const double sight_length = glm::length(sight);
  if (!(sight_length > 0.0))
    throw std::invalid_argument("camera: eye and target coincide");
  const double up_length = glm::length(c.up);
  if (!(up_length > 0.0))
    throw std::invalid_argument("camera: up is the zero vector");
  // The same bound as the picker: below it the right vector is noise.
  if (!(glm::length(glm::cross(sight / sight_length, c.up / up_length)) > 1e-9))
    throw std::invalid_argument("camera: up is parallel to the view direction");
}

RayGenerator::RayGenerator(const View& view)
    : eye_(view.camera.eye), width_(view.width), height_(view.height) {
  forward_ = glm::normalize(view.camera.target - view.camera.eye);
  right_ = glm::normalize(glm::cross(forward_, view.camera.up));
  up_ = glm::cross(right_, forward_);
  scale_y_ = std::tan(view.camera.fov_y_deg * (std::numbers::pi / 180.0) / 2.0);
  scale_x_ = scale_y_ * (width_ / height_);
}

Ray RayGenerator::operator()(double x, double y) const {
  const double sx = (2.0 * x / width_ - 1.0) * scale_x_;
  const double sy = (1.0 - 2.0 * y / height_) * scale_y_;
  return Ray{eye_, glm::normalize(forward_ + sx * right_ + sy * up_)};
}

Ray view_ray(const View& view, double x, double y) {
  return RayGenerator(view)(x, y);
}

std::optional<Projected> project(const View& view, DVec3 point) {
  if (!finite(point))
    return std::nullopt;
  const DVec3 forward = glm::normalize(view.camera.target - view.camera.eye);
  const DVec3 right = glm::normalize(glm::cross(forward, view.camera.up));
  const DVec3 up = glm::cross(right, forward);
  const double scale_y = std::tan(view.camera.fov_y_deg * (std::numbers::pi / 180.0) / 2.0);
  const double scale_x = scale_y * (static_cast<double>(view.width) / view.height);
  const DVec3 d = point - view.camera.eye;
  const double depth = glm::dot(d, forward);
  if (!(depth > 0.0))
    return std::nullopt;
  Projected p;
  p.pixel.x = (glm::dot(d, right) / depth / scale_x + 1.0) * view.width / 2.0;
  p.pixel.y = (1.0 - glm::dot(d, up) / depth / scale_y) * view.height / 2.0;
  p.distance = glm::length(d);
  return p;
}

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
