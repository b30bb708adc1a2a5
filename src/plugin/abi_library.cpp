// Library-wide ABI calls and the exception-to-status mapping every other ABI file uses.
#include "abi_support.hpp"

#include <cstdlib>

namespace pa::plugin {
namespace {
thread_local std::string thread_error;
}

void set_thread_error(std::string message) { thread_error = std::move(message); }
const char* thread_error_c_str() { return thread_error.c_str(); }

pa_status status_of_current_exception(std::string& message) noexcept {
  try {
    throw;
  } catch (const pa_abi_error& e) {
    message = e.what();
    return e.status;
  } catch (const pa::deformer::LayerError& e) {
    message = e.what();
    switch (e.kind()) {
      case pa::deformer::LayerError::Kind::invalid_argument: return PA_ERROR_INVALID_ARGUMENT;
      case pa::deformer::LayerError::Kind::not_bound: return PA_ERROR_NOT_BOUND;
      case pa::deformer::LayerError::Kind::not_found: return PA_ERROR_NOT_FOUND;
      case pa::deformer::LayerError::Kind::topology_mismatch: return PA_ERROR_TOPOLOGY_MISMATCH;
      case pa::deformer::LayerError::Kind::parse: return PA_ERROR_PARSE;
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

}  // namespace pa::plugin

extern "C" {

PA_API uint32_t pa_abi_version(void) { return PA_ABI_VERSION; }

PA_API const char* pa_version_string(void) { return PA_VERSION_STRING; }

PA_API const char* pa_last_error(void) { return pa::plugin::thread_error_c_str(); }

PA_API void pa_free(void* memory) { std::free(memory); }

}  // extern "C"
