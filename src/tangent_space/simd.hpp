// Private to tangent_space: float3 arithmetic four lanes wide (SSE2, part of every x86-64) for
// the per-frame loops, and a scalar stand-in elsewhere. Every operation is the lane-wise IEEE
// single-precision operation the scalar glm code performs, in the same order, so both give the
// same bits (the tests compare them). Lane 3 carries whatever follows a position in memory and is
// never looked at.
#pragma once

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>

#include <glm/vec3.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace pa::tangent_space::simd {

using Vec3 = glm::vec3;

#if defined(__SSE2__)

struct Float3 {
  __m128 v;
};

inline Float3 operator+(Float3 a, Float3 b) {
  return {_mm_add_ps(a.v, b.v)};
}
inline Float3 operator-(Float3 a, Float3 b) {
  return {_mm_sub_ps(a.v, b.v)};
}
inline Float3 operator*(Float3 a, Float3 b) {
  return {_mm_mul_ps(a.v, b.v)};
}
inline Float3 splat(float s) {
  return {_mm_set1_ps(s)};
}
inline Float3 zero() {
  return {_mm_setzero_ps()};
}
// Loads p and the 4 bytes after it: p must not be the last element of its buffer.
inline Float3 load_padded(const Vec3* p) {
  return {_mm_loadu_ps(&p->x)};
}
// Loads exactly the 12 bytes of p (lane 3 is 0). x and y come in through _mm_loadl_epi64, whose
// operand type is declared unaligned; _mm_load_sd dereferences a double*, which is undefined
// behaviour (and a UBSan report) for a Vec3 that is only 4-byte aligned. Both are one movq.
inline Float3 load_exact(const Vec3* p) {
  const __m128 xy = _mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(&p->x)));
  return {_mm_movelh_ps(xy, _mm_load_ss(&p->z))};
}
inline Vec3 to_vec3(Float3 a) {
  Vec3 out;
  _mm_storel_pi(reinterpret_cast<__m64*>(&out.x), a.v);
  out.z = _mm_cvtss_f32(_mm_movehl_ps(a.v, a.v));
  return out;
}
inline Float3 from_vec3(Vec3 p) {
  return {_mm_setr_ps(p.x, p.y, p.z, 0.0f)};
}
// Writes the three lanes of a to p (12 bytes: the next element is not touched).
inline void store(Vec3* p, Float3 a) {
  _mm_storel_pi(reinterpret_cast<__m64*>(&p->x), a.v);
  _mm_store_ss(&p->z, _mm_movehl_ps(a.v, a.v));
}
// glm::cross(a, b): (a.y b.z - b.y a.z, a.z b.x - b.z a.x, a.x b.y - b.x a.y).
inline Float3 cross(Float3 a, Float3 b) {
  const __m128 a_yzx = _mm_shuffle_ps(a.v, a.v, _MM_SHUFFLE(3, 0, 2, 1));
  const __m128 b_zxy = _mm_shuffle_ps(b.v, b.v, _MM_SHUFFLE(3, 1, 0, 2));
  const __m128 a_zxy = _mm_shuffle_ps(a.v, a.v, _MM_SHUFFLE(3, 1, 0, 2));
  const __m128 b_yzx = _mm_shuffle_ps(b.v, b.v, _MM_SHUFFLE(3, 0, 2, 1));
  return {_mm_sub_ps(_mm_mul_ps(a_yzx, b_zxy), _mm_mul_ps(b_yzx, a_zxy))};
}

