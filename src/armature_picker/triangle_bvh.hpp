// Private to the picker: one Embree device and a triangle scene over float positions, built
// once per topology and refitted when only the positions change.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "embree_scene.hpp"

namespace pa::picker::detail {

struct BvhHit {
  uint32_t triangle = 0;
  float u = 0.0f;
  float v = 0.0f;
  float distance = 0.0f;
  bool recovered = false;  // found by a neighbouring ray (the exact one slipped through a seam)
};

class TriangleBvh {
 public:
  // Creates the Embree device; throws std::runtime_error with Embree's message on failure.
  TriangleBvh() = default;
  TriangleBvh(const TriangleBvh&) = delete;
  TriangleBvh& operator=(const TriangleBvh&) = delete;

  // New connectivity: the next set_positions builds the BVH from scratch.
  void set_triangles(std::span<const glm::uvec3> triangles, uint32_t vertex_count);
  // Uploads the positions (vertex_count of them): builds the first time after set_triangles,
  // refits otherwise.
  void set_positions(std::span<const glm::vec3> positions);
  bool ready() const { return scene_.has_value(); }

  // Nearest hit along origin + t * direction, t in [0, inf). Embree's robust mode still has
  // ulp-sized cracks at vertices, so four parallel rays a few ulps away are cast too; when one
  // of them finds a surface clearly nearer (or the exact ray finds none), its triangle is
  // intersected with the exact ray in double and the barycentrics clamped to the triangle.
  std::optional<BvhHit> intersect(const glm::dvec3& origin, const glm::dvec3& direction) const;
  // Appends every triangle whose leaf may overlap the ball (a superset: Embree reports whole
  // leaves); never misses a triangle with a corner inside the ball.
  void triangles_near(const glm::vec3& centre, float radius, std::vector<uint32_t>& out) const;

  uint64_t builds() const { return builds_; }
  uint64_t refits() const { return refits_; }
  uint64_t recoveries() const { return recoveries_; }

 private:
  void update_extent();
  std::optional<BvhHit> cast(const glm::vec3& origin, const glm::vec3& direction) const;
  BvhHit exact_hit(uint32_t triangle, const glm::dvec3& origin, const glm::dvec3& direction,
                   const BvhHit& fallback) const;

  embree::Device device_;
  std::optional<embree::TriangleScene> scene_;
  std::vector<glm::uvec3> triangles_;
  uint32_t vertex_count_ = 0;
  double extent_ = 0.0;  // largest |coordinate| of the scene bounds
  uint64_t builds_ = 0;
  uint64_t refits_ = 0;
  mutable uint64_t recoveries_ = 0;  // picks answered by a neighbouring ray (one thread per picker)
};

}  // namespace pa::picker::detail
