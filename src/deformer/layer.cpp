// Layer set-up and evaluation: displayed = skinned + M(frame) * interpolate(keys, frame), with
// frames built only where the interpolated offsets are non-empty (docs/performance.md).
#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <memory>
#include <mutex>
#include <optional>
#include <string_view>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <pointanim/deformer.hpp>

#include "frame_path.hpp"
#include "layer_checks.hpp"

namespace pa::deformer {
namespace {

using detail::fail;
using tangent_space::Frame;

// Buffers of one evaluation, so that evaluate stays const and several threads may evaluate one
// layer at once; reused from call to call to avoid reallocating mesh-sized arrays every frame.
struct FrameScratch {
  std::vector<Frame> frames;  // dense path, in-place evaluation and edits
  tangent_space::Scratch tangent;
  spline::SparseOffsets offsets;  // the stack's (or the one layer's) interpolated offsets
  // Per contributing layer of a stack its interpolated offsets, merged into `offsets`.
  std::vector<spline::SparseOffsets> layer_offsets;

  size_t bytes() const {
    size_t total = frames.capacity() * sizeof(Frame) + tangent_space::scratch_bytes(tangent) +
                   offsets.vertices.capacity() * sizeof(uint32_t) +
                   offsets.values.capacity() * sizeof(Vec3);
    for (const spline::SparseOffsets& layer : layer_offsets)
      total +=
          layer.vertices.capacity() * sizeof(uint32_t) + layer.values.capacity() * sizeof(Vec3);
    return total;
  }
};

// A region built for one target set (the vertices of the keys influencing some frames).
struct CachedRegion {
  uint32_t iterations = 0;
  bool every_vertex = false;      // the targets are 0 .. n-1: nothing to compare
  std::vector<uint32_t> targets;  // otherwise a copy of them
  tangent_space::Region region;

  bool matches(uint32_t relax_iterations, std::span<const uint32_t> vertices, uint32_t n) const {
    if (iterations != relax_iterations)
      return false;
    if (every_vertex)
      return vertices.size() == n;  // strictly ascending and below n: exactly 0 .. n-1
    return targets.size() == vertices.size() &&
           std::equal(targets.begin(), targets.end(), vertices.begin());
  }
  size_t bytes() const { return targets.capacity() * sizeof(uint32_t) + region.bytes(); }
};

// Regions kept per layer: a frame between two keys and its neighbours reuse one; scrubbing
// across a few key intervals keeps each.
constexpr size_t kept_regions = 4;
// Scratch buffers kept for reuse; more concurrent calls allocate their own.
constexpr size_t kept_scratch = 8;

// The influencing keys all hold the same vertices. Keys of n entries (strictly ascending
// below n) are all 0 .. n-1; others are compared.
bool same_vertices(const spline::KeyTrack& track, const spline::KeyTrack::Weights& weights,
                   uint32_t n) {
  const spline::SparseOffsets& first = track.keys()[weights.terms[0].key_index].offsets;
  for (uint32_t t = 1; t < weights.count; ++t) {
    const spline::SparseOffsets& other = track.keys()[weights.terms[t].key_index].offsets;
    if (other.size() != first.size())
      return false;
    if (first.size() != n &&
        !std::equal(first.vertices.begin(), first.vertices.end(), other.vertices.begin()))
      return false;
  }
  return true;
}

// out[e] = sum over the terms of weight * values[t][e], in double, in term order, rounded once
// (the arithmetic of KeyTrack::evaluate_into); each entry written by one task only. Each block of
// entries takes one sweep per term over flat float arrays into double partial sums that stay in
// cache: loops the compiler vectorises, and each term's array read once, in order.
void sum_terms(std::span<const Vec3* const> values, std::span<const double> weights,
               std::span<Vec3> out) {
  static_assert(sizeof(Vec3) == 3 * sizeof(float));
  constexpr size_t block = 4096;  // entries: 96 KB of partial sums
  const size_t terms = values.size();
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, out.size(), 2 * block),
      [&](const tbb::blocked_range<size_t>& range) {
        std::array<double, 3 * block> sums;
        for (size_t begin = range.begin(); begin < range.end(); begin += block) {
          const size_t floats = 3 * (std::min(range.end(), begin + block) - begin);
          std::fill_n(sums.data(), floats, 0.0);
          // Up to four terms per sweep, added in term order: fewer passes over the sums.
          size_t t = 0;
          for (; t + 4 <= terms; t += 4) {
            const float *a = &values[t][begin].x, *b = &values[t + 1][begin].x,
                        *c = &values[t + 2][begin].x, *d = &values[t + 3][begin].x;
            const double wa = weights[t], wb = weights[t + 1], wc = weights[t + 2],
                         wd = weights[t + 3];
            for (size_t i = 0; i < floats; ++i)
              sums[i] =
                  (((sums[i] + wa * static_cast<double>(a[i])) + wb * static_cast<double>(b[i])) +
                   wc * static_cast<double>(c[i])) +
                  wd * static_cast<double>(d[i]);
          }
          for (; t < terms; ++t) {
            const float* in = &values[t][begin].x;
            const double w = weights[t];
            for (size_t i = 0; i < floats; ++i)
              sums[i] += w * static_cast<double>(in[i]);
          }
          float* result = &out[begin].x;
          for (size_t i = 0; i < floats; ++i)
            result[i] = static_cast<float>(sums[i]);
        }
      },
      tbb::static_partitioner());
}

