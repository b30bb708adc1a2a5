// Layer set-up and evaluation: displayed = skinned + M(frame) * interpolate(keys, frame).
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>
#include <mutex>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <pointanim/deformer.hpp>

#include "layer_checks.hpp"

namespace pa::deformer {
namespace {

using detail::fail;
using tangent_space::Frame;

// Buffers of one evaluation, so that evaluate stays const and several threads may evaluate one
// layer at once; reused from call to call to avoid reallocating mesh-sized arrays every frame.
struct FrameScratch {
  std::vector<Frame> frames;
  tangent_space::Scratch tangent;
  spline::SparseOffsets offsets;
};

// A process-wide pool of scratch buffers: each call leases one for its duration. Not
// thread_local: a host that evaluates from TBB tasks could otherwise run a second evaluate on
// the same thread (work stealing while compute_frames waits) and share the first one's buffers.
class ScratchPool {
 public:
  std::unique_ptr<FrameScratch> acquire() {
    {
      std::lock_guard lock(mutex_);
      if (!free_.empty()) {
        std::unique_ptr<FrameScratch> scratch = std::move(free_.back());
        free_.pop_back();
        return scratch;
      }
    }
    return std::make_unique<FrameScratch>();
  }
  void release(std::unique_ptr<FrameScratch> scratch) noexcept {
    std::lock_guard lock(mutex_);
    if (free_.size() < kKept) {
      try {
        free_.push_back(std::move(scratch));
      } catch (...) {  // cannot keep it: it is freed instead
      }
    }
  }

 private:
  static constexpr size_t kKept = 8;  // buffers kept for reuse; more concurrent calls allocate
  std::mutex mutex_;
  std::vector<std::unique_ptr<FrameScratch>> free_;
};

ScratchPool& scratch_pool() {
  static ScratchPool pool;
  return pool;
}

// One call's lease on a pooled FrameScratch.
class ScratchLease {
 public:
  ScratchLease() : scratch_(scratch_pool().acquire()) {}
  ~ScratchLease() { scratch_pool().release(std::move(scratch_)); }
  ScratchLease(const ScratchLease&) = delete;
  ScratchLease& operator=(const ScratchLease&) = delete;
  FrameScratch& operator*() { return *scratch_; }

 private:
  std::unique_ptr<FrameScratch> scratch_;
};

bool ranges_overlap(const void* a, const void* b, size_t bytes) {
  const auto pa = reinterpret_cast<std::uintptr_t>(a);
  const auto pb = reinterpret_cast<std::uintptr_t>(b);
  return pa < pb + bytes && pb < pa + bytes;
}

}  // namespace

Layer::Layer(mesh::Topology topology)
    : topology_(std::move(topology)), fingerprint_(mesh::topology_fingerprint(topology_)) {}

void Layer::bind(std::span<const Vec3> rest_positions) {
  detail::require_vertex_count(rest_positions, vertex_count(), "rest positions");
  detail::require_finite(rest_positions, "rest positions");
  bind_data_ = tangent_space::bind(topology_, rest_positions);
  bound_ = true;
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
  relax_ = relax;
}

tangent_space::FrameStats Layer::frames(std::span<const Vec3> skinned,
                                        std::span<tangent_space::Frame> out) const {
  if (!bound_)
    fail(LayerError::Kind::not_bound, "frames need a bound layer (bind first)");
  detail::require_vertex_count(skinned, vertex_count(), "skinned positions");
  detail::require_vertex_count(out, vertex_count(), "frames");
  detail::require_finite(skinned, "skinned positions");
  ScratchLease scratch;
  return tangent_space::compute_frames(topology_, bind_data_, relax_, skinned, out,
                                       (*scratch).tangent);
}

namespace {
size_t offsets_bytes(const spline::SparseOffsets& offsets) {
  return offsets.vertices.capacity() * sizeof(uint32_t) + offsets.values.capacity() * sizeof(Vec3);
}
}  // namespace

Layer::MemoryUsage Layer::memory_usage() const {
  MemoryUsage usage;
  usage.bind_bytes = tangent_space::bind_data_bytes(bind_data_);
  for (const spline::Key& key : track_.keys())
    usage.key_bytes += sizeof(spline::Key) + offsets_bytes(key.offsets);
  for (const std::vector<HistoryStep>* stack : {&undo_stack_, &redo_stack_}) {
    usage.history_bytes += stack->capacity() * sizeof(HistoryStep);
    for (const HistoryStep& step : *stack) {
      usage.history_bytes += (step.before ? offsets_bytes(*step.before) : 0) +
                             (step.after ? offsets_bytes(*step.after) : 0);
    }
  }
  return usage;
}

void Layer::evaluate(double frame, std::span<const Vec3> skinned, std::span<Vec3> displayed) const {
  if (!bound_)
    fail(LayerError::Kind::not_bound, "evaluate needs a bound layer (bind first)");
  detail::require_finite_frame(frame);
  detail::require_vertex_count(skinned, vertex_count(), "skinned positions");
  detail::require_vertex_count(displayed, vertex_count(), "displayed positions");
  const bool in_place = static_cast<const void*>(displayed.data()) == skinned.data();
  if (!in_place && ranges_overlap(displayed.data(), skinned.data(), skinned.size_bytes())) {
    fail(LayerError::Kind::invalid_argument,
         "displayed and skinned buffers overlap without being the same buffer");
  }
  detail::require_finite(skinned, "skinned positions");

  // The interpolated offsets: at a key (or holding before the first / after the last) that
  // key's own entries, otherwise the merge of the influencing keys into per-thread scratch.
  ScratchLease lease;
  FrameScratch& scratch = *lease;
  const spline::KeyTrack::Weights weights = track_.weights(frame, interpolation_);
  const spline::SparseOffsets* interpolated = &scratch.offsets;
  if (weights.count == 1 && weights.terms[0].weight == 1.0) {
    interpolated = &track_.keys()[weights.terms[0].key_index].offsets;
  } else {
    track_.evaluate_into(frame, interpolation_, scratch.offsets);
  }
  const spline::SparseOffsets& offsets = *interpolated;
  if (offsets.empty()) {
    if (!in_place)
      std::memcpy(displayed.data(), skinned.data(), skinned.size_bytes());
    return;
  }

  // The frames of the offset vertices. compute_frames builds every vertex's frame today; this
  // is the one place to restrict it to `offsets.vertices` (and the rings their relax reads).
  scratch.frames.resize(vertex_count());
  tangent_space::compute_frames(topology_, bind_data_, relax_, skinned, scratch.frames,
                                scratch.tangent);
  const std::span<const Frame> frames = scratch.frames;

  if (!in_place)
    std::memcpy(displayed.data(), skinned.data(), skinned.size_bytes());
  // Each entry writes only its own vertex: the result is the same with any partitioning.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, offsets.size(), 4096),
                    [&](const tbb::blocked_range<size_t>& range) {
                      for (size_t e = range.begin(); e != range.end(); ++e) {
                        const uint32_t v = offsets.vertices[e];
                        const Vec3 d = offsets.values[e];
                        const Frame& m = frames[v];
                        displayed[v] = skinned[v] + (m.x * d.x + m.y * d.y + m.z * d.z);
                      }
                    });
}

}  // namespace pa::deformer
