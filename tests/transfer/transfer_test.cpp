// pa::transfer: closest points on the old rest surface (hand-computed cases), and the three
// properties of the issue: a reordered mesh gets exactly the old offsets, a subdivided mesh
// reproduces the displayed result at every key within a small tolerance, and removing (or
// adding) a part keeps the rest (and reports what was added).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include <pointanim/deformer.hpp>
#include <pointanim/transfer.hpp>

#include "test_meshes.hpp"

namespace {

using pa::deformer::Layer;
using pa::deformer::LayerError;
using pa::deformer::WorldEdit;
using pa::mesh::Topology;
using pa::test::TestMesh;
using pa::transfer::Options;
using pa::transfer::SurfaceQuery;
using pa::transfer::transfer_layer;
using Vec3 = glm::vec3;

TestMesh single_triangle() {
  TestMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const uint32_t indices[] = {0, 1, 2};
  m.topology = pa::mesh::make_triangle_topology(3, indices);
  return m;
}

TEST(TransferSurfaceQuery, FacePointEdgePointAndCornerAreExact) {
  const TestMesh m = single_triangle();
  const SurfaceQuery query(m.topology, m.positions);
  EXPECT_EQ(query.degenerate_triangles(), 0u);
  EXPECT_DOUBLE_EQ(query.diagonal(), std::sqrt(2.0));

  // Above the face: the foot of the perpendicular, distance 1, weights (0.5, 0.25, 0.25).
  const auto face = query.closest({0.25f, 0.25f, 1.0f}, 10.0);
  ASSERT_TRUE(face.found);
  EXPECT_EQ(face.point.triangle, 0u);
  EXPECT_DOUBLE_EQ(face.distance, 1.0);
  EXPECT_DOUBLE_EQ(face.weights[0], 0.5);
  EXPECT_DOUBLE_EQ(face.weights[1], 0.25);
  EXPECT_DOUBLE_EQ(face.weights[2], 0.25);
  EXPECT_FLOAT_EQ(face.point.u, 0.25f);
  EXPECT_FLOAT_EQ(face.point.v, 0.25f);

  // Beyond edge AB (y < 0): the point (0.5, 0, 0) at distance 0.5.
  const auto edge = query.closest({0.5f, -0.5f, 0.0f}, 10.0);
  ASSERT_TRUE(edge.found);
  EXPECT_DOUBLE_EQ(edge.distance, 0.5);
  EXPECT_DOUBLE_EQ(edge.weights[0], 0.5);
  EXPECT_DOUBLE_EQ(edge.weights[1], 0.5);
  EXPECT_EQ(edge.weights[2], 0.0);

  // Past corner C: exactly C, weights exactly (0, 0, 1).
  const auto corner = query.closest({-1.0f, 2.0f, 0.0f}, 10.0);
  ASSERT_TRUE(corner.found);
  EXPECT_EQ(corner.weights[0], 0.0);
  EXPECT_EQ(corner.weights[1], 0.0);
  EXPECT_EQ(corner.weights[2], 1.0);
  EXPECT_DOUBLE_EQ(corner.distance, std::sqrt(2.0));

  // Out of reach: nothing within the radius.
  EXPECT_FALSE(query.closest({0.25f, 0.25f, 1.0f}, 0.999).found);
  EXPECT_TRUE(query.closest({0.25f, 0.25f, 1.0f}, 1.0).found);
}

TEST(TransferSurfaceQuery, ZeroAreaTrianglesAreSearchedAsTheirEdgesAndCounted) {
  TestMesh m;
  m.positions = {{0, 0, 0}, {2, 0, 0}, {1, 0, 0}};  // collinear: zero area
  const uint32_t indices[] = {0, 1, 2};
  m.topology = pa::mesh::make_triangle_topology(3, indices);
  const SurfaceQuery query(m.topology, m.positions);
  EXPECT_EQ(query.degenerate_triangles(), 1u);
  const auto hit = query.closest({1.5f, 1.0f, 0.0f}, 10.0);
  ASSERT_TRUE(hit.found);
  EXPECT_DOUBLE_EQ(hit.distance, 1.0);
  const Vec3 p = pa::mesh::interpolate(m.topology, hit.point, m.positions);
  EXPECT_NEAR(p.x, 1.5f, 1e-6f);
  EXPECT_FALSE(std::isnan(hit.weights[0] + hit.weights[1] + hit.weights[2]));
}

TEST(TransferSurfaceQuery, TiesGoToTheLowestTriangle) {
  // Vertex 4 of a grid is a corner of six triangles: the answer is the lowest of them.
  const TestMesh grid = pa::test::make_grid(2, 2, 1.0f, pa::test::Faces::triangles);
  const SurfaceQuery query(grid.topology, grid.positions);
  const auto hit = query.closest(grid.positions[4], 0.5);
  ASSERT_TRUE(hit.found);
  uint32_t lowest = UINT32_MAX;
  for (uint32_t t = 0; t < grid.topology.triangles.size(); ++t) {
    const glm::uvec3 tri = grid.topology.triangles[t];
    if (tri.x == 4 || tri.y == 4 || tri.z == 4)
      lowest = std::min(lowest, t);
  }
  EXPECT_EQ(hit.point.triangle, lowest);
  EXPECT_EQ(hit.distance, 0.0);
}

// A bent tube with three keys of smooth bumps, edited at their frames.
struct BentTube {
  TestMesh mesh;
  Layer layer;
  static constexpr int key_frames[3] = {0, 10, 20};
  static pa::test::Bend bend(int frame) { return {1.0f, 0.03f * static_cast<float>(frame), 0.5f}; }
  explicit BentTube(TestMesh m) : mesh(std::move(m)), layer(mesh.topology) {
    // The thesis's frames: they depend on the surface alone, so a renumbered or subdivided mesh
    // has the same frames (the fold guard's clusters follow the vertex order).
    layer.set_frame_method(pa::deformer::FrameMethod::thesis);
    layer.bind(mesh.positions);
    for (int k = 0; k < 3; ++k) {
      const int frame = key_frames[k];
      const std::vector<Vec3> skinned = pa::test::bend_positions(mesh.positions, bend(frame));
      WorldEdit edit;
      edit.frame = frame;
      const float centre = 0.6f + 0.4f * static_cast<float>(k);
      for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
        const float dx = mesh.positions[v].x - centre;
        const float w = std::exp(-dx * dx / 0.08f);
        if (w < 1e-3f)
          continue;
        const Vec3 outward = glm::normalize(Vec3(0.0f, mesh.positions[v].y, mesh.positions[v].z));
        edit.vertices.push_back(v);
        edit.displayed.push_back(skinned[v] + 0.05f * w * outward +
                                 Vec3(0.02f * w * static_cast<float>(k), 0.0f, 0.0f));
      }
      layer.apply_edit(edit, skinned);
    }
  }
};