void weighted_sum(const spline::KeyTrack& track, const spline::KeyTrack::Weights& weights,
                  std::span<Vec3> out) {
  const Vec3* values[4] = {};
  double w[4] = {};
  for (uint32_t t = 0; t < weights.count; ++t) {
    values[t] = track.keys()[weights.terms[t].key_index].offsets.values.data();
    w[t] = weights.terms[t].weight;
  }
  sum_terms(std::span(values, weights.count), std::span(w, weights.count), out);
}

bool ranges_overlap(const void* a, const void* b, size_t bytes) {
  const auto pa = reinterpret_cast<std::uintptr_t>(a);
  const auto pb = reinterpret_cast<std::uintptr_t>(b);
  return pa < pb + bytes && pb < pa + bytes;
}

// A layer's interpolated offsets at one frame: a view of a key's entries or of `storage`.
struct OffsetsView {
  std::span<const uint32_t> targets;
  std::span<const Vec3> values;
};

// The interpolated offsets: at a key (or holding before the first / after the last) that key's
// own entries; between keys over the same vertices (a dense layer, or keys of one region) their
// weighted sum in parallel over those vertices; otherwise the merge of the influencing keys
// (KeyTrack::evaluate_into). Each is the same arithmetic: a vertex's terms summed in double in
// key order and rounded once.
OffsetsView interpolated(const spline::KeyTrack& track, spline::Interpolation mode, double frame,
                         uint32_t n, spline::SparseOffsets& storage) {
  const spline::KeyTrack::Weights weights = track.weights(frame, mode);
  if (weights.count == 1 && weights.terms[0].weight == 1.0) {
    const spline::SparseOffsets& key = track.keys()[weights.terms[0].key_index].offsets;
    return {key.vertices, key.values};
  }
  if (weights.count > 0 && same_vertices(track, weights, n)) {
    const spline::SparseOffsets& first = track.keys()[weights.terms[0].key_index].offsets;
    storage.values.resize(first.size());
    weighted_sum(track, weights, storage.values);
    return {first.vertices, storage.values};
  }
  track.evaluate_into(frame, mode, storage);
  return {storage.vertices, storage.values};
}

// A pose layer's offsets: sum over its keys of c_k * O_k (c: the RBF's coefficients at the pose),
// each vertex's terms summed in double in key order and rounded once. Keys over the same vertices
// (a dense layer, or keys of one region) are summed in parallel over those vertices; otherwise
// over the union of the keys' vertices. Keys whose coefficient is exactly 0 take no part.
OffsetsView pose_interpolated(const StackLayer& layer, std::span<const Quat> layer_pose, uint32_t n,
                              spline::SparseOffsets& storage) {
  const std::span<const spline::Key> keys = layer.track.keys();
  std::vector<double> c(keys.size());
  layer.interpolator.coefficients(layer_pose, c);
  std::vector<uint32_t> used;
  for (uint32_t k = 0; k < keys.size(); ++k)
    if (c[k] != 0.0)
      used.push_back(k);
  if (used.empty())
    return {};
  const spline::SparseOffsets& first = keys[used[0]].offsets;
  bool same = true;
  for (size_t u = 1; u < used.size() && same; ++u) {
    const spline::SparseOffsets& other = keys[used[u]].offsets;
    same = other.size() == first.size() &&
           (first.size() == n ||
            std::equal(first.vertices.begin(), first.vertices.end(), other.vertices.begin()));
  }
  if (same) {
    std::vector<const Vec3*> values(used.size());
    std::vector<double> w(used.size());
    for (size_t u = 0; u < used.size(); ++u) {
      values[u] = keys[used[u]].offsets.values.data();
      w[u] = c[used[u]];
    }
    storage.values.resize(first.size());
    sum_terms(values, w, storage.values);
    return {first.vertices, storage.values};
  }
  std::vector<uint32_t> vertices;
  for (const uint32_t k : used)
    vertices.insert(vertices.end(), keys[k].offsets.vertices.begin(),
                    keys[k].offsets.vertices.end());
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  std::vector<glm::dvec3> sums(vertices.size(), glm::dvec3(0.0));
  for (const uint32_t k : used) {
    const spline::SparseOffsets& key = keys[k].offsets;
    size_t at = 0;
    for (size_t e = 0; e < key.size(); ++e) {
      while (vertices[at] != key.vertices[e])
        ++at;
      sums[at] += c[k] * glm::dvec3(key.values[e]);
    }
  }
  storage.vertices = std::move(vertices);
  storage.values.resize(sums.size());
  for (size_t i = 0; i < sums.size(); ++i)
    storage.values[i] = Vec3(sums[i]);
  return {storage.vertices, storage.values};
}

