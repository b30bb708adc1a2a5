// Per-frame tangent frames: relax a copy, area-weighted normals of it, anchors evaluated on
// it, x made orthogonal to z, y = z x x; every degenerate case has a defined, counted fallback.
#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <glm/geometric.hpp>

#include <pointanim/tangent_space.hpp>

#include "patch_field.hpp"
#include "region_checks.hpp"
#include "relax.hpp"
#include "runs.hpp"
#include "simd.hpp"
#include "simd_wide.hpp"

namespace pa::tangent_space {

namespace {

constexpr uint32_t frame_grain = 4096;
// x is degenerate when what is left of it after removing its z part is smaller than this
// fraction of it (max-norm): within ~0.006 degrees of z its direction is rounding noise.
constexpr float parallel_tolerance = 1e-4f;

float max_abs(Vec3 v) {
  return std::max(std::fabs(v.x), std::max(std::fabs(v.y), std::fabs(v.z)));
}

// d made orthogonal to the unit vector z and normalised, or zero when too little is left.
inline Vec3 orthonormal_part(Vec3 d, Vec3 z) {
  const Vec3 x = d - glm::dot(d, z) * z;
  if (!(max_abs(x) > parallel_tolerance * max_abs(d))) {
    return Vec3(0.0f);
  }
  return mesh::normalize_or_zero(x);
}

// The same four lanes wide (same operations, same bits); non-finite input takes the scalar form,
// whose max of NaNs the lane-wise max does not reproduce.
inline simd::Float3 orthonormal_part(simd::Float3 d, simd::Float3 z) {
  const simd::Float3 x = d - simd::splat(simd::dot(d, z)) * z;
  if (!simd::is_finite(d) || !simd::is_finite(x)) {
    return simd::from_vec3(orthonormal_part(simd::to_vec3(d), simd::to_vec3(z)));
  }
  if (!(simd::max_abs(x) > parallel_tolerance * simd::max_abs(d))) {
    return simd::zero();
  }
  return simd::normalize_or_zero(x);
}

// Counters of one chunk, added to the shared totals once per chunk (integer sums: the total is
// the same whatever the partition).
struct Counts {
  uint32_t normal_from_deformed = 0;
  uint32_t normal_from_edges = 0;
  uint32_t normal_from_axis = 0;
  uint32_t x_from_edge = 0;
  uint32_t x_from_perpendicular = 0;
  uint32_t isolated = 0;
  uint32_t guard_turned = 0;
  uint32_t guard_replaced = 0;
};

struct SharedCounts {
  std::atomic<uint32_t> normal_from_deformed{0};
  std::atomic<uint32_t> normal_from_edges{0};
  std::atomic<uint32_t> normal_from_axis{0};
  std::atomic<uint32_t> x_from_edge{0};
  std::atomic<uint32_t> x_from_perpendicular{0};
  std::atomic<uint32_t> isolated{0};
  std::atomic<uint32_t> guard_turned{0};
  std::atomic<uint32_t> guard_replaced{0};

  void add(const Counts& c) {
    normal_from_deformed.fetch_add(c.normal_from_deformed, std::memory_order_relaxed);
    normal_from_edges.fetch_add(c.normal_from_edges, std::memory_order_relaxed);
    normal_from_axis.fetch_add(c.normal_from_axis, std::memory_order_relaxed);
    x_from_edge.fetch_add(c.x_from_edge, std::memory_order_relaxed);
    x_from_perpendicular.fetch_add(c.x_from_perpendicular, std::memory_order_relaxed);
    isolated.fetch_add(c.isolated, std::memory_order_relaxed);
    guard_turned.fetch_add(c.guard_turned, std::memory_order_relaxed);
    guard_replaced.fetch_add(c.guard_replaced, std::memory_order_relaxed);
  }
};

// A frame's axes four lanes wide, as the builder computes them.
struct Axes {
  simd::Float3 x, y, z;
};
inline Frame to_frame(const Axes& axes) {
  return Frame{simd::to_vec3(axes.x), simd::to_vec3(axes.y), simd::to_vec3(axes.z)};
}

class FrameBuilder {
 public:
  // `topology` is the one the frames are built on (detail::frame_topology); `rotations` the
  // clusters' rotations of this frame when the bind has a fold guard.
  FrameBuilder(const mesh::Topology& topology, const BindData& bind, bool relaxed_differs,
               std::span<const Vec3> deformed, std::span<const Vec3> relaxed,
               const float* rotations)
      : topology_(topology),
        field_(rotations != nullptr ? bind.patch_field.get() : nullptr),
        rotations_(rotations),
        bind_(bind),
        adjacency_(bind.adjacency),
        relaxed_differs_(relaxed_differs),
        wide_(relaxed_differs && detail::wide_simd_enabled()),
        wide_guard_(detail::wide_simd_enabled()),
        deformed_(deformed.data()),
        relaxed_(relaxed.data()) {}

