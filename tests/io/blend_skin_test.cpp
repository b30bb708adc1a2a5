// blend_skin (pa_skin_linear's core): by hand, and its AVX2 loop against the scalar one bit for
// bit, bad input named the same way by both.
#include <array>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include <gtest/gtest.h>

#include <pointanim/io.hpp>

#include "blend_skin_wide.hpp"

namespace pa::io {
namespace {

// Restores the loop choice a test changed.
class LoopChoice {
 public:
  LoopChoice() : saved_(detail::wide_blend_skin_enabled()) {}
  ~LoopChoice() { detail::enable_wide_blend_skin(saved_); }
  LoopChoice(const LoopChoice&) = delete;
  LoopChoice& operator=(const LoopChoice&) = delete;

 private:
  bool saved_;
};

struct Rig {
  std::vector<Vec3> rest;
  uint32_t influences = 0;
  std::vector<uint32_t> joints;
  std::vector<float> weights;
  std::vector<float> matrices;
  std::array<float, 12> base{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};

  BlendSkin skin() const {
    return BlendSkin{influences, joints, weights, matrices, std::span<const float, 12>(base)};
  }
};

Rig random_rig(uint32_t vertices, uint32_t influences, uint32_t joint_count, uint32_t seed) {
  std::mt19937 random(seed);
  std::normal_distribution<float> normal(0.0f, 3.0f);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::uniform_int_distribution<uint32_t> joint(0, joint_count - 1);
  Rig rig;
  rig.influences = influences;
  for (uint32_t v = 0; v < vertices; ++v)
    rig.rest.emplace_back(normal(random), normal(random), 100.0f + normal(random));
  for (uint32_t i = 0; i < vertices * influences; ++i) {
    rig.joints.push_back(joint(random));
    const float w = unit(random);
    rig.weights.push_back(w < 0.3f ? 0.0f : w);  // zero weights are skipped, not summed
  }
  for (uint32_t v = 0; v < vertices; v += 97)  // unweighted: the base map
    for (uint32_t i = 0; i < influences; ++i)
      rig.weights[v * influences + i] = 0.0f;
  for (uint32_t v = 5; v < vertices; v += 101)  // weights adding up to under 1e-4: the base map
    for (uint32_t i = 0; i < influences; ++i)
      rig.weights[v * influences + i] = 1e-5f;
  for (uint32_t m = 0; m < 12 * joint_count; ++m)
    rig.matrices.push_back(normal(random));
  for (float& b : rig.base)
    b += 0.1f * normal(random);
  return rig;
}

std::vector<Vec3> skinned(const Rig& rig) {
  std::vector<Vec3> out(rig.rest.size(), Vec3(-7.0f));
  blend_skin(rig.rest, rig.skin(), out);
  return out;
}

std::string refusal(const Rig& rig) {
  std::vector<Vec3> out(rig.rest.size());
  try {
    blend_skin(rig.rest, rig.skin(), out);
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

TEST(BlendSkin, WeightedMapsAreAveragedByTheirWeightsInBothLoops) {
  LoopChoice keep;
  Rig rig;
  rig.rest = {Vec3(1, 2, 3), Vec3(1, 2, 3)};
  rig.influences = 2;
  rig.joints = {0, 1, 1, 0};
  rig.weights = {1.0f, 3.0f, 0.0f, 0.0f};               // the second vertex is unweighted
  rig.matrices = {1, 0, 0, 1, 0, 1, 0, 0, 0, 0, 1, 0,   // translate +1 in x
                  2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0};  // scale 2
  rig.base = {0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 5};      // swap x and y, +5 in z
  for (const bool wide : {false, true}) {
    if (detail::enable_wide_blend_skin(wide) != wide)
      continue;  // (no AVX2 here)
    const std::vector<Vec3> out = skinned(rig);
    // ((2, 2, 3) + 3 (2, 4, 6)) / 4 and the base map of (1, 2, 3).
    EXPECT_EQ(out[0], Vec3(2.0f, 3.5f, 5.25f)) << "wide " << wide;
    EXPECT_EQ(out[1], Vec3(2.0f, 1.0f, 8.0f)) << "wide " << wide;
  }
}

TEST(BlendSkin, TheAvx2LoopGivesTheScalarLoopsBits) {
  LoopChoice keep;
  if (!detail::enable_wide_blend_skin(true))
    GTEST_SKIP() << "this processor has no AVX2";
  for (const uint32_t influences : {1u, 2u, 3u, 4u, 8u}) {
    const Rig rig = random_rig(30011, influences, 7, 40 + influences);
    detail::enable_wide_blend_skin(false);
    const std::vector<Vec3> scalar = skinned(rig);
    detail::enable_wide_blend_skin(true);
    std::vector<Vec3> wide = skinned(rig);
    ASSERT_EQ(std::memcmp(scalar.data(), wide.data(), scalar.size() * sizeof(Vec3)), 0)
        << influences << " influences";
    {
      const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
      wide = skinned(rig);
    }
    ASSERT_EQ(std::memcmp(scalar.data(), wide.data(), scalar.size() * sizeof(Vec3)), 0)
        << influences << " influences, one thread";
    // Not a trivial agreement: the rig's maps move the vertices.
    EXPECT_NE(scalar[1], rig.rest[1]);
    EXPECT_NE(scalar[0], rig.rest[0]);  // (the base map)
  }
}

TEST(BlendSkin, BothLoopsNameTheFirstBadVertexInOrder) {
  LoopChoice keep;
  for (const bool wide : {false, true}) {
    if (detail::enable_wide_blend_skin(wide) != wide)
      continue;
    Rig rig = random_rig(20000, 3, 4, 9);
    rig.joints[3 * 15000 + 1] = 4;  // out of range
    rig.weights[3 * 9000 + 2] = -1.0f;
    EXPECT_EQ(refusal(rig),
              "blend_skin: vertex 9000 influence 2 has a negative or non-finite weight")
        << "wide " << wide;
    rig.weights[3 * 9000 + 2] = 0.5f;
    EXPECT_EQ(refusal(rig), "blend_skin: vertex 15000 influence 1 names joint 4 of 4")
        << "wide " << wide;
    rig.rest[12000].y = std::numeric_limits<float>::infinity();
    EXPECT_EQ(refusal(rig), "blend_skin: vertex 15000 influence 1 names joint 4 of 4")
        << "wide " << wide << " (influences are checked before rest positions)";
    rig.joints[3 * 15000 + 1] = 0;
    EXPECT_EQ(refusal(rig), "blend_skin: rest position of vertex 12000 is not finite")
        << "wide " << wide;
  }
}

}  // namespace
}  // namespace pa::io