// One layer's part of a stack evaluation: its offsets, weight and mask (null: 1).
struct Contribution {
  OffsetsView offsets;
  double weight = 1.0;
  const float* mask = nullptr;
};

// out = the union of the parts' vertices, each with sum over parts of weight * mask * offset,
// summed in double bottom to top and rounded once. The lists are sorted, so a run of one part
// below every other part's next vertex is scaled in one sweep (layers placed apart merge at the
// cost of a copy); only vertices in several parts are summed term by term.
void merge_contributions(std::span<const Contribution> parts, spline::SparseOffsets& out) {
  size_t total = 0;
  for (const Contribution& part : parts)
    total += part.offsets.targets.size();
  out.vertices.resize(total);
  out.values.resize(total);
  std::vector<size_t> at(parts.size(), 0);  // at most a few layers: no per-vertex memory
  size_t written = 0;
  constexpr uint32_t none = 0xFFFFFFFFu;
  const auto head = [&](size_t p) {
    return at[p] < parts[p].offsets.targets.size() ? parts[p].offsets.targets[at[p]] : none;
  };
  const auto scaled = [](const Contribution& part, size_t e) {
    const uint32_t v = part.offsets.targets[e];
    const double factor =
        part.mask == nullptr ? part.weight : part.weight * static_cast<double>(part.mask[v]);
    return factor * glm::dvec3(part.offsets.values[e]);
  };
  for (;;) {
    // The part with the lowest next vertex, and the lowest next vertex of the others.
    size_t lowest = parts.size();
    uint32_t lowest_vertex = none;
    uint32_t second_vertex = none;
    for (size_t p = 0; p < parts.size(); ++p) {
      const uint32_t v = head(p);
      if (v < lowest_vertex) {
        second_vertex = lowest_vertex;
        lowest_vertex = v;
        lowest = p;
      } else if (v < second_vertex) {
        second_vertex = v;
      }
    }
    if (lowest == parts.size() || lowest_vertex == none)
      break;
    if (lowest_vertex < second_vertex) {
      // A run of `lowest` alone: every vertex below the others' next one.
      const Contribution& part = parts[lowest];
      const std::span<const uint32_t> targets = part.offsets.targets;
      const auto end = static_cast<size_t>(
          std::lower_bound(targets.begin() + static_cast<std::ptrdiff_t>(at[lowest]), targets.end(),
                           second_vertex) -
          targets.begin());
      if (part.weight == 1.0 && part.mask == nullptr) {
        // 1 * value in double rounds back to the value: copied as it is.
        std::copy(targets.begin() + static_cast<std::ptrdiff_t>(at[lowest]),
                  targets.begin() + static_cast<std::ptrdiff_t>(end),
                  out.vertices.begin() + static_cast<std::ptrdiff_t>(written));
        std::copy(part.offsets.values.begin() + static_cast<std::ptrdiff_t>(at[lowest]),
                  part.offsets.values.begin() + static_cast<std::ptrdiff_t>(end),
                  out.values.begin() + static_cast<std::ptrdiff_t>(written));
        written += end - at[lowest];
      } else {
        for (size_t e = at[lowest]; e < end; ++e) {
          out.vertices[written] = targets[e];
          out.values[written] = Vec3(scaled(part, e));
          ++written;
        }
      }
      at[lowest] = end;
      continue;
    }
    // The vertex is in several parts: their terms in stack order.
    glm::dvec3 sum(0.0);
    for (size_t p = 0; p < parts.size(); ++p) {
      if (head(p) == lowest_vertex) {
        sum += scaled(parts[p], at[p]);
        ++at[p];
      }
    }
    out.vertices[written] = lowest_vertex;
    out.values[written] = Vec3(sum);
    ++written;
  }
  out.vertices.resize(written);
  out.values.resize(written);
}

}  // namespace