// The same mesh with vertices renumbered by `permutation` (old v -> new permutation[v]); each
// polygon keeps its first corner (rotating the corners would change the fan triangulation, a
// different surface once the quads bend).
TestMesh renumbered(const TestMesh& mesh, const std::vector<uint32_t>& permutation) {
  TestMesh out;
  out.positions.resize(mesh.positions.size());
  for (size_t v = 0; v < mesh.positions.size(); ++v)
    out.positions[permutation[v]] = mesh.positions[v];
  std::vector<uint32_t> sizes, indices;
  const Topology& t = mesh.topology;
  for (uint32_t p = 0; p < t.polygon_count(); ++p) {
    const uint32_t begin = t.polygon_offsets[p], end = t.polygon_offsets[p + 1];
    sizes.push_back(end - begin);
    for (uint32_t c = begin; c < end; ++c)
      indices.push_back(permutation[t.polygon_indices[c]]);
  }
  out.topology =
      pa::mesh::make_topology(static_cast<uint32_t>(out.positions.size()), sizes, indices);
  return out;
}

TEST(Transfer, AReorderedMeshGetsExactlyTheSameOffsetsAndDisplayedResult) {
  const BentTube old_tube(pa::test::make_tube(20, 12, 0.3f, 2.0f));
  std::vector<uint32_t> permutation(old_tube.mesh.positions.size());
  std::iota(permutation.begin(), permutation.end(), 0u);
  std::mt19937 random(7);
  std::shuffle(permutation.begin(), permutation.end(), random);
  const TestMesh new_mesh = renumbered(old_tube.mesh, permutation);
  Layer target(new_mesh.topology);
  target.set_frame_method(pa::deformer::FrameMethod::thesis);
  target.bind(new_mesh.positions);

  const auto report =
      transfer_layer(old_tube.layer, old_tube.mesh.positions, target, new_mesh.positions);
  EXPECT_EQ(report.vertex_count, new_mesh.positions.size());
  EXPECT_EQ(report.matched, report.vertex_count);
  EXPECT_EQ(report.unmatched, 0u);
  EXPECT_EQ(report.keys, 3u);
  EXPECT_EQ(report.max_distance, 0.0);

  // Every key's offsets, bit for bit, at the renumbered vertices.
  ASSERT_EQ(target.track().keys().size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    const auto& old_key = old_tube.layer.track().keys()[k];
    const auto& new_key = target.track().keys()[k];
    EXPECT_EQ(new_key.frame, old_key.frame);
    ASSERT_EQ(new_key.offsets.size(), old_key.offsets.size());
    for (size_t i = 0; i < old_key.offsets.size(); ++i) {
      const Vec3 moved = new_key.offsets.at(permutation[old_key.offsets.vertices[i]]);
      EXPECT_EQ(std::memcmp(&moved, &old_key.offsets.values[i], sizeof(Vec3)), 0)
          << "key " << k << " vertex " << old_key.offsets.vertices[i];
    }
  }
  // And the displayed result at every key and between them: the same up to the rounding of
  // the frames' neighbour sums, which run in the new vertex order.
  for (double frame : {0.0, 5.5, 10.0, 20.0}) {
    const auto bend = BentTube::bend(static_cast<int>(frame));
    const auto old_skinned = pa::test::bend_positions(old_tube.mesh.positions, bend);
    const auto new_skinned = pa::test::bend_positions(new_mesh.positions, bend);
    std::vector<Vec3> old_out(old_skinned.size()), new_out(new_skinned.size());
    old_tube.layer.evaluate(frame, old_skinned, old_out);
    target.evaluate(frame, new_skinned, new_out);
    float worst = 0.0f;
    for (size_t v = 0; v < old_out.size(); ++v)
      worst = std::max(worst, glm::length(new_out[permutation[v]] - old_out[v]));
    EXPECT_LT(worst, 1e-5f) << "frame " << frame;
  }
  EXPECT_EQ(target.interpolation(), old_tube.layer.interpolation());
  EXPECT_FALSE(target.can_undo());
}

