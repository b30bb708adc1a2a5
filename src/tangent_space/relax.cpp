// Jacobi Laplacian relax: double-buffered, every vertex reads only the previous pass, so the
// result does not depend on how the vertices are split across threads, nor on which other
// vertices a pass computes (a region's pass gives its vertices the same bits as a full pass).
#include "relax.hpp"
#include "runs.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include "simd.hpp"
#include "simd_wide.hpp"

namespace pa::tangent_space {

namespace {

constexpr uint32_t relax_grain = 8192;  // vertices per chunk of a pass

// strength / degree for the common degrees, computed once per pass set: the same division the
// loop would do per vertex, so the same bits.
constexpr uint32_t tabled_degrees = 32;
struct StepTable {
  float step[tabled_degrees];
  float strength;
  simd::Float3 splat4, splat6;  // the steps of degrees 4 and 6 in every lane
  explicit StepTable(float s) : strength(s) {
    for (uint32_t d = 0; d < tabled_degrees; ++d)
      step[d] = d == 0 ? 0.0f : s / static_cast<float>(d);
    splat4 = simd::splat(step[4]);
    splat6 = simd::splat(step[6]);
  }
  float of(uint32_t degree) const {
    return degree < tabled_degrees ? step[degree] : strength / static_cast<float>(degree);
  }
  // The step of a uniform run's degree in every lane.
  template <uint32_t Degree>
  simd::Float3 splat_of() const {
    static_assert(Degree == 4 || Degree == 6);
    return Degree == 6 ? splat6 : splat4;
  }
};

// The sum over a ring of Degree neighbours of (q - p), in ring order from +0 (so a ring of -0
// differences sums to +0): the degrees of regular triangle and quad meshes, unrolled.
template <bool Padded, uint32_t Degree>
inline simd::Float3 ring_sum(const uint32_t* __restrict ring, const Vec3* __restrict source,
                             simd::Float3 p) {
  simd::Float3 d = simd::zero();
  for (uint32_t k = 0; k < Degree; ++k) {
    d = d + (simd::load<Padded>(source + ring[k]) - p);
  }
  return d;
}

// One vertex of one pass, its ring being [ring, ring_end). Sums differences q - p rather than
// positions so that a far-away mesh (large coordinates) keeps the precision of its edge lengths.
// Four lanes at once (simd.hpp): per coordinate the same operations, in the same order, as the
// scalar form
//   dx = 0; dx += q.x - p.x (over the ring);  x' = (p.x - origin.x) + (strength / degree) * dx.
// Padded = false: the first pass, reading the caller's positions (exact loads) and subtracting
// the local origin; every later pass reads a padded scratch buffer with origin 0 (p - 0 is p,
// bit for bit, so it is left out).
template <bool Padded>
inline void relax_vertex(const uint32_t* __restrict ring, const uint32_t* __restrict ring_end,
                         const Vec3* __restrict source, Vec3* __restrict target,
                         const StepTable& steps, simd::Float3 origin, uint32_t v) {
  const auto degree = static_cast<uint32_t>(ring_end - ring);
  const simd::Float3 p = simd::load<Padded>(source + v);
  const simd::Float3 local = Padded ? p : p - origin;
  if (degree == 6) {
    simd::store(target + v, local + steps.splat6 * ring_sum<Padded, 6>(ring, source, p));
    return;
  }
  if (degree == 4) {
    simd::store(target + v, local + steps.splat4 * ring_sum<Padded, 4>(ring, source, p));
    return;
  }
  if (degree == 0) {
    simd::store(target + v, local);
    return;
  }
  // Two neighbours per step, still summed one after the other.
  simd::Float3 d = simd::zero();
  for (; ring_end - ring >= 2; ring += 2) {
    const simd::Float3 q0 = simd::load<Padded>(source + ring[0]);
    const simd::Float3 q1 = simd::load<Padded>(source + ring[1]);
    d = (d + (q0 - p)) + (q1 - p);
  }
  if (ring != ring_end) {
    d = d + (simd::load<Padded>(source + ring[0]) - p);
  }
  simd::store(target + v, local + simd::splat(steps.of(degree)) * d);
}

// A run whose vertices all have Degree neighbours: their rings follow one another in the CSR, so
// the loop reads no ring offsets (the same arithmetic as relax_vertex).
template <bool Padded, uint32_t Degree>
void relax_uniform_run(const uint32_t* __restrict ring, const Vec3* __restrict source,
                       Vec3* __restrict target, simd::Float3 step, simd::Float3 origin,
                       uint32_t begin, uint32_t end) {
  for (uint32_t v = begin; v < end; ++v, ring += Degree) {
    const simd::Float3 p = simd::load<Padded>(source + v);
    const simd::Float3 local = Padded ? p : p - origin;
    simd::store(target + v, local + step * ring_sum<Padded, Degree>(ring, source, p));
  }
}

#if PA_WIDE_SIMD
// Whether the 2 * Degree ring entries of a pair of vertices name `vertex`.
template <uint32_t Degree>
PA_WIDE_SIMD_TARGET bool pair_ring_holds(const uint32_t* ring, uint32_t vertex) {
  static_assert(Degree == 4 || Degree == 6);
  const __m256i wanted = _mm256_set1_epi32(static_cast<int>(vertex));
  const __m256i first =
      _mm256_cmpeq_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(ring)), wanted);
  if constexpr (Degree == 6) {
    const __m128i rest =
        _mm_cmpeq_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(ring + 8)),
                        _mm256_castsi256_si128(wanted));
    return !_mm256_testz_si256(first, first) || !_mm_testz_si128(rest, rest);
  } else {
    return !_mm256_testz_si256(first, first);
  }
}

