// Private to src/render: the per-pixel shading shared by shade() (stored hits) and
// Raycaster::render() (hits traced on the fly), so both give the same bytes.
#pragma once

#include <utility>
#include <vector>

#include <pointanim/render.hpp>

namespace pa::render {

// One sample ray's hit (triangle no_hit: background).
struct SampleHit {
  uint32_t triangle = no_hit;
  float u = 0.0f, v = 0.0f;
  float distance = 0.0f;
};

class PixelShader {
 public:
  // Checks the style against the surface (heat size, heat_max) and prepares normals and lights.
  PixelShader(const Surface& surface, const View& view, const SurfaceStyle& style);

  // The colour of pixel (x, y) from its samples^2 hits (row by row inside the pixel) and the
  // distance of the nearest hit (+inf when all missed).
  std::pair<Rgb, float> pixel(uint32_t x, uint32_t y, std::span<const SampleHit> samples) const;

  uint32_t samples() const { return style_.samples; }
  size_t triangle_count() const { return surface_.triangles.size(); }

 private:
  glm::vec3 sample_colour(const SampleHit& hit, glm::vec3 direction) const;
  glm::vec3 albedo(const glm::uvec3& tri, const double w[3]) const;
  float wire(glm::vec3 a, glm::vec3 b, glm::vec3 c, const double w[3], float distance) const;

  const Surface& surface_;
  View view_;
  SurfaceStyle style_;
  camera::Rays rays_;
  std::vector<Vec3> normals_;
  glm::vec3 key_, fill_, half_key_;  // unit light directions (towards the lights), world space
  // World size of one pixel: pixel_angle_ per unit of distance (perspective) plus pixel_size_
  // (orthographic; then pixel_angle_ is 0).
  double pixel_angle_ = 0.0, pixel_size_ = 0.0;
};

}  // namespace pa::render