TEST(Transfer, OntoTheSameMeshWritesTheSameLayerFile) {
  BentTube tube(pa::test::make_tube(8, 6, 0.3f, 2.0f));
  // A negative zero must survive (not become +0 by adding to a zero sum).
  pa::spline::KeyTrack track =
      tube.layer.track().keys().empty() ? pa::spline::KeyTrack{} : tube.layer.track();
  pa::spline::SparseOffsets extra{{0, 1}, {Vec3(-0.0f, 0.5f, -0.0f), Vec3(1e-30f, -2.0f, 0.0f)}};
  track.set_key(40, extra);
  tube.layer.replace_keys(track);
  Layer target(tube.mesh.topology);
  target.set_frame_method(pa::deformer::FrameMethod::thesis);
  transfer_layer(tube.layer, tube.mesh.positions, target, tube.mesh.positions);
  EXPECT_EQ(target.to_json(), tube.layer.to_json());
}

// Each triangle split into four at its edge midpoints; old vertices keep their indices, the
// midpoints follow.
TestMesh subdivided(const TestMesh& mesh) {
  TestMesh out;
  out.positions = mesh.positions;
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> midpoint;
  auto middle = [&](uint32_t a, uint32_t b) {
    const auto key = std::minmax(a, b);
    const auto it = midpoint.find(key);
    if (it != midpoint.end())
      return it->second;
    const auto index = static_cast<uint32_t>(out.positions.size());
    out.positions.push_back(0.5f * (mesh.positions[a] + mesh.positions[b]));
    midpoint.emplace(key, index);
    return index;
  };
  std::vector<uint32_t> indices;
  for (const glm::uvec3& t : mesh.topology.triangles) {
    const uint32_t ab = middle(t.x, t.y), bc = middle(t.y, t.z), ca = middle(t.z, t.x);
    indices.insert(indices.end(), {t.x, ab, ca, ab, t.y, bc, ca, bc, t.z, ab, bc, ca});
  }
  out.topology =
      pa::mesh::make_triangle_topology(static_cast<uint32_t>(out.positions.size()), indices);
  return out;
}