// relax_uniform_run<Padded, Degree> two vertices at a time, v in the low and v + 1 in the high
// half of each 8-lane register (AVX2, chosen at run time): every lane sees the same operations in
// the same order as in the four-lane loop, and no fused multiply-add is enabled, so the same bits.
// Every position is read with 16-byte loads (lane 3 is never used). The first pass (Padded =
// false) reads the caller's positions, which have no spare element after the last vertex: a pair
// whose ring holds that vertex goes through the four-lane loop's exact loads, and the pairs stop
// two vertices before it. Returns the first vertex left for the four-lane loop.
template <bool Padded, uint32_t Degree>
PA_WIDE_SIMD_TARGET uint32_t relax_uniform_pairs(const uint32_t* __restrict ring,
                                                 const Vec3* __restrict source,
                                                 Vec3* __restrict target, float step,
                                                 simd::Float3 origin, uint32_t begin, uint32_t end,
                                                 uint32_t last_vertex) {
  const __m256 steps = _mm256_set1_ps(step);
  const __m256 origins = wide::join(origin, origin).v;
  // The 24 bytes of v and v + 1 spread into the two halves, and packed back the same way.
  const __m256i spread = _mm256_setr_epi32(0, 1, 2, 2, 3, 4, 5, 5);
  const __m256i pack = _mm256_setr_epi32(0, 1, 2, 4, 5, 6, 6, 6);
  uint32_t v = begin;
  // 32 bytes from v: v + 2 <= n when padded (one spare element after n - 1), else
  // v + 2 <= last_vertex (ending 4 bytes before the caller's buffer does).
  for (; end - v >= 2 && (Padded || v + 2 <= last_vertex); v += 2, ring += 2 * Degree) {
    if (!Padded && pair_ring_holds<Degree>(ring, last_vertex)) {
      relax_uniform_run<false, Degree>(ring, source, target, simd::splat(step), origin, v, v + 2);
      continue;
    }
    const __m256 p = _mm256_permutevar8x32_ps(_mm256_loadu_ps(&source[v].x), spread);
    __m256 d = _mm256_setzero_ps();
    for (uint32_t k = 0; k < Degree; ++k) {
      const __m256 q = wide::load_padded(source + ring[k], source + ring[Degree + k]).v;
      d = _mm256_add_ps(d, _mm256_sub_ps(q, p));
    }
    // (The first pass's positions relative to the local origin; later passes have none.)
    const __m256 local = Padded ? p : _mm256_sub_ps(p, origins);
    const __m256 relaxed =
        _mm256_permutevar8x32_ps(_mm256_add_ps(local, _mm256_mul_ps(steps, d)), pack);
    // Exactly the 24 bytes of v and v + 1: the neighbouring vertices may be another thread's.
    _mm_storeu_ps(&target[v].x, _mm256_castps256_ps128(relaxed));
    _mm_storel_pi(reinterpret_cast<__m64*>(&target[v + 1].y), _mm256_extractf128_ps(relaxed, 1));
  }
  return v;
}
#endif

