// pa_layer_transfer through the C ABI, as a host calls it: the report, the unmatched vertices,
// the keys that arrive, and refusals with a status and a message on the target.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <pointanim/pointanim.h>

#include "test_meshes.hpp"

namespace {

using pa::test::TestMesh;
using Vec3 = glm::vec3;

pa_layer* create(const TestMesh& mesh) {
  std::vector<uint32_t> sizes;
  for (uint32_t p = 0; p < mesh.topology.polygon_count(); ++p)
    sizes.push_back(mesh.topology.polygon_offsets[p + 1] - mesh.topology.polygon_offsets[p]);
  pa_layer* layer = nullptr;
  EXPECT_EQ(
      pa_layer_create(mesh.topology.vertex_count, sizes.data(), static_cast<uint32_t>(sizes.size()),
                      mesh.topology.polygon_indices.data(), &layer),
      PA_OK);
  return layer;
}

const float* xyz(const std::vector<Vec3>& positions) {
  return &positions[0].x;
}

TEST(TransferAbi, MapsKeysReportsAndListsTheUnmatchedVertices) {
  const TestMesh old_mesh = pa::test::make_grid(3, 3, 1.0f);
  pa_layer* source = create(old_mesh);
  ASSERT_EQ(pa_layer_bind(source, xyz(old_mesh.positions)), PA_OK);
  const uint32_t vertices[] = {5};
  const float lifted[] = {old_mesh.positions[5].x, old_mesh.positions[5].y, 0.5f};
  ASSERT_EQ(pa_layer_set_displayed(source, 7, xyz(old_mesh.positions), 1, vertices, lifted), PA_OK);

  // The new mesh: the same grid plus one quad far away (4 new vertices, 16..19).
  TestMesh new_mesh = old_mesh;
  std::vector<uint32_t> sizes(old_mesh.topology.polygon_count(), 4);
  std::vector<uint32_t> indices = old_mesh.topology.polygon_indices;
  for (const Vec3 p : {Vec3(0, 0, 9), Vec3(1, 0, 9), Vec3(1, 1, 9), Vec3(0, 1, 9)})
    new_mesh.positions.push_back(p);
  indices.insert(indices.end(), {16, 17, 18, 19});
  sizes.push_back(4);
  new_mesh.topology = pa::mesh::make_topology(20, sizes, indices);
  pa_layer* target = create(new_mesh);

  pa_transfer_report report{};
  std::vector<uint32_t> unmatched(20, 99);
  ASSERT_EQ(pa_layer_transfer(source, xyz(old_mesh.positions), target, xyz(new_mesh.positions),
                              -1.0, &report, unmatched.data()),
            PA_OK)
      << pa_layer_last_error(target);
  EXPECT_EQ(report.vertex_count, 20u);
  EXPECT_EQ(report.matched, 16u);
  EXPECT_EQ(report.unmatched, 4u);
  EXPECT_EQ(report.keys, 1u);
  EXPECT_EQ(report.degenerate_triangles, 0u);
  EXPECT_NEAR(report.tolerance, 0.01 * std::sqrt(18.0), 1e-9);  // 1% of the 3 x 3 diagonal
  EXPECT_EQ(report.max_distance, 0.0);
  EXPECT_EQ(unmatched[0], 16u);
  EXPECT_EQ(unmatched[3], 19u);
  EXPECT_EQ(unmatched[4], 99u);  // nothing written past the count

  uint32_t keys = 0, entries = 0;
  int32_t frame = 0;
  ASSERT_EQ(pa_layer_key_count(target, &keys), PA_OK);
  ASSERT_EQ(keys, 1u);
  ASSERT_EQ(pa_layer_key_info(target, 0, &frame, &entries), PA_OK);
  EXPECT_EQ(frame, 7);
  EXPECT_EQ(entries, 1u);  // vertex 5 only: its neighbours' closest points are themselves
  ASSERT_EQ(pa_layer_bind(target, xyz(new_mesh.positions)), PA_OK);
  std::vector<Vec3> out(20);
  ASSERT_EQ(pa_layer_evaluate(target, 7.0, xyz(new_mesh.positions), &out[0].x), PA_OK);
  EXPECT_NEAR(out[5].z, 0.5f, 1e-6f);
  EXPECT_EQ(out[16].z, 9.0f);

  // Refusals: a NaN tolerance, one layer as both, null pointers.
  EXPECT_EQ(pa_layer_transfer(source, xyz(old_mesh.positions), target, xyz(new_mesh.positions),
                              std::nan(""), &report, nullptr),
            PA_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(pa_layer_last_error(target)).find("NaN"), std::string::npos);
  EXPECT_EQ(pa_layer_transfer(target, xyz(new_mesh.positions), target, xyz(new_mesh.positions),
                              -1.0, &report, nullptr),
            PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(
      pa_layer_transfer(source, nullptr, target, xyz(new_mesh.positions), -1.0, &report, nullptr),
      PA_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(pa_layer_last_error(target)).find("source_rest_xyz"), std::string::npos);
  EXPECT_EQ(pa_layer_transfer(source, xyz(old_mesh.positions), nullptr, xyz(new_mesh.positions),
                              -1.0, &report, nullptr),
            PA_ERROR_INVALID_ARGUMENT);
  pa_layer_destroy(source);
  pa_layer_destroy(target);
}

}  // namespace