  // Calls visit(i, axes of vertex_of(i)) for i in [begin, end). The relaxed copy lives in the
  // padded scratch buffers, without relax it is the caller's positions: the choice is made once
  // per range, so the per-vertex code is inlined into the loop for each kind of load.
  template <class VertexOf, class Visit>
  void for_each(uint32_t begin, uint32_t end, const VertexOf& vertex_of, const Visit& visit,
                Counts& counts) const {
    if (field_ == nullptr) {
      for_each_local(begin, end, vertex_of, visit, counts);
      return;
    }
    auto guarded = [&](uint32_t i, const Axes& axes, Frame frame) {
      switch (detail::guard_frame(*field_, rotations_, vertex_of(i), frame)) {
        case detail::GuardAction::kept:
          visit(i, axes);
          return;
        case detail::GuardAction::turned:
          ++counts.guard_turned;
          break;
        case detail::GuardAction::replaced:
          ++counts.guard_turned;
          ++counts.guard_replaced;
          break;
      }
      visit(i, Axes{simd::from_vec3(frame.x), simd::from_vec3(frame.y), simd::from_vec3(frame.z)});
    };
#if PA_WIDE_SIMD
    if (wide_guard_) {
      // Eight frames at a time, the same bits as guard_frame (with or without a relaxed copy). Blocks start at begin + 8k, so
      // for_each_local pairs the same vertices as over the whole range.
      constexpr uint32_t block = 8;
      static_assert(sizeof(Axes) == 12 * sizeof(float));
      const detail::GuardView view = detail::guard_view(*field_, rotations_);
      Axes axes[block];
      uint32_t vertices[block];
      for (uint32_t first = begin; first < end; first += block) {
        const uint32_t last = std::min(end, first + block);
        for_each_local(
            first, last, vertex_of, [&](uint32_t i, const Axes& a) { axes[i - first] = a; },
            counts);
        for (uint32_t i = first; i < last; ++i)
          vertices[i - first] = vertex_of(i);
        const uint32_t actions =
            detail::guard_frames8(view, vertices, last - first, reinterpret_cast<float*>(axes));
        counts.guard_turned += static_cast<uint32_t>(std::popcount(actions & 0xFFu));
        counts.guard_replaced += static_cast<uint32_t>(std::popcount(actions >> 8));
        for (uint32_t i = first; i < last; ++i)
          visit(i, axes[i - first]);
      }
      return;
    }
#endif
    for_each_local(
        begin, end, vertex_of,
        [&](uint32_t i, const Axes& axes) { guarded(i, axes, to_frame(axes)); }, counts);
  }

  void build(uint32_t begin, uint32_t end, Frame* frames, Counts& counts) const {
    const BindData& bind = bind_;
    for_each(
        begin, end, [&bind](uint32_t v) { return bind.frame_vertex(v); },
        [frames](uint32_t v, const Axes& axes) { frames[v] = to_frame(axes); }, counts);
  }

