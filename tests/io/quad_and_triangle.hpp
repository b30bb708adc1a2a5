// The static mesh that the OBJ and PLY tests each write in their own format: a unit quad
// (0 0 0) (1 0 0) (1 1 0) (0 1 0) and the triangle 1 4 2 with a fifth vertex (2, 0.5, -0.15), so
// that both loaders are held to the same Scene.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <gtest/gtest.h>

#include <pointanim/io.hpp>

namespace pa::io::test {

// What load_scene must return for the quad and the triangle read from `path`.
inline void expect_quad_and_triangle(const Scene& scene, const std::filesystem::path& path) {
  EXPECT_TRUE(scene.is_static());
  EXPECT_EQ(scene.source, path.string());
  EXPECT_EQ(scene.vertex_count, 5u);
  EXPECT_EQ(scene.rest_positions[4], Vec3(2.0f, 0.5f, -0.15f));
  EXPECT_EQ(scene.polygon_sizes, (std::vector<uint32_t>{4, 3}));
  EXPECT_EQ(scene.polygon_indices, (std::vector<uint32_t>{0, 1, 2, 3, 1, 4, 2}));
  EXPECT_EQ(scene.triangle_count, 3u);  // the quad counts as 2
}

}  // namespace pa::io::test
