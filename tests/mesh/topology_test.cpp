// make_topology / make_triangle_topology validation, fan triangulation and the fingerprint.
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <pointanim/mesh.hpp>

namespace pa::mesh {
namespace {

// Runs `build`, expects std::invalid_argument and returns its message.
template <typename Build>
std::string invalid_argument_message(Build&& build) {
  try {
    build();
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  ADD_FAILURE() << "no std::invalid_argument thrown";
  return {};
}

TEST(Topology, FanTriangulatesEveryPolygonInPolygonOrder) {
  // A triangle, a pentagon and a quad.
  const std::vector<uint32_t> sizes = {3, 5, 4};
  const std::vector<uint32_t> indices = {0, 1, 2, 1, 3, 4, 5, 2, 5, 6, 7, 4};
  const Topology topology = make_topology(8, sizes, indices);
  EXPECT_EQ(topology.vertex_count, 8u);
  EXPECT_EQ(topology.polygon_count(), 3u);
  EXPECT_EQ(topology.polygon_offsets, (std::vector<uint32_t>{0, 3, 8, 12}));
  EXPECT_EQ(topology.polygon_indices, indices);
  const std::vector<glm::uvec3> expected = {{0, 1, 2}, {1, 3, 4}, {1, 4, 5},
                                            {1, 5, 2}, {5, 6, 7}, {5, 7, 4}};
  EXPECT_EQ(topology.triangles, expected);
  EXPECT_EQ(topology.triangle_polygon, (std::vector<uint32_t>{0, 1, 1, 1, 2, 2}));
}

TEST(Topology, TriangleListIsOnePolygonPerTriangle) {
  const std::vector<uint32_t> indices = {0, 1, 2, 2, 1, 3};
  const Topology topology = make_triangle_topology(4, indices);
  EXPECT_EQ(topology.polygon_count(), 2u);
  EXPECT_EQ(topology.triangles, (std::vector<glm::uvec3>{{0, 1, 2}, {2, 1, 3}}));
  EXPECT_EQ(topology.triangle_polygon, (std::vector<uint32_t>{0, 1}));
}

TEST(Topology, EmptyMeshHasNoPolygons) {
  const Topology topology = make_topology(3, {}, {});
  EXPECT_EQ(topology.polygon_count(), 0u);
  EXPECT_TRUE(topology.triangles.empty());
  EXPECT_EQ(topology.polygon_offsets, (std::vector<uint32_t>{0}));
}

TEST(Topology, RejectsPolygonWithFewerThanThreeCornersNamingIt) {
  const std::vector<uint32_t> sizes = {3, 2, 3};
  const std::vector<uint32_t> indices = {0, 1, 2, 0, 1, 1, 2, 3};
  const std::string message = invalid_argument_message([&] { make_topology(4, sizes, indices); });
  EXPECT_NE(message.find("polygon 1 "), std::string::npos) << message;
  EXPECT_NE(message.find("2 corners"), std::string::npos) << message;
}

TEST(Topology, RejectsOutOfRangeIndexNamingPolygonAndCorner) {
  const std::vector<uint32_t> sizes = {3, 3, 4};
  const std::vector<uint32_t> indices = {0, 1, 2, 1, 2, 3, 0, 9, 2, 3};
  const std::string message = invalid_argument_message([&] { make_topology(4, sizes, indices); });
  EXPECT_NE(message.find("polygon 2, corner 1"), std::string::npos) << message;
  EXPECT_NE(message.find("vertex index 9"), std::string::npos) << message;
  EXPECT_NE(message.find("vertex count 4"), std::string::npos) << message;
}

TEST(Topology, RejectsSizesThatDoNotMatchTheIndexCount) {
  const std::vector<uint32_t> sizes = {3, 4};
  const std::vector<uint32_t> indices = {0, 1, 2, 0, 1, 2};
  const std::string message = invalid_argument_message([&] { make_topology(4, sizes, indices); });
  EXPECT_NE(message.find("7 corners"), std::string::npos) << message;
  EXPECT_NE(message.find("6 corner indices"), std::string::npos) << message;
}

TEST(Topology, RejectsTriangleListNotAMultipleOfThree) {
  const std::vector<uint32_t> indices = {0, 1, 2, 3};
  const std::string message = invalid_argument_message([&] { make_triangle_topology(4, indices); });
  EXPECT_NE(message.find("4 indices"), std::string::npos) << message;
}

TEST(Topology, RejectsTriangleWithIndexOutOfRange) {
  const std::vector<uint32_t> indices = {0, 1, 2, 2, 1, 3};
  const std::string message = invalid_argument_message([&] { make_triangle_topology(3, indices); });
  EXPECT_NE(message.find("polygon 1, corner 2"), std::string::npos) << message;
}

TEST(Topology, KeepsPolygonWithRepeatedVertex) {
  // Degenerate but valid: the zero-area fan triangle is dealt with downstream.
  const std::vector<uint32_t> sizes = {4};
  const std::vector<uint32_t> indices = {0, 1, 1, 2};
  const Topology topology = make_topology(3, sizes, indices);
  EXPECT_EQ(topology.triangles, (std::vector<glm::uvec3>{{0, 1, 1}, {0, 1, 2}}));
}

TEST(Fingerprint, MatchesHandComputedFnv1a) {
  // FNV-1a 64 of the little-endian words 4 | 4 | 0 1 2 3 and 4 | 3 3 | 0 1 2 0 2 3,
  // computed independently (Python, offset basis 0xcbf29ce484222325, prime 0x100000001b3).
  const std::vector<uint32_t> quad = {0, 1, 2, 3};
  const std::vector<uint32_t> quad_size = {4};
  EXPECT_EQ(topology_fingerprint(make_topology(4, quad_size, quad)), 0x189de8da104cfbc5ull);
  const std::vector<uint32_t> two_triangles = {0, 1, 2, 0, 2, 3};
  EXPECT_EQ(topology_fingerprint(make_triangle_topology(4, two_triangles)), 0x441f1a8a4b83d6e3ull);
}

TEST(Fingerprint, EqualTopologiesAgreeAndAnyChangeDiffers) {
  const std::vector<uint32_t> sizes = {4, 3};
  const std::vector<uint32_t> indices = {0, 1, 2, 3, 3, 2, 4};
  const uint64_t base = topology_fingerprint(make_topology(5, sizes, indices));
  EXPECT_EQ(base, topology_fingerprint(make_topology(5, sizes, indices)));

  EXPECT_NE(base, topology_fingerprint(make_topology(6, sizes, indices)));  // vertex count
  std::vector<uint32_t> swapped = indices;
  std::swap(swapped[5], swapped[6]);  // winding of the triangle
  EXPECT_NE(base, topology_fingerprint(make_topology(5, sizes, swapped)));
  const std::vector<uint32_t> other_sizes = {3, 4};  // same corners, other split
  EXPECT_NE(base, topology_fingerprint(make_topology(5, other_sizes, indices)));
}

}  // namespace
}  // namespace pa::mesh