 private:
  // for_each without the guard: the frames of the relaxed surface.
  template <class VertexOf, class Visit>
  void for_each_local(uint32_t begin, uint32_t end, const VertexOf& vertex_of, const Visit& visit,
                      Counts& counts) const {
    if (relaxed_differs_) {
      uint32_t i = begin;
#if PA_WIDE_SIMD
      // Two vertices at a time where both take the common path, else each on its own.
      for (; wide_ && end - i >= 2; i += 2) {
        const uint32_t v0 = vertex_of(i), v1 = vertex_of(i + 1);
        Axes a0, a1;
        if (pair_axes(v0, v1, a0, a1)) {
          visit(i, a0);
          visit(i + 1, a1);
        } else {
          visit(i, axes_of<true>(v0, counts));
          visit(i + 1, axes_of<true>(v1, counts));
        }
      }
#endif
      for (; i < end; ++i)
        visit(i, axes_of<true>(vertex_of(i), counts));
    } else {
      for (uint32_t i = begin; i < end; ++i)
        visit(i, axes_of<false>(vertex_of(i), counts));
    }
  }

  // The frame of one vertex: it reads the relaxed copy only on the corners of v's incident
  // triangles and, in the edge-normal fallback, of its neighbours' (what a Region provides).
  template <bool Padded>
  [[gnu::always_inline]] Axes axes_of(uint32_t v, Counts& counts) const {
    if (bind_.fallback[v] == Fallback::no_triangles) {
      ++counts.isolated;
      return Axes{simd::from_vec3(Vec3(1, 0, 0)), simd::from_vec3(Vec3(0, 1, 0)),
                  simd::from_vec3(Vec3(0, 0, 1))};
    }
    // Triangle crosses are recomputed per corner rather than stored: on a memory-bound
    // machine three cached gathers are cheaper than writing and re-reading a per-triangle array.
    simd::Float3 z = relaxed_normal<Padded>(v);
    if (simd::is_zero(z)) {
      z = simd::from_vec3(fallback_normal(v, counts));
    }
    const simd::Float3 origin = simd::load<Padded>(relaxed_ + v);
    simd::Float3 x = orthonormal_part(anchor_offset<Padded>(bind_.anchor_positive[v], origin) -
                                          anchor_offset<Padded>(bind_.anchor_negative[v], origin),
                                      z);
    if (simd::is_zero(x)) {
      x = simd::from_vec3(fallback_x(v, simd::to_vec3(z), counts));
    }
    return Axes{x, simd::cross(z, x), z};
  }

#if PA_WIDE_SIMD
  // axes_of<true> of v0 and v1 at once, one in each half of the AVX2 registers (the same
  // operations per half, so the same bits), when both have triangles and neither normal nor x
  // needs a fallback or a rescaling: then true. Otherwise false, having counted nothing: the
  // caller builds each frame with axes_of.
  PA_WIDE_SIMD_TARGET bool pair_axes(uint32_t v0, uint32_t v1, Axes& a0, Axes& a1) const {
    const uint32_t* offsets = adjacency_.triangle_offsets.data();
    const uint32_t count0 = offsets[v0 + 1] - offsets[v0];
    const uint32_t count1 = offsets[v1 + 1] - offsets[v1];
    if (count0 == 0 || count1 == 0 || bind_.fallback[v0] == Fallback::no_triangles ||
        bind_.fallback[v1] == Fallback::no_triangles) {
      return false;  // (the world axes)
    }
    const glm::uvec3* triangles = topology_.triangles.data();
    const uint32_t* incident0 = adjacency_.vertex_triangles.data() + offsets[v0];
    const uint32_t* incident1 = adjacency_.vertex_triangles.data() + offsets[v1];
    const Vec3* p = relaxed_;
    wide::Float3x2 sum = wide::zero();
    const uint32_t common = std::min(count0, count1);
    for (uint32_t k = 0; k < common; ++k) {
      const glm::uvec3 t0 = triangles[incident0[k]];
      const glm::uvec3 t1 = triangles[incident1[k]];
      const wide::Float3x2 a = wide::load_padded(p + t0.x, p + t1.x);
      sum = sum + wide::cross_zxy(wide::load_padded(p + t0.y, p + t1.y) - a,
                                  wide::load_padded(p + t0.z, p + t1.z) - a);
    }
    // The longer fan's remaining terms, +0 in the other half: a sum that starts at +0 is never
    // -0, and x + 0 is x, so the shorter sum keeps its bits.
    for (uint32_t k = common; k < count0; ++k) {
      sum = sum + wide::join(triangle_term<true>(triangles[incident0[k]]), simd::zero());
    }
    for (uint32_t k = common; k < count1; ++k) {
      sum = sum + wide::join(simd::zero(), triangle_term<true>(triangles[incident1[k]]));
    }
    wide::Float3x2 z = wide::yzx(sum);
    if (!wide::normalize_common(z)) {
      return false;
    }
    const wide::Float3x2 origin = wide::load_padded(p + v0, p + v1);
    const Anchor& plus0 = bind_.anchor_positive[v0];
    const Anchor& plus1 = bind_.anchor_positive[v1];
    const Anchor& minus0 = bind_.anchor_negative[v0];
    const Anchor& minus1 = bind_.anchor_negative[v1];
    const wide::Float3x2 d =
        anchor_offset_pair(plus0, plus1, origin) - anchor_offset_pair(minus0, minus1, origin);
    // orthonormal_part: d minus its z part, refused where the scalar form or the zero and
    // fallback branches would be taken.
    wide::Float3x2 x = d - wide::broadcast_first(wide::dot(d, z)) * z;
    if (!wide::both_finite(d) || !wide::both_finite(x)) {
      return false;
    }
    const __m256 limit = _mm256_mul_ps(_mm256_set1_ps(parallel_tolerance), wide::max_abs(d).v);
    if (!wide::both_first(_mm256_cmp_ps(wide::max_abs(x).v, limit, _CMP_GT_OQ)) ||
        !wide::normalize_common(x)) {
      return false;
    }
    const wide::Float3x2 y = wide::cross(z, x);
    a0 = Axes{wide::low(x), wide::low(y), wide::low(z)};
    a1 = Axes{wide::high(x), wide::high(y), wide::high(z)};
    return true;
  }

