// Shading of ray hits: smooth two-sided Lambert from two camera-fixed lights, a little Blinn
// specular, clay or heat albedo, a faint wireframe, the background gradient, and the average
// of each pixel's samples (in sample order, so the result never depends on threads).
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include <pointanim/render.hpp>

#include "shading.hpp"

namespace pa::render {

namespace {

using FVec3 = glm::vec3;

FVec3 unit_colour(Rgb c) {
  return FVec3(c.r, c.g, c.b) / 255.0f;
}

FVec3 normalized_or(FVec3 v, FVec3 fallback) {
  const float length = glm::length(v);
  if (!(length > 1e-30f) || !std::isfinite(length))
    return fallback;
  return v / length;
}

constexpr float ambient = 0.24f;
constexpr float key_weight = 0.66f;
constexpr float fill_weight = 0.22f;
constexpr float specular_weight = 0.10f;
constexpr float shininess = 40.0f;
constexpr float wire_darkening = 0.4f;

}  // namespace

std::vector<Vec3> vertex_normals(const Surface& surface) {
  std::vector<Vec3> sums(surface.positions.size(), Vec3(0.0f));
  for (const glm::uvec3& t : surface.triangles) {
    const Vec3 a = surface.positions[t.x], b = surface.positions[t.y], c = surface.positions[t.z];
    const Vec3 cross = glm::cross(b - a, c - a);
    if (!(std::isfinite(cross.x) && std::isfinite(cross.y) && std::isfinite(cross.z)))
      continue;
    sums[t.x] += cross;
    sums[t.y] += cross;
    sums[t.z] += cross;
  }
  for (Vec3& n : sums)
    n = normalized_or(n, Vec3(0.0f));
  return sums;
}

Rgb background_colour(uint32_t y, uint32_t height) {
  const float t = height > 1 ? static_cast<float>(y) / static_cast<float>(height - 1) : 0.0f;
  const auto lerp = [t](uint8_t from, uint8_t to) {
    return static_cast<uint8_t>(std::lround(from + (static_cast<float>(to) - from) * t));
  };
  return {lerp(background_top.r, background_bottom.r), lerp(background_top.g, background_bottom.g),
          lerp(background_top.b, background_bottom.b)};
}

PixelShader::PixelShader(const Surface& surface, const View& view, const SurfaceStyle& style)
    : surface_(surface), view_(view), style_(style), rays_(view) {
  if (style.samples < 1 || style.samples > 4)
    throw std::invalid_argument("shading: samples per axis must be 1..4");
  if (!style.heat.empty()) {
    if (style.heat.size() != surface.positions.size())
      throw std::invalid_argument("shading: heat values do not match the vertex count");
    if (!(style.heat_max > 0.0f) || !std::isfinite(style.heat_max))
      throw std::invalid_argument("shading: heat_max must be a positive number");
  }
  normals_ = vertex_normals(surface);
  const DVec3 forward = glm::normalize(view.camera.target - view.camera.eye);
  const DVec3 right = glm::normalize(glm::cross(forward, view.camera.up));
  const DVec3 up = glm::cross(right, forward);
  const auto in_world = [&](double r, double u, double towards_viewer) {
    return FVec3(glm::normalize(r * right + u * up - towards_viewer * forward));
  };
  key_ = in_world(-0.45, 0.70, 0.55);   // upper left, in front
  fill_ = in_world(0.70, -0.15, 0.45);  // right, a little below
  half_key_ = FVec3(glm::normalize(DVec3(key_) - forward));
  if (view.camera.projection == camera::Projection::orthographic)
    pixel_size_ = view.camera.ortho_height / view.height;
  else
    pixel_angle_ = 2.0 * std::tan(view.camera.fov_y_deg * std::numbers::pi / 360.0) / view.height;
}

FVec3 PixelShader::albedo(const glm::uvec3& tri, const double w[3]) const {
  if (style_.heat.empty())
    return unit_colour(clay_colour);
  const double value =
      w[0] * style_.heat[tri.x] + w[1] * style_.heat[tri.y] + w[2] * style_.heat[tri.z];
  if (!(value > 0.0))
    return unit_colour(clay_colour);
  // Any positive value is off clay, however small against the maximum.
  const double t = std::max(value / style_.heat_max, static_cast<double>(FLT_MIN));
  return unit_colour(heat_colour(static_cast<float>(std::min(t, 1.0))));
}

// How much of a one-pixel line along the nearest triangle edge covers this sample; faded out
// for triangles under about ten pixels across, where lines would be a dark blur.
float PixelShader::wire(FVec3 a, FVec3 b, FVec3 c, const double w[3], float distance) const {
  const double twice_area = glm::length(glm::cross(b - a, c - a));
  const double footprint = distance * pixel_angle_ + pixel_size_;
  if (!(twice_area > 0.0) || !(footprint > 0.0))
    return 0.0f;
  const double edges[3] = {glm::length(c - b), glm::length(a - c), glm::length(b - a)};
  double nearest = std::numeric_limits<double>::infinity();
  double smallest_altitude = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double altitude = edges[i] > 0.0 ? twice_area / edges[i] : 0.0;
    smallest_altitude = std::min(smallest_altitude, altitude);
    nearest = std::min(nearest, w[i] * altitude);
  }
  const double line = std::clamp(1.0 - nearest / (0.6 * footprint), 0.0, 1.0);
  const double fade = std::clamp((smallest_altitude / footprint - 4.0) / 6.0, 0.0, 1.0);
  return static_cast<float>(line * fade);
}