// Per-layer pool of scratch buffers (each call leases one for its duration; not thread_local:
// a host evaluating from TBB tasks could otherwise run a second evaluate on the same thread,
// work-stealing while compute_frames waits, and share the first one's buffers) and the cache of
// regions (shared, immutable once built: a region evicted while in use stays alive).
struct Layer::EvaluationCache {
  std::mutex mutex;
  std::vector<std::unique_ptr<FrameScratch>> free_scratch;
  std::vector<std::shared_ptr<const CachedRegion>> regions;  // most recently used first

  std::unique_ptr<FrameScratch> acquire() {
    {
      std::lock_guard lock(mutex);
      if (!free_scratch.empty()) {
        std::unique_ptr<FrameScratch> scratch = std::move(free_scratch.back());
        free_scratch.pop_back();
        return scratch;
      }
    }
    return std::make_unique<FrameScratch>();
  }

  void release(std::unique_ptr<FrameScratch> scratch) noexcept {
    std::lock_guard lock(mutex);
    if (free_scratch.size() < kept_scratch) {
      try {
        free_scratch.push_back(std::move(scratch));
      } catch (...) {  // cannot keep it: it is freed instead
      }
    }
  }

  std::shared_ptr<const CachedRegion> find(uint32_t iterations, std::span<const uint32_t> targets,
                                           uint32_t n) {
    std::lock_guard lock(mutex);
    for (size_t i = 0; i < regions.size(); ++i) {
      if (regions[i]->matches(iterations, targets, n)) {
        std::rotate(regions.begin(), regions.begin() + static_cast<std::ptrdiff_t>(i),
                    regions.begin() + static_cast<std::ptrdiff_t>(i) + 1);
        return regions.front();
      }
    }
    return nullptr;
  }

  void insert(std::shared_ptr<const CachedRegion> region) {
    std::lock_guard lock(mutex);
    regions.insert(regions.begin(), std::move(region));
    if (regions.size() > kept_regions)
      regions.pop_back();
  }

  void clear_regions() {
    std::lock_guard lock(mutex);
    regions.clear();
  }

  size_t bytes() {
    std::lock_guard lock(mutex);
    size_t total = 0;
    for (const auto& scratch : free_scratch)
      total += scratch->bytes();
    for (const auto& region : regions)
      total += region->bytes();
    return total;
  }
};

namespace {

// One call's lease on a pooled FrameScratch of a layer.
class ScratchLease {
 public:
  explicit ScratchLease(Layer::EvaluationCache& cache) : cache_(cache), scratch_(cache.acquire()) {}
  ~ScratchLease() { cache_.release(std::move(scratch_)); }
  ScratchLease(const ScratchLease&) = delete;
  ScratchLease& operator=(const ScratchLease&) = delete;
  FrameScratch& operator*() { return *scratch_; }

 private:
  Layer::EvaluationCache& cache_;
  std::unique_ptr<FrameScratch> scratch_;
};

// to[0, count) = from[0, count) (floats), returning whether all were finite: one load and one
// store per four floats, the exponent test on the loaded register (a float is inf or NaN exactly
// when its exponent bits are all ones). About half the time of a check loop and a memcpy.
bool copy_finite_floats(const float* __restrict from, float* __restrict to, size_t count) {
  size_t i = 0;
  uint32_t bad = 0;
#if defined(__SSE2__)
  const __m128i exponent = _mm_set1_epi32(0x7f800000);
  __m128i any = _mm_setzero_si128();
  for (; i + 8 <= count; i += 8) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(from + i));
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(from + i + 4));
    any = _mm_or_si128(any, _mm_or_si128(_mm_cmpeq_epi32(_mm_and_si128(a, exponent), exponent),
                                         _mm_cmpeq_epi32(_mm_and_si128(b, exponent), exponent)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(to + i), a);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(to + i + 4), b);
  }
  bad = static_cast<uint32_t>(_mm_movemask_epi8(any) != 0);
#endif
  for (; i < count; ++i) {
    bad |= static_cast<uint32_t>((std::bit_cast<uint32_t>(from[i]) & 0x7f800000u) == 0x7f800000u);
    to[i] = from[i];
  }
  return bad == 0;
}