  // anchor_offset of two vertices' anchors, relative to their own origins.
  PA_WIDE_SIMD_TARGET wide::Float3x2 anchor_offset_pair(const Anchor& first, const Anchor& second,
                                                        wide::Float3x2 origin) const {
    const Vec3* p = relaxed_;
    return wide::splat(first.weights[0], second.weights[0]) *
               (wide::load_padded(p + first.vertices[0], p + second.vertices[0]) - origin) +
           wide::splat(first.weights[1], second.weights[1]) *
               (wide::load_padded(p + first.vertices[1], p + second.vertices[1]) - origin) +
           wide::splat(first.weights[2], second.weights[2]) *
               (wide::load_padded(p + first.vertices[2], p + second.vertices[2]) - origin);
  }
#endif

  // The term relaxed_normal adds for one triangle: its cross product before the final lane
  // rotation.
  template <bool Padded>
  simd::Float3 triangle_term(glm::uvec3 tri) const {
    const simd::Float3 a = simd::load<Padded>(relaxed_ + tri.x);
    return simd::cross_zxy(simd::load<Padded>(relaxed_ + tri.y) - a,
                           simd::load<Padded>(relaxed_ + tri.z) - a);
  }

  // mesh::vertex_normal of the relaxed copy, four lanes wide: the same crosses summed in the
  // same (ascending triangle) order, so the same bits. The crosses are summed before their final
  // lane rotation (simd::cross_zxy), which is applied once to the sum.
  template <bool Padded>
  simd::Float3 relaxed_normal(uint32_t v) const {
    const glm::uvec3* triangles = topology_.triangles.data();
    const uint32_t* incident = adjacency_.vertex_triangles.data();
    const uint32_t* k = incident + adjacency_.triangle_offsets[v];
    const uint32_t* const end = incident + adjacency_.triangle_offsets[v + 1];
    simd::Float3 sum = simd::zero();
    for (; k != end; ++k) {
      sum = sum + triangle_term<Padded>(triangles[*k]);
    }
    return simd::normalize_or_zero(simd::yzx(sum));
  }

  // Sum of weights * (P[vertex] - P[v]): the anchor relative to v, exact under translation.
  template <bool Padded>
  simd::Float3 anchor_offset(const Anchor& anchor, simd::Float3 origin) const {
    return simd::splat(anchor.weights[0]) *
               (simd::load<Padded>(relaxed_ + anchor.vertices[0]) - origin) +
           simd::splat(anchor.weights[1]) *
               (simd::load<Padded>(relaxed_ + anchor.vertices[1]) - origin) +
           simd::splat(anchor.weights[2]) *
               (simd::load<Padded>(relaxed_ + anchor.vertices[2]) - origin);
  }

