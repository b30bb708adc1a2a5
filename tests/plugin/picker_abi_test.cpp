// The picker half of the C ABI, driven exactly as a host does: pa_picker_* on a grid, argument
// validation and state errors as status codes, and pa_layer_apply_stroke into a real pa_layer.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <pointanim/pointanim.h>

#include "test_meshes.hpp"

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// A 5 x 5 vertex unit grid (4 x 4 quads) as flat host buffers.
struct HostMesh {
  uint32_t vertex_count = 0;
  std::vector<uint32_t> sizes;
  std::vector<uint32_t> indices;
  std::vector<float> xyz;
  uint32_t index(uint32_t i, uint32_t j) const { return j * 5 + i; }
};

HostMesh grid_mesh(uint32_t cells = 4) {
  const pa::test::TestMesh grid = pa::test::make_grid(cells, cells, 1.0f);
  HostMesh mesh;
  mesh.vertex_count = grid.topology.vertex_count;
  for (uint32_t p = 0; p < grid.topology.polygon_count(); ++p) {
    mesh.sizes.push_back(grid.topology.polygon_offsets[p + 1] - grid.topology.polygon_offsets[p]);
  }
  mesh.indices = grid.topology.polygon_indices;
  for (const auto& p : grid.positions)
    mesh.xyz.insert(mesh.xyz.end(), {p.x, p.y, p.z});
  return mesh;
}

class PickerAbi : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(
        pa_picker_create(mesh.vertex_count, mesh.sizes.data(),
                         static_cast<uint32_t>(mesh.sizes.size()), mesh.indices.data(), &picker),
        PA_OK)
        << pa_last_error();
  }
  void TearDown() override { pa_picker_destroy(picker); }

  // Looking straight down at the grid centre (2, 2): 5 px per world unit on z = 0.
  void top_camera() {
    const double eye[3] = {2, 2, 10}, target[3] = {2, 2, 0}, up[3] = {0, 1, 0};
    ASSERT_EQ(pa_picker_set_camera(picker, eye, target, up, 90.0, 100, 100), PA_OK)
        << pa_picker_last_error(picker);
  }
  void flat_mesh() {
    ASSERT_EQ(pa_picker_set_mesh(picker, mesh.xyz.data(), mesh.xyz.data()), PA_OK)
        << pa_picker_last_error(picker);
  }
  std::string error() const { return pa_picker_last_error(picker); }

  HostMesh mesh = grid_mesh();
  pa_picker* picker = nullptr;
};

TEST_F(PickerAbi, RayMatchesTheSpecExample) {
  // click-session-v1 examples/arm_rigid_three_keys: camera and expected "rays".
  const double eye[3] = {0.8, 0.6, 4.5}, target[3] = {1.0, 0.1, 0.0}, up[3] = {0, 1, 0};
  ASSERT_EQ(pa_picker_set_camera(picker, eye, target, up, 35.0, 800, 600), PA_OK);
  struct Expected {
    double x, y, direction[3];
  };
  const Expected expected[] = {
      {0, 0, {-0.3313451216724359, 0.17974333313263774, -0.9262303949548666}},
      {400, 300, {0.044129578164068775, -0.11032394541017197, -0.9929155086915477}},
      {799.5, 123.25, {0.4221314639408273, 0.0675282171061233, -0.9040160214540682}}};
  for (const Expected& e : expected) {
    double direction[3] = {0, 0, 0};
    ASSERT_EQ(pa_picker_ray(picker, e.x, e.y, direction), PA_OK) << error();
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(direction[k], e.direction[k], 1e-9);
  }
}

