// SparseOffsets: a sorted sparse per-vertex vector set.
#include <algorithm>
#include <stdexcept>
#include <string>

#include <pointanim/spline.hpp>

namespace pa::spline {

Vec3 SparseOffsets::at(uint32_t v) const {
  const auto it = std::lower_bound(vertices.begin(), vertices.end(), v);
  if (it == vertices.end() || *it != v)
    return Vec3(0.0f);
  return values[static_cast<size_t>(it - vertices.begin())];
}

SparseOffsets SparseOffsets::from_dense(std::span<const Vec3> dense) {
  SparseOffsets sparse;
  for (size_t v = 0; v < dense.size(); ++v) {
    if (dense[v] == Vec3(0.0f))
      continue;
    sparse.vertices.push_back(static_cast<uint32_t>(v));
    sparse.values.push_back(dense[v]);
  }
  return sparse;
}

void SparseOffsets::validate() const {
  if (values.size() != vertices.size()) {
    throw std::invalid_argument("sparse offsets: " + std::to_string(vertices.size()) +
                                " vertices but " + std::to_string(values.size()) + " values");
  }
  for (size_t i = 1; i < vertices.size(); ++i) {
    if (vertices[i] <= vertices[i - 1]) {
      throw std::invalid_argument(
          "sparse offsets: vertex indices not strictly ascending at entry " + std::to_string(i) +
          " (" + std::to_string(vertices[i - 1]) + " then " + std::to_string(vertices[i]) + ")");
    }
  }
}

}  // namespace pa::spline