// The largest distance, over the key frames, between the displayed old vertices of the coarse
// layer and of its transfer onto the subdivided mesh (the old vertices keep their indices).
float subdivision_error(uint32_t relax_iterations, float& largest_offset) {
  BentTube old_tube(pa::test::make_tube(24, 16, 0.3f, 2.0f, pa::test::Faces::triangles));
  old_tube.layer.set_relax({relax_iterations, 0.5f});
  const TestMesh fine = subdivided(old_tube.mesh);
  EXPECT_GT(fine.positions.size(), 3 * old_tube.mesh.positions.size());
  Layer target(fine.topology);
  target.set_frame_method(pa::deformer::FrameMethod::thesis);
  target.bind(fine.positions);
  const auto report =
      transfer_layer(old_tube.layer, old_tube.mesh.positions, target, fine.positions);
  EXPECT_EQ(report.matched, report.vertex_count);  // every midpoint lies on the old surface
  EXPECT_LT(report.max_distance, 1e-6);
  EXPECT_EQ(target.relax().iterations, relax_iterations);

  float worst = 0.0f;
  largest_offset = 0.0f;
  for (int frame : BentTube::key_frames) {
    const auto bend = BentTube::bend(frame);
    const auto old_skinned = pa::test::bend_positions(old_tube.mesh.positions, bend);
    const auto fine_skinned = pa::test::bend_positions(fine.positions, bend);
    std::vector<Vec3> old_out(old_skinned.size()), fine_out(fine_skinned.size());
    old_tube.layer.evaluate(frame, old_skinned, old_out);
    target.evaluate(frame, fine_skinned, fine_out);
    for (size_t v = 0; v < old_out.size(); ++v) {
      largest_offset = std::max(largest_offset, glm::length(old_out[v] - old_skinned[v]));
      worst = std::max(worst, glm::length(fine_out[v] - old_out[v]));
    }
  }
  return worst;
}

TEST(Transfer, ASubdividedMeshReproducesTheDisplayedResultAtEveryKey) {
  // Without relax the frames are the surface's own, and the finer mesh has nearly the same.
  float largest_offset = 0.0f;
  const float unrelaxed = subdivision_error(0, largest_offset);
  EXPECT_GT(largest_offset, 0.04f);              // the comparison is about a real displacement
  EXPECT_LT(unrelaxed, 0.03f * largest_offset);  // measured: 2%
  // With the default relax (10 passes over 1-rings) the relaxed copy of the finer mesh is smoothed
  // over half the distance, so its frames turn a little less in the bend (docs/reliability.md).
  const float relaxed = subdivision_error(10, largest_offset);
  EXPECT_LT(relaxed, 0.10f * largest_offset);  // measured: 7%
  std::printf(
      "subdivided tube: largest displayed difference %.3g without relax, %.3g with the "
      "default relax, largest edit %.3g\n",
      unrelaxed, relaxed, largest_offset);
}

// Two separate quad grids: part A at the origin, part B far along +X.
TestMesh two_parts(bool with_b, bool with_c) {
  const TestMesh a = pa::test::make_grid(4, 3, 0.25f);
  TestMesh out = a;
  std::vector<uint32_t> sizes(a.topology.polygon_count(), 4), indices = a.topology.polygon_indices;
  auto append = [&](Vec3 shift) {
    const auto base = static_cast<uint32_t>(out.positions.size());
    for (const Vec3& p : a.positions)
      out.positions.push_back(p + shift);
    for (uint32_t i : a.topology.polygon_indices)
      indices.push_back(base + i);
    sizes.insert(sizes.end(), a.topology.polygon_count(), 4);
  };
  if (with_b)
    append({10.0f, 0.0f, 0.0f});
  if (with_c)
    append({0.0f, 0.0f, 5.0f});  // a part that was not there before
  out.topology =
      pa::mesh::make_topology(static_cast<uint32_t>(out.positions.size()), sizes, indices);
  return out;
}

