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

#include "test_meshes.hpp"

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

// A layer bound to a small tube (8 rings x 8 segments, radius 1, length 7) skinned by a bend of
// 1.1 radians at its middle: the scene the deformer's edit and stack tests share.
struct BentTube {
  TestMesh mesh = make_tube(8, 8, 1.0f, 7.0f);
  deformer::Layer layer{mesh.topology};
  std::vector<glm::vec3> skinned = bend_positions(mesh.positions, Bend{3.5f, 1.1f, 2.0f});
  BentTube() { layer.bind(mesh.positions); }

  std::vector<glm::vec3> evaluate(double frame) const {
    std::vector<glm::vec3> out(skinned.size());
    layer.evaluate(frame, skinned, out);
    return out;
  }
  // Moves `vertices` by `delta` from what is displayed at `frame` (like a move brush).
  deformer::WorldEdit move(int32_t frame, std::vector<uint32_t> vertices, glm::vec3 delta) const {
    const std::vector<glm::vec3> shown = evaluate(frame);
    deformer::WorldEdit edit{frame, std::move(vertices), {}};
    for (uint32_t v : edit.vertices)
      edit.displayed.push_back(shown[v] + delta);
    return edit;
  }
};

}  // namespace pa::test
