// PC2 / MDD caches: exact byte layout of the headers, round trips, and rejected files.
#include <bit>
#include <cstring>
#include <fstream>

#include <gtest/gtest.h>

#include <pointanim/io.hpp>

#include "gltf_builder.hpp"

namespace pa::io {
namespace {

uint32_t le32(const std::vector<char>& bytes, size_t offset) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v |= uint32_t{static_cast<unsigned char>(bytes[offset + i])} << (8 * i);
  return v;
}
uint32_t be32(const std::vector<char>& bytes, size_t offset) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v = (v << 8) | static_cast<unsigned char>(bytes[offset + i]);
  return v;
}

CacheWriter two_frames() {
  CacheWriter writer(2, 10, 24.0);
  writer.add_frame(std::vector<Vec3>{{1, 2, 3}, {4, 5, 6}});
  writer.add_frame(std::vector<Vec3>{{-1, -2, -3}, {0.5f, 0.25f, 1e-3f}});
  return writer;
}

void write_bytes(const std::filesystem::path& path, const std::vector<char>& bytes) {
  write_file_atomic(path, bytes);
}

TEST(Cache, Pc2HeaderIsTheDocumentedLayout) {
  const std::vector<char> bytes = two_frames().pc2_bytes();
  ASSERT_EQ(bytes.size(), 32u + 2 * 2 * 12);
  EXPECT_EQ(0, std::memcmp(bytes.data(), "POINTCACHE2\0", 12));
  EXPECT_EQ(le32(bytes, 12), 1u);                                   // version
  EXPECT_EQ(le32(bytes, 16), 2u);                                   // points
  EXPECT_EQ(std::bit_cast<float>(le32(bytes, 20)), 10.0f);          // start frame
  EXPECT_EQ(std::bit_cast<float>(le32(bytes, 24)), 1.0f);           // sample rate
  EXPECT_EQ(le32(bytes, 28), 2u);                                   // samples
  EXPECT_EQ(std::bit_cast<float>(le32(bytes, 32)), 1.0f);           // frame 0, point 0, x
  EXPECT_EQ(std::bit_cast<float>(le32(bytes, 32 + 12 + 8)), 6.0f);  // frame 0, point 1, z
}

TEST(Cache, MddIsBigEndianWithTimesFromFramesAndFps) {
  const std::vector<char> bytes = two_frames().mdd_bytes();
  ASSERT_EQ(bytes.size(), 8u + 2 * 4 + 2 * 2 * 12);
  EXPECT_EQ(be32(bytes, 0), 2u);  // frames
  EXPECT_EQ(be32(bytes, 4), 2u);  // points
  EXPECT_EQ(std::bit_cast<float>(be32(bytes, 8)), static_cast<float>(10.0 / 24.0));
  EXPECT_EQ(std::bit_cast<float>(be32(bytes, 12)), static_cast<float>(11.0 / 24.0));
  EXPECT_EQ(std::bit_cast<float>(be32(bytes, 16)), 1.0f);
  EXPECT_EQ(std::bit_cast<float>(be32(bytes, 16 + 4 * 11)), 1e-3f);
}

TEST(Cache, Pc2AndMddRoundTrip) {
  const auto dir = test::scratch_dir("cache_round_trip");
  const CacheWriter writer = two_frames();
  write_bytes(dir / "out.pc2", writer.pc2_bytes());
  write_bytes(dir / "out.mdd", writer.mdd_bytes());
  const std::vector<float> expected{1, 2, 3, 4, 5, 6, -1, -2, -3, 0.5f, 0.25f, 1e-3f};
  const PointCache pc2 = read_pc2(dir / "out.pc2");
  EXPECT_EQ(pc2.points, 2u);
  EXPECT_EQ(pc2.samples, 2u);
  EXPECT_EQ(pc2.start_frame, 10.0f);
  EXPECT_EQ(pc2.sample_rate, 1.0f);
  EXPECT_EQ(pc2.xyz, expected);
  const PointCache mdd = read_mdd(dir / "out.mdd");
  EXPECT_EQ(mdd.points, 2u);
  EXPECT_EQ(mdd.samples, 2u);
  EXPECT_EQ(mdd.xyz, expected);
  ASSERT_EQ(mdd.times.size(), 2u);
  EXPECT_FLOAT_EQ(mdd.times[1], 11.0f / 24.0f);
}