Layer layer_with_keys(const TestMesh& mesh) {
  Layer layer(mesh.topology);
  layer.bind(mesh.positions);
  for (int frame : {3, 9}) {
    WorldEdit edit;
    edit.frame = frame;
    for (uint32_t v = 0; v < mesh.positions.size(); v += 3) {
      edit.vertices.push_back(v);
      edit.displayed.push_back(mesh.positions[v] +
                               Vec3(0.0f, 0.0f, 0.01f * static_cast<float>(frame + v % 5)));
    }
    layer.apply_edit(edit, mesh.positions);
  }
  return layer;
}

TEST(Transfer, RemovingAPartKeepsTheRestAndAnAddedPartIsReportedWithoutOffsets) {
  const TestMesh old_mesh = two_parts(true, false);
  const Layer old_layer = layer_with_keys(old_mesh);
  const TestMesh new_mesh = two_parts(false, true);  // B removed, C added
  const uint32_t part = static_cast<uint32_t>(old_mesh.positions.size() / 2);
  Layer target(new_mesh.topology);
  target.set_frame_method(pa::deformer::FrameMethod::thesis);
  target.bind(new_mesh.positions);
  const auto report = transfer_layer(old_layer, old_mesh.positions, target, new_mesh.positions);

  EXPECT_EQ(report.matched, part);
  EXPECT_EQ(report.unmatched, part);
  ASSERT_EQ(report.unmatched_vertices.size(), part);
  for (uint32_t i = 0; i < part; ++i)
    EXPECT_EQ(report.unmatched_vertices[i], part + i);  // exactly the vertices of C
  // Default tolerance: 1% of the old diagonal, from (0, 0) to (11, 0.75).
  EXPECT_NEAR(report.tolerance, 0.01 * std::sqrt(11.0 * 11.0 + 0.75 * 0.75), 1e-9);

  for (size_t k = 0; k < 2; ++k) {
    const auto& old_key = old_layer.track().keys()[k];
    const auto& new_key = target.track().keys()[k];
    EXPECT_EQ(new_key.frame, old_key.frame);
    // Part A: the same entries with the same values; part C: nothing.
    for (uint32_t v = 0; v < part; ++v) {
      EXPECT_EQ(new_key.offsets.at(v), old_key.offsets.at(v)) << "vertex " << v;
    }
    for (uint32_t v : new_key.offsets.vertices)
      EXPECT_LT(v, part);
  }
}

TEST(Transfer, TheToleranceOptionDecidesWhoIsMatched) {
  const TestMesh old_mesh = pa::test::make_grid(2, 2, 1.0f);
  const Layer old_layer = layer_with_keys(old_mesh);
  TestMesh lifted = old_mesh;
  for (Vec3& p : lifted.positions)
    p.z += 0.25f;  // every new vertex 0.25 above the old surface
  for (double tolerance : {0.2, 0.3}) {
    Layer target(lifted.topology);
    Options options;
    options.tolerance = tolerance;
    const auto report =
        transfer_layer(old_layer, old_mesh.positions, target, lifted.positions, options);
    EXPECT_EQ(report.tolerance, tolerance);
    EXPECT_EQ(report.matched, tolerance > 0.25 ? 9u : 0u);
    EXPECT_EQ(target.track().keys().size(), 2u);  // keys are kept, empty when nothing matched
    EXPECT_EQ(target.track().keys()[0].offsets.empty(), tolerance < 0.25);
  }
}

Options with_tolerance(double tolerance) {
  Options options;
  options.tolerance = tolerance;
  return options;
}

