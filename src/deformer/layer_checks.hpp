// Private to the deformer: argument checks that throw LayerError with a message naming what was
// wrong and where.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>

#include <pointanim/deformer.hpp>

namespace pa::deformer::detail {

inline bool is_finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

[[noreturn]] inline void fail(LayerError::Kind kind, const std::string& message) {
  throw LayerError(kind, "layer: " + message);
}

// `what` must hold one entry per vertex of the layer.
template <class T>
void require_vertex_count(std::span<T> values, uint32_t vertex_count, const char* what) {
  if (values.size() != vertex_count) {
    fail(LayerError::Kind::invalid_argument,
         std::string(what) + ": " + std::to_string(values.size()) +
             " vertices given, the layer's mesh has " + std::to_string(vertex_count));
  }
}

// Whether every coordinate of positions[begin, end) is finite: a float is inf or NaN exactly
// when its exponent bits are all ones. Branch-free, so the compiler vectorises it.
inline bool all_finite(std::span<const Vec3> positions, size_t begin, size_t end) {
  static_assert(sizeof(Vec3) == 3 * sizeof(float));
  const float* coordinates = &positions.data()->x;  // the positions' floats, x y z per vertex
  uint32_t bad = 0;
  for (size_t i = 3 * begin; i < 3 * end; ++i) {
    bad |= static_cast<uint32_t>((std::bit_cast<uint32_t>(coordinates[i]) & 0x7f800000u) ==
                                 0x7f800000u);
  }
  return bad == 0;
}

// Throws for the first vertex of `positions` that is not finite (call it once one is known not
// to be); returns if there is none.
inline void fail_on_first_non_finite(std::span<const Vec3> positions, const char* what) {
  for (size_t v = 0; v < positions.size(); ++v) {
    if (!is_finite(positions[v])) {
      fail(LayerError::Kind::invalid_argument,
           std::string(what) + ": vertex " + std::to_string(v) + " is not a finite position");
    }
  }
}

// Every position is finite; the message names the first vertex that is not. Meshes of more
// than a few thousand vertices are checked in parallel (a yes/no answer: the same with any
// partition); the first bad vertex is then looked up sequentially.
void require_finite_parallel(std::span<const Vec3> positions, const char* what);

inline void require_finite(std::span<const Vec3> positions, const char* what) {
  if (positions.size() > 16384) {
    require_finite_parallel(positions, what);
    return;
  }
  if (!all_finite(positions, 0, positions.size()))
    fail_on_first_non_finite(positions, what);
}

inline void require_finite_frame(double frame) {
  if (!std::isfinite(frame))
    fail(LayerError::Kind::invalid_argument, "frame is not finite");
}

}  // namespace pa::deformer::detail
