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
// targets, and whether the list is strictly ascending below vertex_count: one branch-free pass,
// as it runs over every target of every sparse evaluation.
struct TargetScan {
  uint64_t checksum = 0;
  bool valid = true;
};
inline TargetScan scan_targets(std::span<const uint32_t> targets, uint32_t vertex_count) {
  uint64_t sum = 0;
  uint64_t weighted = 0;
  uint32_t bad = 0;
  uint32_t previous = 0;
  for (size_t i = 0; i < targets.size(); ++i) {
    const uint32_t t = targets[i];
    sum += t;
    weighted += uint64_t{t} * (i + 1);
    bad |= static_cast<uint32_t>(t >= vertex_count) | static_cast<uint32_t>(i > 0 && t <= previous);
    previous = t;
  }
  return {sum ^ (weighted << 1) ^ (uint64_t{targets.size()} << 40), bad == 0};
}

inline uint64_t target_checksum(std::span<const uint32_t> targets) {
  return scan_targets(targets, UINT32_MAX).checksum;
}

}  // namespace pa::tangent_space::detail
