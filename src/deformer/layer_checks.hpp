// Private to the deformer: argument checks that throw LayerError with a message naming what was
// wrong and where.
#pragma once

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

// Every position is finite; the message names the first vertex that is not.
inline void require_finite(std::span<const Vec3> positions, const char* what) {
  for (size_t v = 0; v < positions.size(); ++v) {
    if (!is_finite(positions[v])) {
      fail(LayerError::Kind::invalid_argument,
           std::string(what) + ": vertex " + std::to_string(v) + " is not a finite position");
    }
  }
}

inline void require_finite_frame(double frame) {
  if (!std::isfinite(frame))
    fail(LayerError::Kind::invalid_argument, "frame is not finite");
}

}  // namespace pa::deformer::detail
