// The stack file's checksum as docs/layer-file.md defines it, computed independently of
// src/deformer/layer_file.cpp for the tests that write or damage stack files. Header only (it
// needs nlohmann::json, which pa_test_support does not link).
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

namespace pa::test {

// FNV-1a 64 of the compact dump (members sorted) of the document without "checksum", as 16
// lowercase hex digits.
inline std::string checksum_of(nlohmann::json document) {
  document.erase("checksum");
  const std::string canonical = document.dump();
  uint64_t hash = 0xcbf29ce484222325ull;
  for (char c : canonical) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ull;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

}  // namespace pa::test
