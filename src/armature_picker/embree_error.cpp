// Embree's error codes in words, for the messages of the picker's and the renderer's Embree
// devices.
#include <embree3/rtcore.h>

#include <pointanim/picker.hpp>

namespace pa::picker {

const char* embree_error_name(int code) {
  switch (static_cast<RTCError>(code)) {
    case RTC_ERROR_NONE:
      return "no error";
    case RTC_ERROR_UNKNOWN:
      return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
      return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
      return "cancelled";
  }
  return "unrecognised error code";
}

}  // namespace pa::picker