// to = from, checking that every position is finite on the way (the copy of an empty or sparse
// layer): one read of the mesh-sized input instead of a check and a copy each reading it;
// parallel slices above 64k vertices (two threads move more bytes per second than one). Throws
// naming the first non-finite vertex; `to` then holds part of the copy.
void copy_checked(std::span<const Vec3> from, std::span<Vec3> to, const char* what) {
  static_assert(sizeof(Vec3) == 3 * sizeof(float));
  constexpr size_t slice = 65536;  // vertices (768 KiB)
  const float* source = &from.data()->x;
  float* target = &to.data()->x;
  std::atomic<bool> bad{false};
  auto copy_range = [&](size_t begin, size_t end) {
    if (!copy_finite_floats(source + 3 * begin, target + 3 * begin, 3 * (end - begin)))
      bad.store(true, std::memory_order_relaxed);
  };
  if (from.size() <= slice) {
    copy_range(0, from.size());
  } else {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, from.size(), slice),
        [&](const tbb::blocked_range<size_t>& range) { copy_range(range.begin(), range.end()); },
        tbb::static_partitioner());
  }
  if (bad.load())
    detail::fail_on_first_non_finite(from, what);
}

}  // namespace

namespace detail {

void require_finite_parallel(std::span<const Vec3> positions, const char* what) {
  std::atomic<bool> bad{false};
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, positions.size(), 16384),
      [&](const tbb::blocked_range<size_t>& range) {
        if (!all_finite(positions, range.begin(), range.end()))
          bad.store(true, std::memory_order_relaxed);
      },
      tbb::static_partitioner());
  if (bad.load())
    fail_on_first_non_finite(positions, what);
}

}  // namespace detail

Layer::Layer(mesh::Topology topology)
    : topology_(std::move(topology)),
      fingerprint_(mesh::topology_fingerprint(topology_)),
      cache_(std::make_unique<EvaluationCache>()) {
  StackLayer first;
  first.name = "Layer 1";
  first.id = next_layer_id_++;
  layers_.push_back(std::move(first));
}

Layer::~Layer() = default;
Layer::Layer(Layer&& other) noexcept = default;
Layer& Layer::operator=(Layer&& other) noexcept = default;

std::optional<FrameMethod> parse_frame_method(std::string_view name) {
  if (name == "guarded")
    return FrameMethod::guarded;
  if (name == "thesis")
    return FrameMethod::thesis;
  return std::nullopt;
}

const char* frame_method_name(FrameMethod method) {
  return method == FrameMethod::thesis ? "thesis" : "guarded";
}

void Layer::bind(std::span<const Vec3> rest_positions) {
  detail::require_vertex_count(rest_positions, vertex_count(), "rest positions");
  detail::require_finite(rest_positions, "rest positions");
  rest_.assign(rest_positions.begin(), rest_positions.end());
  bound_ = true;
  rebind();
}

void Layer::rebind() {
  if (!bound_)
    return;
  tangent_space::BindOptions options = frame_method_ == FrameMethod::thesis
                                           ? tangent_space::BindOptions::legacy()
                                           : tangent_space::BindOptions{};
  // Without the anchors' surface-point copies, which serve inspection only (per-frame code uses
  // the flat anchors): 24 bytes per vertex less (docs/performance.md, memory).
  options.with_surface_points = false;
  options.weld_keys = weld_keys_;
  options.skin_influences = skin_influences_;
  options.skin_joints = skin_joints_;
  options.skin_weights = skin_weights_;
  options.rest_relax = relax_;
  bind_data_ = tangent_space::bind(topology_, rest_, options);
  cache_->clear_regions();  // they index the adjacency of the previous bind
  build_mirror();           // partners of the new rest positions

  constexpr uint32_t no_group = 0xFFFFFFFFu;
  group_offsets_.assign(1, 0u);
  group_members_.clear();
  group_of_.clear();
  const std::vector<uint32_t>& representative = bind_data_.weld_representative;
  if (representative.empty())
    return;
  const uint32_t n = vertex_count();
  std::vector<uint32_t> size(n, 0);
  for (uint32_t v = 0; v < n; ++v)
    ++size[representative[v]];
  group_of_.assign(n, no_group);
  std::vector<uint32_t> group_of_representative(n, no_group);
  for (uint32_t v = 0; v < n; ++v) {
    const uint32_t r = representative[v];
    if (size[r] < 2)
      continue;
    if (group_of_representative[r] == no_group) {
      group_of_representative[r] = static_cast<uint32_t>(group_offsets_.size() - 1);
      group_offsets_.push_back(group_offsets_.back() + size[r]);
    }
    group_of_[v] = group_of_representative[r];
  }
  group_members_.resize(group_offsets_.back());
  std::vector<uint32_t> fill(group_offsets_.begin(), group_offsets_.end() - 1);
  for (uint32_t v = 0; v < n; ++v)
    if (group_of_[v] != no_group)
      group_members_[fill[group_of_[v]]++] = v;  // ascending within each group
}

