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

// A checksum of a target list (order-sensitive), so that a region is not used with other
// targets, and whether the list is strictly ascending below vertex_count: it runs over every
// target of every sparse evaluation, so each pass is a loop without branches or carried values
// other than its sums, which the compiler vectorises (32 x 32 -> 64-bit products, unsigned
// comparisons of neighbouring elements).
struct TargetScan {
  uint64_t checksum = 0;
  bool valid = true;
};
inline TargetScan scan_targets(std::span<const uint32_t> targets, uint32_t vertex_count) {
  const uint32_t* t = targets.data();
  const size_t count = targets.size();
  uint64_t sum = 0;
  uint64_t weighted = 0;
  uint32_t bad = 0;
  for (size_t i = 0; i < count; ++i) {
    sum += t[i];
    // (i + 1 fits 32 bits: a list longer than that cannot be strictly ascending below 2^32.)
    weighted += uint64_t{t[i]} * uint64_t{static_cast<uint32_t>(i + 1)};
    bad |= static_cast<uint32_t>(t[i] >= vertex_count);
  }
  for (size_t i = 1; i < count; ++i) {
    bad |= static_cast<uint32_t>(t[i] <= t[i - 1]);
  }
  return {sum ^ (weighted << 1) ^ (uint64_t{count} << 40), bad == 0};
}

inline uint64_t target_checksum(std::span<const uint32_t> targets) {
  return scan_targets(targets, UINT32_MAX).checksum;
}

}  // namespace pa::tangent_space::detail
