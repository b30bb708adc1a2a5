// Checks shared by the tests that drive a pa::deformer::Layer (tests/deformer, tests/concurrency):
// bit-for-bit equality of position arrays and the kind of LayerError a call throws. Header only,
// because pa_test_support itself (mesh generators, also linked by the benchmarks) does not link
// pa_deformer; a test including this links it anyway.
#pragma once

#include <cstring>
#include <functional>
#include <vector>

#include <gtest/gtest.h>
#include <glm/vec3.hpp>

#include <pointanim/deformer.hpp>

namespace pa::test {

// True when a and b hold the same floats bit for bit: determinism is promised to the bit, so a
// tolerance would hide exactly what these tests look for.
inline bool same_bits(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(glm::vec3)) == 0;
}

// The kind of the LayerError that `call` throws; a test failure (reported as Kind::parse) when it
// throws none.
inline deformer::LayerError::Kind kind_of(const std::function<void()>& call) {
  try {
    call();
  } catch (const deformer::LayerError& e) {
    return e.kind();
  }
  ADD_FAILURE() << "no LayerError thrown";
  return deformer::LayerError::Kind::parse;
}

}  // namespace pa::test