// A uniform run through the wide loop when it is enabled, the rest (or all of it) through the
// four-lane one. last_vertex: the mesh's last vertex (n - 1).
template <bool Padded, uint32_t Degree>
void relax_uniform(const uint32_t* __restrict ring, const Vec3* __restrict source,
                   Vec3* __restrict target, const StepTable& steps, simd::Float3 origin,
                   uint32_t begin, uint32_t end, bool wide, uint32_t last_vertex) {
#if PA_WIDE_SIMD
  if (wide) {
    const uint32_t rest = relax_uniform_pairs<Padded, Degree>(
        ring, source, target, steps.step[Degree], origin, begin, end, last_vertex);
    ring += (rest - begin) * Degree;
    begin = rest;
  }
#else
  (void)wide;
  (void)last_vertex;
#endif
  relax_uniform_run<Padded, Degree>(ring, source, target, steps.splat_of<Degree>(), origin, begin,
                                    end);
}

template <bool Padded>
void relax_runs(const uint32_t* __restrict offsets, const uint32_t* __restrict neighbours,
                const Vec3* __restrict source, Vec3* __restrict target, const StepTable& steps,
                simd::Float3 origin, const VertexRun* __restrict runs,
                const uint32_t* __restrict list, uint32_t begin, uint32_t end, bool wide,
                uint32_t last_vertex) {
  for (uint32_t r = begin; r < end; ++r) {
    const VertexRun run = runs[r];
    if (run.degree == list_run) {
      // List runs exist only in a region's passes, which always pass Region::pass_list: `list`
      // is null only for the bind data's runs, which have none.
      for (uint32_t i = run.begin; i < run.end; ++i) {
        const uint32_t v = list[i];  // NOLINT(clang-analyzer-core.NullDereference)
        relax_vertex<Padded>(neighbours + offsets[v], neighbours + offsets[v + 1], source, target,
                             steps, origin, v);
      }
      continue;
    }
    const uint32_t* ring = neighbours + offsets[run.begin];
    if (run.degree == 6) {
      relax_uniform<Padded, 6>(ring, source, target, steps, origin, run.begin, run.end, wide,
                               last_vertex);
    } else if (run.degree == 4) {
      relax_uniform<Padded, 4>(ring, source, target, steps, origin, run.begin, run.end, wide,
                               last_vertex);
    } else {
      for (uint32_t v = run.begin; v < run.end; ++v) {
        const uint32_t* ring_end = neighbours + offsets[v + 1];
        relax_vertex<Padded>(ring, ring_end, source, target, steps, origin, v);
        ring = ring_end;
      }
    }
  }
}

// One pass over runs of vertices (the whole mesh's or a region pass's, whose list runs index
// `list`), reading the caller's positions (exact loads) or a padded scratch buffer. Every vertex
// is written once from the previous pass only, so any split gives the same bits.
template <bool Padded>
void relax_pass(const uint32_t* offsets, const uint32_t* neighbours, const Vec3* source,
                Vec3* target, const StepTable& steps, simd::Float3 origin,
                std::span<const VertexRun> runs, const uint32_t* list, uint64_t updates, bool wide,
                uint32_t last_vertex) {
  const VertexRun* first = runs.data();
  const auto run_count = static_cast<uint32_t>(runs.size());
  // A small pass (an edit's region) runs on the calling thread: splitting it would cost more in
  // waking and joining a worker than it saves. A large one is split into chunks of about
  // relax_grain vertices.
  if (updates <= relax_grain) {
    relax_runs<Padded>(offsets, neighbours, source, target, steps, origin, first, list, 0,
                       run_count, wide, last_vertex);
    return;
  }
  const auto grain =
      static_cast<uint32_t>(std::max<uint64_t>(1, uint64_t{run_count} * relax_grain / updates));
  tbb::parallel_for(
      tbb::blocked_range<uint32_t>(0, run_count, grain),
      [=, &steps](const tbb::blocked_range<uint32_t>& range) {
        relax_runs<Padded>(offsets, neighbours, source, target, steps, origin, first, list,
                           range.begin(), range.end(), wide, last_vertex);
      },
      tbb::static_partitioner());
}

