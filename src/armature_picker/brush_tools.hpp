// Private to the picker: the per-vertex pieces of the brush tools (click-session-v1
// "Brush tools"). Every tool's result is X_i + w_i * D_i; these compute w_i and D_i.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include <pointanim/mesh.hpp>
#include <pointanim/picker.hpp>

namespace pa::picker::detail {

// w = strength * falloff(distance / radius); 0 outside the brush.
double brush_weight(const Brush& brush, double distance);

// move: delta = Q - P, Q where `ray` meets the plane through P with normal `plane_normal`;
// nullopt when the ray is parallel to the plane or meets it behind its origin.
std::optional<DVec3> move_delta(const DVec3& press_point, const DVec3& plane_normal,
                                const Ray& ray);

// smooth: mean of v's 1-ring neighbours minus X_v; nullopt when v has no neighbours.
std::optional<DVec3> smooth_direction(const mesh::Adjacency& adjacency,
                                      std::span<const Vec3> positions, uint32_t v);

// inflate: radius * 0.1 * n_v, n_v the area-weighted normal (sum of incident triangles'
// (B-A) x (C-A), normalised); nullopt when that sum vanishes.
std::optional<DVec3> inflate_direction(const mesh::Topology& topology,
                                       const mesh::Adjacency& adjacency,
                                       std::span<const Vec3> positions, uint32_t v, double radius);

}  // namespace pa::picker::detail
