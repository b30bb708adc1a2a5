// The fold guard's per-frame arithmetic on AVX2 registers: its rule eight frames at a time
// (guard_frames8, guard_lanes.hpp) and the clusters' fits four at a time (fit_rotations4,
// fit_lanes.hpp). This file alone is compiled for AVX2 (CMakeLists.txt) and includes no header
// with external inline functions (the linker could keep its AVX2 copy of one for the whole
// program); it runs only where wide_simd_enabled() says the processor has it.
#include "fit_lanes.hpp"
#include "guard_lanes.hpp"

#if defined(__AVX2__)
#include <immintrin.h>

#include <cstddef>

namespace pa::tangent_space::detail {
namespace {

struct WideLane {
  struct F {
    __m256 v;
    friend F operator+(F a, F b) { return {_mm256_add_ps(a.v, b.v)}; }
    friend F operator-(F a, F b) { return {_mm256_sub_ps(a.v, b.v)}; }
    friend F operator*(F a, F b) { return {_mm256_mul_ps(a.v, b.v)}; }
    friend F operator/(F a, F b) { return {_mm256_div_ps(a.v, b.v)}; }
  };
  using Mask = __m256;
  static F splat(float x) { return {_mm256_set1_ps(x)}; }
  static F sqrt(F x) { return {_mm256_sqrt_ps(x.v)}; }
  static Mask less(F a, F b) { return _mm256_cmp_ps(a.v, b.v, _CMP_LT_OQ); }
  static Mask less_equal(F a, F b) { return _mm256_cmp_ps(a.v, b.v, _CMP_LE_OQ); }
  static Mask greater(F a, F b) { return _mm256_cmp_ps(a.v, b.v, _CMP_GT_OQ); }
  static F select(Mask m, F a, F b) { return {_mm256_blendv_ps(b.v, a.v, m)}; }
  static F negate_where(Mask m, F x) {
    return {_mm256_xor_ps(x.v, _mm256_and_ps(m, _mm256_set1_ps(-0.0f)))};
  }
  // The scalar twin's x < 0 ? 0 : (x > 1 ? 1 : x), lane by lane (max/min would differ on NaN).
  static F clamp01(F x) {
    const __m256 low = _mm256_cmp_ps(x.v, _mm256_setzero_ps(), _CMP_LT_OQ);
    const __m256 high = _mm256_cmp_ps(x.v, _mm256_set1_ps(1.0f), _CMP_GT_OQ);
    const __m256 upper = _mm256_blendv_ps(x.v, _mm256_set1_ps(1.0f), high);
    return {_mm256_blendv_ps(upper, _mm256_setzero_ps(), low)};
  }
  static Mask or_(Mask a, Mask b) { return _mm256_or_ps(a, b); }
  static Mask not_(Mask a) { return _mm256_xor_ps(a, _mm256_castsi256_ps(_mm256_set1_epi32(-1))); }
  static bool all(Mask m) { return _mm256_movemask_ps(m) == 0xFF; }
};

struct WideDoubleLane {
  struct F {
    __m256d v;
    friend F operator+(F a, F b) { return {_mm256_add_pd(a.v, b.v)}; }
    friend F operator-(F a, F b) { return {_mm256_sub_pd(a.v, b.v)}; }
    friend F operator*(F a, F b) { return {_mm256_mul_pd(a.v, b.v)}; }
    friend F operator/(F a, F b) { return {_mm256_div_pd(a.v, b.v)}; }
  };
  using Mask = __m256d;
  static F splat(double x) { return {_mm256_set1_pd(x)}; }
  static F sqrt(F x) { return {_mm256_sqrt_pd(x.v)}; }
  static F abs(F x) { return {_mm256_andnot_pd(_mm256_set1_pd(-0.0), x.v)}; }
  static Mask less(F a, F b) { return _mm256_cmp_pd(a.v, b.v, _CMP_LT_OQ); }
  static Mask less_equal(F a, F b) { return _mm256_cmp_pd(a.v, b.v, _CMP_LE_OQ); }
  static Mask greater(F a, F b) { return _mm256_cmp_pd(a.v, b.v, _CMP_GT_OQ); }
  static F select(Mask m, F a, F b) { return {_mm256_blendv_pd(b.v, a.v, m)}; }
  static Mask and_(Mask a, Mask b) { return _mm256_and_pd(a, b); }
  static Mask and_not(Mask a, Mask b) { return _mm256_andnot_pd(b, a); }
  static bool any(Mask m) { return _mm256_movemask_pd(m) != 0; }
};

// Four floats at each of rows[0..7], transposed: out[k] holds float k of row j in lane j.
inline void transpose_rows(const float* const rows[8], WideLane::F out[4]) {
  __m256 r[4];
  for (int m = 0; m < 4; ++m)
    r[m] = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(rows[m])),
                                _mm_loadu_ps(rows[m + 4]), 1);
  const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
  const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
  out[0] = {_mm256_shuffle_ps(t0, t2, 0x44)};
  out[1] = {_mm256_shuffle_ps(t0, t2, 0xEE)};
  out[2] = {_mm256_shuffle_ps(t1, t3, 0x44)};
  out[3] = {_mm256_shuffle_ps(t1, t3, 0xEE)};
}

}  // namespace

