// The picker: owns the Embree scene of the displayed mesh, casts the camera's rays and runs
// brush strokes. A stroke fixes at press everything but the move tool's end point, so drag and
// release only combine what press gathered.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include <glm/geometric.hpp>

#include <pointanim/picker.hpp>

#include "brush_tools.hpp"
#include "triangle_bvh.hpp"

namespace pa::picker {

struct Picker::EmbreeScene {
  detail::TriangleBvh bvh;
};

namespace {

void check_triangles(const mesh::Topology& topology) {
  for (size_t t = 0; t < topology.triangles.size(); ++t) {
    const glm::uvec3& tri = topology.triangles[t];
    if (tri.x >= topology.vertex_count || tri.y >= topology.vertex_count ||
        tri.z >= topology.vertex_count) {
      throw std::invalid_argument("picker: triangle " + std::to_string(t) +
                                  " has a vertex index >= vertex count " +
                                  std::to_string(topology.vertex_count));
    }
  }
}

std::vector<uint32_t> find_unreferenced(const mesh::Topology& topology) {
  std::vector<uint8_t> used(topology.vertex_count, 0);
  for (const glm::uvec3& tri : topology.triangles) {
    used[tri.x] = used[tri.y] = used[tri.z] = 1;
  }
  std::vector<uint32_t> unreferenced;
  for (uint32_t v = 0; v < topology.vertex_count; ++v) {
    if (used[v] == 0)
      unreferenced.push_back(v);
  }
  return unreferenced;
}

bool finite(const Vec3& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

bool finite(const DVec3& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

void check_positions(std::span<const Vec3> positions, uint32_t vertex_count, const char* name) {
  if (positions.size() != vertex_count) {
    throw std::invalid_argument(std::string("picker: ") + std::to_string(positions.size()) + " " +
                                name + " positions for a mesh of " + std::to_string(vertex_count) +
                                " vertices");
  }
  for (size_t v = 0; v < positions.size(); ++v) {
    if (!finite(positions[v])) {
      throw std::invalid_argument(std::string("picker: ") + name + " position of vertex " +
                                  std::to_string(v) + " is not finite");
    }
  }
}

}  // namespace

Picker::Picker(mesh::Topology topology)
    : topology_(std::move(topology)), embree_(std::make_unique<EmbreeScene>()) {
  check_triangles(topology_);
  fingerprint_ = mesh::topology_fingerprint(topology_);
  adjacency_ = mesh::build_adjacency(topology_);
  unreferenced_vertices_ = find_unreferenced(topology_);
  embree_->bvh.set_triangles(topology_.triangles, topology_.vertex_count);
}

Picker::~Picker() = default;

void Picker::set_topology(mesh::Topology topology) {
  if (in_stroke_)
    throw std::logic_error("picker: cannot change the topology inside a stroke");
  check_triangles(topology);
  const uint64_t fingerprint = mesh::topology_fingerprint(topology);
  mesh::Adjacency adjacency = mesh::build_adjacency(topology);
  std::vector<uint32_t> unreferenced = find_unreferenced(topology);
  topology_ = std::move(topology);
  fingerprint_ = fingerprint;
  adjacency_ = std::move(adjacency);
  unreferenced_vertices_ = std::move(unreferenced);
  has_mesh_ = false;
  displayed_.clear();
  skinned_.clear();
  embree_->bvh.set_triangles(topology_.triangles, topology_.vertex_count);
}

void Picker::set_mesh(std::span<const Vec3> displayed, std::span<const Vec3> skinned) {
  check_positions(displayed, topology_.vertex_count, "displayed");
  check_positions(skinned, topology_.vertex_count, "skinned");
  has_mesh_ = false;  // until the BVH matches displayed_ again
  displayed_.assign(displayed.begin(), displayed.end());
  skinned_.assign(skinned.begin(), skinned.end());
  embree_->bvh.set_positions(displayed_);
  has_mesh_ = true;
}

SceneStats Picker::scene_stats() const {
  return SceneStats{embree_->bvh.builds(), embree_->bvh.refits(), embree_->bvh.recoveries()};
}

void Picker::set_camera(const View& view) {
  camera::validate_view(view);
  camera_ = view;
}

void Picker::set_brush(const Brush& brush) {
  validate_brush(brush);
  brush_ = brush;
}

void Picker::require_mesh(const char* what) const {
  if (!has_mesh_)
    throw std::logic_error(std::string("picker: ") + what + " before set_mesh");
}

std::optional<Hit> Picker::pick(const Ray& ray) const {
  require_mesh("pick");
  if (!finite(ray.origin) || !finite(ray.direction) || !(glm::length(ray.direction) > 0.0)) {
    throw std::invalid_argument("picker: the ray is not finite or has no direction");
  }
  const auto found = embree_->bvh.intersect(ray.origin, ray.direction);
  if (!found)
    return std::nullopt;
  Hit hit;
  hit.point = mesh::SurfacePoint{found->triangle, found->u, found->v};
  hit.position = mesh::interpolate(topology_, hit.point, displayed_);
  hit.nearest_vertex = mesh::nearest_vertex(topology_, hit.point, displayed_);
  hit.distance = found->distance;
  return hit;
}

std::optional<Hit> Picker::pick_pixel(double x, double y) const {
  return pick(camera::view_ray(camera_, x, y));
}

std::vector<uint32_t> Picker::vertices_near(const Vec3& centre, double radius) const {
  // Embree's ball-versus-box tests run in float: widen the query by more than their rounding
  // (relative to the radius and to the coordinates' magnitude), then decide in double.
  const double magnitude = std::max({std::abs(centre.x), std::abs(centre.y), std::abs(centre.z)});
  const double query_radius = radius * (1.0 + 1e-5) + (magnitude + radius) * 1e-6;
  std::vector<uint32_t> triangles;
  embree_->bvh.triangles_near(centre, static_cast<float>(query_radius), triangles);
  std::vector<uint32_t> candidates;
  candidates.reserve(3 * triangles.size() + unreferenced_vertices_.size());
  for (const uint32_t t : triangles) {
    const glm::uvec3& tri = topology_.triangles[t];
    candidates.insert(candidates.end(), {tri.x, tri.y, tri.z});
  }
  candidates.insert(candidates.end(), unreferenced_vertices_.begin(), unreferenced_vertices_.end());
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  const DVec3 c(centre);
  std::erase_if(candidates,
                [&](uint32_t v) { return !(glm::length(DVec3(displayed_[v]) - c) < radius); });
  return candidates;
}

void Picker::plan_stroke(const Hit& hit) {
  Stroke stroke;
  stroke.brush = brush_;
  stroke.hit = hit;
  stroke.plane_normal = camera::forward(camera_.camera);
  const DVec3 press_point(hit.position);
  for (const uint32_t v : vertices_near(hit.position, brush_.radius)) {
    const double weight =
        detail::brush_weight(brush_, glm::length(DVec3(displayed_[v]) - press_point));
    if (weight == 0.0)
      continue;
    stroke.vertices.push_back(v);
    stroke.weights.push_back(weight);
    stroke.grabbed.push_back(displayed_[v]);
    if (brush_.tool == Tool::move || brush_.tool == Tool::mask || brush_.tool == Tool::unmask)
      continue;
    std::optional<DVec3> direction;
    switch (brush_.tool) {
      case Tool::smooth:
        direction = detail::smooth_direction(adjacency_, displayed_, v);
        break;
      case Tool::inflate:
        direction = detail::inflate_direction(topology_, adjacency_, displayed_, v, brush_.radius);
        break;
      case Tool::erase:
        direction = DVec3(skinned_[v]) - DVec3(displayed_[v]);
        break;
      case Tool::move:
      case Tool::mask:
      case Tool::unmask:
        break;
    }
    if (!direction)
      ++stroke.fallback_count;
    stroke.directions.push_back(direction.value_or(DVec3(0.0)));
  }
  stroke_ = std::move(stroke);
}

std::optional<Hit> Picker::press(double x, double y) {
  if (in_stroke_)
    throw std::logic_error("picker: press inside a stroke");
  require_mesh("press");
  const std::optional<Hit> hit = pick_pixel(x, y);
  if (!hit)
    return std::nullopt;
  plan_stroke(*hit);
  in_stroke_ = true;
  return hit;
}

StrokeResult Picker::stroke_result(double x, double y) const {
  const Ray ray = camera::view_ray(camera_, x, y);  // validates the pixel for every tool
  StrokeResult result;
  result.tool = stroke_.brush.tool;
  result.vertices = stroke_.vertices;
  result.displayed.resize(stroke_.vertices.size());
  result.weights.resize(stroke_.vertices.size());
  for (size_t i = 0; i < stroke_.vertices.size(); ++i)
    result.weights[i] = static_cast<float>(stroke_.weights[i]);
  if (stroke_.brush.tool == Tool::mask || stroke_.brush.tool == Tool::unmask) {
    result.displayed = stroke_.grabbed;  // a mask stroke moves nothing
    return result;
  }
  if (stroke_.brush.tool == Tool::move) {
    const std::optional<DVec3> delta =
        detail::move_delta(DVec3(stroke_.hit.position), stroke_.plane_normal, ray);
    if (!delta)
      result.fallback_count = static_cast<uint32_t>(stroke_.vertices.size());
    const DVec3 d = delta.value_or(DVec3(0.0));
    for (size_t i = 0; i < stroke_.vertices.size(); ++i) {
      result.displayed[i] = Vec3(DVec3(stroke_.grabbed[i]) + stroke_.weights[i] * d);
    }
    return result;
  }
  for (size_t i = 0; i < stroke_.vertices.size(); ++i) {
    result.displayed[i] =
        Vec3(DVec3(stroke_.grabbed[i]) + stroke_.weights[i] * stroke_.directions[i]);
  }
  result.fallback_count = stroke_.fallback_count;
  return result;
}

StrokeResult Picker::drag(double x, double y) {
  if (!in_stroke_)
    throw std::logic_error("picker: drag without a press");
  return stroke_result(x, y);
}

StrokeResult Picker::release(double x, double y) {
  if (!in_stroke_)
    throw std::logic_error("picker: release without a press");
  StrokeResult result = stroke_result(x, y);
  in_stroke_ = false;
  stroke_ = Stroke{};
  return result;
}

}  // namespace pa::picker
