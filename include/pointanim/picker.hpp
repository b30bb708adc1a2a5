// The armature picker: an Embree scene of the displayed mesh, ray picks through the session
// camera (pointanim/camera.hpp) with barycentric coordinates, and brush strokes that produce new
// displayed positions.
// Knows nothing of keys: a stroke's result is handed to the deformer as a WorldEdit-like list.
// Conventions and the choices the spec leaves open are in docs/picking.md. The folder keeps the
// design's module name (src/armature_picker); the namespace is the shorter pa::picker because
// every call site reads picker::Brush, picker::Picker (the armature is the host's, not ours).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include <pointanim/camera.hpp>
#include <pointanim/mesh.hpp>

namespace pa::picker {

using Vec3 = glm::vec3;
using DVec3 = glm::dvec3;

// The camera and its rays are pa::camera's (one camera for picker, renderer and sessions).
using camera::Ray;
using camera::View;

// A pick: where the ray first meets the displayed surface.
struct Hit {
  mesh::SurfacePoint point;
  Vec3 position{0.0f};  // interpolated from the displayed positions at `point`
  uint32_t nearest_vertex = 0;
  float distance = 0.0f;  // along the ray
};

// mask / unmask paint the current layer's mask with the stroke's weights: the displayed positions
// stay as they were.
enum class Tool : uint8_t { move, smooth, inflate, erase, mask, unmask };
enum class Falloff : uint8_t { smooth, linear, constant, sphere };
// The names of pointanim/names.hpp's tables ("move", ...); nullopt for anything else.
std::optional<Tool> parse_tool(std::string_view name);
// "smooth" / "linear" / "constant" / "sphere" (names::falloffs); nullopt for anything else.
std::optional<Falloff> parse_falloff(std::string_view name);
// falloff(t) for 0 <= t < 1 as the spec's table defines; 0 for t >= 1 (and for t < 0, NaN).
double falloff_value(Falloff falloff, double t);

struct Brush {
  Tool tool = Tool::move;
  double radius = 0.1;    // world units, > 0
  double strength = 1.0;  // any finite value; the weight is strength * falloff(t)
  Falloff falloff = Falloff::smooth;
};
// Throws std::invalid_argument for a radius that is not finite and > 0, a non-finite strength,
// or an enum value outside the declared ones.
void validate_brush(const Brush& brush);

// What a stroke produced: new displayed positions of the touched vertices (ascending), and their
// brush weights w_i (what mask and unmask paint with).
struct StrokeResult {
  Tool tool = Tool::move;
  std::vector<uint32_t> vertices;
  std::vector<Vec3> displayed;
  std::vector<float> weights;
  // Touched vertices whose tool had no defined direction and so stayed where they were:
  // smooth without 1-ring neighbours, inflate with a vanishing normal, move whose current ray
  // does not meet the drag plane in front of the eye (then every touched vertex counts).
  uint32_t fallback_count = 0;
};

// How often the BVH was built from scratch and how often it was refitted; how many picks the
// exact ray missed through one of the ulp-sized cracks Embree's robust mode leaves at vertices
// and a neighbouring ray answered (docs/picking.md).
struct SceneStats {
  uint64_t builds = 0;
  uint64_t refits = 0;
  uint64_t seam_recoveries = 0;
};

// One picker per mesh. Not thread safe: a host drives it from one thread.
class Picker {
 public:
  // Throws std::invalid_argument when a triangle index is >= topology.vertex_count.
  explicit Picker(mesh::Topology topology);
  ~Picker();
  Picker(const Picker&) = delete;
  Picker& operator=(const Picker&) = delete;

  const mesh::Topology& topology() const { return topology_; }
  uint64_t fingerprint() const { return fingerprint_; }
  // Replaces the topology (the next set_mesh rebuilds the BVH). Throws std::logic_error inside
  // a stroke.
  void set_topology(mesh::Topology topology);

  // Sets the positions shown at the current frame (`displayed`) and the layer's input
  // (`skinned`, used by erase), vertex_count each, finite. Builds the BVH the first time and
  // after set_topology, refits it otherwise. Throws std::invalid_argument naming the vertex.
  void set_mesh(std::span<const Vec3> displayed, std::span<const Vec3> skinned);
  bool has_mesh() const { return has_mesh_; }
  std::span<const Vec3> displayed() const { return displayed_; }
  SceneStats scene_stats() const;

  void set_camera(const View& view);  // validates (std::invalid_argument)
  const View& camera() const { return camera_; }
  void set_brush(const Brush& brush);  // validates (std::invalid_argument)
  const Brush& brush() const { return brush_; }

  // Nearest hit of `ray` with the displayed mesh, or nullopt. Throws std::logic_error before
  // the first set_mesh.
  std::optional<Hit> pick(const Ray& ray) const;
  std::optional<Hit> pick_pixel(double x, double y) const;

  // Stroke: press casts the ray and grabs the displayed positions (nullopt and no stroke when
  // it misses); drag updates the preview; release ends the stroke and returns its result.
  // press inside a stroke, and drag/release outside one, throw std::logic_error.
  std::optional<Hit> press(double x, double y);
  StrokeResult drag(double x, double y);
  StrokeResult release(double x, double y);
  bool in_stroke() const { return in_stroke_; }

 private:
  // Everything a stroke needs, fixed at press: the touched vertices (ascending), their weights
  // and grabbed positions, and for smooth/inflate/erase the per-vertex direction D_i such that
  // the result is X_i + w_i * D_i.
  struct Stroke {
    Brush brush;
    Hit hit;
    DVec3 plane_normal{0.0};  // camera forward at press
    std::vector<uint32_t> vertices;
    std::vector<double> weights;
    std::vector<Vec3> grabbed;
    std::vector<DVec3> directions;  // empty for move
    uint32_t fallback_count = 0;
  };
  void require_mesh(const char* what) const;
  std::vector<uint32_t> vertices_near(const Vec3& centre, double radius) const;
  void plan_stroke(const Hit& hit);
  StrokeResult stroke_result(double x, double y) const;

  struct EmbreeScene;
  mesh::Topology topology_;
  uint64_t fingerprint_ = 0;
  mesh::Adjacency adjacency_;
  std::vector<uint32_t> unreferenced_vertices_;  // in no triangle: the BVH cannot find them
  std::unique_ptr<EmbreeScene> embree_;
  bool has_mesh_ = false;
  std::vector<Vec3> displayed_;
  std::vector<Vec3> skinned_;
  View camera_;
  Brush brush_;
  bool in_stroke_ = false;
  Stroke stroke_;
};

}  // namespace pa::picker