void Layer::set_weld_keys(std::span<const uint64_t> keys) {
  if (!keys.empty() && keys.size() != vertex_count()) {
    fail(LayerError::Kind::invalid_argument, std::to_string(keys.size()) +
                                                 " weld keys for a mesh of " +
                                                 std::to_string(vertex_count()) + " vertices");
  }
  weld_keys_.assign(keys.begin(), keys.end());
  rebind();
}

void Layer::set_skin_hint(uint32_t influences, std::span<const uint32_t> joints,
                          std::span<const float> weights) {
  if (influences > max_skin_influences) {
    fail(LayerError::Kind::invalid_argument, "a skin hint of " + std::to_string(influences) +
                                                 " influences per vertex (at most " +
                                                 std::to_string(max_skin_influences) + ")");
  }
  const size_t expected = size_t{vertex_count()} * influences;
  if (joints.size() != expected || weights.size() != expected) {
    fail(LayerError::Kind::invalid_argument,
         "a skin hint of " + std::to_string(joints.size()) + " joints and " +
             std::to_string(weights.size()) + " weights for " + std::to_string(vertex_count()) +
             " vertices of " + std::to_string(influences) + " influences");
  }
  for (size_t k = 0; k < weights.size(); ++k) {
    if (!(weights[k] >= 0.0f && weights[k] <= 1.0f)) {
      fail(LayerError::Kind::invalid_argument, "skin weight " + std::to_string(k % influences) +
                                                   " of vertex " + std::to_string(k / influences) +
                                                   " is not in [0, 1]");
    }
  }
  skin_influences_ = influences;
  skin_joints_.assign(joints.begin(), joints.end());
  skin_weights_.assign(weights.begin(), weights.end());
  rebind();
}

void Layer::set_frame_method(FrameMethod method) {
  if (method == frame_method_)
    return;
  frame_method_ = method;
  rebind();
}

void Layer::set_relax(tangent_space::RelaxSettings relax) {
  if (relax.iterations > tangent_space::max_relax_iterations) {
    fail(LayerError::Kind::invalid_argument,
         "relax iterations " + std::to_string(relax.iterations) + " exceed the maximum of " +
             std::to_string(tangent_space::max_relax_iterations));
  }
  if (!(relax.strength >= 0.0f && relax.strength <= 1.0f)) {
    fail(LayerError::Kind::invalid_argument,
         "relax strength " + std::to_string(relax.strength) + " is not in [0, 1]");
  }
  const bool changed = relax.iterations != relax_.iterations || relax.strength != relax_.strength;
  relax_ = relax;
  // The fold guard's rest frames are built with the relax: a new relax rebinds.
  if (changed && bind_data_.patch_field)
    rebind();
}

tangent_space::FrameStats Layer::frames(std::span<const Vec3> skinned,
                                        std::span<tangent_space::Frame> out) const {
  if (!bound_)
    fail(LayerError::Kind::not_bound, "frames need a bound layer (bind first)");
  detail::require_vertex_count(skinned, vertex_count(), "skinned positions");
  detail::require_vertex_count(out, vertex_count(), "frames");
  detail::require_finite(skinned, "skinned positions");
  ScratchLease scratch(*cache_);
  return tangent_space::compute_frames(topology_, bind_data_, relax_, skinned, out,
                                       (*scratch).tangent);
}

void Layer::frames_of(std::span<const uint32_t> vertices, std::span<const Vec3> skinned,
                      std::span<tangent_space::Frame> out) const {
  ScratchLease lease(*cache_);
  FrameScratch& scratch = *lease;
  if (detail::LayerFramePath::get(*this) == detail::FramePath::dense) {
    scratch.frames.resize(vertex_count());
    tangent_space::compute_frames(topology_, bind_data_, relax_, skinned, scratch.frames,
                                  scratch.tangent);
    for (size_t i = 0; i < vertices.size(); ++i)
      out[i] = scratch.frames[vertices[i]];
    return;
  }
  // An edit's vertices rarely repeat: its region is built for the one use, not cached.
  const tangent_space::Region region =
      tangent_space::build_region(topology_, bind_data_, relax_.iterations, vertices);
  tangent_space::compute_frames_at(topology_, bind_data_, relax_, region, vertices, skinned, out,
                                   scratch.tangent);
}

