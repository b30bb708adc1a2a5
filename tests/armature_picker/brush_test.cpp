// Brush falloffs and the four tools, against hand-computed values on small grids.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include <pointanim/picker.hpp>

#include "grid_mesh.hpp"
#include "views.hpp"

namespace pa::picker {
namespace {

using test::GridMesh;
using test::make_grid;
using test::top_camera;

std::map<uint32_t, Vec3> by_vertex(const StrokeResult& result) {
  EXPECT_EQ(result.vertices.size(), result.displayed.size());
  EXPECT_TRUE(std::is_sorted(result.vertices.begin(), result.vertices.end()));
  EXPECT_EQ(std::adjacent_find(result.vertices.begin(), result.vertices.end()),
            result.vertices.end());
  std::map<uint32_t, Vec3> out;
  for (size_t i = 0; i < result.vertices.size(); ++i)
    out[result.vertices[i]] = result.displayed[i];
  return out;
}

void expect_near(const Vec3& actual, const DVec3& expected, double tolerance = 2e-6) {
  EXPECT_NEAR(actual.x, expected.x, tolerance);
  EXPECT_NEAR(actual.y, expected.y, tolerance);
  EXPECT_NEAR(actual.z, expected.z, tolerance);
}

TEST(Falloff, ValuesAtZeroHalfAndOne) {
  EXPECT_DOUBLE_EQ(falloff_value(Falloff::smooth, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(falloff_value(Falloff::smooth, 0.5), 0.5);  // 1 - 3/4 + 2/8
  EXPECT_DOUBLE_EQ(falloff_value(Falloff::smooth, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(falloff_value(Falloff::linear, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(falloff_value(Falloff::linear, 0.5), 0.5);
  EXPECT_DOUBLE_EQ(falloff_value(Falloff::linear, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(falloff_value(Falloff::constant, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(falloff_value(Falloff::constant, 0.5), 1.0);
  EXPECT_DOUBLE_EQ(falloff_value(Falloff::constant, 1.0), 0.0);  // t >= 1 is untouched
  EXPECT_DOUBLE_EQ(falloff_value(Falloff::sphere, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(falloff_value(Falloff::sphere, 0.5), std::sqrt(0.75));
  EXPECT_DOUBLE_EQ(falloff_value(Falloff::sphere, 1.0), 0.0);
}

TEST(Falloff, SmoothAtOtherPointsAndOutsideTheBrush) {
  EXPECT_DOUBLE_EQ(falloff_value(Falloff::smooth, 0.25), 1.0 - 3.0 / 16 + 2.0 / 64);
  EXPECT_DOUBLE_EQ(falloff_value(Falloff::linear, 0.75), 0.25);
  for (Falloff f : {Falloff::smooth, Falloff::linear, Falloff::constant, Falloff::sphere}) {
    EXPECT_EQ(falloff_value(f, 1.5), 0.0);
    EXPECT_EQ(falloff_value(f, -0.1), 0.0);
    EXPECT_EQ(falloff_value(f, std::numeric_limits<double>::quiet_NaN()), 0.0);
    EXPECT_GT(falloff_value(f, 0.999), 0.0);  // strictly inside the brush stays touched
  }
}

TEST(BrushNames, ParseTheSpecNamesOnly) {
  EXPECT_EQ(parse_tool("move"), Tool::move);
  EXPECT_EQ(parse_tool("smooth"), Tool::smooth);
  EXPECT_EQ(parse_tool("inflate"), Tool::inflate);
  EXPECT_EQ(parse_tool("erase"), Tool::erase);
  EXPECT_EQ(parse_tool("mask"), Tool::mask);
  EXPECT_EQ(parse_tool("unmask"), Tool::unmask);
  EXPECT_FALSE(parse_tool("Move").has_value());
  EXPECT_FALSE(parse_tool("").has_value());
  EXPECT_EQ(parse_falloff("smooth"), Falloff::smooth);
  EXPECT_EQ(parse_falloff("linear"), Falloff::linear);
  EXPECT_EQ(parse_falloff("constant"), Falloff::constant);
  EXPECT_EQ(parse_falloff("sphere"), Falloff::sphere);
  EXPECT_FALSE(parse_falloff("gauss").has_value());
}

TEST(ValidateBrush, RefusesBadRadiusStrengthAndEnums) {
  EXPECT_NO_THROW(validate_brush(Brush{}));
  EXPECT_NO_THROW(validate_brush(Brush{Tool::inflate, 2.0, -0.5, Falloff::sphere}));
  EXPECT_THROW(validate_brush(Brush{Tool::move, 0.0, 1.0, Falloff::smooth}), std::invalid_argument);
  EXPECT_THROW(validate_brush(Brush{Tool::move, -1.0, 1.0, Falloff::smooth}),
               std::invalid_argument);
  EXPECT_THROW(validate_brush(Brush{Tool::move, std::numeric_limits<double>::infinity(), 1.0,
                                    Falloff::smooth}),
               std::invalid_argument);
  EXPECT_THROW(validate_brush(Brush{Tool::move, 1.0, std::numeric_limits<double>::quiet_NaN(),
                                    Falloff::smooth}),
               std::invalid_argument);
  EXPECT_THROW(validate_brush(Brush{static_cast<Tool>(6), 1.0, 1.0, Falloff::smooth}),
               std::invalid_argument);
  EXPECT_THROW(validate_brush(Brush{Tool::move, 1.0, 1.0, static_cast<Falloff>(7)}),
               std::invalid_argument);
  Picker picker(make_grid(3, 3).topology);
  EXPECT_THROW(picker.set_brush(Brush{Tool::move, 0.0, 1.0, Falloff::smooth}),
               std::invalid_argument);
}

class BrushOnGrid : public ::testing::Test {
 protected:
  BrushOnGrid() : grid(make_grid(5, 5)), picker(grid.topology) { picker.set_camera(top_camera()); }
  void stroke_setup(const Brush& brush, std::span<const Vec3> displayed,
                    std::span<const Vec3> skinned) {
    picker.set_mesh(displayed, skinned);
    picker.set_brush(brush);
  }
  uint32_t at(uint32_t i, uint32_t j) const { return grid.index(i, j); }
  GridMesh grid;
  Picker picker;
};

// Linear falloff, radius 1.5, press on (2, 2), release 5 px to the right: delta = (1, 0, 0).
// Weights: centre 1, axis neighbours 1 - 1/1.5 = 1/3, diagonal ones 1 - sqrt(2)/1.5.
TEST_F(BrushOnGrid, MoveHandComputed) {
  stroke_setup(Brush{Tool::move, 1.5, 1.0, Falloff::linear}, grid.positions, grid.positions);
  const auto hit = picker.press(50, 50);
  ASSERT_TRUE(hit.has_value());
  expect_near(hit->position, {2, 2, 0});
  const auto moved = by_vertex(picker.release(55, 50));
  ASSERT_EQ(moved.size(), 9u);
  const double axis = 1.0 / 3.0;
  const double diagonal = 1.0 - std::sqrt(2.0) / 1.5;
  expect_near(moved.at(at(2, 2)), {3, 2, 0});
  expect_near(moved.at(at(1, 2)), {1 + axis, 2, 0});
  expect_near(moved.at(at(3, 2)), {3 + axis, 2, 0});
  expect_near(moved.at(at(2, 1)), {2 + axis, 1, 0});
  expect_near(moved.at(at(2, 3)), {2 + axis, 3, 0});
  expect_near(moved.at(at(1, 1)), {1 + diagonal, 1, 0});
  expect_near(moved.at(at(3, 3)), {3 + diagonal, 3, 0});
  expect_near(moved.at(at(1, 3)), {1 + diagonal, 3, 0});
  expect_near(moved.at(at(3, 1)), {3 + diagonal, 1, 0});
  EXPECT_FALSE(picker.in_stroke());
}

TEST_F(BrushOnGrid, DragIsAPreviewThatDoesNotAccumulate) {
  stroke_setup(Brush{Tool::move, 1.5, 1.0, Falloff::linear}, grid.positions, grid.positions);
  ASSERT_TRUE(picker.press(50, 50).has_value());
  expect_near(by_vertex(picker.drag(52.5, 50)).at(at(2, 2)), {2.5, 2, 0});
  expect_near(by_vertex(picker.drag(50, 45)).at(at(2, 2)), {2, 3, 0});  // y down = world +y
  EXPECT_TRUE(picker.in_stroke());
  const StrokeResult preview = picker.drag(55, 50);
  const StrokeResult final_result = picker.release(55, 50);
  EXPECT_EQ(preview.vertices, final_result.vertices);
  EXPECT_EQ(preview.displayed, final_result.displayed);
  expect_near(by_vertex(final_result).at(at(2, 2)), {3, 2, 0});
}

// An oblique camera: every vertex at weight 1 (constant falloff) moves by exactly
// delta = Q - P, with Q on the release ray and in the plane through P perpendicular to f.
TEST_F(BrushOnGrid, MoveAtWeightOneMovesByExactlyDelta) {
  const View view = pa::test::perspective_view({5.5, -3.25, 7.0}, {2.1, 1.9, 0.0}, {0.2, 1.0, 0.1},
                                               40.0, 640, 480);
  picker.set_camera(view);
  stroke_setup(Brush{Tool::move, 1.2, 1.0, Falloff::constant}, grid.positions, grid.positions);
  const auto hit = picker.press(331.0, 247.5);
  ASSERT_TRUE(hit.has_value());
  const StrokeResult result = picker.release(402.25, 190.0);
  ASSERT_FALSE(result.vertices.empty());
  EXPECT_EQ(result.fallback_count, 0u);

  const DVec3 p(hit->position);
  const DVec3 f = camera::forward(view.camera);
  const Ray ray = camera::view_ray(view, 402.25, 190.0);
  const double s = glm::dot(p - ray.origin, f) / glm::dot(ray.direction, f);
  const DVec3 delta = ray.origin + s * ray.direction - p;
  EXPECT_GT(glm::length(delta), 0.5);  // the stroke really moves something
  EXPECT_NEAR(glm::dot(delta, f), 0.0, 1e-12);
  for (size_t i = 0; i < result.vertices.size(); ++i) {
    const DVec3 grabbed(grid.positions[result.vertices[i]]);
    expect_near(result.displayed[i], grabbed + delta, 1e-5);
    EXPECT_LT(glm::length(grabbed - p), 1.2);
  }
}

// Triangle grid, centre vertex lifted to z = 1; press straight onto it (P = (2, 2, 1));
// constant falloff with strength 0.5 and radius 1.5 touches the centre (d = 0) and its axis
// neighbours (d = sqrt 2), not the diagonal ones (d = sqrt 3). Ring means: the centre's six
// neighbours lie at z = 0 symmetrically around it, so its mean is (2, 2, 0); an axis
// neighbour's six-vertex ring holds the centre once and is otherwise symmetric about it, so
// its mean is its own position raised by 1/6.
TEST(BrushSmooth, HandComputedOnATriangleGrid) {
  const GridMesh grid = make_grid(5, 5, 1.0f, glm::vec3(0.0f), true);
  Picker picker(grid.topology);
  picker.set_camera(top_camera());
  std::vector<Vec3> lifted = grid.positions;
  lifted[grid.index(2, 2)].z = 1.0f;
  picker.set_mesh(lifted, grid.positions);
  picker.set_brush(Brush{Tool::smooth, 1.5, 0.5, Falloff::constant});
  const auto hit = picker.press(50, 50);
  ASSERT_TRUE(hit.has_value());
  expect_near(hit->position, {2, 2, 1});
  const StrokeResult result = picker.release(80, 10);  // smooth ignores the release point
  const auto moved = by_vertex(result);
  ASSERT_EQ(moved.size(), 5u);
  EXPECT_EQ(result.fallback_count, 0u);
  expect_near(moved.at(grid.index(2, 2)), {2, 2, 0.5});
  expect_near(moved.at(grid.index(1, 2)), {1, 2, 1.0 / 12});
  expect_near(moved.at(grid.index(3, 2)), {3, 2, 1.0 / 12});
  expect_near(moved.at(grid.index(2, 1)), {2, 1, 1.0 / 12});
  expect_near(moved.at(grid.index(2, 3)), {2, 3, 1.0 / 12});
}

// On any mesh the target is the mean of mesh::Adjacency's 1-ring (one pass, on the positions
// grabbed at press), weighted by the falloff.
TEST_F(BrushOnGrid, SmoothMovesTowardsTheRingMean) {
  std::vector<Vec3> bumped = grid.positions;
  for (Vec3& p : bumped)
    p.z = 0.4f * std::sin(1.3f * p.x + 0.2f) * std::cos(0.9f * p.y);
  const mesh::Adjacency adjacency = mesh::build_adjacency(grid.topology);
  stroke_setup(Brush{Tool::smooth, 1.7, 0.8, Falloff::sphere}, bumped, grid.positions);
  const auto hit = picker.press(53, 47);
  ASSERT_TRUE(hit.has_value());
  const StrokeResult result = picker.release(53, 47);
  ASSERT_GE(result.vertices.size(), 5u);
  for (size_t i = 0; i < result.vertices.size(); ++i) {
    const uint32_t v = result.vertices[i];
    DVec3 mean(0.0);
    for (uint32_t n : adjacency.ring(v))
      mean += DVec3(bumped[n]);
    mean /= static_cast<double>(adjacency.ring(v).size());
    const double t = glm::length(DVec3(bumped[v]) - DVec3(hit->position)) / 1.7;
    const double w = 0.8 * std::sqrt(1 - t * t);
    expect_near(result.displayed[i], DVec3(bumped[v]) + w * (mean - DVec3(bumped[v])), 1e-5);
  }
}

// Flat grid, normals +z; smooth falloff, radius 1.5: centre w = 1, axis neighbours
// t = 2/3 -> w = 7/27, diagonal t = sqrt(2)/1.5; each rises by w * 1.5 * 0.1.
TEST_F(BrushOnGrid, InflateHandComputed) {
  stroke_setup(Brush{Tool::inflate, 1.5, 1.0, Falloff::smooth}, grid.positions, grid.positions);
  ASSERT_TRUE(picker.press(50, 50).has_value());
  const auto moved = by_vertex(picker.release(50, 50));
  ASSERT_EQ(moved.size(), 9u);
  const double td = std::sqrt(2.0) / 1.5;
  const double wd = 1 - 3 * td * td + 2 * td * td * td;
  expect_near(moved.at(at(2, 2)), {2, 2, 0.15});
  expect_near(moved.at(at(3, 2)), {3, 2, 0.15 * 7.0 / 27.0});
  expect_near(moved.at(at(2, 1)), {2, 1, 0.15 * 7.0 / 27.0});
  expect_near(moved.at(at(1, 1)), {1, 1, 0.15 * wd});
  expect_near(moved.at(at(3, 3)), {3, 3, 0.15 * wd});
}

// On a curved surface the direction is the area-weighted vertex normal of the displayed mesh
// (the same quantity mesh::vertex_normals defines); a negative strength deflates.
TEST_F(BrushOnGrid, InflateFollowsTheAreaWeightedNormal) {
  std::vector<Vec3> bumped = grid.positions;
  for (Vec3& p : bumped)
    p.z = 0.3f * std::sin(p.x) * std::cos(0.7f * p.y);
  const mesh::Adjacency adjacency = mesh::build_adjacency(grid.topology);
  std::vector<Vec3> normals(bumped.size());
  mesh::vertex_normals(grid.topology, adjacency, bumped, normals);
  for (double strength : {1.0, -0.5}) {
    stroke_setup(Brush{Tool::inflate, 1.1, strength, Falloff::linear}, bumped, grid.positions);
    const auto hit = picker.press(51, 48);
    ASSERT_TRUE(hit.has_value());
    const StrokeResult result = picker.release(51, 48);
    ASSERT_GE(result.vertices.size(), 3u);
    for (size_t i = 0; i < result.vertices.size(); ++i) {
      const uint32_t v = result.vertices[i];
      const double w =
          strength * (1.0 - glm::length(DVec3(bumped[v]) - DVec3(hit->position)) / 1.1);
      expect_near(result.displayed[i], DVec3(bumped[v]) + w * 0.11 * DVec3(normals[v]), 1e-5);
    }
  }
}

// displayed = skinned + (0, 0, 0.5): the press hits (2, 2, 0.5); linear radius 1.5; the
// centre (w = 1) returns to the skinned position, the others keep 1 - w of their offset.
TEST_F(BrushOnGrid, EraseHandComputed) {
  std::vector<Vec3> displayed = grid.positions;
  for (Vec3& p : displayed)
    p.z += 0.5f;
  stroke_setup(Brush{Tool::erase, 1.5, 1.0, Falloff::linear}, displayed, grid.positions);
  const auto hit = picker.press(50, 50);
  ASSERT_TRUE(hit.has_value());
  expect_near(hit->position, {2, 2, 0.5});
  const auto moved = by_vertex(picker.release(50, 50));
  ASSERT_EQ(moved.size(), 9u);
  expect_near(moved.at(at(2, 2)), {2, 2, 0});
  expect_near(moved.at(at(1, 2)), {1, 2, 0.5 * (2.0 / 3.0)});
  expect_near(moved.at(at(2, 3)), {2, 3, 0.5 * (2.0 / 3.0)});
  expect_near(moved.at(at(3, 3)), {3, 3, 0.5 * std::sqrt(2.0) / 1.5});
  EXPECT_EQ(moved.count(at(0, 0)), 0u);
}

// Mask tools move nothing: the result is the grabbed positions, with the brush's weights (what
// the layer's mask is painted with), hand-computed for a linear falloff of radius 1.5.
TEST_F(BrushOnGrid, MaskToolsKeepThePositionsAndGiveTheWeights) {
  for (const Tool tool : {Tool::mask, Tool::unmask}) {
    stroke_setup(Brush{tool, 1.5, 0.8, Falloff::linear}, grid.positions, grid.positions);
    ASSERT_TRUE(picker.press(50, 50).has_value());
    const StrokeResult result = picker.release(70, 40);  // the release point does not matter
    EXPECT_EQ(result.tool, tool);
    ASSERT_EQ(result.vertices.size(), 9u);
    ASSERT_EQ(result.weights.size(), 9u);
    for (size_t i = 0; i < result.vertices.size(); ++i) {
      const Vec3 p = grid.positions[result.vertices[i]];
      EXPECT_EQ(result.displayed[i], p);
      const double d = std::hypot(p.x - 2.0, p.y - 2.0);
      EXPECT_NEAR(result.weights[i], 0.8 * (1.0 - d / 1.5), 1e-6) << result.vertices[i];
    }
  }
}

TEST_F(BrushOnGrid, ZeroStrengthTouchesNothing) {
  stroke_setup(Brush{Tool::move, 1.5, 0.0, Falloff::linear}, grid.positions, grid.positions);
  ASSERT_TRUE(picker.press(50, 50).has_value());
  const StrokeResult result = picker.release(60, 50);
  EXPECT_TRUE(result.vertices.empty());
  EXPECT_TRUE(result.displayed.empty());
}

// The grab happens at press: a new frame's mesh set mid-stroke does not change the stroke.
TEST_F(BrushOnGrid, StrokeUsesThePositionsGrabbedAtPress) {
  stroke_setup(Brush{Tool::move, 0.5, 1.0, Falloff::constant}, grid.positions, grid.positions);
  ASSERT_TRUE(picker.press(50, 50).has_value());
  std::vector<Vec3> raised = grid.positions;
  for (Vec3& p : raised)
    p.z += 3.0f;
  picker.set_mesh(raised, raised);
  picker.set_brush(Brush{Tool::erase, 3.0, 1.0, Falloff::constant});
  const auto moved = by_vertex(picker.release(55, 50));
  ASSERT_EQ(moved.size(), 1u);
  expect_near(moved.at(at(2, 2)), {3, 2, 0});
}

// A vertex in no polygon cannot be found through the BVH; it is still touched when it lies in
// the brush.
TEST(BrushTouchedSet, IncludesVerticesInNoPolygon) {
  const GridMesh grid = make_grid(5, 5);
  std::vector<uint32_t> sizes(grid.topology.polygon_count(), 4);
  mesh::Topology topology =
      mesh::make_topology(26, sizes, grid.topology.polygon_indices);  // vertex 25 is isolated
  std::vector<Vec3> positions = grid.positions;
  positions.push_back({2.2f, 2.1f, 0.3f});
  Picker picker(topology);
  picker.set_camera(top_camera());
  picker.set_mesh(positions, positions);
  picker.set_brush(Brush{Tool::move, 0.5, 1.0, Falloff::constant});
  ASSERT_TRUE(picker.press(50, 50).has_value());
  const auto moved = by_vertex(picker.release(55, 50));
  ASSERT_EQ(moved.size(), 2u);
  expect_near(moved.at(25), {3.2, 2.1, 0.3});
  expect_near(moved.at(grid.index(2, 2)), {3, 2, 0});
}

// Property: on a bumpy 40 x 40 grid, every stroke touches exactly the vertices with
// |X - P| < radius and a non-zero weight, whatever radius, falloff and pixel.
TEST(BrushTouchedSet, ExactlyTheVerticesInsideTheRadius) {
  GridMesh grid = make_grid(40, 40, 0.1f, {-2.0f, -2.0f, 0.0f});
  test::Lcg random(7);
  for (Vec3& p : grid.positions)
    p.z = static_cast<float>(0.1 * (random.next() - 0.5));
  Picker picker(grid.topology);
  View view;
  view.camera.eye = {0.3, -1.0, 4.0};
  view.camera.target = {-0.1, 0.1, 0.0};
  view.width = 400;
  view.height = 300;
  picker.set_camera(view);
  picker.set_mesh(grid.positions, grid.positions);
  const Falloff falloffs[] = {Falloff::smooth, Falloff::linear, Falloff::constant, Falloff::sphere};
  int strokes = 0;
  for (int k = 0; k < 60; ++k) {
    const double radius = 0.02 + 0.6 * random.next();
    picker.set_brush(Brush{Tool::move, radius, 0.25 + random.next(), falloffs[k % 4]});
    const auto hit = picker.press(60 + 280 * random.next(), 40 + 220 * random.next());
    if (!hit)
      continue;
    ++strokes;
    const StrokeResult result = picker.release(200, 150);
    std::vector<uint32_t> expected;
    for (uint32_t v = 0; v < grid.positions.size(); ++v) {
      const double d = glm::length(DVec3(grid.positions[v]) - DVec3(hit->position));
      if (d < radius && falloff_value(falloffs[k % 4], d / radius) != 0.0)
        expected.push_back(v);
    }
    EXPECT_EQ(result.vertices, expected) << "stroke " << k << " radius " << radius;
  }
  EXPECT_GT(strokes, 40);
}

}  // namespace
}  // namespace pa::picker
