// Library-wide ABI calls and the exception-to-status mapping every other ABI file uses.
#include "abi_support.hpp"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <vector>

#include <tbb/info.h>
#include <tbb/task_arena.h>

namespace pa::plugin {
namespace {
thread_local std::string thread_error;

// The arena of pa_set_thread_count (null: no limit). Arenas are kept until the library unloads,
// one per count asked for, so a pointer read by a running call never dangles.
std::atomic<tbb::task_arena*> limiting_arena{nullptr};
std::mutex arenas_mutex;
std::vector<std::unique_ptr<tbb::task_arena>>& arenas() {
  static std::vector<std::unique_ptr<tbb::task_arena>> kept;
  return kept;
}

// Counts above this are refused: they are typos, and each arena reserves per-slot state.
constexpr uint32_t max_thread_count = 1024;
}  // namespace

void run_with_thread_limit(void (*call)(void*), void* context) {
  tbb::task_arena* arena = limiting_arena.load(std::memory_order_acquire);
  if (arena == nullptr) {
    call(context);
  } else {
    arena->execute([&] { call(context); });
  }
}

namespace {
void set_thread_count(uint32_t count) {
  if (count > max_thread_count) {
    // snprintf, not std::to_string: its instantiations would be exported beside the C ABI.
    char message[96];
    std::snprintf(message, sizeof message, "thread count %u is more than %u", count,
                  max_thread_count);
    throw pa_abi_error(PA_ERROR_INVALID_ARGUMENT, message);
  }
  if (count == 0) {
    limiting_arena.store(nullptr, std::memory_order_release);
    return;
  }
  std::lock_guard lock(arenas_mutex);
  for (const auto& arena : arenas()) {
    if (arena->max_concurrency() == static_cast<int>(count)) {
      limiting_arena.store(arena.get(), std::memory_order_release);
      return;
    }
  }
  auto arena = std::make_unique<tbb::task_arena>(static_cast<int>(count));
  arena->initialize();
  arenas().push_back(std::move(arena));
  limiting_arena.store(arenas().back().get(), std::memory_order_release);
}
}  // namespace

void set_thread_error(std::string message) {
  thread_error = std::move(message);
}
const char* thread_error_c_str() {
  return thread_error.c_str();
}

pa_status status_of_current_exception(std::string& message) noexcept {
  try {
    throw;
  } catch (const pa_abi_error& e) {
    message = e.what();
    return e.status;
  } catch (const pa::deformer::LayerError& e) {
    message = e.what();
    switch (e.kind()) {
      case pa::deformer::LayerError::Kind::invalid_argument:
        return PA_ERROR_INVALID_ARGUMENT;
      case pa::deformer::LayerError::Kind::not_bound:
        return PA_ERROR_NOT_BOUND;
      case pa::deformer::LayerError::Kind::not_found:
        return PA_ERROR_NOT_FOUND;
      case pa::deformer::LayerError::Kind::topology_mismatch:
        return PA_ERROR_TOPOLOGY_MISMATCH;
      case pa::deformer::LayerError::Kind::parse:
        return PA_ERROR_PARSE;
      case pa::deformer::LayerError::Kind::inactive_layer:
        return PA_ERROR_INACTIVE_LAYER;
    }
    return PA_ERROR_INTERNAL;
  } catch (const pa::io::InputError& e) {
    message = e.what();
    return PA_ERROR_IO;
  } catch (const std::invalid_argument& e) {
    message = e.what();
    return PA_ERROR_INVALID_ARGUMENT;
  } catch (const std::bad_alloc&) {
    message = "out of memory";
    return PA_ERROR_OUT_OF_MEMORY;
  } catch (const std::exception& e) {
    message = e.what();
    return PA_ERROR_INTERNAL;
  } catch (...) {
    message = "unknown internal error";
    return PA_ERROR_INTERNAL;
  }
}

pa::mesh::Topology topology_from_abi(uint32_t vertex_count, const uint32_t* polygon_sizes,
                                     uint32_t polygon_count, const uint32_t* polygon_indices) {
  if (polygon_count > 0)
    require(polygon_sizes, "polygon_sizes");
  uint64_t corner_count = 0;
  for (uint32_t p = 0; p < polygon_count; ++p)
    corner_count += polygon_sizes[p];
  if (corner_count > UINT32_MAX) {
    char count[32];
    std::snprintf(count, sizeof count, "%llu", static_cast<unsigned long long>(corner_count));
    throw pa_abi_error(PA_ERROR_INVALID_ARGUMENT, std::string("polygon sizes add up to ") + count +
                                                      " corners, more than 2^32 - 1");
  }
  if (corner_count > 0)
    require(polygon_indices, "polygon_indices");
  return pa::mesh::make_topology(
      vertex_count, std::span<const uint32_t>(polygon_sizes, polygon_count),
      std::span<const uint32_t>(polygon_indices, static_cast<size_t>(corner_count)));
}

}  // namespace pa::plugin

