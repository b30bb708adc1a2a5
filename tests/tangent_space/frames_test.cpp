// compute_frames: orthonormality, rigid invariance, continuity under bending, the relax step
// at a sharp fold, every per-frame fallback, determinism across thread counts.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <pointanim/tangent_space.hpp>

#include "allocation_counter.hpp"
#include "test_meshes.hpp"

namespace pa::tangent_space {
namespace {

// These tests pin down the thesis's frame machinery (anchors, relax, fallbacks) on small hand-made
// meshes: they bind without welds, small-piece pinning or the fold guard, which
// tests/tangent_space/guard_test.cpp covers.
tangent_space::BindOptions thesis_options(bool with_surface_points = true) {
  tangent_space::BindOptions options = tangent_space::BindOptions::legacy();
  options.with_surface_points = with_surface_points;
  return options;
}


constexpr float pi = std::numbers::pi_v<float>;
constexpr float degree = pi / 180.0f;

struct Evaluation {
  std::vector<Frame> frames;
  FrameStats stats;
};

Evaluation evaluate(const mesh::Topology& topology, const BindData& data,
                    std::span<const Vec3> deformed, RelaxSettings relax = {}) {
  Evaluation result;
  result.frames.resize(topology.vertex_count);
  Scratch scratch;
  result.stats = compute_frames(topology, data, relax, deformed, result.frames, scratch);
  return result;
}

bool finite(Vec3 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Largest deviation from an orthonormal right-handed basis over all frames.
float orthonormal_error(std::span<const Frame> frames) {
  float worst = 0.0f;
  for (const Frame& f : frames) {
    if (!finite(f.x) || !finite(f.y) || !finite(f.z)) {
      return std::numeric_limits<float>::infinity();
    }
    for (const float e : {glm::length(f.x) - 1.0f, glm::length(f.y) - 1.0f, glm::length(f.z) - 1.0f,
                          glm::dot(f.x, f.y), glm::dot(f.y, f.z), glm::dot(f.z, f.x),
                          glm::dot(glm::cross(f.x, f.y), f.z) - 1.0f}) {
      worst = std::max(worst, std::fabs(e));
    }
  }
  return worst;
}

float angle(Vec3 a, Vec3 b) {
  return std::acos(std::clamp(glm::dot(a, b), -1.0f, 1.0f));
}

// Largest angle any axis of any vertex turns between two evaluations.
float max_axis_change(std::span<const Frame> before, std::span<const Frame> after) {
  float worst = 0.0f;
  for (size_t v = 0; v < before.size(); ++v) {
    worst = std::max({worst, angle(before[v].x, after[v].x), angle(before[v].y, after[v].y),
                      angle(before[v].z, after[v].z)});
  }
  return worst;
}

const test::Bend elbow{3.0f, 0.0f, 1.0f};  // tube of length 6 bent at its middle

test::TestMesh arm() {
  return test::make_tube(61, 24, 0.5f, 6.0f);
}

TEST(Frames, OrthonormalAndRightHandedOnEveryVertexOfSeveralMeshes) {
  std::vector<test::TestMesh> meshes = {test::make_grid(12, 9, 0.25f),
                                        test::make_grid(12, 9, 0.25f, test::Faces::triangles),
                                        test::make_tube(20, 16, 0.5f, 3.0f),
                                        test::make_tube(20, 16, 0.5f, 3.0f, test::Faces::triangles),
                                        test::make_torus(32, 12, 2.0f, 0.6f),
                                        test::make_icosphere(3)};
  meshes.back().positions = test::jitter(meshes.back().positions, 0.02f, 7);
  for (const test::TestMesh& mesh : meshes) {
    const BindData data = tangent_space::bind(mesh.topology, mesh.positions, thesis_options());
    std::vector<std::vector<Vec3>> poses = {mesh.positions,
                                            test::jitter(mesh.positions, 0.05f, 11)};
    test::Bend bend = elbow;
    bend.elbow_x = 1.5f;
    bend.angle = 100.0f * degree;
    poses.push_back(test::bend_positions(mesh.positions, bend));
    for (const auto& pose : poses) {
      for (const RelaxSettings relax : {RelaxSettings{}, RelaxSettings{0, 0.5f}}) {
        const Evaluation result = evaluate(mesh.topology, data, pose, relax);
        EXPECT_LT(orthonormal_error(result.frames), 2e-6f);
      }
    }
  }
}

TEST(Frames, FlatGridFramesAreTheWorldAxes) {
  // Anchors at -+ x of every interior vertex, normal +Z: the frame is the identity. A uniform
  // grid is its own relaxed copy away from the border (the 1-ring mean is the vertex), so with
  // the default relax the same holds more than 10 rings in.
  const test::TestMesh grid = test::make_grid(30, 30, 0.5f);
  const BindData data = tangent_space::bind(grid.topology, grid.positions, thesis_options());
  for (const RelaxSettings relax : {RelaxSettings{0, 0.5f}, RelaxSettings{}}) {
    const Evaluation result = evaluate(grid.topology, data, grid.positions, relax);
    EXPECT_EQ(result.stats.fallback_total(), 0u);
    const uint32_t margin = relax.iterations == 0 ? 1 : 11;
    for (uint32_t j = margin; j <= 30 - margin; ++j) {
      for (uint32_t i = margin; i <= 30 - margin; ++i) {
        const Frame& f = result.frames[j * 31 + i];
        EXPECT_NEAR(f.x.x, 1.0f, 1e-6f);
        EXPECT_NEAR(f.y.y, 1.0f, 1e-6f);
        EXPECT_EQ(f.z, Vec3(0, 0, 1));
      }
    }
  }
}

TEST(Frames, TubeFramesRunAlongTheAxisWithOutwardNormals) {
  // Radial normals flatten the tube axis X to length 1, longer than Y or Z: x runs along +X.
  const test::TestMesh tube = test::make_tube(20, 16, 0.5f, 3.0f);
  const BindData data = tangent_space::bind(tube.topology, tube.positions, thesis_options());
  for (const RelaxSettings relax : {RelaxSettings{}, RelaxSettings{0, 0.5f}}) {
    const Evaluation result = evaluate(tube.topology, data, tube.positions, relax);
    for (uint32_t v = 16; v < 19 * 16; ++v) {  // rings 1..18
      const Vec3 radial = glm::normalize(Vec3(0.0f, tube.positions[v].y, tube.positions[v].z));
      EXPECT_GT(glm::dot(result.frames[v].z, radial), 0.99f) << "vertex " << v;
      EXPECT_GT(result.frames[v].x.x, 0.99f) << "vertex " << v;
    }
  }
}

TEST(Frames, OneRelaxPassMatchesAHandComputedPyramid) {
  // Apex 0 at (0, 0, 1) over the square 1..4 at (+-1, 0, 0), (0, +-1, 0). One pass at 0.5:
  // apex -> (0, 0, 1/2); vertex 1 (ring 0, 2, 4, mean (0, 0, 1/3)) -> (1/2, 0, 1/6), and so on.
  // Vertex 1's triangle crosses are then (1/6, 1/6, 1/4) + (1/6, -1/6, 1/4): z = (2, 0, 3)/sqrt 13.
  // Unrelaxed: (1, 1, 1) + (1, -1, 1): z = (1, 0, 1)/sqrt 2.
  const mesh::Topology topology =
      mesh::make_triangle_topology(5, std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1});
  const std::vector<Vec3> positions = {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  const BindData data = tangent_space::bind(topology, positions, thesis_options());
  const Evaluation relaxed = evaluate(topology, data, positions, {1, 0.5f});
  const Vec3 expected = Vec3(2, 0, 3) / std::sqrt(13.0f);
  EXPECT_NEAR(relaxed.frames[1].z.x, expected.x, 1e-6f);
  EXPECT_NEAR(relaxed.frames[1].z.y, expected.y, 1e-6f);
  EXPECT_NEAR(relaxed.frames[1].z.z, expected.z, 1e-6f);
  EXPECT_NEAR(relaxed.frames[0].z.z, 1.0f, 1e-6f);
  const Evaluation unrelaxed = evaluate(topology, data, positions, {0, 0.5f});
  EXPECT_NEAR(unrelaxed.frames[1].z.x, std::sqrt(0.5f), 1e-6f);
  EXPECT_NEAR(unrelaxed.frames[1].z.z, std::sqrt(0.5f), 1e-6f);
}

TEST(Frames, WithoutRelaxZIsTheAreaWeightedVertexNormal) {
  test::TestMesh sphere = test::make_icosphere(3);
  sphere.positions = test::jitter(sphere.positions, 0.03f, 3);
  const BindData data = tangent_space::bind(sphere.topology, sphere.positions, thesis_options());
  std::vector<Vec3> normals(sphere.positions.size());
  mesh::vertex_normals(sphere.topology, data.adjacency, sphere.positions, normals);
  const Evaluation result = evaluate(sphere.topology, data, sphere.positions, {0, 0.5f});
  for (size_t v = 0; v < normals.size(); ++v) {
    EXPECT_EQ(result.frames[v].z, normals[v]) << "vertex " << v;
  }
  // Strength 0 relaxes nothing (the copy only moves to a local origin): the same frames.
  const Evaluation still = evaluate(sphere.topology, data, sphere.positions, {10, 0.0f});
  for (size_t v = 0; v < normals.size(); ++v) {
    EXPECT_NEAR(glm::length(still.frames[v].z - result.frames[v].z), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(still.frames[v].x - result.frames[v].x), 0.0f, 1e-6f);
  }
}

TEST(Frames, RigidMotionRotatesEveryFrame) {
  test::Bend bend = elbow;
  bend.angle = 60.0f * degree;
  test::TestMesh bent = arm();
  const std::vector<Vec3> bent_pose = test::bend_positions(bent.positions, bend);
  test::TestMesh sphere = test::make_icosphere(3, 1.5f);
  const std::vector<Vec3> rough_sphere = test::jitter(sphere.positions, 0.03f, 5);
  const test::TestMesh torus = test::make_torus(40, 16, 2.0f, 0.7f);

  const glm::mat3 rotation = test::rotation(Vec3(0.3f, -1.0f, 0.5f), 2.0f);
  const Vec3 translation(0.7f, -1.2f, 2.0f);
  struct Case {
    const test::TestMesh* mesh;
    std::vector<Vec3> pose;
  };
  for (const Case& c :
       {Case{&bent, bent_pose}, Case{&sphere, rough_sphere}, Case{&torus, torus.positions}}) {
    const BindData data = tangent_space::bind(c.mesh->topology, c.mesh->positions, thesis_options());
    const std::vector<Vec3> moved = test::rigid_transform(c.pose, rotation, translation);
    const Evaluation here = evaluate(c.mesh->topology, data, c.pose);
    const Evaluation there = evaluate(c.mesh->topology, data, moved);
    float worst = 0.0f;
    for (size_t v = 0; v < here.frames.size(); ++v) {
      const Frame& a = here.frames[v];
      const Frame& b = there.frames[v];
      for (const Vec3 d : {rotation * a.x - b.x, rotation * a.y - b.y, rotation * a.z - b.z}) {
        worst = std::max({worst, std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
      }
    }
    EXPECT_LT(worst, 1e-5f);
  }
}

TEST(Frames, ChangeContinuouslyWhileATubeBends) {
  // A soft elbow (blend zone two radii long) bent 1 degree a step up to 90, short of where the
  // linear blend itself starts to fold the inner skin.
  const test::TestMesh tube = arm();
  const BindData data = tangent_space::bind(tube.topology, tube.positions, thesis_options());
  test::Bend bend = elbow;
  bend.blend_width = 2.0f;
  Evaluation previous = evaluate(tube.topology, data, tube.positions);
  float worst = 0.0f;
  for (int step = 1; step <= 90; ++step) {
    bend.angle = static_cast<float>(step) * degree;
    const Evaluation current =
        evaluate(tube.topology, data, test::bend_positions(tube.positions, bend));
    EXPECT_EQ(current.stats.fallback_total(), 0u);
    worst = std::max(worst, max_axis_change(previous.frames, current.frames));
    previous = current;
  }
  std::printf("largest frame turn per 1-degree bend step: %.3f degrees\n", worst / degree);
  // The blend zone's compressed inner side turns somewhat faster than the bend; a flip or a
  // jumping anchor would turn a frame by tens of degrees.
  EXPECT_LT(worst, 3.0f * degree);
}

// Vertices whose z points against the rest normal carried along rigidly by the bend.
uint32_t count_flips(const test::TestMesh& tube, const BindData& data, const test::Bend& bend,
                     std::span<const Frame> frames) {
  std::vector<Vec3> rest_normals(tube.positions.size());
  mesh::vertex_normals(tube.topology, data.adjacency, tube.positions, rest_normals);
  uint32_t flips = 0;
  for (size_t v = 0; v < frames.size(); ++v) {
    const Vec3 transported = test::bend_rotation(bend, tube.positions[v].x) * rest_normals[v];
    flips += glm::dot(frames[v].z, transported) < 0.0f ? 1u : 0u;
  }
  return flips;
}

TEST(Frames, RelaxReducesFlipsAtASharpFold) {
  // 170 degrees on a soft elbow (a blend zone of three tube diameters): the linear blend
  // collapses and folds the inner skin over a wide zone. Narrower zones at this
  // angle are not helped by the default relax (docs/tangent-space.md has the measurements).
  const test::TestMesh tube = test::make_tube(61, 16, 0.5f, 6.0f);
  const BindData data = tangent_space::bind(tube.topology, tube.positions, thesis_options());
  const test::Bend bend{3.0f, 170.0f * degree, 3.0f};
  const std::vector<Vec3> folded = test::bend_positions(tube.positions, bend);
  const Evaluation raw = evaluate(tube.topology, data, folded, {0, 0.5f});
  const Evaluation relaxed = evaluate(tube.topology, data, folded);
  const uint32_t raw_flips = count_flips(tube, data, bend, raw.frames);
  const uint32_t relaxed_flips = count_flips(tube, data, bend, relaxed.frames);
  std::printf(
      "flipped normals at a 170-degree fold (%u vertices): %u without relax, %u with "
      "%u x %.2f\n",
      tube.topology.vertex_count, raw_flips, relaxed_flips, RelaxSettings{}.iterations,
      RelaxSettings{}.strength);
  EXPECT_GT(raw_flips, 0u);
  EXPECT_LT(relaxed_flips, raw_flips);
  EXPECT_LT(orthonormal_error(relaxed.frames), 2e-6f);
}

TEST(Frames, BitIdenticalWithOneAndTwoThreads) {
  const test::TestMesh tube = test::make_tube(200, 64, 0.5f, 6.0f, test::Faces::triangles);
  const BindData data = tangent_space::bind(tube.topology, tube.positions, thesis_options());
  test::Bend bend = elbow;
  bend.angle = 150.0f * degree;
  std::vector<Vec3> pose = test::jitter(test::bend_positions(tube.positions, bend), 0.01f, 9);
  pose[100] = pose[101];  // a zero-length edge and a few fallbacks too
  Evaluation one, two;
  tbb::task_arena(1).execute([&] { one = evaluate(tube.topology, data, pose); });
  tbb::task_arena(2).execute([&] { two = evaluate(tube.topology, data, pose); });
  ASSERT_EQ(one.frames.size(), two.frames.size());
  EXPECT_EQ(std::memcmp(one.frames.data(), two.frames.data(), one.frames.size() * sizeof(Frame)),
            0);
  EXPECT_EQ(std::memcmp(&one.stats, &two.stats, sizeof(FrameStats)), 0);
}

TEST(Frames, ReusedScratchAllocatesNothingAndGivesTheSameFrames) {
  const test::TestMesh tube = arm();
  const BindData data = tangent_space::bind(tube.topology, tube.positions, thesis_options());
  std::vector<Frame> first(tube.positions.size()), second(tube.positions.size());
  Scratch scratch;
  const std::vector<Vec3> pose = test::jitter(tube.positions, 0.02f, 1);
  compute_frames(tube.topology, data, {}, pose, first, scratch);
  const Vec3* relaxed = scratch.relaxed.data();
  const Vec3* next = scratch.relaxed_next.data();
  compute_frames(tube.topology, data, {}, tube.positions, second, scratch);
  compute_frames(tube.topology, data, {}, pose, second, scratch);
  EXPECT_EQ(scratch.relaxed.data(), relaxed);
  EXPECT_EQ(scratch.relaxed_next.data(), next);
  // And nothing else allocates either (one thread, so no worker start-up is counted).
  tbb::task_arena(1).execute([&] {
    compute_frames(tube.topology, data, {}, pose, second, scratch);
    const uint64_t before = test::allocation_count();
    std::vector<Frame> third(tube.positions.size());
    const uint64_t before_third = test::allocation_count();
    EXPECT_GT(before_third, before);  // the counter does count
    compute_frames(tube.topology, data, {}, pose, third, scratch);
    compute_frames(tube.topology, data, {0, 0.5f}, pose, third, scratch);
    EXPECT_EQ(test::allocation_count(), before_third);
  });
  EXPECT_EQ(std::memcmp(first.data(), second.data(), first.size() * sizeof(Frame)), 0);
}

// --- degenerate input: finite orthonormal frames and counted fallbacks ---

TEST(FramesDegenerate, ZeroAreaTrianglesFallBackAndStayFinite) {
  // A good quad grid plus a separate collinear triangle (9, 10, 11).
  test::TestMesh grid = test::make_grid(2, 2);
  std::vector<uint32_t> indices = grid.topology.polygon_indices;
  std::vector<uint32_t> sizes(4, 4);
  indices.insert(indices.end(), {9, 10, 11});
  sizes.push_back(3);
  const mesh::Topology topology = mesh::make_topology(12, sizes, indices);
  std::vector<Vec3> positions = grid.positions;
  positions.insert(positions.end(), {{5, 0, 0}, {6, 1, 0}, {7, 2, 0}});
  const BindData data = tangent_space::bind(topology, positions, thesis_options());
  EXPECT_EQ(data.fallback_count, 3u);
  for (const RelaxSettings relax : {RelaxSettings{}, RelaxSettings{0, 0.5f}}) {
    const Evaluation result = evaluate(topology, data, positions, relax);
    EXPECT_LT(orthonormal_error(result.frames), 2e-6f);
    EXPECT_EQ(result.stats.zero_normal, 3u);
    // Collinear edges span no plane: z is world +Z; the edges still give x.
    EXPECT_EQ(result.stats.normal_from_axis, 3u);
    EXPECT_EQ(result.stats.degenerate_x, 0u);
    EXPECT_NEAR(result.frames[9].x.x, std::sqrt(0.5f), 1e-6f);
    EXPECT_NEAR(result.frames[9].x.y, std::sqrt(0.5f), 1e-6f);
    EXPECT_EQ(result.frames[9].z, Vec3(0, 0, 1));
  }
}

TEST(FramesDegenerate, DuplicateVerticesFallBackAndStayFinite) {
  // Triangle (0, 1, 2) with three coincident corners hangs off a good triangle (0, 3, 4).
  const mesh::Topology topology =
      mesh::make_triangle_topology(5, std::vector<uint32_t>{0, 1, 2, 0, 3, 4});
  const std::vector<Vec3> positions = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const BindData data = tangent_space::bind(topology, positions, thesis_options());
  EXPECT_EQ(data.fallback[1], Fallback::degenerate_ring);
  EXPECT_EQ(data.fallback[2], Fallback::degenerate_ring);
  EXPECT_EQ(data.fallback[0], Fallback::none);
  for (const RelaxSettings relax : {RelaxSettings{}, RelaxSettings{0, 0.5f}}) {
    const Evaluation result = evaluate(topology, data, positions, relax);
    EXPECT_LT(orthonormal_error(result.frames), 2e-6f);
    EXPECT_GE(result.stats.zero_normal, relax.iterations == 0 ? 2u : 0u);
    EXPECT_GT(result.stats.fallback_total(), 0u);
  }
}

TEST(FramesDegenerate, CoincidingAnchorsUseTheFirstNeighbourEdge) {
  // 4 x 4 unit grid: vertex 12 = (2, 2) has anchors at 13 (+x) and 11 (-x). Moving 13 onto 11
  // makes them coincide; two of its six triangles turn over, the normal stays +Z (4 - 2 half
  // cells), and x comes from the edge to its first neighbour, 7 = (2, 1): -Y.
  const test::TestMesh grid = test::make_grid(4, 4);
  const BindData data = tangent_space::bind(grid.topology, grid.positions, thesis_options());
  std::vector<Vec3> pose = grid.positions;
  pose[13] = pose[11];
  const Evaluation result = evaluate(grid.topology, data, pose, {0, 0.5f});
  EXPECT_EQ(result.stats.degenerate_x, 1u);
  EXPECT_EQ(result.stats.x_from_edge, 1u);
  EXPECT_EQ(result.stats.zero_normal, 0u);
  EXPECT_EQ(result.frames[12].z, Vec3(0, 0, 1));
  EXPECT_EQ(result.frames[12].x, Vec3(0, -1, 0));
  EXPECT_EQ(result.frames[12].y, Vec3(1, 0, 0));
}

TEST(FramesDegenerate, IsolatedVertexGetsTheWorldAxes) {
  const std::vector<uint32_t> sizes = {4};
  const std::vector<uint32_t> indices = {0, 1, 2, 3};
  const mesh::Topology topology = mesh::make_topology(5, sizes, indices);
  const std::vector<Vec3> positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {5, 5, 5}};
  const BindData data = tangent_space::bind(topology, positions, thesis_options());
  const Evaluation result = evaluate(topology, data, positions);
  EXPECT_EQ(result.stats.isolated, 1u);
  EXPECT_EQ(result.stats.zero_normal, 0u);
  EXPECT_EQ(result.frames[4].x, Vec3(1, 0, 0));
  EXPECT_EQ(result.frames[4].y, Vec3(0, 1, 0));
  EXPECT_EQ(result.frames[4].z, Vec3(0, 0, 1));
  EXPECT_LT(orthonormal_error(result.frames), 2e-6f);
}

TEST(FramesDegenerate, NonManifoldFanWithCancellingNormals) {
  // Four triangles on edge 0-1, two folded flat back onto the other two (3 = 2, 5 = 4), so the
  // normals of 0 and 1 cancel exactly; OpenMesh refuses the third and fourth.
  const mesh::Topology topology =
      mesh::make_triangle_topology(6, std::vector<uint32_t>{0, 1, 2, 1, 0, 3, 0, 1, 4, 1, 0, 5});
  const std::vector<Vec3> positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0},
                                       {0, 1, 0}, {0, 0, 1}, {0, 0, 1}};
  const BindData data = tangent_space::bind(topology, positions, thesis_options());
  EXPECT_EQ(data.adjacency.non_manifold_count, 2u);
  EXPECT_EQ(data.fallback[0], Fallback::degenerate_ring);
  EXPECT_EQ(data.fallback[1], Fallback::degenerate_ring);
  const Evaluation result = evaluate(topology, data, positions, {0, 0.5f});
  EXPECT_LT(orthonormal_error(result.frames), 2e-6f);
  EXPECT_EQ(result.stats.zero_normal, 2u);
  EXPECT_EQ(result.stats.normal_from_edges, 2u);  // the edges 0-1 and 0-2 still span a plane
  const Evaluation relaxed = evaluate(topology, data, positions);
  EXPECT_LT(orthonormal_error(relaxed.frames), 2e-6f);
}

TEST(FramesDegenerate, FullyCollapsedMeshGivesTheDefinedFallbackFrame) {
  const test::TestMesh tube = test::make_tube(6, 8, 0.5f, 1.0f);
  const std::vector<Vec3> point(tube.positions.size(), Vec3(0.25f, -1.0f, 3.0f));
  const uint32_t n = tube.topology.vertex_count;
  // Bound on the collapsed mesh itself: every ring is degenerate.
  const BindData collapsed = tangent_space::bind(tube.topology, point, thesis_options());
  EXPECT_EQ(collapsed.fallback_count, n);
  // Bound on the real tube, evaluated on the collapse.
  const BindData proper = tangent_space::bind(tube.topology, tube.positions, thesis_options());
  for (const BindData* data : {&collapsed, &proper}) {
    for (const RelaxSettings relax : {RelaxSettings{}, RelaxSettings{0, 0.5f}}) {
      const Evaluation result = evaluate(tube.topology, *data, point, relax);
      EXPECT_LT(orthonormal_error(result.frames), 2e-6f);
      EXPECT_EQ(result.stats.normal_from_axis, n);
      EXPECT_EQ(result.stats.x_from_perpendicular, n);
      for (const Frame& f : result.frames) {
        EXPECT_EQ(f.z, Vec3(0, 0, 1));
        EXPECT_EQ(f.x, Vec3(1, 0, 0));
      }
    }
  }
}

TEST(FramesDegenerate, NonFinitePositionsEndInCountedFallbacks) {
  const test::TestMesh grid = test::make_grid(6, 6);
  const BindData data = tangent_space::bind(grid.topology, grid.positions, thesis_options());
  std::vector<Vec3> pose = grid.positions;
  pose[24].z = std::numeric_limits<float>::quiet_NaN();
  pose[10].x = std::numeric_limits<float>::infinity();
  for (const RelaxSettings relax : {RelaxSettings{}, RelaxSettings{0, 0.5f}}) {
    const Evaluation result = evaluate(grid.topology, data, pose, relax);
    EXPECT_LT(orthonormal_error(result.frames), 2e-6f);
    EXPECT_GT(result.stats.zero_normal, 0u);
  }
}

// --- bad arguments ---

TEST(FramesArguments, RejectsMismatchedSizesAndBadRelaxSettings) {
  const test::TestMesh grid = test::make_grid(3, 3);
  const BindData data = tangent_space::bind(grid.topology, grid.positions, thesis_options());
  std::vector<Frame> frames(grid.positions.size());
  Scratch scratch;
  auto message = [&](RelaxSettings relax, std::span<const Vec3> pose, std::span<Frame> out,
                     const BindData& bound) -> std::string {
    try {
      compute_frames(grid.topology, bound, relax, pose, out, scratch);
    } catch (const std::invalid_argument& error) {
      return error.what();
    }
    return "no exception";
  };
  const std::span<const Vec3> pose = grid.positions;
  EXPECT_NE(message({10, 1.5f}, pose, frames, data).find("strength"), std::string::npos);
  EXPECT_NE(message({10, std::nanf("")}, pose, frames, data).find("strength"), std::string::npos);
  EXPECT_NE(message({10, -0.1f}, pose, frames, data).find("strength"), std::string::npos);
  EXPECT_NE(message({max_relax_iterations + 1, 0.5f}, pose, frames, data).find("iterations"),
            std::string::npos);
  EXPECT_NE(message({}, pose.first(5), frames, data).find("5 deformed positions"),
            std::string::npos);
  EXPECT_NE(message({}, pose, std::span(frames).first(3), data).find("3 frames"),
            std::string::npos);
  const test::TestMesh other = test::make_grid(4, 3, 1.0f, test::Faces::triangles);
  const BindData other_data = tangent_space::bind(other.topology, other.positions, thesis_options());
  EXPECT_NE(message({}, pose, frames, other_data).find("bind data"), std::string::npos);
  EXPECT_EQ(message({1000, 1.0f}, pose, frames, data), "no exception");
}

}  // namespace
}  // namespace pa::tangent_space
