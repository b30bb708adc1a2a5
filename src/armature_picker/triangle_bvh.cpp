// The Embree side of the picker. Robust traversal (rays do not slip between triangles sharing
// an edge) plus neighbouring rays for the cracks robust mode leaves at vertices; a dynamic
// two-level scene (build quality LOW) so that the geometry's REFIT quality is honoured and a
// frame change only refits the BVH.
#include "triangle_bvh.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>
#include <stdexcept>

#include <glm/geometric.hpp>

namespace pa::picker::detail {
namespace {

// Collects the primitive ids Embree reports; never lets an exception unwind through Embree.
struct NearCollector {
  std::vector<uint32_t>* out = nullptr;
  bool out_of_memory = false;
};

bool collect_near(RTCPointQueryFunctionArguments* args) {
  auto* collector = static_cast<NearCollector*>(args->userPtr);
  try {
    collector->out->push_back(args->primID);
  } catch (const std::bad_alloc&) {
    collector->out_of_memory = true;
  }
  return false;  // the query radius is unchanged
}

}  // namespace

void TriangleBvh::set_triangles(std::span<const glm::uvec3> triangles, uint32_t vertex_count) {
  scene_.reset();
  triangles_.assign(triangles.begin(), triangles.end());
  vertex_count_ = vertex_count;
}

void TriangleBvh::update_extent() {
  extent_ = 0.0;
  if (!scene_->has_triangles())
    return;
  const RTCBounds bounds = scene_->bounds();
  for (float c : {bounds.lower_x, bounds.lower_y, bounds.lower_z, bounds.upper_x, bounds.upper_y,
                  bounds.upper_z}) {
    extent_ = std::max(extent_, static_cast<double>(std::abs(c)));
  }
}

// The scene: DYNAMIC is what makes Embree 3 honour the geometry's REFIT quality (without it a
// commit after new positions rebuilds, measured ten times slower at 1M triangles).
const embree::SceneSettings scene_settings{RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_DYNAMIC,
                                           RTC_BUILD_QUALITY_LOW, RTC_BUILD_QUALITY_REFIT, false};

void TriangleBvh::set_positions(std::span<const glm::vec3> positions) {
  if (positions.size() != vertex_count_) {
    throw std::invalid_argument("picker: " + std::to_string(positions.size()) +
                                " positions for a mesh of " + std::to_string(vertex_count_) +
                                " vertices");
  }
  if (!scene_) {
    scene_.emplace(device_, scene_settings, triangles_, positions);
    update_extent();
    ++builds_;
    return;
  }
  scene_->refit(positions);
  update_extent();
  ++refits_;
}

std::optional<BvhHit> TriangleBvh::cast(const glm::vec3& origin, const glm::vec3& direction) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  const auto hit = scene_->intersect(origin, direction, context);
  if (!hit)
    return std::nullopt;
  return BvhHit{hit->triangle, hit->u, hit->v, hit->distance, false};
}

BvhHit TriangleBvh::exact_hit(uint32_t triangle, const glm::dvec3& origin,
                              const glm::dvec3& direction, const BvhHit& fallback) const {
  const glm::uvec3& tri = triangles_[triangle];
  const float* vertices = scene_->vertices();
  auto corner = [&](uint32_t v) {
    return glm::dvec3(vertices[3 * v], vertices[3 * v + 1], vertices[3 * v + 2]);
  };
  const glm::dvec3 a = corner(tri.x);
  const glm::dvec3 edge1 = corner(tri.y) - a;
  const glm::dvec3 edge2 = corner(tri.z) - a;
  const glm::dvec3 normal = glm::cross(edge1, edge2);
  const double facing = glm::dot(normal, direction);
  const double d00 = glm::dot(edge1, edge1), d01 = glm::dot(edge1, edge2);
  const double d11 = glm::dot(edge2, edge2);
  const double area = d00 * d11 - d01 * d01;
  // A ray in the triangle's plane or a sliver triangle: keep what the neighbouring ray found.
  if (!(std::abs(facing) > 1e-30) || !(area > 0.0))
    return BvhHit{triangle, fallback.u, fallback.v, fallback.distance, true};
  const double t = std::max(0.0, glm::dot(normal, a - origin) / facing);
  const glm::dvec3 offset = origin + t * direction - a;
  const double d20 = glm::dot(offset, edge1), d21 = glm::dot(offset, edge2);
  double u = std::max(0.0, (d11 * d20 - d01 * d21) / area);
  double v = std::max(0.0, (d00 * d21 - d01 * d20) / area);
  if (u + v > 1.0) {
    const double sum = u + v;
    u /= sum;
    v /= sum;
  }
  return BvhHit{triangle, static_cast<float>(u), static_cast<float>(v), static_cast<float>(t),
                true};
}

std::optional<BvhHit> TriangleBvh::intersect(const glm::dvec3& origin,
                                             const glm::dvec3& direction) const {
  if (!scene_)
    throw std::logic_error("picker: the BVH has not been built");
  if (!scene_->has_triangles())
    return std::nullopt;
  const glm::vec3 float_direction(direction);
  std::optional<BvhHit> best = cast(glm::vec3(origin), float_direction);
  // Parallel rays 2^-20 of the largest coordinate in play away: a few float ulps at the
  // surface, far more than Embree's vertex cracks, far less than any feature of a mesh.
  const double scale =
      std::max({extent_, std::abs(origin.x), std::abs(origin.y), std::abs(origin.z)});
  const double offset = scale * 0x1p-20;
  const glm::dvec3 unit = glm::normalize(direction);
  const glm::dvec3 helper = std::abs(unit.x) < 0.5 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 side1 = glm::normalize(glm::cross(unit, helper));
  const glm::dvec3 side2 = glm::cross(unit, side1);
  const glm::dvec3 shifts[] = {side1, -side1, side2, -side2};
  std::optional<BvhHit> neighbour;
  for (const glm::dvec3& shift : shifts) {
    const auto found = cast(glm::vec3(origin + offset * shift), float_direction);
    if (found && (!neighbour || found->distance < neighbour->distance))
      neighbour = found;
  }
  if (!neighbour)
    return best;
  // Nearer by more than the offset could explain on any surface not seen edge-on: the exact
  // ray went through a crack (to a surface behind, or to nothing).
  const double length = glm::length(direction);
  const bool slipped = !best || (best->distance - neighbour->distance) * length >
                                    64.0 * offset + 1e-5 * best->distance * length;
  if (!slipped)
    return best;
  ++recoveries_;
  return exact_hit(neighbour->triangle, origin, direction, *neighbour);
}

void TriangleBvh::triangles_near(const glm::vec3& centre, float radius,
                                 std::vector<uint32_t>& out) const {
  if (!scene_)
    throw std::logic_error("picker: the BVH has not been built");
  RTCPointQuery query{};
  query.x = centre.x;
  query.y = centre.y;
  query.z = centre.z;
  query.radius = radius;
  query.time = 0.0f;
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  NearCollector collector{&out, false};
  rtcPointQuery(scene_->get(), &query, &context, collect_near, &collector);
  if (collector.out_of_memory)
    throw std::bad_alloc();
}

}  // namespace pa::picker::detail
