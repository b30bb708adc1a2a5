// blend_skin's AVX2 loop: the one file of src/io compiled for AVX2 (without FMA). It runs only
// where wide_blend_skin_enabled() (skinning.cpp) says the processor has AVX2.
#include "blend_skin_wide.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && defined(__AVX2__)
#include <immintrin.h>

namespace pa::io::detail {

namespace {

// ((c0 x + c1 y) + c2 z) + c3 per lane: the scalar apply's m[0] * p.x + m[1] * p.y + m[2] * p.z
// + m[3], the three rows at once.
inline __m256d apply(const double* map, __m256d x, __m256d y, __m256d z) {
  const __m256d xy = _mm256_add_pd(_mm256_mul_pd(_mm256_loadu_pd(map), x),
                                   _mm256_mul_pd(_mm256_loadu_pd(map + 4), y));
  return _mm256_add_pd(_mm256_add_pd(xy, _mm256_mul_pd(_mm256_loadu_pd(map + 8), z)),
                       _mm256_loadu_pd(map + 12));
}

}  // namespace

size_t blend_skin_wide(const BlendSkinPass& pass, size_t begin, size_t end) {
  const size_t k = pass.influences;
  const double* base = pass.columns + 16 * pass.joint_count;
  size_t first_bad = end;
  for (size_t v = begin; v != end; ++v) {
    const float* r = pass.rest + 3 * v;
    bool bad = !(__builtin_isfinite(r[0]) && __builtin_isfinite(r[1]) && __builtin_isfinite(r[2]));
    const __m256d x = _mm256_set1_pd(static_cast<double>(r[0]));
    const __m256d y = _mm256_set1_pd(static_cast<double>(r[1]));
    const __m256d z = _mm256_set1_pd(static_cast<double>(r[2]));
    __m256d sum = _mm256_setzero_pd();
    double total = 0.0;
    for (size_t i = v * k; i < (v + 1) * k; ++i) {
      const uint32_t joint = pass.joints[i];
      const float weight = pass.weights[i];
      bad = bad || joint >= pass.joint_count || !(weight >= 0.0f && __builtin_isfinite(weight));
      if (bad || weight == 0.0f)
        continue;
      sum = _mm256_add_pd(sum, _mm256_mul_pd(_mm256_set1_pd(static_cast<double>(weight)),
                                             apply(pass.columns + 16 * size_t{joint}, x, y, z)));
      total += weight;
    }
    if (bad) {
      if (first_bad == end)
        first_bad = v;
      continue;
    }
    const __m256d position = total > pass.unweighted_below
                                 ? _mm256_div_pd(sum, _mm256_set1_pd(total))
                                 : apply(base, x, y, z);
    // Exactly the 12 bytes of vertex v: the next one may be another thread's.
    const __m128 rounded = _mm256_cvtpd_ps(position);
    float* out = pass.out + 3 * v;
    _mm_storel_pi(reinterpret_cast<__m64*>(out), rounded);
    _mm_store_ss(out + 2, _mm_movehl_ps(rounded, rounded));
  }
  return first_bad;
}

}  // namespace pa::io::detail

#else

namespace pa::io::detail {

size_t blend_skin_wide(const BlendSkinPass&, size_t, size_t end) {
  return end;  // never called: wide_blend_skin_enabled() is false without AVX2
}

}  // namespace pa::io::detail

#endif
