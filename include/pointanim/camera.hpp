// The click-session camera, the one every module uses: the picker's rays, the renderer's
// pictures, the session parser's validation and the bench's aiming. Perspective
// (click-session-v1 "Camera and rays") or orthographic (layers-and-poses "Orthographic views"),
// in double like the spec's rays. Conventions are in docs/session-format.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace pa::camera {

using DVec3 = glm::dvec3;

enum class Projection : uint8_t { perspective, orthographic };

// Where the camera is and how it projects; the picture size is the View's.
struct Camera {
  Projection projection = Projection::perspective;
  DVec3 eye{0, 0, 5};
  DVec3 target{0, 0, 0};
  DVec3 up{0, 1, 0};
  double fov_y_deg = 50.0;    // perspective: vertical field of view, in (0, 180)
  double ortho_height = 2.0;  // orthographic: the view's vertical extent in world units, > 0
};

// A camera and the viewport (pixels) it looks through.
struct View {
  Camera camera;
  uint32_t width = 1280;
  uint32_t height = 720;
};

struct Ray {
  DVec3 origin{0.0};
  DVec3 direction{0, 0, -1};  // unit length
};

// What makes the camera unusable, in the words of the session format ("\"up\" is parallel to
// the view direction"), or nullopt: non-finite vectors, eye == target, a zero up or one along
// the view (sine of the angle below 1e-9, where the right vector is noise), a field of view
// outside (0, 180) or an orthographic height that is not > 0. The one rule every reader applies.
std::optional<std::string> camera_problem(const Camera& camera);
// Throws std::invalid_argument ("camera: " + the problem) for an unusable camera or an empty
// viewport.
void validate_view(const View& view);

// The unit view direction f = normalize(target - eye) of a valid camera.
DVec3 forward(const Camera& camera);

// The camera basis computed once, so that every ray costs a few multiplications; every ray of
// the project comes from here, so picker, renderer and tests agree bit for bit.
class Rays {
 public:
  // Throws std::invalid_argument like validate_view.
  explicit Rays(const View& view);
  // The spec's ray through pixel (x, y) (pixel units, origin top-left, no half-pixel shift):
  // perspective from the eye along normalize(f + sx r + sy u), orthographic from
  // eye + sx r + sy u along f. x and y must be finite.
  Ray operator()(double x, double y) const;

 private:
  Projection projection_;
  DVec3 eye_, forward_, right_, up_;
  double half_height_;  // tan(fov / 2), or ortho_height / 2
  double width_, height_, aspect_;
};

// The ray through pixel (x, y). Throws std::invalid_argument for a non-finite pixel or an
// unusable view.
Ray view_ray(const View& view, double x, double y);

// A point of the picture: x, y in pixel units and its distance from the eye (perspective) or
// from the eye's plane (orthographic).
struct Projected {
  glm::dvec2 pixel{0.0};
  double distance = 0.0;
};
// Where `point` appears (the inverse of the rays); nullopt when it is not in front of the eye
// (or its plane). The view must be valid.
std::optional<Projected> project(const View& view, DVec3 point);

}  // namespace pa::camera