namespace {
size_t offsets_bytes(const spline::SparseOffsets& offsets) {
  return offsets.vertices.capacity() * sizeof(uint32_t) + offsets.values.capacity() * sizeof(Vec3);
}
}  // namespace

Layer::MemoryUsage Layer::memory_usage() const {
  MemoryUsage usage;
  usage.bind_bytes = tangent_space::bind_data_bytes(bind_data_) +
                     mirror_partner_.capacity() * sizeof(uint32_t);  // only with a mirror
  usage.scratch_bytes = cache_->bytes();
  for (const StackLayer& layer : layers_) {
    usage.key_bytes += layer.mask.capacity() * sizeof(float) +
                       layer.weights.size() * (sizeof(spline::Key) + sizeof(double)) +
                       layer.key_poses.capacity() * sizeof(Quat);
    for (const spline::Key& key : layer.track.keys())
      usage.key_bytes += sizeof(spline::Key) + offsets_bytes(key.offsets);
  }
  for (const std::vector<HistoryStep>* stack : {&undo_stack_, &redo_stack_}) {
    usage.history_bytes += stack->capacity() * sizeof(HistoryStep);
    for (const HistoryStep& step : *stack) {
      usage.history_bytes +=
          (step.before ? offsets_bytes(*step.before) : 0) +
          (step.after ? offsets_bytes(*step.after) : 0) + step.key_pose.capacity() * sizeof(Quat) +
          step.mask_vertices.capacity() * sizeof(uint32_t) +
          (step.mask_before.capacity() + step.mask_after.capacity()) * sizeof(float);
    }
  }
  return usage;
}

void Layer::evaluate(double frame, std::span<const Vec3> skinned, std::span<Vec3> displayed,
                     std::span<const Quat> pose) const {
  evaluate_stack(frame, skinned, displayed, static_cast<size_t>(-1), pose);
}

void Layer::evaluate_without_current(double frame, std::span<const Vec3> skinned,
                                     std::span<Vec3> displayed, std::span<const Quat> pose) const {
  evaluate_stack(frame, skinned, displayed, current_, pose);
}

spline::SparseOffsets Layer::layer_offsets(size_t index, double frame,
                                           std::span<const Quat> pose) const {
  const StackLayer& layer = layers_[index];
  if (!layer.is_pose_driven())
    return layer.track.evaluate(frame, layer.interpolation);
  spline::SparseOffsets storage;
  const OffsetsView view = pose_interpolated(layer, pose_of(pose, index), vertex_count(), storage);
  spline::SparseOffsets out;
  out.vertices.assign(view.targets.begin(), view.targets.end());
  out.values.assign(view.values.begin(), view.values.end());
  return out;
}

spline::SparseOffsets Layer::current_offsets(double frame, std::span<const Quat> pose) const {
  detail::require_finite_frame(frame);
  require_pose(pose);
  return layer_offsets(current_, frame, pose);
}