// The lanes of a in the order y, z, x (lane 3 stays).
inline Float3 yzx(Float3 a) {
  return {_mm_shuffle_ps(a.v, a.v, _MM_SHUFFLE(3, 0, 2, 1))};
}
// cross(a, b) before its final lane rotation: lanes (z, x, y) of the cross product, so that
// cross(a, b) = yzx(cross_zxy(a, b)). A sum of crosses can be rotated once at the end (a lane
// permutation changes no sum).
inline Float3 cross_zxy(Float3 a, Float3 b) {
  // lane 0: a.x b.y - a.y b.x, lane 1: a.y b.z - a.z b.y, lane 2: a.z b.x - a.x b.z; the same
  // products and differences as glm::cross (a product's operand order changes no bit).
  return {_mm_sub_ps(_mm_mul_ps(a.v, yzx(b).v), _mm_mul_ps(yzx(a).v, b.v))};
}
// glm::dot(a, b) = (a.x b.x + a.y b.y) + a.z b.z.
inline float dot(Float3 a, Float3 b) {
  const __m128 products = _mm_mul_ps(a.v, b.v);
  const __m128 xy =
      _mm_add_ss(products, _mm_shuffle_ps(products, products, _MM_SHUFFLE(1, 1, 1, 1)));
  return _mm_cvtss_f32(_mm_add_ss(xy, _mm_movehl_ps(products, products)));
}
inline Float3 abs(Float3 a) {
  return {_mm_andnot_ps(_mm_set1_ps(-0.0f), a.v)};
}
// max(|x|, max(|y|, |z|)) of finite lanes (the value std::max gives).
inline float max_abs(Float3 a) {
  const __m128 m = abs(a).v;
  const __m128 yz = _mm_max_ss(_mm_shuffle_ps(m, m, _MM_SHUFFLE(1, 1, 1, 1)), _mm_movehl_ps(m, m));
  return _mm_cvtss_f32(_mm_max_ss(m, yz));
}
// x, y and z all == 0 (as glm's ==: -0 counts, NaN does not).
inline bool is_zero(Float3 a) {
  return (_mm_movemask_ps(_mm_cmpeq_ps(a.v, _mm_setzero_ps())) & 7) == 7;
}
// x, y and z all finite.
inline bool is_finite(Float3 a) {
  return (_mm_movemask_ps(_mm_cmple_ps(abs(a).v, _mm_set1_ps(FLT_MAX))) & 7) == 7;
}

#else

struct Float3 {
  Vec3 v;
};

inline Float3 yzx(Float3 a) {
  return {Vec3(a.v.y, a.v.z, a.v.x)};
}
inline Float3 cross_zxy(Float3 a, Float3 b) {
  return {Vec3(a.v.x * b.v.y - a.v.y * b.v.x, a.v.y * b.v.z - a.v.z * b.v.y,
               a.v.z * b.v.x - a.v.x * b.v.z)};
}
inline float dot(Float3 a, Float3 b) {
  return (a.v.x * b.v.x + a.v.y * b.v.y) + a.v.z * b.v.z;
}
inline Float3 abs(Float3 a) {
  return {Vec3(std::fabs(a.v.x), std::fabs(a.v.y), std::fabs(a.v.z))};
}
inline float max_abs(Float3 a) {
  return std::max(std::fabs(a.v.x), std::max(std::fabs(a.v.y), std::fabs(a.v.z)));
}
inline bool is_zero(Float3 a) {
  return a.v == Vec3(0.0f);
}
inline bool is_finite(Float3 a) {
  return std::isfinite(a.v.x) && std::isfinite(a.v.y) && std::isfinite(a.v.z);
}

inline Float3 operator+(Float3 a, Float3 b) {
  return {a.v + b.v};
}
inline Float3 operator-(Float3 a, Float3 b) {
  return {a.v - b.v};
}
inline Float3 operator*(Float3 a, Float3 b) {
  return {a.v * b.v};
}
inline Float3 splat(float s) {
  return {Vec3(s)};
}
inline Float3 zero() {
  return {Vec3(0.0f)};
}
inline Float3 load_padded(const Vec3* p) {
  return {*p};
}
inline Float3 load_exact(const Vec3* p) {
  return {*p};
}
inline Vec3 to_vec3(Float3 a) {
  return a.v;
}
inline Float3 from_vec3(Vec3 p) {
  return {p};
}
inline void store(Vec3* p, Float3 a) {
  *p = a.v;
}
inline Float3 cross(Float3 a, Float3 b) {
  return {Vec3(a.v.y * b.v.z - b.v.y * a.v.z, a.v.z * b.v.x - b.v.z * a.v.x,
               a.v.x * b.v.y - b.v.x * a.v.y)};
}

#endif

// mesh::normalize_or_zero, lane-wise: zero unless every lane is finite and the largest is at
// least FLT_MIN; vectors outside [2^-60, 2^60] scaled by their largest component first; then
// a * (1 / sqrt(dot(a, a))). The same operations, so the same bits.
inline Float3 normalize_or_zero(Float3 a) {
  if (!is_finite(a)) {
    return zero();
  }
  const float largest = max_abs(a);
  if (!(largest >= FLT_MIN)) {
    return zero();
  }
  constexpr float small = 0x1p-60f, large = 0x1p60f;
  if (!(largest >= small && largest <= large)) {
    a = a * splat(1.0f / largest);
  }
  return a * splat(1.0f / std::sqrt(dot(a, a)));
}

// Loads a position from a buffer with at least one element after the last position
// (Padded = true) or from one without (the caller's deformed positions).
template <bool Padded>
inline Float3 load(const Vec3* p) {
  if constexpr (Padded) {
    return load_padded(p);
  } else {
    return load_exact(p);
  }
}

}  // namespace pa::tangent_space::simd