FVec3 PixelShader::sample_colour(const SampleHit& hit, FVec3 direction) const {
  const glm::uvec3 tri = surface_.triangles[hit.triangle];
  const FVec3 a = surface_.positions[tri.x], b = surface_.positions[tri.y],
              c = surface_.positions[tri.z];
  const double w[3] = {std::max(0.0, 1.0 - double{hit.u} - double{hit.v}),
                       std::max(0.0, double{hit.u}), std::max(0.0, double{hit.v})};
  FVec3 geometric = normalized_or(glm::cross(b - a, c - a), -direction);
  FVec3 n = normalized_or(static_cast<float>(w[0]) * normals_[tri.x] +
                              static_cast<float>(w[1]) * normals_[tri.y] +
                              static_cast<float>(w[2]) * normals_[tri.z],
                          geometric);
  // Two-sided: the side the ray sees decides, so back faces are lit like front faces.
  if (glm::dot(geometric, direction) > 0.0f) {
    geometric = -geometric;
    n = -n;
  }
  if (glm::dot(n, geometric) < 0.0f)
    n = geometric;
  const float key = std::max(0.0f, glm::dot(n, key_));
  const float fill = std::max(0.0f, glm::dot(n, fill_));
  const float specular =
      key > 0.0f ? std::pow(std::max(0.0f, glm::dot(n, half_key_)), shininess) : 0.0f;
  FVec3 colour = albedo(tri, w) * (ambient + key_weight * key + fill_weight * fill) +
                 FVec3(specular_weight * specular);
  if (style_.wireframe)
    colour *= 1.0f - wire_darkening * wire(a, b, c, w, hit.distance);
  return glm::clamp(colour, FVec3(0.0f), FVec3(1.0f));
}

std::pair<Rgb, float> PixelShader::pixel(uint32_t x, uint32_t y,
                                         std::span<const SampleHit> samples) const {
  const uint32_t s = style_.samples;
  const double step = 1.0 / s;
  const FVec3 background = unit_colour(background_colour(y, view_.height));
  FVec3 sum(0.0f);
  float nearest = std::numeric_limits<float>::infinity();
  for (uint32_t j = 0; j < s; ++j) {
    for (uint32_t i = 0; i < s; ++i) {
      const SampleHit& hit = samples[j * s + i];
      if (hit.triangle == no_hit) {
        sum += background;
        continue;
      }
      const Ray ray = rays_(x + (i + 0.5) * step, y + (j + 0.5) * step);
      sum += sample_colour(hit, FVec3(ray.direction));
      nearest = std::min(nearest, hit.distance);
    }
  }
  const FVec3 c =
      glm::clamp(sum * (255.0f / static_cast<float>(s * s)), FVec3(0.0f), FVec3(255.0f));
  return {Rgb{static_cast<uint8_t>(std::lround(c.x)), static_cast<uint8_t>(std::lround(c.y)),
              static_cast<uint8_t>(std::lround(c.z))},
          nearest};
}

ShadedView shade(const Surface& surface, const View& view, const Hits& hits,
                 const SurfaceStyle& style) {
  const PixelShader shader(surface, view, style);
  const uint32_t s = style.samples;
  if (hits.samples != s || hits.width != view.width * s || hits.height != view.height * s ||
      hits.triangle.size() != size_t{hits.width} * hits.height ||
      hits.u.size() != hits.triangle.size() || hits.v.size() != hits.triangle.size() ||
      hits.distance.size() != hits.triangle.size()) {
    throw std::invalid_argument("shading: the hits do not match the view and samples");
  }
  for (uint32_t t : hits.triangle) {
    if (t != no_hit && t >= surface.triangles.size())
      throw std::invalid_argument("shading: a hit names a triangle past the surface's");
  }
  ShadedView out{Image(view.width, view.height),
                 std::vector<float>(size_t{view.width} * view.height)};
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, view.height), [&](const auto& rows) {
    std::vector<SampleHit> samples(size_t{s} * s);
    for (uint32_t y = rows.begin(); y != rows.end(); ++y) {
      for (uint32_t x = 0; x < view.width; ++x) {
        for (uint32_t j = 0; j < s; ++j) {
          for (uint32_t i = 0; i < s; ++i) {
            const size_t k = size_t{y * s + j} * hits.width + (x * s + i);
            samples[j * s + i] = {hits.triangle[k], hits.u[k], hits.v[k], hits.distance[k]};
          }
        }
        const auto [colour, depth] = shader.pixel(x, y, samples);
        out.image.set(x, y, colour);
        out.depth[size_t{y} * view.width + x] = depth;
      }
    }
  });
  return out;
}

}  // namespace pa::render
