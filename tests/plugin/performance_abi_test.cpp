// The ABI calls added for performance work: pa_set_thread_count / pa_thread_count (a task arena
// around every call; the same bits with any count) and pa_layer_memory (bytes by kind).
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/info.h>

#include <pointanim/pointanim.h>

#include "test_meshes.hpp"

namespace {

struct Mesh {
  pa::test::TestMesh mesh = pa::test::make_tube(80, 48, 0.5f, 4.0f);
  std::vector<uint32_t> sizes = std::vector<uint32_t>(mesh.topology.polygon_count(), 4);
  const float* rest() const { return &mesh.positions[0].x; }
};

pa_layer* make_layer(const Mesh& m) {
  pa_layer* layer = nullptr;
  EXPECT_EQ(pa_layer_create(m.mesh.topology.vertex_count, m.sizes.data(),
                            static_cast<uint32_t>(m.sizes.size()),
                            m.mesh.topology.polygon_indices.data(), &layer),
            PA_OK);
  EXPECT_EQ(pa_layer_bind(layer, m.rest()), PA_OK);
  return layer;
}

// A dense key at frame 0 and a patch at frame 10: frame 4.5 merges them.
void add_keys(pa_layer* layer, const Mesh& m) {
  const uint32_t n = m.mesh.topology.vertex_count;
  std::vector<uint32_t> all(n);
  std::vector<float> moved(3 * n);
  for (uint32_t v = 0; v < n; ++v) {
    all[v] = v;
    moved[3 * v] = m.mesh.positions[v].x + 0.01f;
    moved[3 * v + 1] = m.mesh.positions[v].y;
    moved[3 * v + 2] = m.mesh.positions[v].z - 0.02f;
  }
  ASSERT_EQ(pa_layer_set_displayed(layer, 0, m.rest(), n, all.data(), moved.data()), PA_OK);
  ASSERT_EQ(
      pa_layer_set_displayed(layer, 10, m.rest(), 100, all.data() + 1000, moved.data() + 3000),
      PA_OK);
}

TEST(PerformanceAbi, ThreadCountIsSetReadAndChangesNoBit) {
  const Mesh m;
  pa_layer* layer = make_layer(m);
  add_keys(layer, m);
  const uint32_t n = m.mesh.topology.vertex_count;
  std::vector<std::vector<float>> results;
  for (const uint32_t threads : {1u, 2u, 0u}) {
    ASSERT_EQ(pa_set_thread_count(threads), PA_OK);
    const uint32_t expected =
        threads == 0 ? static_cast<uint32_t>(tbb::info::default_concurrency()) : threads;
    EXPECT_EQ(pa_thread_count(), expected);
    std::vector<float> out(3 * n);
    ASSERT_EQ(pa_layer_evaluate(layer, 4.5, m.rest(), out.data()), PA_OK);
    results.push_back(out);
  }
  for (size_t i = 1; i < results.size(); ++i) {
    EXPECT_EQ(std::memcmp(results[0].data(), results[i].data(), results[0].size() * 4), 0) << i;
  }
  // A count that is a typo is refused and leaves the setting as it was.
  ASSERT_EQ(pa_set_thread_count(2), PA_OK);
  EXPECT_EQ(pa_set_thread_count(5000), PA_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(pa_last_error()).find("5000"), std::string::npos) << pa_last_error();
  EXPECT_EQ(pa_thread_count(), 2u);
  // Errors inside the arena still come back as statuses with the layer's message.
  EXPECT_EQ(pa_layer_evaluate(layer, 1.0, nullptr, results[0].data()), PA_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(pa_layer_last_error(layer)).find("skinned_xyz"), std::string::npos);
  ASSERT_EQ(pa_set_thread_count(0), PA_OK);
  pa_layer_destroy(layer);
}

TEST(PerformanceAbi, LayerMemoryReportsEachKind) {
  const Mesh m;
  pa_layer* layer = make_layer(m);
  uint64_t bind = 0, scratch = 0, keys = 0, history = 0;
  ASSERT_EQ(pa_layer_memory(layer, &bind, &scratch, &keys, &history), PA_OK);
  const uint32_t n = m.mesh.topology.vertex_count;
  // At least the two anchors (24 B each) and the two CSR offset arrays (4 B each) per vertex.
  EXPECT_GE(bind, uint64_t{n} * 56);
  EXPECT_EQ(keys, 0u);
  EXPECT_EQ(history, 0u);
  add_keys(layer, m);
  std::vector<float> out(3 * n);
  ASSERT_EQ(pa_layer_evaluate(layer, 4.5, m.rest(), out.data()), PA_OK);
  ASSERT_EQ(pa_layer_memory(layer, nullptr, &scratch, &keys, nullptr), PA_OK);
  EXPECT_GE(keys, uint64_t{n} * 16 + 100 * 16);  // every vertex at key 0, 100 more at key 10
  EXPECT_GE(scratch, uint64_t{n} * 24);          // the two relax buffers at least
  ASSERT_EQ(pa_layer_memory(layer, nullptr, nullptr, nullptr, &history), PA_OK);
  EXPECT_GT(history, 0u);
  EXPECT_EQ(pa_layer_memory(nullptr, &bind, nullptr, nullptr, nullptr), PA_ERROR_INVALID_ARGUMENT);
  pa_layer_destroy(layer);
}

}  // namespace