TEST(Cache, EmptyCacheIsValid) {
  const auto dir = test::scratch_dir("cache_empty");
  const CacheWriter writer(0, 0, 24.0);
  write_bytes(dir / "empty.pc2", writer.pc2_bytes());
  const PointCache pc2 = read_pc2(dir / "empty.pc2");
  EXPECT_EQ(pc2.points, 0u);
  EXPECT_EQ(pc2.samples, 0u);
  EXPECT_EQ(writer.frame_count(), 0u);
}

TEST(Cache, WriterRejectsAFrameOfTheWrongSize) {
  CacheWriter writer(3, 0, 24.0);
  EXPECT_THROW(writer.add_frame(std::vector<Vec3>(2)), std::invalid_argument);
  EXPECT_THROW(CacheWriter(1, 0, 0.0), std::invalid_argument);
}

void expect_cache_error(const std::filesystem::path& path, bool pc2, const std::string& expected) {
  try {
    pc2 ? read_pc2(path) : read_mdd(path);
    ADD_FAILURE() << path << " was read";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_NE(message.find(expected), std::string::npos)
        << "expected \"" << expected << "\" in " << message;
  }
}

TEST(Cache, DamagedFilesAreRejected) {
  const auto dir = test::scratch_dir("cache_damaged");
  std::vector<char> pc2 = two_frames().pc2_bytes();
  write_bytes(dir / "short.pc2", {pc2.begin(), pc2.begin() + 20});
  expect_cache_error(dir / "short.pc2", true, "too short");
  write_bytes(dir / "cut.pc2", {pc2.begin(), pc2.end() - 4});
  expect_cache_error(dir / "cut.pc2", true, "need 80");
  std::vector<char> wrong = pc2;
  wrong[0] = 'X';
  write_bytes(dir / "signature.pc2", wrong);
  expect_cache_error(dir / "signature.pc2", true, "signature");
  wrong = pc2;
  wrong[12] = 2;
  write_bytes(dir / "version.pc2", wrong);
  expect_cache_error(dir / "version.pc2", true, "version 2");
  // A PC2 read as MDD: its first word is not a plausible frame count for its size.
  write_bytes(dir / "pc2.mdd", pc2);
  expect_cache_error(dir / "pc2.mdd", false, "not an MDD file");
  expect_cache_error(dir / "absent.mdd", false, "cannot open");
}

TEST(Cache, WriteObjWritesOneFrameAndReadsBack) {
  const auto path = test::scratch_dir("write_obj") / "frame.obj";
  const std::vector<Vec3> positions{{0, 0, 0}, {1.5f, 0, 0}, {1, 1, 0.1f}, {0, 1, -2}};
  const std::vector<uint32_t> sizes{4};
  const std::vector<uint32_t> indices{0, 1, 2, 3};
  write_obj(path, positions, sizes, indices);
  const Scene scene = load_scene(path);
  EXPECT_EQ(scene.rest_positions, positions);  // shortest round-trip formatting is exact
  EXPECT_EQ(scene.polygon_sizes, sizes);
  EXPECT_EQ(scene.polygon_indices, indices);
  EXPECT_THROW(write_obj(path, positions, sizes, std::vector<uint32_t>{0, 1, 2, 7}),
               std::invalid_argument);
  EXPECT_THROW(write_obj(path, positions, std::vector<uint32_t>{3}, indices),
               std::invalid_argument);
}

}  // namespace
}  // namespace pa::io
