// The armature picker: an Embree scene of the displayed mesh, the session camera, ray picks
// with barycentric coordinates, and brush strokes that produce new displayed positions.
// Knows nothing of keys: a stroke's result is handed to the deformer as a WorldEdit-like list.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include <pointanim/mesh.hpp>

namespace pa::picker {

using Vec3 = glm::vec3;

// The session camera (click-session-v1 "Camera and rays").
struct Camera {
  Vec3 eye{0, 0, 5};
  Vec3 target{0, 0, 0};
  Vec3 up{0, 1, 0};
  double fov_y_deg = 50.0;
  uint32_t width = 1280;
  uint32_t height = 720;
};

struct Ray {
  Vec3 origin;
  Vec3 direction;  // unit length
};

// The ray through pixel (x, y), exactly as the spec defines it (computed in double).
Ray camera_ray(const Camera& camera, double x, double y);
// Throws std::invalid_argument when the camera is unusable (fov out of (0,180), eye == target,
// up parallel to the view direction, zero viewport).
void validate_camera(const Camera& camera);

// A pick: where the ray first meets the displayed surface.
struct Hit {
  mesh::SurfacePoint point;
  Vec3 position{0.0f};
  uint32_t nearest_vertex = 0;
  float distance = 0.0f;  // along the ray
};

enum class Tool : uint8_t { move, smooth, inflate, erase };
enum class Falloff : uint8_t { smooth, linear, constant, sphere };
std::optional<Tool> parse_tool(std::string_view name);
std::optional<Falloff> parse_falloff(std::string_view name);
// falloff(t) for 0 <= t < 1 as the spec's table defines; 0 for t >= 1.
double falloff_value(Falloff falloff, double t);

struct Brush {
  Tool tool = Tool::move;
  double radius = 0.1;   // world units, > 0
  double strength = 1.0;
  Falloff falloff = Falloff::smooth;
};

// What a stroke produced: new displayed positions of the touched vertices (ascending).
struct StrokeResult {
  std::vector<uint32_t> vertices;
  std::vector<Vec3> displayed;
};

// One picker per mesh. Not thread safe: a host drives it from one thread.
class Picker {
 public:
  explicit Picker(mesh::Topology topology);
  ~Picker();
  Picker(const Picker&) = delete;
  Picker& operator=(const Picker&) = delete;

  // Sets the positions shown at the current frame (`displayed`) and the layer's input
  // (`skinned`, used by erase). Refits the BVH; rebuilds it only the first time.
  void set_mesh(std::span<const Vec3> displayed, std::span<const Vec3> skinned);
  void set_camera(const Camera& camera);
  const Camera& camera() const { return camera_; }
  void set_brush(const Brush& brush);
  const Brush& brush() const { return brush_; }

  // Nearest hit of `ray` with the displayed mesh, or nullopt.
  std::optional<Hit> pick(const Ray& ray) const;
  std::optional<Hit> pick_pixel(double x, double y) const;

  // Stroke: press casts the ray and grabs the displayed positions (nullopt and no stroke when
  // it misses); drag updates the preview; release ends the stroke and returns its result.
  std::optional<Hit> press(double x, double y);
  StrokeResult drag(double x, double y);
  StrokeResult release(double x, double y);
  bool in_stroke() const { return in_stroke_; }

 private:
  StrokeResult stroke_result(double x, double y) const;

  struct EmbreeScene;
  mesh::Topology topology_;
  mesh::Adjacency adjacency_;
  std::unique_ptr<EmbreeScene> embree_;
  std::vector<Vec3> displayed_;
  std::vector<Vec3> skinned_;
  Camera camera_;
  Brush brush_;
  bool in_stroke_ = false;
  Hit press_hit_;
  std::vector<Vec3> grabbed_;  // displayed positions at press
};

}  // namespace pa::picker
