// Grids for the picker tests, on top of pa_test_support's make_grid: nx x ny *vertices*
// (vertex (i, j) = index j * nx + i) at origin + (i, j, 0) * spacing. Quads (i,j) (i+1,j)
// (i+1,j+1) (i,j+1), so the fan triangles are (i,j)(i+1,j)(i+1,j+1) and (i,j)(i+1,j+1)(i,j+1):
// the diagonal runs from (i,j) to (i+1,j+1) and every triangle faces +z. With `as_triangles`
// the mesh is made of those triangles instead of quads (then the diagonals are edges too).
// Also the camera the picker and brush tests look at such a grid with.
#pragma once

#include <cstdint>
#include <vector>

#include <pointanim/mesh.hpp>
#include <pointanim/picker.hpp>

#include "test_meshes.hpp"
#include "views.hpp"

namespace pa::picker::test {

struct GridMesh {
  uint32_t nx = 0, ny = 0;
  mesh::Topology topology;
  std::vector<glm::vec3> positions;
  uint32_t index(uint32_t i, uint32_t j) const { return j * nx + i; }
};

inline GridMesh make_grid(uint32_t nx, uint32_t ny, float spacing = 1.0f,
                          glm::vec3 origin = glm::vec3(0.0f), bool as_triangles = false) {
  pa::test::TestMesh cells = pa::test::make_grid(
      nx - 1, ny - 1, spacing, as_triangles ? pa::test::Faces::triangles : pa::test::Faces::quads);
  GridMesh grid;
  grid.nx = nx;
  grid.ny = ny;
  grid.topology = std::move(cells.topology);
  grid.positions = std::move(cells.positions);
  for (glm::vec3& p : grid.positions)
    p += origin;
  return grid;
}

// Looking straight down at the 5 x 5 unit grid's centre vertex (2, 2) (tests/support/views.hpp).
inline View top_camera() {
  return pa::test::top_view();
}

// Deterministic pseudo-random numbers in [0, 1) (no dependence on the standard library's
// distributions, whose output differs between implementations).
struct Lcg {
  uint64_t state;
  explicit Lcg(uint64_t seed) : state(seed) {}
  double next() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * (1.0 / 9007199254740992.0);
  }
};

}  // namespace pa::picker::test
