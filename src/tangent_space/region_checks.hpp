// Private to tangent_space: the argument checks compute_frames, compute_frames_at and
// build_region share.
#pragma once

#include <cstdint>
#include <span>

#include <pointanim/tangent_space.hpp>

namespace pa::tangent_space::detail {

// The bind data belongs to a topology of this size (vertex and triangle counts, array sizes);
// throws std::invalid_argument starting with `caller` otherwise. Allocates only when it throws.
void check_bind_data(const mesh::Topology& topology, const BindData& bind_data, const char* caller);

// A checksum of a target list (order-sensitive), so that a region is not used with other targets.
inline uint64_t target_checksum(std::span<const uint32_t> targets) {
  uint64_t sum = 0;
  uint64_t weighted = 0;
  for (size_t i = 0; i < targets.size(); ++i) {
    sum += targets[i];
    weighted += uint64_t{targets[i]} * (i + 1);
  }
  return sum ^ (weighted << 1) ^ (uint64_t{targets.size()} << 40);
}

}  // namespace pa::tangent_space::detail