  // z when the relaxed normal vanished: the unrelaxed normal, then two neighbour edges, then +Z.
  [[gnu::noinline]] Vec3 fallback_normal(uint32_t v, Counts& counts) const {
    if (relaxed_differs_) {
      const Vec3 z = mesh::vertex_normal(topology_, adjacency_, deformed_, v);
      if (z != Vec3(0.0f)) {
        ++counts.normal_from_deformed;
        return z;
      }
    }
    const Vec3 z = edge_normal(v);
    if (z != Vec3(0.0f)) {
      ++counts.normal_from_edges;
      return z;
    }
    ++counts.normal_from_axis;
    return Vec3(0.0f, 0.0f, 1.0f);
  }

  // The plane of two neighbour edges on the deformed mesh: the first edge that has a length
  // and, of the later ones, the one spanning the largest parallelogram with it. The sign
  // follows the neighbours' relaxed normals when they say anything, else the ring order.
  Vec3 edge_normal(uint32_t v) const {
    const auto ring = adjacency_.ring(v);
    const Vec3 p = deformed_[v];
    size_t first = 0;
    while (first < ring.size() && max_abs(deformed_[ring[first]] - p) == 0.0f) {
      ++first;
    }
    if (first + 1 >= ring.size()) {
      return Vec3(0.0f);
    }
    const Vec3 e0 = deformed_[ring[first]] - p;
    Vec3 best(0.0f);
    float best_size = 0.0f;
    for (size_t k = first + 1; k < ring.size(); ++k) {
      const Vec3 c = glm::cross(e0, deformed_[ring[k]] - p);
      const float size = max_abs(c);
      if (size > best_size) {
        best = c;
        best_size = size;
      }
    }
    Vec3 z = mesh::normalize_or_zero(best);
    Vec3 around(0.0f);
    for (const uint32_t w : ring) {
      around += mesh::vertex_normal(topology_, adjacency_, relaxed_, w);
    }
    if (glm::dot(z, around) < 0.0f) {
      z = -z;
    }
    return z;
  }

  // x when the anchors gave none: the edge to the first neighbour, then the world axis least
  // aligned with z (ties: x before y before z), each made orthogonal to z.
  [[gnu::noinline]] Vec3 fallback_x(uint32_t v, Vec3 z, Counts& counts) const {
    const auto ring = adjacency_.ring(v);
    if (!ring.empty()) {
      const Vec3 x = orthonormal_part(relaxed_[ring.front()] - relaxed_[v], z);
      if (x != Vec3(0.0f)) {
        ++counts.x_from_edge;
        return x;
      }
    }
    ++counts.x_from_perpendicular;
    int k = 0;
    for (int i = 1; i < 3; ++i) {
      if (std::fabs(z[i]) < std::fabs(z[k])) {
        k = i;
      }
    }
    Vec3 axis(0.0f);
    axis[k] = 1.0f;
    // |axis - z_k z|^2 = 1 - z_k^2 >= 2/3: never degenerate.
    return mesh::normalize_or_zero(axis - z[k] * z);
  }

