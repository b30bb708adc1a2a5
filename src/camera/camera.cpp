// The session camera's validation, rays and projection (click-session-v1 "Camera and rays",
// layers-and-poses "Orthographic views"), in double precision.
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

#include <pointanim/camera.hpp>

namespace pa::camera {
namespace {

bool finite(const DVec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// tan(fov / 2) for perspective, the half height for orthographic: the extent of sy at the
// top edge (perspective per unit of depth).
double half_height(const Camera& camera) {
  if (camera.projection == Projection::orthographic)
    return camera.ortho_height / 2.0;
  return std::tan(camera.fov_y_deg * (std::numbers::pi / 180.0) / 2.0);
}

}  // namespace

std::optional<std::string> camera_problem(const Camera& camera) {
  if (!finite(camera.eye))
    return "\"eye\" is not finite";
  if (!finite(camera.target))
    return "\"target\" is not finite";
  if (!finite(camera.up))
    return "\"up\" is not finite";
  switch (camera.projection) {
    case Projection::perspective:
      if (!(camera.fov_y_deg > 0.0 && camera.fov_y_deg < 180.0))
        return "\"fov_y_deg\" " + std::to_string(camera.fov_y_deg) + " is outside (0, 180)";
      break;
    case Projection::orthographic:
      if (!(camera.ortho_height > 0.0 && std::isfinite(camera.ortho_height)))
        return "\"height\" must be a finite number > 0, not " + std::to_string(camera.ortho_height);
      break;
    default:
      return "unknown projection " + std::to_string(static_cast<unsigned>(camera.projection));
  }
  // The rays normalise target - eye and forward x up: both must exist.
  const DVec3 sight = camera.target - camera.eye;
  const double sight_length = glm::length(sight);
  if (!(sight_length > 0.0))
    return "\"eye\" and \"target\" are the same point";
  const double up_length = glm::length(camera.up);
  if (!(up_length > 0.0))
    return "\"up\" is the zero vector";
  // sin of the angle between view and up; below 1e-9 the right vector is noise.
  if (!(glm::length(glm::cross(sight / sight_length, camera.up / up_length)) > 1e-9))
    return "\"up\" is parallel to the view direction";
  return std::nullopt;
}

void validate_view(const View& view) {
  if (const auto problem = camera_problem(view.camera))
    throw std::invalid_argument("camera: " + *problem);
  if (view.width == 0 || view.height == 0) {
    throw std::invalid_argument("camera: viewport " + std::to_string(view.width) + "x" +
                                std::to_string(view.height) + " is empty");
  }
}

DVec3 forward(const Camera& camera) {
  return glm::normalize(camera.target - camera.eye);
}

Rays::Rays(const View& view)
    : projection_(view.camera.projection),
      eye_(view.camera.eye),
      width_(view.width),
      height_(view.height) {
  validate_view(view);
  forward_ = forward(view.camera);
  right_ = glm::normalize(glm::cross(forward_, view.camera.up));
  up_ = glm::cross(right_, forward_);
  half_height_ = half_height(view.camera);
  aspect_ = width_ / height_;
}

Ray Rays::operator()(double x, double y) const {
  // The spec's order of operations (the session goldens hold its bits).
  const double sx = (2.0 * x / width_ - 1.0) * half_height_ * aspect_;
  const double sy = (1.0 - 2.0 * y / height_) * half_height_;
  if (projection_ == Projection::orthographic)
    return Ray{eye_ + sx * right_ + sy * up_, forward_};
  return Ray{eye_, glm::normalize(forward_ + sx * right_ + sy * up_)};
}

Ray view_ray(const View& view, double x, double y) {
  if (!std::isfinite(x) || !std::isfinite(y))
    throw std::invalid_argument("camera ray: pixel coordinates are not finite");
  return Rays(view)(x, y);
}

std::optional<Projected> project(const View& view, DVec3 point) {
  if (!finite(point))
    return std::nullopt;
  const Camera& camera = view.camera;
  const DVec3 f = forward(camera);
  const DVec3 right = glm::normalize(glm::cross(f, camera.up));
  const DVec3 up = glm::cross(right, f);
  const double scale_y = half_height(camera);
  const double scale_x = scale_y * (static_cast<double>(view.width) / view.height);
  const DVec3 d = point - camera.eye;
  const double depth = glm::dot(d, f);
  if (!(depth > 0.0))
    return std::nullopt;
  Projected p;
  if (camera.projection == Projection::orthographic) {
    p.pixel.x = (glm::dot(d, right) / scale_x + 1.0) * view.width / 2.0;
    p.pixel.y = (1.0 - glm::dot(d, up) / scale_y) * view.height / 2.0;
    p.distance = depth;
    return p;
  }
  p.pixel.x = (glm::dot(d, right) / depth / scale_x + 1.0) * view.width / 2.0;
  p.pixel.y = (1.0 - glm::dot(d, up) / depth / scale_y) * view.height / 2.0;
  p.distance = glm::length(d);
  return p;
}

}  // namespace pa::camera
