#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include <pointanim/spline.hpp>

namespace {

using pa::spline::SparseOffsets;
using pa::spline::Vec3;

TEST(SplineSparseOffsets, AtReturnsStoredValueOrZero) {
  SparseOffsets s;
  s.vertices = {2, 7, 9};
  s.values = {Vec3(1, 2, 3), Vec3(-1, 0, 0), Vec3(0, 0, 5)};
  EXPECT_EQ(s.at(2), Vec3(1, 2, 3));
  EXPECT_EQ(s.at(7), Vec3(-1, 0, 0));
  EXPECT_EQ(s.at(9), Vec3(0, 0, 5));
  EXPECT_EQ(s.at(0), Vec3(0.0f));
  EXPECT_EQ(s.at(8), Vec3(0.0f));
  EXPECT_EQ(s.at(100), Vec3(0.0f));
  EXPECT_EQ(SparseOffsets{}.at(0), Vec3(0.0f));
}

TEST(SplineSparseOffsets, FromDenseDropsExactZerosOnly) {
  const std::vector<Vec3> dense = {Vec3(0.0f), Vec3(1e-30f, 0, 0), Vec3(0.0f), Vec3(0, 0, -2),
                                   Vec3(0.0f)};
  const SparseOffsets s = SparseOffsets::from_dense(dense);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.vertices, (std::vector<uint32_t>{1, 3}));
  EXPECT_EQ(s.values[0], Vec3(1e-30f, 0, 0));
  EXPECT_EQ(s.values[1], Vec3(0, 0, -2));
  EXPECT_NO_THROW(s.validate());
  EXPECT_TRUE(SparseOffsets::from_dense(std::vector<Vec3>(4, Vec3(0.0f))).empty());
}

TEST(SplineSparseOffsets, ValidateRefusesBrokenInvariant) {
  SparseOffsets unsorted;
  unsorted.vertices = {3, 1};
  unsorted.values = {Vec3(1.0f), Vec3(1.0f)};
  EXPECT_THROW(unsorted.validate(), std::invalid_argument);

  SparseOffsets duplicate;
  duplicate.vertices = {1, 1};
  duplicate.values = {Vec3(1.0f), Vec3(1.0f)};
  EXPECT_THROW(duplicate.validate(), std::invalid_argument);

  SparseOffsets sizes;
  sizes.vertices = {1, 2};
  sizes.values = {Vec3(1.0f)};
  EXPECT_THROW(sizes.validate(), std::invalid_argument);
}

}  // namespace