void Layer::evaluate_stack(double frame, std::span<const Vec3> skinned, std::span<Vec3> displayed,
                           size_t excluded, std::span<const Quat> pose) const {
  if (!bound_)
    fail(LayerError::Kind::not_bound, "evaluate needs a bound layer (bind first)");
  detail::require_finite_frame(frame);
  require_pose(pose);
  detail::require_vertex_count(skinned, vertex_count(), "skinned positions");
  detail::require_vertex_count(displayed, vertex_count(), "displayed positions");
  const bool in_place = static_cast<const void*>(displayed.data()) == skinned.data();
  if (!in_place && ranges_overlap(displayed.data(), skinned.data(), skinned.size_bytes())) {
    fail(LayerError::Kind::invalid_argument,
         "displayed and skinned buffers overlap without being the same buffer");
  }

  // The stack's tangent-space offsets: the layers are summed here, so that the frames (the
  // cost) are built once for the union of their vertices. Layers that are inactive, empty or at
  // weight 0 take no part; a single part at weight 1 without a mask is that layer's offsets as
  // they are (what a one-layer deformer always did, bit for bit).
  ScratchLease lease(*cache_);
  FrameScratch& scratch = *lease;
  const uint32_t n = vertex_count();
  Contribution parts_storage[8];
  std::vector<Contribution> parts_overflow;
  size_t part_count = 0;
  const auto add_part = [&](const Contribution& part) {
    if (part_count < std::size(parts_storage)) {
      parts_storage[part_count] = part;
    } else {
      if (parts_overflow.empty())
        parts_overflow.assign(parts_storage, parts_storage + part_count);
      parts_overflow.push_back(part);
    }
    ++part_count;
  };
  if (scratch.layer_offsets.size() < layers_.size())
    scratch.layer_offsets.resize(layers_.size());
  for (size_t l = 0; l < layers_.size(); ++l) {
    const StackLayer& layer = layers_[l];
    if (l == excluded || layer.track.empty() || !is_active(l))
      continue;
    const double weight = layer.weight_at(frame);
    if (weight == 0.0)
      continue;
    const OffsetsView offsets =
        layer.is_pose_driven()
            ? pose_interpolated(layer, pose_of(pose, l), n, scratch.layer_offsets[l])
            : interpolated(layer.track, layer.interpolation, frame, n, scratch.layer_offsets[l]);
    if (offsets.targets.empty())
      continue;
    add_part({offsets, weight, layer.mask.empty() ? nullptr : layer.mask.data()});
  }
  const std::span<const Contribution> parts =
      parts_overflow.empty() ? std::span<const Contribution>(parts_storage, part_count)
                             : std::span<const Contribution>(parts_overflow);
  std::span<const uint32_t> targets;
  std::span<const Vec3> values;
  if (parts.size() == 1 && parts[0].weight == 1.0 && parts[0].mask == nullptr) {
    targets = parts[0].offsets.targets;
    values = parts[0].offsets.values;
  } else if (!parts.empty()) {
    merge_contributions(parts, scratch.offsets);
    targets = scratch.offsets.vertices;
    values = scratch.offsets.values;
  }
  // The input check, fused with the copy of the vertices without offsets when there is one.
  const bool every_vertex = targets.size() == n;
  if (!in_place && !every_vertex)
    copy_checked(skinned, displayed, "skinned positions");
  else
    detail::require_finite(skinned, "skinned positions");
  if (targets.empty())
    return;

  if (detail::LayerFramePath::get(*this) == detail::FramePath::dense) {
    // Every frame of the mesh, then the offsets: the reference the sparse path must match.
    scratch.frames.resize(n);
    tangent_space::compute_frames(topology_, bind_data_, relax_, skinned, scratch.frames,
                                  scratch.tangent);
    const Frame* frames = scratch.frames.data();
    // Each entry writes only its own vertex: the result is the same with any partitioning.
    tbb::parallel_for(tbb::blocked_range<size_t>(0, targets.size(), 4096),
                      [&](const tbb::blocked_range<size_t>& range) {
                        for (size_t e = range.begin(); e != range.end(); ++e) {
                          const uint32_t v = targets[e];
                          displayed[v] =
                              skinned[v] + tangent_space::offset_to_world(frames[v], values[e]);
                        }
                      });
    return;
  }

  // The region of the offset vertices: cached per target set, so consecutive frames between
  // the same keys (and every frame of a dense layer) reuse it.
  std::shared_ptr<const CachedRegion> cached = cache_->find(relax_.iterations, targets, n);
  if (cached == nullptr) {
    auto built = std::make_shared<CachedRegion>();
    built->iterations = relax_.iterations;
    built->every_vertex = every_vertex;
    if (!built->every_vertex)
      built->targets.assign(targets.begin(), targets.end());
    built->region = tangent_space::build_region(topology_, bind_data_, relax_.iterations, targets);
    cached = built;
    cache_->insert(built);
  }

  if (!in_place) {
    tangent_space::add_offsets_at(topology_, bind_data_, relax_, cached->region, targets, values,
                                  skinned, displayed, scratch.tangent);
    return;
  }
  // In place: the frames read skinned neighbours, so they are all built before any is moved.
  scratch.frames.resize(targets.size());
  tangent_space::compute_frames_at(topology_, bind_data_, relax_, cached->region, targets, skinned,
                                   scratch.frames, scratch.tangent);
  const Frame* frames = scratch.frames.data();
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, targets.size(), 4096),
      [&](const tbb::blocked_range<size_t>& range) {
        for (size_t e = range.begin(); e != range.end(); ++e) {
          const uint32_t v = targets[e];
          displayed[v] = skinned[v] + tangent_space::offset_to_world(frames[e], values[e]);
        }
      },
      tbb::static_partitioner());
}

}  // namespace pa::deformer
