// Interpolation per click-session-v1 "Keys and interpolation". Every expected number below was
// worked out by hand from the spec's formulas (Hermite basis h00 = 2s^3 - 3s^2 + 1,
// h10 = s^3 - 2s^2 + s, h01 = -2s^3 + 3s^2, h11 = s^3 - s^2); the arithmetic is in the comments.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include <pointanim/spline.hpp>

namespace {

using pa::spline::Interpolation;
using pa::spline::KeyTrack;
using pa::spline::SparseOffsets;
using pa::spline::Vec3;

SparseOffsets offsets(std::vector<uint32_t> vertices, std::vector<Vec3> values) {
  SparseOffsets s;
  s.vertices = std::move(vertices);
  s.values = std::move(values);
  return s;
}

// Keys at frames 0, 4, 10, 12 (non-uniform spacing).
// Vertex 0: x = 0, 8, 2, 6; y = 1 at every key; z = 0.
// Vertex 3: (10,0,0) at frame 0 and (0,0,-4) at frame 12, absent (zero) at frames 4 and 10.
KeyTrack four_keys() {
  KeyTrack track;
  track.set_key(0, offsets({0, 3}, {Vec3(0, 1, 0), Vec3(10, 0, 0)}));
  track.set_key(4, offsets({0}, {Vec3(8, 1, 0)}));
  track.set_key(10, offsets({0}, {Vec3(2, 1, 0)}));
  track.set_key(12, offsets({0, 3}, {Vec3(6, 1, 0), Vec3(0, 0, -4)}));
  return track;
}

// The interpolated x of `vertex` in double, straight from weights() (no float rounding of the sum).
double value_x(const KeyTrack& track, uint32_t vertex, double frame, Interpolation mode) {
  const KeyTrack::Weights w = track.weights(frame, mode);
  double sum = 0.0;
  for (uint32_t t = 0; t < w.count; ++t) {
    sum += w.terms[t].weight * track.keys()[w.terms[t].key_index].offsets.at(vertex).x;
  }
  return sum;
}

TEST(SplineInterpolation, NamesRoundTrip) {
  for (Interpolation mode :
       {Interpolation::step, Interpolation::linear, Interpolation::catmull_rom}) {
    EXPECT_EQ(pa::spline::parse_interpolation(pa::spline::interpolation_name(mode)), mode);
  }
  EXPECT_EQ(pa::spline::interpolation_name(Interpolation::catmull_rom), "catmull-rom");
  EXPECT_FALSE(pa::spline::parse_interpolation("catmull_rom").has_value());
  EXPECT_FALSE(pa::spline::parse_interpolation("Linear").has_value());
  EXPECT_FALSE(pa::spline::parse_interpolation("").has_value());
}

TEST(SplineInterpolation, ExactAtEveryKeyInEveryMode) {
  const KeyTrack track = four_keys();
  for (Interpolation mode :
       {Interpolation::step, Interpolation::linear, Interpolation::catmull_rom}) {
    for (const pa::spline::Key& key : track.keys()) {
      const SparseOffsets value = track.evaluate(key.frame, mode);
      EXPECT_EQ(value.vertices, key.offsets.vertices) << "frame " << key.frame;
      EXPECT_EQ(value.values, key.offsets.values) << "frame " << key.frame;
    }
  }
}

TEST(SplineInterpolation, HoldsBeforeTheFirstAndAfterTheLastKey) {
  const KeyTrack track = four_keys();
  for (Interpolation mode :
       {Interpolation::step, Interpolation::linear, Interpolation::catmull_rom}) {
    for (double f : {-1000.0, -0.5, -1e-9}) {
      const SparseOffsets v = track.evaluate(f, mode);
      EXPECT_EQ(v.values, track.keys().front().offsets.values) << f;
    }
    for (double f : {12.0 + 1e-9, 12.5, 1e6}) {
      const SparseOffsets v = track.evaluate(f, mode);
      EXPECT_EQ(v.values, track.keys().back().offsets.values) << f;
    }
  }
}

TEST(SplineInterpolation, SingleKeyHoldsEverywhere) {
  KeyTrack track;
  track.set_key(7, offsets({2, 5}, {Vec3(1, 2, 3), Vec3(-4, 5, -6)}));
  for (Interpolation mode :
       {Interpolation::step, Interpolation::linear, Interpolation::catmull_rom}) {
    for (double f : {-100.0, 6.99, 7.0, 7.25, 1e9}) {
      const SparseOffsets v = track.evaluate(f, mode);
      EXPECT_EQ(v.vertices, (std::vector<uint32_t>{2, 5}));
      EXPECT_EQ(v.values, (std::vector<Vec3>{Vec3(1, 2, 3), Vec3(-4, 5, -6)}));
    }
  }
}

TEST(SplineInterpolation, StepHoldsTheEarlierKeyUntilTheNextOne) {
  const KeyTrack track = four_keys();
  EXPECT_EQ(track.evaluate(3.999, Interpolation::step).at(0), Vec3(0, 1, 0));
  EXPECT_EQ(track.evaluate(3.999, Interpolation::step).at(3), Vec3(10, 0, 0));
  EXPECT_EQ(track.evaluate(4.0, Interpolation::step).at(0), Vec3(8, 1, 0));
  EXPECT_EQ(track.evaluate(7.0, Interpolation::step).at(0), Vec3(8, 1, 0));
  EXPECT_EQ(track.evaluate(9.999, Interpolation::step).at(0), Vec3(8, 1, 0));
  EXPECT_EQ(track.evaluate(10.0, Interpolation::step).at(0), Vec3(2, 1, 0));
  EXPECT_EQ(track.evaluate(11.5, Interpolation::step).at(3), Vec3(0.0f));
}

TEST(SplineInterpolation, LinearBetweenTheBracketingKeys) {
  const KeyTrack track = four_keys();
  // [4, 10]: s = (7 - 4) / 6 = 0.5 -> 8 * 0.5 + 2 * 0.5 = 5.
  EXPECT_FLOAT_EQ(track.evaluate(7.0, Interpolation::linear).at(0).x, 5.0f);
  // s = 1.5 / 6 = 0.25 -> 8 * 0.75 + 2 * 0.25 = 6.5.
  EXPECT_FLOAT_EQ(track.evaluate(5.5, Interpolation::linear).at(0).x, 6.5f);
  // [0, 4]: s = 1 / 4 -> vertex 3: 10 * 0.75 + 0 = 7.5.
  EXPECT_FLOAT_EQ(track.evaluate(1.0, Interpolation::linear).at(3).x, 7.5f);
  // [10, 12]: s = 0.5 -> vertex 3 z: 0 * 0.5 + -4 * 0.5 = -2; vertex 0 x: (2 + 6) / 2 = 4.
  EXPECT_FLOAT_EQ(track.evaluate(11.0, Interpolation::linear).at(3).z, -2.0f);
  EXPECT_FLOAT_EQ(track.evaluate(11.0, Interpolation::linear).at(0).x, 4.0f);
  // Only the two bracketing keys contribute: vertex 3 is in neither key 4 nor key 10.
  EXPECT_EQ(track.evaluate(7.0, Interpolation::linear).vertices, (std::vector<uint32_t>{0}));
  EXPECT_EQ(track.weights(7.0, Interpolation::linear).count, 2u);
}

TEST(SplineInterpolation, CatmullRomInteriorSegmentUsesFourKeys) {
  const KeyTrack track = four_keys();
  // Segment [4, 10], i = 1, h = 6.
  // Vertex 0: m_1 = (p_2 - p_0) / (10 - 0) = (2 - 0) / 10 = 0.2,
  //           m_2 = (p_3 - p_1) / (12 - 4) = (6 - 8) / 8 = -0.25.
  // f = 7: s = 0.5, h00 = 0.5, h10 = 0.125, h01 = 0.5, h11 = -0.125:
  //   0.5*8 + 0.125*6*0.2 + 0.5*2 + (-0.125)*6*(-0.25) = 4 + 0.15 + 1 + 0.1875 = 5.3375.
  EXPECT_NEAR(track.evaluate(7.0, Interpolation::catmull_rom).at(0).x, 5.3375, 1e-6);
  EXPECT_NEAR(value_x(track, 0, 7.0, Interpolation::catmull_rom), 5.3375, 1e-12);
  // f = 5.5: s = 0.25, h00 = 0.84375, h10 = 0.140625, h01 = 0.15625, h11 = -0.046875:
  //   6.75 + 0.16875 + 0.3125 + 0.0703125 = 7.3015625.
  EXPECT_NEAR(track.evaluate(5.5, Interpolation::catmull_rom).at(0).x, 7.3015625, 1e-6);
  EXPECT_NEAR(value_x(track, 0, 5.5, Interpolation::catmull_rom), 7.3015625, 1e-12);
  // Vertex 3 at f = 7: p = (10,0,0), 0, 0, (0,0,-4):
  //   x: m_1 = (0 - 10) / 10 = -1 -> 0.125*6*(-1) = -0.75; m_2.x = 0.
  //   z: m_1.z = 0; m_2.z = (-4 - 0) / 8 = -0.5 -> (-0.125)*6*(-0.5) = 0.375.
  const Vec3 v3 = track.evaluate(7.0, Interpolation::catmull_rom).at(3);
  EXPECT_NEAR(v3.x, -0.75, 1e-6);
  EXPECT_NEAR(v3.y, 0.0, 1e-6);
  EXPECT_NEAR(v3.z, 0.375, 1e-6);
  // Constant y = 1 at every key stays 1 (the weights sum to one).
  EXPECT_NEAR(track.evaluate(5.5, Interpolation::catmull_rom).at(0).y, 1.0, 1e-6);
  EXPECT_EQ(track.weights(7.0, Interpolation::catmull_rom).count, 4u);
}

TEST(SplineInterpolation, CatmullRomEndSegmentsHaveZeroTangentAtTheEnds) {
  const KeyTrack track = four_keys();
  // [0, 4], i = 0, h = 4: m_0 = 0, m_1 = 0.2; f = 2, s = 0.5:
  //   0.5*0 + 0 + 0.5*8 + (-0.125)*4*0.2 = 4 - 0.1 = 3.9.
  EXPECT_NEAR(value_x(track, 0, 2.0, Interpolation::catmull_rom), 3.9, 1e-12);
  EXPECT_NEAR(track.evaluate(2.0, Interpolation::catmull_rom).at(0).x, 3.9, 1e-6);
  EXPECT_EQ(track.weights(2.0, Interpolation::catmull_rom).count, 3u);
  // [10, 12], i = 2, h = 2: m_2 = -0.25, m_3 = 0; f = 11, s = 0.5:
  //   0.5*2 + 0.125*2*(-0.25) + 0.5*6 + 0 = 1 - 0.0625 + 3 = 3.9375.
  EXPECT_NEAR(value_x(track, 0, 11.0, Interpolation::catmull_rom), 3.9375, 1e-12);
  EXPECT_NEAR(track.evaluate(11.0, Interpolation::catmull_rom).at(0).x, 3.9375, 1e-6);
  EXPECT_EQ(track.weights(11.0, Interpolation::catmull_rom).count, 3u);
}

TEST(SplineInterpolation, CatmullRomTwoKeysIsAnEaseInOut) {
  KeyTrack track;
  track.set_key(0, offsets({0}, {Vec3(0.0f)}));
  track.set_key(10, offsets({0}, {Vec3(10, 0, 0)}));
  // Both tangents 0: value = h01(s) * 10; f = 2.5, s = 0.25: h01 = -0.03125 + 0.1875 = 0.15625.
  EXPECT_NEAR(track.evaluate(2.5, Interpolation::catmull_rom).at(0).x, 1.5625, 1e-6);
  // f = 5: h01(0.5) = 0.5.
  EXPECT_NEAR(track.evaluate(5.0, Interpolation::catmull_rom).at(0).x, 5.0, 1e-6);
  // Linear differs there: 2.5.
  EXPECT_NEAR(track.evaluate(2.5, Interpolation::linear).at(0).x, 2.5, 1e-6);
}

TEST(SplineInterpolation, WeightsSumToOneAndAreAtMostFour) {
  const KeyTrack track = four_keys();
  for (Interpolation mode :
       {Interpolation::step, Interpolation::linear, Interpolation::catmull_rom}) {
    for (double f = -2.0; f <= 14.0; f += 0.37) {
      const KeyTrack::Weights w = track.weights(f, mode);
      ASSERT_GE(w.count, 1u);
      ASSERT_LE(w.count, 4u);
      double sum = 0.0;
      for (uint32_t t = 0; t < w.count; ++t) {
        sum += w.terms[t].weight;
        ASSERT_LT(w.terms[t].key_index, track.keys().size());
        if (t > 0) {
          EXPECT_GT(w.terms[t].key_index, w.terms[t - 1].key_index);
        }
      }
      EXPECT_NEAR(sum, 1.0, 1e-12) << f;
    }
  }
}

// One-sided difference quotients of the value at an interior key.
struct Slopes {
  double left, right;
};
Slopes slopes_at(const KeyTrack& track, double key_frame, Interpolation mode) {
  const double e = 1e-6;
  const double at = value_x(track, 0, key_frame, mode);
  return {(at - value_x(track, 0, key_frame - e, mode)) / e,
          (value_x(track, 0, key_frame + e, mode) - at) / e};
}

TEST(SplineInterpolation, CatmullRomIsC1AtInteriorKeys) {
  const KeyTrack track = four_keys();
  // At frame 4 both sides have slope m_1 = 0.2; at frame 10, m_2 = -0.25.
  const Slopes at4 = slopes_at(track, 4.0, Interpolation::catmull_rom);
  EXPECT_NEAR(at4.left, at4.right, 1e-4);
  EXPECT_NEAR(at4.left, 0.2, 1e-4);
  const Slopes at10 = slopes_at(track, 10.0, Interpolation::catmull_rom);
  EXPECT_NEAR(at10.left, at10.right, 1e-4);
  EXPECT_NEAR(at10.left, -0.25, 1e-4);
  // The same measurement does tell a kink apart: linear has slopes 8/4 = 2 and -6/6 = -1 at 4.
  const Slopes linear4 = slopes_at(track, 4.0, Interpolation::linear);
  EXPECT_NEAR(linear4.left, 2.0, 1e-4);
  EXPECT_NEAR(linear4.right, -1.0, 1e-4);
}

TEST(SplineInterpolation, SparseAndDenseAgreeWithANaiveDenseReference) {
  constexpr uint32_t kVertices = 64;
  uint32_t state = 12345u;
  const auto next = [&state]() {
    state = state * 1664525u + 1013904223u;
    return state >> 8;
  };
  KeyTrack track;
  const int32_t frames[] = {-3, 2, 3, 9, 20, 21};
  for (int32_t frame : frames) {
    std::vector<Vec3> dense(kVertices, Vec3(0.0f));
    for (uint32_t v = 0; v < kVertices; ++v) {
      if (next() % 3 == 0)
        continue;  // about a third of the vertices absent
      dense[v] = Vec3(static_cast<float>(next() % 2001) / 100.0f - 10.0f,
                      static_cast<float>(next() % 2001) / 100.0f - 10.0f,
                      static_cast<float>(next() % 2001) / 100.0f - 10.0f);
    }
    track.set_key(frame, SparseOffsets::from_dense(dense));
  }
  for (Interpolation mode :
       {Interpolation::step, Interpolation::linear, Interpolation::catmull_rom}) {
    for (double f = -5.0; f <= 23.0; f += 0.3) {
      const SparseOffsets sparse = track.evaluate(f, mode);
      ASSERT_NO_THROW(sparse.validate());
      std::vector<Vec3> dense(kVertices, Vec3(99.0f));
      track.evaluate_dense(f, mode, dense);
      const KeyTrack::Weights w = track.weights(f, mode);
      for (uint32_t v = 0; v < kVertices; ++v) {
        // Naive reference: every vertex, every influencing key, in term order, in double.
        double x = 0, y = 0, z = 0;
        bool present = false;
        for (uint32_t t = 0; t < w.count; ++t) {
          const SparseOffsets& key = track.keys()[w.terms[t].key_index].offsets;
          present = present || std::binary_search(key.vertices.begin(), key.vertices.end(), v);
          const Vec3 p = key.at(v);
          x += w.terms[t].weight * p.x;
          y += w.terms[t].weight * p.y;
          z += w.terms[t].weight * p.z;
        }
        const Vec3 reference(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
        EXPECT_EQ(dense[v], sparse.at(v)) << "vertex " << v << " frame " << f;
        EXPECT_EQ(dense[v], reference) << "vertex " << v << " frame " << f;
        EXPECT_EQ(present, std::binary_search(sparse.vertices.begin(), sparse.vertices.end(), v));
      }
    }
  }
}

TEST(SplineInterpolation, KeysOverTheSameVerticesAgreeWithTheNaiveReference) {
  // Every key holds the same vertex list (as in a dense layer): the merge-free path.
  KeyTrack track;
  const int32_t frames[] = {0, 5, 6, 14, 30};
  for (int32_t k = 0; k < 5; ++k) {
    SparseOffsets s;
    for (uint32_t v = 0; v < 40; v += 3) {
      s.vertices.push_back(v);
      s.values.push_back(Vec3(0.37f * static_cast<float>(v) - static_cast<float>(k),
                              1.0f / static_cast<float>(v + static_cast<uint32_t>(k) + 1),
                              static_cast<float>(k * k)));
    }
    track.set_key(frames[k], s);
  }
  for (Interpolation mode :
       {Interpolation::step, Interpolation::linear, Interpolation::catmull_rom}) {
    for (double f = -1.0; f <= 31.0; f += 0.45) {
      const SparseOffsets sparse = track.evaluate(f, mode);
      EXPECT_EQ(sparse.vertices, track.keys()[0].offsets.vertices);
      const KeyTrack::Weights w = track.weights(f, mode);
      for (size_t e = 0; e < sparse.size(); ++e) {
        double x = 0, y = 0, z = 0;
        for (uint32_t t = 0; t < w.count; ++t) {
          const Vec3 p = track.keys()[w.terms[t].key_index].offsets.values[e];
          x += w.terms[t].weight * p.x;
          y += w.terms[t].weight * p.y;
          z += w.terms[t].weight * p.z;
        }
        EXPECT_EQ(sparse.values[e],
                  Vec3(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)))
            << "entry " << e << " frame " << f;
      }
    }
  }
}

TEST(SplineInterpolation, EvaluateIntoReplacesThePreviousContent) {
  const KeyTrack track = four_keys();
  SparseOffsets out = offsets({1, 2, 50}, {Vec3(9.0f), Vec3(9.0f), Vec3(9.0f)});
  track.evaluate_into(7.0, Interpolation::catmull_rom, out);
  const SparseOffsets fresh = track.evaluate(7.0, Interpolation::catmull_rom);
  EXPECT_EQ(out.vertices, fresh.vertices);
  EXPECT_EQ(out.values, fresh.values);
  track.evaluate_into(4.0, Interpolation::catmull_rom, out);
  EXPECT_EQ(out.vertices, track.keys()[1].offsets.vertices);
  EXPECT_EQ(out.values, track.keys()[1].offsets.values);
  KeyTrack().evaluate_into(1.0, Interpolation::linear, out);
  EXPECT_TRUE(out.empty());
}

TEST(SplineInterpolation, DenseRefusesAnArrayTooSmallAndNonFiniteFrames) {
  const KeyTrack track = four_keys();
  std::vector<Vec3> small(3, Vec3(0.0f));  // vertex 3 does not fit
  EXPECT_THROW(track.evaluate_dense(1.0, Interpolation::linear, small), std::invalid_argument);
  EXPECT_THROW(track.evaluate(std::numeric_limits<double>::quiet_NaN(), Interpolation::linear),
               std::invalid_argument);
  EXPECT_THROW(track.weights(std::numeric_limits<double>::infinity(), Interpolation::step),
               std::invalid_argument);
}

}  // namespace
