#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include <pointanim/spline.hpp>

namespace {

using pa::spline::Key;
using pa::spline::KeyTrack;
using pa::spline::SparseOffsets;
using pa::spline::Vec3;

SparseOffsets one(uint32_t vertex, Vec3 value) {
  SparseOffsets s;
  s.vertices = {vertex};
  s.values = {value};
  return s;
}

std::vector<int32_t> frames_of(const KeyTrack& track) {
  std::vector<int32_t> frames;
  for (const Key& key : track.keys())
    frames.push_back(key.frame);
  return frames;
}

TEST(SplineKeyTrack, InsertKeepsKeysAscendingByFrame) {
  KeyTrack track;
  EXPECT_TRUE(track.empty());
  track.set_key(30, one(0, Vec3(3.0f)));
  track.set_key(-4, one(0, Vec3(-4.0f)));
  track.set_key(8, one(0, Vec3(8.0f)));
  track.set_key(44, one(0, Vec3(44.0f)));
  EXPECT_FALSE(track.empty());
  EXPECT_EQ(frames_of(track), (std::vector<int32_t>{-4, 8, 30, 44}));
  ASSERT_NE(track.find_key(8), nullptr);
  EXPECT_EQ(track.find_key(8)->offsets.at(0), Vec3(8.0f));
  EXPECT_EQ(track.find_key(7), nullptr);
}

TEST(SplineKeyTrack, SetKeyReplacesTheKeyAtThatFrame) {
  KeyTrack track;
  track.set_key(5, one(1, Vec3(1.0f)));
  track.set_key(9, one(1, Vec3(9.0f)));
  track.set_key(5, one(2, Vec3(2.0f)));
  EXPECT_EQ(frames_of(track), (std::vector<int32_t>{5, 9}));
  const Key* key = track.find_key(5);
  ASSERT_NE(key, nullptr);
  EXPECT_EQ(key->offsets.vertices, (std::vector<uint32_t>{2}));
  EXPECT_EQ(key->offsets.at(1), Vec3(0.0f));
  EXPECT_EQ(key->offsets.at(2), Vec3(2.0f));
}

TEST(SplineKeyTrack, RemoveKeyDeletesOnlyAnExistingKey) {
  KeyTrack track;
  track.set_key(1, one(0, Vec3(1.0f)));
  track.set_key(2, one(0, Vec3(2.0f)));
  track.set_key(3, one(0, Vec3(3.0f)));
  EXPECT_FALSE(track.remove_key(4));
  EXPECT_TRUE(track.remove_key(2));
  EXPECT_FALSE(track.remove_key(2));
  EXPECT_EQ(frames_of(track), (std::vector<int32_t>{1, 3}));
  track.clear();
  EXPECT_TRUE(track.empty());
  EXPECT_EQ(track.keys().size(), 0u);
}

TEST(SplineKeyTrack, SetKeyRefusesBrokenOffsetsAndKeepsTrack) {
  KeyTrack track;
  track.set_key(1, one(0, Vec3(1.0f)));
  SparseOffsets bad;
  bad.vertices = {4, 2};
  bad.values = {Vec3(1.0f), Vec3(1.0f)};
  EXPECT_THROW(track.set_key(1, bad), std::invalid_argument);
  EXPECT_THROW(track.set_key(2, bad), std::invalid_argument);
  EXPECT_EQ(frames_of(track), (std::vector<int32_t>{1}));
  EXPECT_EQ(track.find_key(1)->offsets.at(0), Vec3(1.0f));
}

TEST(SplineKeyTrack, EmptyTrackEvaluatesToNothing) {
  const KeyTrack track;
  EXPECT_TRUE(track.evaluate(3.5, pa::spline::Interpolation::catmull_rom).empty());
  EXPECT_EQ(track.weights(3.5, pa::spline::Interpolation::linear).count, 0u);
  std::vector<Vec3> dense(3, Vec3(7.0f));
  track.evaluate_dense(3.5, pa::spline::Interpolation::step, dense);
  for (const Vec3& v : dense)
    EXPECT_EQ(v, Vec3(0.0f));
}

}  // namespace
