// libFuzzer target: the click-session parser (pa::io::parse_session) on arbitrary bytes.
// Refusal is InputError; anything else escaping, or any sanitizer report, is a bug.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include <pointanim/io.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const pa::io::Session session = pa::io::parse_session(text, "fuzz.json");
    // A session that parsed must be self-consistent: a positive viewport.
    if (session.width == 0 || session.height == 0)
      __builtin_trap();
  } catch (const pa::io::InputError&) {
  }
  return 0;
}