Vec3 local_origin(uint32_t origin_vertex, std::span<const Vec3> deformed) {
  auto finite = [](Vec3 p) {
    return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
  };
  if (origin_vertex < deformed.size() && finite(deformed[origin_vertex])) {
    return deformed[origin_vertex];
  }
  for (const Vec3 p : deformed) {
    if (finite(p)) {
      return p;
    }
  }
  return Vec3(0.0f);
}

// Whether the two-vertex loops may run: the processor (and its operating system) has AVX2, and
// POINTANIM_SIMD is not "sse2" (a way to compare them with the four-lane loops in one build).
bool wide_simd_supported() {
#if PA_WIDE_SIMD
  const char* choice = std::getenv("POINTANIM_SIMD");
  if (choice != nullptr && std::strcmp(choice, "sse2") == 0) {
    return false;
  }
  __builtin_cpu_init();  // (a no-op once the runtime's constructor has run)
  return __builtin_cpu_supports("avx2") != 0;
#else
  return false;
#endif
}

std::atomic<bool>& wide_simd_switch() {
  static std::atomic<bool> enabled{wide_simd_supported()};
  return enabled;
}

}  // namespace

namespace detail {

bool wide_simd_enabled() {
  return wide_simd_switch().load(std::memory_order_relaxed);
}

bool enable_wide_simd(bool enabled) {
  const bool granted = enabled && wide_simd_supported();
  wide_simd_switch().store(granted, std::memory_order_relaxed);
  return granted;
}

}  // namespace detail

std::span<const Vec3> relax_positions(const BindData& bind_data, const RelaxSettings& relax,
                                      const Region* region, std::span<const Vec3> deformed,
                                      Scratch& scratch) {
  if (relax.iterations == 0) {
    return deformed;
  }
  const auto n = static_cast<uint32_t>(deformed.size());
  const uint32_t* offsets = bind_data.adjacency.neighbour_offsets.data();
  const uint32_t* neighbours = bind_data.adjacency.neighbours.data();
  const Vec3* source = deformed.data();
  Vec3* target = scratch.relaxed.data();
  Vec3* spare = scratch.relaxed_next.data();
  const StepTable steps(relax.strength);
  const bool wide = detail::wide_simd_enabled();
  simd::Float3 origin = simd::from_vec3(local_origin(bind_data.origin_vertex, deformed));
  for (uint32_t pass = 0; pass < relax.iterations; ++pass) {
    const bool dense = region == nullptr || region->pass_is_dense(pass);
    const std::span<const VertexRun> runs =
        dense ? std::span<const VertexRun>(bind_data.relax_runs->runs)
              : std::span<const VertexRun>(region->passes->pass_runs)
                    .subspan(region->passes->pass_offsets[pass],
                             region->passes->pass_offsets[pass + 1] -
                                 region->passes->pass_offsets[pass]);
    const uint32_t* list = dense ? nullptr : region->passes->pass_list.data();
    const uint64_t updates = region == nullptr ? n : region->pass_updates(pass);
    if (pass == 0) {
      relax_pass<false>(offsets, neighbours, source, target, steps, origin, runs, list, updates,
                        wide, n - 1);
    } else {
      relax_pass<true>(offsets, neighbours, source, target, steps, origin, runs, list, updates,
                       wide, n - 1);
    }
    source = target;
    std::swap(target, spare);
    origin = simd::zero();
  }
  return {source, n};
}

}  // namespace pa::tangent_space
