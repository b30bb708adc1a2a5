// Private to tangent_space: two float3 values in one 8-lane AVX2 register, the first in the low
// and the second in the high 128 bits, for the per-frame loops that handle two vertices at once.
// Every function does, in each half, exactly what its four-lane namesake in simd.hpp does in its
// register (AVX2 shuffles and arithmetic act on each 128-bit half alike), so both give the same
// bits. These functions are compiled for AVX2 only (PA_WIDE_SIMD_TARGET) and may run only when
// detail::wide_simd_enabled() says the processor has it.
#pragma once

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define PA_WIDE_SIMD 1
#include <immintrin.h>

#include <cfloat>

#include "simd.hpp"

// AVX2 without FMA: no multiply-add can be contracted, so the sums keep their roundings.
#define PA_WIDE_SIMD_TARGET __attribute__((target("avx2")))

namespace pa::tangent_space::wide {

using simd::Vec3;

struct Float3x2 {
  __m256 v;
};

PA_WIDE_SIMD_TARGET inline Float3x2 operator+(Float3x2 a, Float3x2 b) {
  return {_mm256_add_ps(a.v, b.v)};
}
PA_WIDE_SIMD_TARGET inline Float3x2 operator-(Float3x2 a, Float3x2 b) {
  return {_mm256_sub_ps(a.v, b.v)};
}
PA_WIDE_SIMD_TARGET inline Float3x2 operator*(Float3x2 a, Float3x2 b) {
  return {_mm256_mul_ps(a.v, b.v)};
}
PA_WIDE_SIMD_TARGET inline Float3x2 zero() {
  return {_mm256_setzero_ps()};
}
// a in every lane of the low half, b in every lane of the high half.
PA_WIDE_SIMD_TARGET inline Float3x2 splat(float a, float b) {
  return {_mm256_insertf128_ps(_mm256_castps128_ps256(_mm_set1_ps(a)), _mm_set1_ps(b), 1)};
}
// simd::load_padded of p and of q: each must have an element after it in its buffer.
PA_WIDE_SIMD_TARGET inline Float3x2 load_padded(const Vec3* p, const Vec3* q) {
  return {
      _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(&p->x)), _mm_loadu_ps(&q->x), 1)};
}
// a in the low half, b in the high half.
PA_WIDE_SIMD_TARGET inline Float3x2 join(simd::Float3 a, simd::Float3 b) {
  return {_mm256_insertf128_ps(_mm256_castps128_ps256(a.v), b.v, 1)};
}
PA_WIDE_SIMD_TARGET inline simd::Float3 low(Float3x2 a) {
  return {_mm256_castps256_ps128(a.v)};
}
PA_WIDE_SIMD_TARGET inline simd::Float3 high(Float3x2 a) {
  return {_mm256_extractf128_ps(a.v, 1)};
}
// Lane 0 of each half in every lane of that half (what simd::splat of a scalar result gives).
PA_WIDE_SIMD_TARGET inline Float3x2 broadcast_first(Float3x2 a) {
  return {_mm256_shuffle_ps(a.v, a.v, _MM_SHUFFLE(0, 0, 0, 0))};
}
PA_WIDE_SIMD_TARGET inline Float3x2 yzx(Float3x2 a) {
  return {_mm256_shuffle_ps(a.v, a.v, _MM_SHUFFLE(3, 0, 2, 1))};
}
PA_WIDE_SIMD_TARGET inline Float3x2 cross_zxy(Float3x2 a, Float3x2 b) {
  return {_mm256_sub_ps(_mm256_mul_ps(a.v, yzx(b).v), _mm256_mul_ps(yzx(a).v, b.v))};
}
PA_WIDE_SIMD_TARGET inline Float3x2 cross(Float3x2 a, Float3x2 b) {
  const __m256 a_yzx = _mm256_shuffle_ps(a.v, a.v, _MM_SHUFFLE(3, 0, 2, 1));
  const __m256 b_zxy = _mm256_shuffle_ps(b.v, b.v, _MM_SHUFFLE(3, 1, 0, 2));
  const __m256 a_zxy = _mm256_shuffle_ps(a.v, a.v, _MM_SHUFFLE(3, 1, 0, 2));
  const __m256 b_yzx = _mm256_shuffle_ps(b.v, b.v, _MM_SHUFFLE(3, 0, 2, 1));
  return {_mm256_sub_ps(_mm256_mul_ps(a_yzx, b_zxy), _mm256_mul_ps(b_yzx, a_zxy))};
}
// simd::dot per half, in lane 0 of each half: (x x' + y y') + z z'.
PA_WIDE_SIMD_TARGET inline Float3x2 dot(Float3x2 a, Float3x2 b) {
  const __m256 products = _mm256_mul_ps(a.v, b.v);
  const __m256 xy =
      _mm256_add_ps(products, _mm256_shuffle_ps(products, products, _MM_SHUFFLE(1, 1, 1, 1)));
  return {_mm256_add_ps(xy, _mm256_shuffle_ps(products, products, _MM_SHUFFLE(2, 2, 2, 2)))};
}
// simd::max_abs per half, in lane 0 of each half.
PA_WIDE_SIMD_TARGET inline Float3x2 max_abs(Float3x2 a) {
  const __m256 m = _mm256_andnot_ps(_mm256_set1_ps(-0.0f), a.v);
  const __m256 yz = _mm256_max_ps(_mm256_shuffle_ps(m, m, _MM_SHUFFLE(1, 1, 1, 1)),
                                  _mm256_shuffle_ps(m, m, _MM_SHUFFLE(2, 2, 2, 2)));
  return {_mm256_max_ps(m, yz)};
}
// x, y and z of both halves finite.
PA_WIDE_SIMD_TARGET inline bool both_finite(Float3x2 a) {
  const __m256 m = _mm256_andnot_ps(_mm256_set1_ps(-0.0f), a.v);
  return (_mm256_movemask_ps(_mm256_cmp_ps(m, _mm256_set1_ps(FLT_MAX), _CMP_LE_OQ)) & 0x77) == 0x77;
}
// Lane 0 of both halves of a mask (a comparison's result) set.
PA_WIDE_SIMD_TARGET inline bool both_first(__m256 mask) {
  return (_mm256_movemask_ps(mask) & 0x11) == 0x11;
}

// simd::normalize_or_zero of both halves when both take its common path (finite, largest
// component within [2^-60, 2^60], so no rescaling): then true and `a` normalised. Otherwise
// false, and the caller must use the four-lane code (whose other branches this leaves out).
PA_WIDE_SIMD_TARGET inline bool normalize_common(Float3x2& a) {
  if (!both_finite(a)) {
    return false;
  }
  const __m256 largest = max_abs(a).v;
  const __m256 in_range =
      _mm256_and_ps(_mm256_cmp_ps(largest, _mm256_set1_ps(0x1p-60f), _CMP_GE_OQ),
                    _mm256_cmp_ps(largest, _mm256_set1_ps(0x1p60f), _CMP_LE_OQ));
  if (!both_first(in_range)) {
    return false;
  }
  const __m256 inverse_length = _mm256_div_ps(_mm256_set1_ps(1.0f), _mm256_sqrt_ps(dot(a, a).v));
  a = a * broadcast_first({inverse_length});
  return true;
}

}  // namespace pa::tangent_space::wide

#else
#define PA_WIDE_SIMD 0
#endif