TEST_F(PickerAbi, CameraArgumentsAreValidated) {
  const double eye[3] = {2, 2, 10}, target[3] = {2, 2, 0}, up[3] = {0, 1, 0};
  const double bad[3] = {2, kNan, 10};
  EXPECT_EQ(pa_picker_set_camera(picker, nullptr, target, up, 50, 10, 10),
            PA_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(error().find("eye"), std::string::npos) << error();
  EXPECT_EQ(pa_picker_set_camera(picker, eye, nullptr, up, 50, 10, 10), PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pa_picker_set_camera(picker, eye, target, nullptr, 50, 10, 10),
            PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pa_picker_set_camera(picker, bad, target, up, 50, 10, 10), PA_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(error().find("eye[1]"), std::string::npos) << error();
  for (double fov : {0.0, 180.0, -5.0, 200.0, kNan, std::numeric_limits<double>::infinity()}) {
    EXPECT_EQ(pa_picker_set_camera(picker, eye, target, up, fov, 10, 10), PA_ERROR_INVALID_ARGUMENT)
        << fov;
  }
  EXPECT_NE(error().find("fov_y_deg"), std::string::npos) << error();
  EXPECT_EQ(pa_picker_set_camera(picker, eye, target, up, 50, 0, 10), PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pa_picker_set_camera(picker, eye, target, up, 50, 10, 0), PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pa_picker_set_camera(picker, eye, eye, up, 50, 10, 10), PA_ERROR_INVALID_ARGUMENT);
  const double along[3] = {0, 0, -3};
  EXPECT_EQ(pa_picker_set_camera(picker, eye, target, along, 50, 10, 10),
            PA_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(error().find("parallel"), std::string::npos) << error();
  EXPECT_EQ(pa_picker_set_camera(picker, eye, target, up, 50, 10, 10), PA_OK);
  double direction[3];
  EXPECT_EQ(pa_picker_ray(picker, kNan, 1, direction), PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pa_picker_ray(picker, 1, 1, nullptr), PA_ERROR_INVALID_ARGUMENT);
}

TEST_F(PickerAbi, CreateAndMeshArgumentsAreValidated) {
  pa_picker* other = nullptr;
  EXPECT_EQ(
      pa_picker_create(mesh.vertex_count, mesh.sizes.data(), 16, mesh.indices.data(), nullptr),
      PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pa_picker_create(mesh.vertex_count, nullptr, 16, mesh.indices.data(), &other),
            PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(other, nullptr);
  EXPECT_EQ(pa_picker_create(10, mesh.sizes.data(), 16, mesh.indices.data(), &other),
            PA_ERROR_INVALID_ARGUMENT);  // indices up to 24 on 10 vertices
  EXPECT_EQ(other, nullptr);
  EXPECT_NE(std::string(pa_last_error()), "");

  EXPECT_EQ(pa_picker_set_mesh(picker, nullptr, mesh.xyz.data()), PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pa_picker_set_mesh(picker, mesh.xyz.data(), nullptr), PA_ERROR_INVALID_ARGUMENT);
  std::vector<float> broken = mesh.xyz;
  broken[3 * 7 + 2] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(pa_picker_set_mesh(picker, broken.data(), mesh.xyz.data()), PA_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(error().find("vertex 7"), std::string::npos) << error();

  EXPECT_EQ(pa_picker_set_mesh(nullptr, mesh.xyz.data(), mesh.xyz.data()),
            PA_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(pa_last_error()).find("picker"), std::string::npos);
  EXPECT_STRNE(pa_picker_last_error(nullptr), nullptr);
  pa_picker_destroy(nullptr);  // allowed
}

TEST_F(PickerAbi, PickFillsTheSurfacePoint) {
  top_camera();
  int hit = -1;
  pa_surface_point point{};
  EXPECT_EQ(pa_picker_pick(picker, 50, 50, &hit, &point), PA_ERROR_STATE);  // no mesh yet
  EXPECT_EQ(hit, 0);
  flat_mesh();
  // Pixel (57.5, 43.75) is world (3.5, 3.25, 0): inside cell (3, 3), upper-left triangle.
  ASSERT_EQ(pa_picker_pick(picker, 57.5, 43.75, &hit, &point), PA_OK) << error();
  ASSERT_EQ(hit, 1);
  EXPECT_NEAR(point.position[0], 3.5, 1e-5);
  EXPECT_NEAR(point.position[1], 3.25, 1e-5);
  EXPECT_NEAR(point.position[2], 0.0, 1e-6);
  EXPECT_NEAR(point.distance, std::sqrt(1.5 * 1.5 + 1.25 * 1.25 + 100.0), 1e-5);
  // Cell (3, 3) is polygon 15, fan triangles 30 = (a, b, c) and 31 = (a, c, d) with a = (3, 3);
  // (3.5, 3.25) lies below the diagonal, in triangle 30: u = 0.25, v = 0.25 from
  // p = (1 - u - v) a + u b + v c with b = (4, 3), c = (4, 4).
  EXPECT_EQ(point.triangle, 30u);
  EXPECT_NEAR(point.u, 0.25, 1e-5);
  EXPECT_NEAR(point.v, 0.25, 1e-5);
  EXPECT_EQ(point.nearest_vertex, mesh.index(3, 3));
  ASSERT_EQ(pa_picker_pick(picker, 1, 1, &hit, &point), PA_OK);
  EXPECT_EQ(hit, 0);
  EXPECT_EQ(pa_picker_pick(picker, kNan, 1, &hit, &point), PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pa_picker_pick(picker, 1, 1, nullptr, &point), PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pa_picker_pick(picker, 1, 1, &hit, nullptr), PA_ERROR_INVALID_ARGUMENT);
}

TEST_F(PickerAbi, BrushArgumentsAreValidated) {
  EXPECT_EQ(pa_picker_set_brush(picker, PA_TOOL_MOVE, 0.0, 1.0, PA_FALLOFF_SMOOTH),
            PA_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(error().find("radius"), std::string::npos) << error();
  EXPECT_EQ(pa_picker_set_brush(picker, PA_TOOL_MOVE, -1.0, 1.0, PA_FALLOFF_SMOOTH),
            PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pa_picker_set_brush(picker, PA_TOOL_MOVE, kNan, 1.0, PA_FALLOFF_SMOOTH),
            PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pa_picker_set_brush(picker, PA_TOOL_MOVE, 1.0, kNan, PA_FALLOFF_SMOOTH),
            PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pa_picker_set_brush(picker, static_cast<pa_tool>(6), 1.0, 1.0, PA_FALLOFF_SMOOTH),
            PA_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(error().find("tool 6"), std::string::npos) << error();
  EXPECT_EQ(pa_picker_set_brush(picker, static_cast<pa_tool>(-1), 1.0, 1.0, PA_FALLOFF_SMOOTH),
            PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pa_picker_set_brush(picker, PA_TOOL_ERASE, 1.0, 1.0, static_cast<pa_falloff>(9)),
            PA_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(error().find("falloff 9"), std::string::npos) << error();
  EXPECT_EQ(pa_picker_set_brush(picker, PA_TOOL_INFLATE, 0.5, -2.0, PA_FALLOFF_SPHERE), PA_OK);
}

TEST_F(PickerAbi, StrokeStateErrors) {
  top_camera();
  int hit = -1;
  pa_surface_point point{};
  EXPECT_EQ(pa_picker_press(picker, 50, 50, &hit, &point), PA_ERROR_STATE);  // no mesh
  flat_mesh();
  EXPECT_EQ(pa_picker_drag(picker, 50, 50), PA_ERROR_STATE);
  EXPECT_NE(error().find("without a press"), std::string::npos) << error();
  EXPECT_EQ(pa_picker_release(picker, 50, 50), PA_ERROR_STATE);
  // A press that misses starts nothing.
  ASSERT_EQ(pa_picker_press(picker, 1, 1, &hit, &point), PA_OK);
  EXPECT_EQ(hit, 0);
  EXPECT_EQ(pa_picker_drag(picker, 50, 50), PA_ERROR_STATE);
  EXPECT_EQ(pa_picker_release(picker, 50, 50), PA_ERROR_STATE);
  // A press inside a stroke is refused and leaves the stroke alone.
  ASSERT_EQ(pa_picker_press(picker, 50, 50, &hit, &point), PA_OK);
  ASSERT_EQ(hit, 1);
  EXPECT_EQ(pa_picker_press(picker, 50, 50, &hit, &point), PA_ERROR_STATE);
  EXPECT_EQ(pa_picker_drag(picker, kNan, 50), PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pa_picker_release(picker, 55, 50), PA_OK) << error();
  EXPECT_EQ(pa_picker_release(picker, 55, 50), PA_ERROR_STATE);
}

// Linear falloff, radius 1.5, press (2, 2), drag to 2.5 then release at 3 in x: nine vertices,
// centre weight 1, axis neighbours 1/3 (hand computed, as in the picker's own tests).
TEST_F(PickerAbi, ResultsOfDragAndRelease) {
  top_camera();
  flat_mesh();
  ASSERT_EQ(pa_picker_set_brush(picker, PA_TOOL_MOVE, 1.5, 1.0, PA_FALLOFF_LINEAR), PA_OK);
  uint32_t count = 99;
  ASSERT_EQ(pa_picker_result_count(picker, &count), PA_OK);
  EXPECT_EQ(count, 0u);
  int hit = 0;
  pa_surface_point point{};
  ASSERT_EQ(pa_picker_press(picker, 50, 50, &hit, &point), PA_OK);
  ASSERT_EQ(hit, 1);
  EXPECT_NEAR(point.position[0], 2.0, 1e-5);
  EXPECT_NEAR(point.position[1], 2.0, 1e-5);

  ASSERT_EQ(pa_picker_drag(picker, 52.5, 50), PA_OK) << error();
  ASSERT_EQ(pa_picker_result_count(picker, &count), PA_OK);
  ASSERT_EQ(count, 9u);
  std::vector<uint32_t> vertices(count);
  std::vector<float> xyz(3 * count);
  ASSERT_EQ(pa_picker_result_get(picker, vertices.data(), xyz.data()), PA_OK);
  const std::vector<uint32_t> expected = {6, 7, 8, 11, 12, 13, 16, 17, 18};
  EXPECT_EQ(vertices, expected);
  EXPECT_NEAR(xyz[3 * 4 + 0], 2.5, 1e-5);  // vertex 12, the centre

  ASSERT_EQ(pa_picker_release(picker, 55, 50), PA_OK) << error();
  ASSERT_EQ(pa_picker_result_get(picker, vertices.data(), xyz.data()), PA_OK);
  EXPECT_EQ(vertices, expected);
  EXPECT_NEAR(xyz[3 * 4 + 0], 3.0, 1e-5);
  EXPECT_NEAR(xyz[3 * 4 + 1], 2.0, 1e-5);
  EXPECT_NEAR(xyz[3 * 5 + 0], 3.0 + 1.0 / 3.0, 1e-5);  // vertex 13 at (3, 2)
  EXPECT_NEAR(xyz[3 * 1 + 1], 1.0, 1e-5);              // vertex 7 at (2, 1)
  EXPECT_NEAR(xyz[3 * 1 + 0], 2.0 + 1.0 / 3.0, 1e-5);
  EXPECT_EQ(pa_picker_result_get(picker, nullptr, xyz.data()), PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pa_picker_result_get(picker, vertices.data(), nullptr), PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pa_picker_result_count(picker, nullptr), PA_ERROR_INVALID_ARGUMENT);
}

// The released stroke becomes a key: evaluating the layer at that frame shows exactly the
// stroke's positions on the touched vertices and the skinned mesh everywhere else.
TEST_F(PickerAbi, ApplyStrokeCommitsTheReleasedResultIntoALayer) {
  pa_layer* layer = nullptr;
  ASSERT_EQ(pa_layer_create(mesh.vertex_count, mesh.sizes.data(),
                            static_cast<uint32_t>(mesh.sizes.size()), mesh.indices.data(), &layer),
            PA_OK)
      << pa_last_error();
  ASSERT_EQ(pa_layer_bind(layer, mesh.xyz.data()), PA_OK) << pa_layer_last_error(layer);
  top_camera();
  flat_mesh();
  ASSERT_EQ(pa_picker_set_brush(picker, PA_TOOL_MOVE, 1.5, 1.0, PA_FALLOFF_LINEAR), PA_OK);

  EXPECT_EQ(pa_layer_apply_stroke(layer, picker, 3, mesh.xyz.data()), PA_ERROR_STATE);
  EXPECT_NE(std::string(pa_layer_last_error(layer)).find("release"), std::string::npos);
  int hit = 0;
  pa_surface_point point{};
  ASSERT_EQ(pa_picker_press(picker, 50, 50, &hit, &point), PA_OK);
  ASSERT_EQ(hit, 1);
  ASSERT_EQ(pa_picker_drag(picker, 53, 47), PA_OK);
  EXPECT_EQ(pa_layer_apply_stroke(layer, picker, 3, mesh.xyz.data()), PA_ERROR_STATE);  // preview
  ASSERT_EQ(pa_picker_release(picker, 55, 45), PA_OK);
  EXPECT_EQ(pa_layer_apply_stroke(nullptr, picker, 3, mesh.xyz.data()), PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pa_layer_apply_stroke(layer, nullptr, 3, mesh.xyz.data()), PA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pa_layer_apply_stroke(layer, picker, 3, nullptr), PA_ERROR_INVALID_ARGUMENT);
  ASSERT_EQ(pa_layer_apply_stroke(layer, picker, 3, mesh.xyz.data()), PA_OK)
      << pa_layer_last_error(layer);

  uint32_t keys = 0;
  ASSERT_EQ(pa_layer_key_count(layer, &keys), PA_OK);
  EXPECT_EQ(keys, 1u);
  int32_t key_frame = -1;
  uint32_t key_vertices = 0;
  ASSERT_EQ(pa_layer_key_info(layer, 0, &key_frame, &key_vertices), PA_OK);
  EXPECT_EQ(key_frame, 3);

  uint32_t count = 0;
  ASSERT_EQ(pa_picker_result_count(picker, &count), PA_OK);
  ASSERT_EQ(count, 9u);
  std::vector<uint32_t> vertices(count);
  std::vector<float> stroke_xyz(3 * count);
  ASSERT_EQ(pa_picker_result_get(picker, vertices.data(), stroke_xyz.data()), PA_OK);
  std::vector<float> displayed(mesh.xyz.size());
  ASSERT_EQ(pa_layer_evaluate(layer, 3.0, mesh.xyz.data(), displayed.data()), PA_OK);
  std::vector<float> expected = mesh.xyz;
  for (uint32_t i = 0; i < count; ++i) {
    for (int k = 0; k < 3; ++k)
      expected[3 * vertices[i] + k] = stroke_xyz[3 * i + k];
  }
  for (size_t k = 0; k < expected.size(); ++k)
    EXPECT_NEAR(displayed[k], expected[k], 1e-5) << k;
  EXPECT_NEAR(displayed[3 * 12 + 0], 3.0, 1e-5);  // the centre went to Q = (3, 3, 0)
  EXPECT_NEAR(displayed[3 * 12 + 1], 3.0, 1e-5);

  // A picker on another mesh cannot write into this layer.
  const HostMesh bigger = grid_mesh(5);
  pa_picker* other = nullptr;
  ASSERT_EQ(
      pa_picker_create(bigger.vertex_count, bigger.sizes.data(),
                       static_cast<uint32_t>(bigger.sizes.size()), bigger.indices.data(), &other),
      PA_OK);
  EXPECT_EQ(pa_layer_apply_stroke(layer, other, 3, mesh.xyz.data()), PA_ERROR_TOPOLOGY_MISMATCH);
  pa_picker_destroy(other);
  pa_layer_destroy(layer);
}

}  // namespace
