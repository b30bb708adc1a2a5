// Private to the plugin: the handle structs behind the C ABI and the one place where C++
// exceptions become status codes. The ABI is a thin layer: no logic lives here.
#pragma once

#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <mutex>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <pointanim/pointanim.h>
#include <pointanim/deformer.hpp>
#include <pointanim/io.hpp>
#include <pointanim/picker.hpp>

// Thrown inside the plugin to return a specific status with a message.
struct pa_abi_error : std::runtime_error {
  pa_status status;
  pa_abi_error(pa_status s, const std::string& message) : std::runtime_error(message), status(s) {}
};

// Per-handle last error; a mutex because const calls (evaluate) may run concurrently.
class pa_error_slot {
 public:
  void set(std::string message) const {
    std::lock_guard lock(mutex_);
    message_ = std::move(message);
  }
  const char* get() const {
    std::lock_guard lock(mutex_);
    return message_.c_str();
  }

 private:
  mutable std::mutex mutex_;
  mutable std::string message_;
};

struct pa_layer {
  explicit pa_layer(pa::mesh::Topology topology) : layer(std::move(topology)) {}
  pa::deformer::Layer layer;
  // The pose of pa_layer_set_pose, which evaluations and edits pass to the layer.
  std::vector<pa::deformer::Quat> pose;
  pa_error_slot error;
  pa_error_slot export_notes;  // pa_export_report::notes of the last export
};

struct pa_picker {
  explicit pa_picker(pa::mesh::Topology topology) : picker(std::move(topology)) {}
  pa::picker::Picker picker;
  pa::picker::StrokeResult result;  // last drag/release result
  bool result_is_final = false;     // set by release, cleared by press
  pa_error_slot error;
};

namespace pa::plugin {

// Stores `message` where pa_last_error() finds it (per thread).
void set_thread_error(std::string message);
const char* thread_error_c_str();

// Maps the current exception to a status code and its message.
pa_status status_of_current_exception(std::string& message) noexcept;

// Runs call(context) in the task arena of pa_set_thread_count, or directly when no count is set.
// Exceptions propagate to the caller.
void run_with_thread_limit(void (*call)(void*), void* context);

// Runs `body` and turns any exception into a status code, recording the message on `slot`
// (or on the thread when slot is null). The only try/catch of the ABI.
template <class Body>
pa_status guarded(const pa_error_slot* slot, Body&& body) noexcept {
  try {
    using BodyType = std::remove_reference_t<Body>;
    run_with_thread_limit([](void* context) { (*static_cast<BodyType*>(context))(); },
                          const_cast<void*>(static_cast<const void*>(std::addressof(body))));
    return PA_OK;
  } catch (...) {
    std::string message;
    const pa_status status = status_of_current_exception(message);
    if (slot != nullptr) {
      slot->set(message);
    } else {
      set_thread_error(message);
    }
    return status;
  }
}

// The topology a host describes to pa_layer_create / pa_picker_create (polygon sizes and corner
// indices), checked: null pointers, a corner count past 2^32 - 1, bad sizes or indices.
pa::mesh::Topology topology_from_abi(uint32_t vertex_count, const uint32_t* polygon_sizes,
                                     uint32_t polygon_count, const uint32_t* polygon_indices);

// Where a call reports its error: a null handle to the thread (pa_last_error), others to the
// handle.
inline const pa_error_slot* slot_of(const pa_layer* layer) {
  return layer == nullptr ? nullptr : &layer->error;
}
inline const pa_error_slot* slot_of(const pa_picker* picker) {
  return picker == nullptr ? nullptr : &picker->error;
}

// Decimal text of n. Not std::to_string: its instantiations carry default visibility (namespace
// std) and would be exported from the plugin beside the C ABI (tests/plugin/check_exports.cmake).
inline std::string decimal(long long n) {
  char text[24];
  std::snprintf(text, sizeof text, "%lld", n);
  return text;
}

// Throws pa_abi_error(PA_ERROR_INVALID_ARGUMENT) naming `what` when `pointer` is null.
inline void require(const void* pointer, const char* what) {
  if (pointer == nullptr)
    throw pa_abi_error(PA_ERROR_INVALID_ARGUMENT, std::string(what) + " is null");
}

}  // namespace pa::plugin