  const mesh::Topology& topology_;
  const detail::PatchField* field_;
  const float* rotations_;
  const BindData& bind_;
  const mesh::Adjacency& adjacency_;
  bool relaxed_differs_;
  bool wide_;        // pair_axes may run (relaxed copy in padded buffers, AVX2 enabled)
  bool wide_guard_;  // guard_frames8 may run (AVX2 enabled)
  const Vec3* deformed_;
  const Vec3* relaxed_;
};

void check_relax(const RelaxSettings& relax, const char* caller) {
  if (!(relax.strength >= 0.0f && relax.strength <= 1.0f)) {
    throw std::invalid_argument(std::string(caller) + ": relax strength " +
                                std::to_string(relax.strength) + " is outside [0, 1]");
  }
  if (relax.iterations > max_relax_iterations) {
    throw std::invalid_argument(std::string(caller) + ": " + std::to_string(relax.iterations) +
                                " relax iterations (at most " +
                                std::to_string(max_relax_iterations) + ")");
  }
}

void check_size(size_t given, uint32_t n, const char* caller, const char* what) {
  if (given != n) {
    throw std::invalid_argument(std::string(caller) + ": " + std::to_string(given) + " " + what +
                                " for a mesh of " + std::to_string(n) + " vertices");
  }
}

void check_inputs(const mesh::Topology& topology, const BindData& bind_data,
                  const RelaxSettings& relax, std::span<const Vec3> deformed,
                  std::span<Frame> frames) {
  const uint32_t n = topology.vertex_count;
  detail::check_bind_data(topology, bind_data, "compute_frames");
  check_size(deformed.size(), n, "compute_frames", "deformed positions");
  if (frames.size() != n) {
    throw std::invalid_argument("compute_frames: room for " + std::to_string(frames.size()) +
                                " frames for a mesh of " + std::to_string(n) + " vertices");
  }
  check_relax(relax, "compute_frames");
}

// The checks compute_frames_at and add_offsets_at share: the region fits the mesh, the relax
// settings and the targets (strictly ascending, in range).
void check_region_inputs(const mesh::Topology& topology, const BindData& bind_data,
                         const RelaxSettings& relax, const Region& region,
                         std::span<const uint32_t> targets, std::span<const Vec3> deformed,
                         const char* caller) {
  const uint32_t n = topology.vertex_count;
  detail::check_bind_data(topology, bind_data, caller);
  check_size(deformed.size(), n, caller, "deformed positions");
  check_relax(relax, caller);
  const detail::TargetScan scan = detail::scan_targets(targets, n);
  if (region.vertex_count != n || region.triangle_count != topology.triangles.size() ||
      region.iterations != relax.iterations || region.pass_count() != relax.iterations ||
      (region.passes && region.passes->pass_offsets.size() != size_t{relax.iterations} + 1) ||
      region.target_count != targets.size() || region.target_checksum != scan.checksum) {
    throw std::invalid_argument(std::string(caller) +
                                ": the region was built for other targets, relax iterations or "
                                "mesh (build_region with these)");
  }
  if (scan.valid)
    return;
  for (size_t i = 0; i < targets.size(); ++i) {
    if (targets[i] >= n || (i > 0 && targets[i] <= targets[i - 1])) {
      throw std::invalid_argument(std::string(caller) + ": target " + std::to_string(i) +
                                  " (vertex " + std::to_string(targets[i]) +
                                  ") is out of range or out of order");
    }
  }
}

FrameStats to_stats(const SharedCounts& shared) {
  FrameStats stats;
  stats.normal_from_deformed = shared.normal_from_deformed.load();
  stats.normal_from_edges = shared.normal_from_edges.load();
  stats.normal_from_axis = shared.normal_from_axis.load();
  stats.zero_normal = stats.normal_from_deformed + stats.normal_from_edges + stats.normal_from_axis;
  stats.x_from_edge = shared.x_from_edge.load();
  stats.x_from_perpendicular = shared.x_from_perpendicular.load();
  stats.degenerate_x = stats.x_from_edge + stats.x_from_perpendicular;
  stats.isolated = shared.isolated.load();
  stats.guard_turned = shared.guard_turned.load();
  stats.guard_replaced = shared.guard_replaced.load();
  return stats;
}

// The clusters' rotations of this frame (those a region needs, or all), or null without a guard.
const float* prepare_guard(const BindData& bind_data, const Region* region,
                           std::span<const Vec3> deformed, Scratch& scratch) {
  const detail::PatchField* field = bind_data.patch_field.get();
  if (field == nullptr || field->cluster_count == 0) {
    return nullptr;
  }
  scratch.cluster_states.resize(detail::state_stride * field->cluster_count);
  // One more rotation, zero: the one unused blend slots name.
  scratch.cluster_rotations.resize(detail::rotation_stride * (size_t{field->cluster_count} + 1));
  std::fill_n(scratch.cluster_rotations.end() - detail::rotation_stride, detail::rotation_stride,
              0.0f);
  detail::compute_cluster_rotations(*field, deformed,
                                    region ? &region->guard_sum_clusters : nullptr,
                                    region ? &region->guard_clusters : nullptr, scratch);
  return scratch.cluster_rotations.data();
}

// Relaxes what `region` needs, then calls visit(i, axes of targets[i]) for every target, in
// parallel (each i once; the visitor writes only what belongs to i).
template <class Visit>
FrameStats for_each_target_frame(const mesh::Topology& topology, const BindData& bind_data,
                                 const RelaxSettings& relax, const Region& region,
                                 std::span<const uint32_t> targets, std::span<const Vec3> deformed,
                                 Scratch& scratch, const Visit& visit) {
  const uint32_t n = topology.vertex_count;
  if (relax.iterations > 0) {
    scratch.relaxed.resize(n + size_t{1});  // one spare element: see relax.hpp
    scratch.relaxed_next.resize(n + size_t{1});
  }
  const std::span<const Vec3> relaxed =
      relax_positions(bind_data, relax, &region, deformed, scratch);
  const float* rotations = prepare_guard(bind_data, &region, deformed, scratch);
  const FrameBuilder builder(detail::frame_topology(topology, bind_data), bind_data,
                             relax.iterations > 0, deformed, relaxed, rotations);
  SharedCounts shared;
  const uint32_t* vertices = targets.data();
  tbb::parallel_for(
      tbb::blocked_range<uint32_t>(0, static_cast<uint32_t>(targets.size()), frame_grain),
      [&](const tbb::blocked_range<uint32_t>& range) {
        Counts counts;
        builder.for_each(
            range.begin(), range.end(),
            [vertices, &bind_data](uint32_t i) { return bind_data.frame_vertex(vertices[i]); },
            visit, counts);
        shared.add(counts);
      },
      tbb::static_partitioner());
  return to_stats(shared);
}

}  // namespace

namespace detail {

void check_bind_data(const mesh::Topology& topology, const BindData& bind_data,
                     const char* caller) {
  const uint32_t n = topology.vertex_count;
  if (bind_data.vertex_count != n || bind_data.triangle_count != topology.triangles.size() ||
      bind_data.anchor_positive.size() != n || bind_data.anchor_negative.size() != n ||
      bind_data.fallback.size() != n ||
      bind_data.adjacency.neighbour_offsets.size() != n + size_t{1} ||
      bind_data.adjacency.triangle_offsets.size() != n + size_t{1} ||
      (n > 0 && (!bind_data.relax_runs || bind_data.relax_runs->runs.empty() ||
                 bind_data.relax_runs->runs.back().end != n))) {
    throw std::invalid_argument(
        std::string(caller) + ": bind data of " + std::to_string(bind_data.vertex_count) +
        " vertices and " + std::to_string(bind_data.triangle_count) + " triangles for a mesh of " +
        std::to_string(n) + " vertices and " + std::to_string(topology.triangles.size()) +
        " triangles (bind this topology first)");
  }
}

}  // namespace detail

FrameStats compute_frames(const mesh::Topology& topology, const BindData& bind_data,
                          const RelaxSettings& relax, std::span<const Vec3> deformed,
                          std::span<Frame> frames, Scratch& scratch) {
  check_inputs(topology, bind_data, relax, deformed, frames);
  const uint32_t n = topology.vertex_count;
  // resize() keeps the storage when the size is already right: no allocation after the first.
  if (relax.iterations > 0) {
    scratch.relaxed.resize(n + size_t{1});  // one spare element: see relax.hpp
    scratch.relaxed_next.resize(n + size_t{1});
  }
  const std::span<const Vec3> relaxed =
      relax_positions(bind_data, relax, nullptr, deformed, scratch);
  const float* rotations = prepare_guard(bind_data, nullptr, deformed, scratch);
  const FrameBuilder builder(detail::frame_topology(topology, bind_data), bind_data,
                             relax.iterations > 0, deformed, relaxed, rotations);
  SharedCounts shared;
  Frame* out = frames.data();
  tbb::parallel_for(
      tbb::blocked_range<uint32_t>(0, n, frame_grain),
      [&](const tbb::blocked_range<uint32_t>& range) {
        Counts counts;
        builder.build(range.begin(), range.end(), out, counts);
        shared.add(counts);
      },
      tbb::static_partitioner());
  return to_stats(shared);
}

FrameStats compute_frames_at(const mesh::Topology& topology, const BindData& bind_data,
                             const RelaxSettings& relax, const Region& region,
                             std::span<const uint32_t> targets, std::span<const Vec3> deformed,
                             std::span<Frame> frames, Scratch& scratch) {
  check_region_inputs(topology, bind_data, relax, region, targets, deformed, "compute_frames_at");
  if (frames.size() != targets.size()) {
    throw std::invalid_argument("compute_frames_at: room for " + std::to_string(frames.size()) +
                                " frames for " + std::to_string(targets.size()) + " targets");
  }
  Frame* out = frames.data();
  return for_each_target_frame(topology, bind_data, relax, region, targets, deformed, scratch,
                               [out](uint32_t i, const Axes& axes) { out[i] = to_frame(axes); });
}

FrameStats add_offsets_at(const mesh::Topology& topology, const BindData& bind_data,
                          const RelaxSettings& relax, const Region& region,
                          std::span<const uint32_t> targets, std::span<const Vec3> offsets,
                          std::span<const Vec3> deformed, std::span<Vec3> displayed,
                          Scratch& scratch) {
  check_region_inputs(topology, bind_data, relax, region, targets, deformed, "add_offsets_at");
  if (offsets.size() != targets.size()) {
    throw std::invalid_argument("add_offsets_at: " + std::to_string(offsets.size()) +
                                " offsets for " + std::to_string(targets.size()) + " targets");
  }
  check_size(displayed.size(), topology.vertex_count, "add_offsets_at", "displayed positions");
  const auto* d_begin = reinterpret_cast<const char*>(displayed.data());
  const auto* s_begin = reinterpret_cast<const char*>(deformed.data());
  if (d_begin < s_begin + deformed.size_bytes() && s_begin < d_begin + displayed.size_bytes()) {
    throw std::invalid_argument(
        "add_offsets_at: displayed overlaps deformed (compute the frames first for in-place "
        "work)");
  }
  const uint32_t* vertices = targets.data();
  const Vec3* in = deformed.data();
  const Vec3* delta = offsets.data();
  Vec3* out = displayed.data();
  return for_each_target_frame(
      topology, bind_data, relax, region, targets, deformed, scratch,
      [=](uint32_t i, const Axes& axes) {
        const uint32_t v = vertices[i];
        // offset_to_world, lane-wise: the same bits.
        const Vec3 d = delta[i];
        simd::store(out + v, simd::load_exact(in + v) +
                                 ((axes.x * simd::splat(d.x) + axes.y * simd::splat(d.y)) +
                                  axes.z * simd::splat(d.z)));
      });
}

size_t bind_data_bytes(const BindData& bind_data) {
  const mesh::Adjacency& a = bind_data.adjacency;
  return (a.neighbour_offsets.capacity() + a.neighbours.capacity() + a.triangle_offsets.capacity() +
          a.vertex_triangles.capacity()) *
             sizeof(uint32_t) +
         a.irregular.capacity() * sizeof(uint8_t) +
         (bind_data.anchor_positive.capacity() + bind_data.anchor_negative.capacity()) *
             sizeof(Anchor) +
         (bind_data.anchor_positive_points.capacity() +
          bind_data.anchor_negative_points.capacity()) *
             sizeof(mesh::SurfacePoint) +
         bind_data.fallback.capacity() * sizeof(Fallback) +
         (bind_data.relax_runs ? bind_data.relax_runs->runs.capacity() * sizeof(VertexRun) : 0) +
         bind_data.weld_representative.capacity() * sizeof(uint32_t) +
         (bind_data.welded_topology
              ? bind_data.welded_topology->triangles.capacity() * sizeof(glm::uvec3) +
                    bind_data.welded_topology->polygon_indices.capacity() * sizeof(uint32_t)
              : 0) +
         (bind_data.patch_field ? bind_data.patch_field->bytes() : 0);
}

size_t scratch_bytes(const Scratch& scratch) {
  return (scratch.relaxed.capacity() + scratch.relaxed_next.capacity()) * sizeof(Vec3) +
         scratch.cluster_states.capacity() * sizeof(float) +
         scratch.cluster_rotations.capacity() * sizeof(float);
}

}  // namespace pa::tangent_space