extern "C" {

PA_API uint32_t pa_abi_version(void) {
  return PA_ABI_VERSION;
}

PA_API const char* pa_version_string(void) {
  return PA_VERSION_STRING;
}

PA_API const char* pa_last_error(void) {
  return pa::plugin::thread_error_c_str();
}

PA_API void pa_free(void* memory) {
  std::free(memory);
}

PA_API pa_status pa_set_thread_count(uint32_t count) {
  return pa::plugin::guarded(nullptr, [&] { pa::plugin::set_thread_count(count); });
}

PA_API pa_status pa_skin_linear(uint32_t vertex_count, const float* rest_xyz, uint32_t influences,
                                const uint32_t* joints, const float* weights, uint32_t joint_count,
                                const float* matrices, const float* base_matrix, float* out_xyz) {
  return pa::plugin::guarded(nullptr, [&] {
    const size_t n = vertex_count, entries = size_t{vertex_count} * influences;
    if (n > 0) {
      pa::plugin::require(rest_xyz, "rest_xyz");
      pa::plugin::require(out_xyz, "out_xyz");
    }
    if (entries > 0) {
      pa::plugin::require(joints, "joints");
      pa::plugin::require(weights, "weights");
    }
    if (joint_count > 0)
      pa::plugin::require(matrices, "matrices");
    pa::plugin::require(base_matrix, "base_matrix");
    static_assert(sizeof(pa::io::Vec3) == 3 * sizeof(float));
    pa::io::BlendSkin skin{influences, std::span<const uint32_t>(joints, entries),
                           std::span<const float>(weights, entries),
                           std::span<const float>(matrices, size_t{joint_count} * 12),
                           std::span<const float, 12>(base_matrix, 12)};
    pa::io::blend_skin(
        std::span<const pa::io::Vec3>(reinterpret_cast<const pa::io::Vec3*>(rest_xyz), n), skin,
        std::span<pa::io::Vec3>(reinterpret_cast<pa::io::Vec3*>(out_xyz), n));
  });
}

PA_API pa_status pa_transform_points(uint32_t count, const float* in_xyz, const float* matrix,
                                     float* out_xyz) {
  return pa::plugin::guarded(nullptr, [&] {
    if (count > 0) {
      pa::plugin::require(in_xyz, "in_xyz");
      pa::plugin::require(out_xyz, "out_xyz");
    }
    pa::plugin::require(matrix, "matrix");
    static_assert(sizeof(pa::io::Vec3) == 3 * sizeof(float));
    pa::io::transform_points(
        std::span<const pa::io::Vec3>(reinterpret_cast<const pa::io::Vec3*>(in_xyz), count),
        std::span<const float, 12>(matrix, 12),
        std::span<pa::io::Vec3>(reinterpret_cast<pa::io::Vec3*>(out_xyz), count));
  });
}

PA_API uint32_t pa_thread_count(void) {
  const tbb::task_arena* arena = pa::plugin::limiting_arena.load(std::memory_order_acquire);
  const int count = arena != nullptr ? arena->max_concurrency() : tbb::info::default_concurrency();
  return count > 0 ? static_cast<uint32_t>(count) : 1u;
}

}  // extern "C"
