// Private to io: blend_skin's per-vertex loop with each vertex's x, y, z in one four-double AVX2
// register. Every lane does the scalar loop's double operations in the same order, and no
// multiply-add is contracted, so both loops give the same bits (tests/io/blend_skin_test.cpp).
// Plain types only: blend_skin_wide.cpp, compiled for AVX2, includes this and nothing that has
// inline functions another file could link in their AVX2 form.
#pragma once

#include <cstddef>
#include <cstdint>

namespace pa::io::detail {

// What one pass of blend_skin reads and writes (positions as x, y, z floats). `columns` holds,
// per joint and then for the base map, the map's four columns as doubles, each padded to four
// lanes: 16 doubles per map.
struct BlendSkinPass {
  const float* rest = nullptr;
  const uint32_t* joints = nullptr;
  const float* weights = nullptr;
  size_t influences = 0;
  const double* columns = nullptr;
  size_t joint_count = 0;
  double unweighted_below = 0.0;
  float* out = nullptr;
};

// Whether blend_skin takes the AVX2 loop: the processor has AVX2, POINTANIM_SIMD is not "sse2",
// and enable_wide_blend_skin did not turn it off.
bool wide_blend_skin_enabled();

// Turns the AVX2 loop on (where the processor has it) or off, for tests; returns whether it is on.
bool enable_wide_blend_skin(bool enabled);

// Skins [begin, end) as the scalar loop does (a bad vertex's output left unwritten); returns the
// first bad vertex of the range (a non-finite rest position, a joint out of range, a negative or
// non-finite weight) or `end`. Only where wide_blend_skin_enabled().
size_t blend_skin_wide(const BlendSkinPass& pass, size_t begin, size_t end);

}  // namespace pa::io::detail
