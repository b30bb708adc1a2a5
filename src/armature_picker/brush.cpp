// Brush weights and the tools' per-vertex directions, in double precision.
#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

#include <pointanim/names.hpp>

#include "brush_tools.hpp"

namespace pa::picker {

// The picker's enums are the C ABI's values (names.hpp's tables are keyed by those).
static_assert(static_cast<int>(Tool::move) == PA_TOOL_MOVE &&
              static_cast<int>(Tool::smooth) == PA_TOOL_SMOOTH &&
              static_cast<int>(Tool::inflate) == PA_TOOL_INFLATE &&
              static_cast<int>(Tool::erase) == PA_TOOL_ERASE &&
              static_cast<int>(Tool::mask) == PA_TOOL_MASK &&
              static_cast<int>(Tool::unmask) == PA_TOOL_UNMASK);
static_assert(static_cast<int>(Falloff::smooth) == PA_FALLOFF_SMOOTH &&
              static_cast<int>(Falloff::linear) == PA_FALLOFF_LINEAR &&
              static_cast<int>(Falloff::constant) == PA_FALLOFF_CONSTANT &&
              static_cast<int>(Falloff::sphere) == PA_FALLOFF_SPHERE);

std::optional<Tool> parse_tool(std::string_view name) {
  const auto tool = names::parse(names::tools, name);
  return tool ? std::optional(static_cast<Tool>(*tool)) : std::nullopt;
}

std::optional<Falloff> parse_falloff(std::string_view name) {
  const auto falloff = names::parse(names::falloffs, name);
  return falloff ? std::optional(static_cast<Falloff>(*falloff)) : std::nullopt;
}

double falloff_value(Falloff falloff, double t) {
  if (!(t >= 0.0 && t < 1.0))
    return 0.0;
  switch (falloff) {
    case Falloff::smooth:
      return 1.0 - 3.0 * t * t + 2.0 * t * t * t;
    case Falloff::linear:
      return 1.0 - t;
    case Falloff::constant:
      return 1.0;
    case Falloff::sphere:
      return std::sqrt(1.0 - t * t);
  }
  return 0.0;
}

void validate_brush(const Brush& brush) {
  if (!(std::isfinite(brush.radius) && brush.radius > 0.0)) {
    throw std::invalid_argument("brush: radius " + std::to_string(brush.radius) +
                                " is not a finite number > 0");
  }
  if (!std::isfinite(brush.strength))
    throw std::invalid_argument("brush: strength is not finite");
  if (static_cast<unsigned>(brush.tool) > static_cast<unsigned>(Tool::unmask)) {
    throw std::invalid_argument("brush: unknown tool " +
                                std::to_string(static_cast<unsigned>(brush.tool)));
  }
  if (static_cast<unsigned>(brush.falloff) > static_cast<unsigned>(Falloff::sphere)) {
    throw std::invalid_argument("brush: unknown falloff " +
                                std::to_string(static_cast<unsigned>(brush.falloff)));
  }
}

namespace detail {

double brush_weight(const Brush& brush, double distance) {
  return brush.strength * falloff_value(brush.falloff, distance / brush.radius);
}

std::optional<DVec3> move_delta(const DVec3& press_point, const DVec3& plane_normal,
                                const Ray& ray) {
  const double facing = glm::dot(ray.direction, plane_normal);
  // With the press camera unchanged, facing = 1 / |f + sx r + sy u| > 0; only a camera moved
  // mid-stroke can make the plane unreachable.
  if (!(std::abs(facing) > 1e-12))
    return std::nullopt;
  const double along = glm::dot(press_point - ray.origin, plane_normal) / facing;
  if (!(along > 0.0) || !std::isfinite(along))
    return std::nullopt;
  return ray.origin + along * ray.direction - press_point;
}

std::optional<DVec3> smooth_direction(const mesh::Adjacency& adjacency,
                                      std::span<const Vec3> positions, uint32_t v) {
  const auto ring = adjacency.ring(v);
  if (ring.empty())
    return std::nullopt;
  DVec3 sum(0.0);
  for (const uint32_t n : ring)
    sum += DVec3(positions[n]);
  return sum / static_cast<double>(ring.size()) - DVec3(positions[v]);
}

std::optional<DVec3> inflate_direction(const mesh::Topology& topology,
                                       const mesh::Adjacency& adjacency,
                                       std::span<const Vec3> positions, uint32_t v, double radius) {
  DVec3 sum(0.0);
  for (const uint32_t t : adjacency.incident_triangles(v)) {
    const glm::uvec3& tri = topology.triangles[t];
    const DVec3 a(positions[tri.x]);
    sum += glm::cross(DVec3(positions[tri.y]) - a, DVec3(positions[tri.z]) - a);
  }
  const double length = glm::length(sum);
  if (!(length > 0.0) || !std::isfinite(length))
    return std::nullopt;
  return (radius * 0.1 / length) * sum;
}

}  // namespace detail
}  // namespace pa::picker