TEST(Transfer, BadInputIsRefusedAndTheTargetIsUnchanged) {
  const TestMesh mesh = pa::test::make_grid(2, 2, 1.0f);
  const Layer old_layer = layer_with_keys(mesh);
  Layer target = layer_with_keys(mesh);
  const std::string before = target.to_json();
  auto refused = [&](std::span<const Vec3> old_rest, std::span<const Vec3> new_rest,
                     Options options, const char* fragment) {
    try {
      transfer_layer(old_layer, old_rest, target, new_rest, options);
      ADD_FAILURE() << "accepted; expected: " << fragment;
    } catch (const LayerError& e) {
      EXPECT_EQ(e.kind(), LayerError::Kind::invalid_argument);
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
    EXPECT_EQ(target.to_json(), before);
  };
  std::vector<Vec3> short_rest(mesh.positions.begin(), mesh.positions.end() - 1);
  refused(short_rest, mesh.positions, {}, "old rest positions: 8 positions");
  std::vector<Vec3> nan_rest = mesh.positions;
  nan_rest[4].y = std::nanf("");
  refused(mesh.positions, nan_rest, {}, "vertex 4 is not a finite position");
  refused(mesh.positions, mesh.positions, with_tolerance(-1.0), "tolerance");
  refused(mesh.positions, mesh.positions, with_tolerance(INFINITY), "tolerance");
}

// A pose layer's keys carry poses (docs/poses.md): neither side of a transfer may be one yet.
TEST(Transfer, PoseDrivenLayersAreRefusedAndTheTargetIsUnchanged) {
  const TestMesh mesh = pa::test::make_grid(2, 2, 1.0f);
  Layer posed(mesh.topology);
  posed.bind(mesh.positions);
  posed.add_layer("corrective");
  posed.set_drivers(1, {"elbow"});
  Layer time_layer = layer_with_keys(mesh);
  const std::string before_time = time_layer.to_json();
  const std::string before_posed = posed.to_json();
  for (const bool pose_source : {true, false}) {
    try {
      if (pose_source)
        transfer_layer(posed, mesh.positions, time_layer, mesh.positions, {});
      else
        transfer_layer(time_layer, mesh.positions, posed, mesh.positions, {});
      ADD_FAILURE() << "accepted";
    } catch (const LayerError& e) {
      EXPECT_EQ(e.kind(), LayerError::Kind::invalid_argument);
      EXPECT_NE(std::string(e.what()).find("\"corrective\" is pose-driven"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_EQ(time_layer.to_json(), before_time);
  EXPECT_EQ(posed.to_json(), before_posed);
}

TEST(Transfer, MoreKeyEntriesThanTheLimitAreRefusedUpFront) {
  const TestMesh mesh = pa::test::make_grid(2, 2, 1.0f);
  const Layer old_layer = layer_with_keys(mesh);  // 2 keys
  Layer target(mesh.topology);
  Options options;
  options.max_key_entries = 17;  // 2 keys x 9 vertices = 18 entries at most
  try {
    transfer_layer(old_layer, mesh.positions, target, mesh.positions, options);
    ADD_FAILURE() << "accepted";
  } catch (const LayerError& e) {
    EXPECT_NE(std::string(e.what()).find("could need 18 key entries, more than the 17"),
              std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(target.track().empty());
  options.max_key_entries = 18;
  EXPECT_EQ(transfer_layer(old_layer, mesh.positions, target, mesh.positions, options).keys, 2u);
  EXPECT_EQ(pa::transfer::default_max_key_entries, uint64_t{1} << 28);
}

TEST(LayerReplaceKeys, RefusesBrokenKeysAndKeepsTheLayer) {
  const TestMesh mesh = pa::test::make_grid(1, 1, 1.0f);
  Layer layer(mesh.topology);
  auto refused = [&](pa::spline::SparseOffsets offsets, const char* fragment) {
    pa::spline::KeyTrack track;
    track.set_key(4, std::move(offsets));
    try {
      layer.replace_keys(std::move(track));
      ADD_FAILURE() << "accepted; expected " << fragment;
    } catch (const LayerError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
    EXPECT_TRUE(layer.track().empty());
  };
  refused({{4}, {Vec3(1.0f)}}, "vertex 4) is out of range");
  refused({{1}, {Vec3(INFINITY)}}, "not finite");
  refused({{0, 1, 2, 3}, {Vec3(0.0f), Vec3(1.0f), Vec3(NAN), Vec3(0.0f)}},
          "vertex 2 is not finite");
}

}  // namespace
