// The session camera's rays (click-session-v1 "Camera and rays"), in double precision.
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

#include <pointanim/picker.hpp>

namespace pa::picker {
namespace {

bool finite(const DVec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

void validate_camera(const Camera& camera) {
  if (!finite(camera.eye))
    throw std::invalid_argument("camera: eye is not finite");
  if (!finite(camera.target))
    throw std::invalid_argument("camera: target is not finite");
  if (!finite(camera.up))
    throw std::invalid_argument("camera: up is not finite");
  if (!(camera.fov_y_deg > 0.0 && camera.fov_y_deg < 180.0)) {
    throw std::invalid_argument("camera: fov_y_deg " + std::to_string(camera.fov_y_deg) +
                                " is outside (0, 180)");
  }
  if (camera.width == 0 || camera.height == 0) {
    throw std::invalid_argument("camera: viewport " + std::to_string(camera.width) + "x" +
                                std::to_string(camera.height) + " is empty");
  }
  const DVec3 view = camera.target - camera.eye;
  const double view_length = glm::length(view);
  if (!(view_length > 0.0))
    throw std::invalid_argument("camera: eye and target coincide");
  const double up_length = glm::length(camera.up);
  if (!(up_length > 0.0))
    throw std::invalid_argument("camera: up is the zero vector");
  // sin of the angle between view and up; below 1e-9 the right vector is noise.
  const double sine = glm::length(glm::cross(view / view_length, camera.up / up_length));
  if (!(sine > 1e-9))
    throw std::invalid_argument("camera: up is parallel to the view direction");
}

DVec3 camera_forward(const Camera& camera) {
  return glm::normalize(camera.target - camera.eye);
}

Ray camera_ray(const Camera& camera, double x, double y) {
  if (!std::isfinite(x) || !std::isfinite(y)) {
    throw std::invalid_argument("camera ray: pixel coordinates are not finite");
  }
  validate_camera(camera);
  const DVec3 forward = glm::normalize(camera.target - camera.eye);
  const DVec3 right = glm::normalize(glm::cross(forward, camera.up));
  const DVec3 up = glm::cross(right, forward);
  const double width = static_cast<double>(camera.width);
  const double height = static_cast<double>(camera.height);
  const double aspect = width / height;
  const double half_height = std::tan(camera.fov_y_deg * (std::numbers::pi / 180.0) / 2.0);
  const double sx = (2.0 * x / width - 1.0) * half_height * aspect;
  const double sy = (1.0 - 2.0 * y / height) * half_height;
  return Ray{camera.eye, glm::normalize(forward + sx * right + sy * up)};
}

}  // namespace pa::picker