uint32_t guard_frames8(const GuardView& view, const uint32_t* vertices, uint32_t count,
                       float* axes) {
  // The lanes' inputs loaded four floats at a time and transposed (AVX2 gathers are slower on
  // the processors measured); lanes past `count` and unused blend slots read zeros, which the
  // rule keeps (no patch frame) or weighs by nothing, as guard_frame's zero-filled inputs do.
  alignas(16) static constexpr float zeros[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  // Each lane's slots as they are: its clusters' rotations, its four weights in one load.
  const float* rows[8][guard_blend_slots];
  GuardLanes<WideLane::F> in;
  {
    const float* weight_rows[8];
    for (uint32_t j = 0; j < 8; ++j) {
      const size_t slots = size_t{guard_blend_slots} * (j < count ? vertices[j] : 0u);
      for (uint32_t k = 0; k < guard_blend_slots; ++k)
        rows[j][k] =
            j < count ? view.rotations + 4 * size_t{view.blend_clusters[slots + k]} : zeros;
      weight_rows[j] = j < count ? view.blend_weights + slots : zeros;
    }
    transpose_rows(weight_rows, in.weight);
  }
  auto load_rotations = [&] {
    for (uint32_t k = 0; k < guard_blend_slots; ++k) {
      const float* slot[8];
      for (uint32_t j = 0; j < 8; ++j)
        slot[j] = rows[j][k];
      transpose_rows(slot, in.q[k]);
    }
  };
  load_rotations();
  __m256 missing = _mm256_setzero_ps();
  for (uint32_t k = 0; k < guard_blend_slots; ++k)
    missing = _mm256_or_ps(missing, _mm256_cmp_ps(in.q[k][0].v, _mm256_set1_ps(1.5f), _CMP_GT_OQ));
  if (_mm256_movemask_ps(missing) != 0) {
    // A cluster without a rotation this frame (rare): the blends as guard_frame forms them,
    // those clusters left out, the others moved up.
    alignas(32) float weights[guard_blend_slots][8] = {};
    for (uint32_t j = 0; j < 8; ++j) {
      float lane_weights[guard_blend_slots];
      const uint32_t used = j < count ? blend_rows(view, vertices[j], rows[j], lane_weights) : 0u;
      for (uint32_t k = 0; k < used; ++k)
        weights[k][j] = lane_weights[k];
      for (uint32_t k = used; k < guard_blend_slots; ++k)
        rows[j][k] = zeros;
    }
    load_rotations();
    for (uint32_t k = 0; k < guard_blend_slots; ++k)
      in.weight[k] = {_mm256_load_ps(weights[k])};
  }
  {
    // Rest frames: glm stores (x, y, z, w).
    const float* slot[8];
    for (uint32_t j = 0; j < 8; ++j)
      slot[j] = j < count ? view.rest_frames + 4 * size_t{vertices[j]} : zeros;
    WideLane::F xyzw[4];
    transpose_rows(slot, xyzw);
    in.rest[0] = xyzw[3];
    in.rest[1] = xyzw[0];
    in.rest[2] = xyzw[1];
    in.rest[3] = xyzw[2];
  }
  for (int i = 0; i < 3; ++i) {
    const float* slot[8];
    for (uint32_t j = 0; j < 8; ++j)
      slot[j] = j < count ? axes + 12 * j + 4 * i : zeros;
    WideLane::F xyz[4];
    transpose_rows(slot, xyz);
    for (int c = 0; c < 3; ++c)
      in.axis[3 * i + c] = xyz[c];
  }
  const GuardDecision<WideLane> decision = guard_rule<WideLane>(in);
  const uint32_t lanes = (1u << count) - 1u;
  const uint32_t turned = ~static_cast<uint32_t>(_mm256_movemask_ps(decision.kept)) & lanes;
  if (turned == 0)
    return 0;
  const uint32_t replaced = static_cast<uint32_t>(_mm256_movemask_ps(decision.replaced)) & turned;
  alignas(32) float out[9][8];
  for (int i = 0; i < 9; ++i)
    _mm256_store_ps(out[i], decision.axis[i].v);
  for (uint32_t j = 0; j < 8; ++j) {
    if (!((turned >> j) & 1u))
      continue;
    float* a = axes + 12 * j;
    for (int i = 0; i < 3; ++i) {
      for (int c = 0; c < 3; ++c)
        a[4 * i + c] = out[3 * i + c][j];
      a[4 * i + 3] = 0.0f;
    }
  }
  return turned | (replaced << 8);
}

uint32_t fit_rotations4(const double m[][9], const double upper_bound[], uint32_t count,
                        double q[][4], double lambda[]) {
  // Lanes past `count` fit a zero matrix (not fitted, nothing written).
  alignas(32) double in[10][4] = {};
  for (uint32_t j = 0; j < count; ++j) {
    for (int k = 0; k < 9; ++k)
      in[k][j] = m[j][k];
    in[9][j] = upper_bound[j];
  }
  WideDoubleLane::F matrix[9];
  for (int k = 0; k < 9; ++k)
    matrix[k] = {_mm256_load_pd(in[k])};
  WideDoubleLane::F rotation[4], largest;
  const __m256d fitted =
      fit_lanes<WideDoubleLane>(matrix, {_mm256_load_pd(in[9])}, rotation, largest);
  alignas(32) double out[5][4];
  for (int c = 0; c < 4; ++c)
    _mm256_store_pd(out[c], rotation[c].v);
  _mm256_store_pd(out[4], largest.v);
  for (uint32_t j = 0; j < count; ++j) {
    for (int c = 0; c < 4; ++c)
      q[j][c] = out[c][j];
    lambda[j] = out[4][j];
  }
  return static_cast<uint32_t>(_mm256_movemask_pd(fitted)) & ((1u << count) - 1u);
}

}  // namespace pa::tangent_space::detail
#endif
