// Sparse frames (build_region, compute_frames_at, add_offsets_at): the same bits as
// compute_frames for every target, whatever the mesh, pose, relax and fallbacks; regions that
// grow with the edit and not with the mesh; the argument checks.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <pointanim/tangent_space.hpp>

#include "allocation_counter.hpp"
#include "run_checks.hpp"
#include "test_meshes.hpp"

namespace pa::tangent_space {
namespace {

constexpr float degree = std::numbers::pi_v<float> / 180.0f;

std::vector<Frame> dense_frames(const mesh::Topology& topology, const BindData& data,
                                const RelaxSettings& relax, std::span<const Vec3> pose) {
  std::vector<Frame> frames(topology.vertex_count);
  Scratch scratch;
  compute_frames(topology, data, relax, pose, frames, scratch);
  return frames;
}

bool same_bits(const Frame& a, const Frame& b) {
  return std::memcmp(&a, &b, sizeof(Frame)) == 0;
}

// Target sets of several shapes: one vertex, a block of consecutive indices, a scattered
// random set, every vertex, none.
std::vector<std::vector<uint32_t>> target_sets(uint32_t n) {
  std::vector<std::vector<uint32_t>> sets;
  sets.push_back({n / 2});
  std::vector<uint32_t> block;
  for (uint32_t v = n / 3; v < n / 3 + n / 10 + 1 && v < n; ++v) {
    block.push_back(v);
  }
  sets.push_back(block);
  std::mt19937 random(5);
  std::vector<uint32_t> scattered;
  for (uint32_t v = 0; v < n; ++v) {
    if (random() % 17 == 0) {
      scattered.push_back(v);
    }
  }
  sets.push_back(scattered);
  std::vector<uint32_t> all(n);
  for (uint32_t v = 0; v < n; ++v) {
    all[v] = v;
  }
  sets.push_back(all);
  sets.push_back({});
  return sets;
}

// Checks compute_frames_at against compute_frames for every target set and relax setting.
void expect_sparse_equals_dense(const test::TestMesh& mesh, std::span<const Vec3> pose,
                                const char* what) {
  const BindData data = tangent_space::bind(mesh.topology, mesh.positions);
  for (const RelaxSettings relax :
       {RelaxSettings{0, 0.5f}, RelaxSettings{1, 0.5f}, RelaxSettings{3, 1.0f}, RelaxSettings{}}) {
    const std::vector<Frame> dense = dense_frames(mesh.topology, data, relax, pose);
    Scratch scratch;  // shared across target sets: stale values from other regions must not leak
    for (const std::vector<uint32_t>& targets : target_sets(mesh.topology.vertex_count)) {
      const Region region = build_region(mesh.topology, data, relax.iterations, targets);
      std::vector<Frame> sparse(targets.size());
      compute_frames_at(mesh.topology, data, relax, region, targets, pose, sparse, scratch);
      size_t mismatches = 0;
      for (size_t i = 0; i < targets.size(); ++i) {
        mismatches += same_bits(sparse[i], dense[targets[i]]) ? 0 : 1;
      }
      EXPECT_EQ(mismatches, 0u) << what << ", " << relax.iterations << " iterations, "
                                << targets.size() << " targets";
    }
  }
}

TEST(Region, SparseFramesAreTheDenseFramesBitForBit) {
  const test::TestMesh tube = test::make_tube(40, 24, 0.5f, 6.0f);
  expect_sparse_equals_dense(tube, test::bend_positions(tube.positions, {3.0f, 120 * degree, 1}),
                             "bent quad tube");
  const test::TestMesh triangles = test::make_tube(30, 16, 0.5f, 3.0f, test::Faces::triangles);
  expect_sparse_equals_dense(triangles, test::jitter(triangles.positions, 0.05f, 3),
                             "jittered triangle tube");
  const test::TestMesh grid = test::make_grid(25, 20, 0.25f);  // boundaries
  expect_sparse_equals_dense(grid, test::jitter(grid.positions, 0.05f, 4), "jittered grid");
  const test::TestMesh sphere = test::make_icosphere(3);
  expect_sparse_equals_dense(sphere, test::jitter(sphere.positions, 0.02f, 8), "icosphere");
}

TEST(Region, FallbackFramesAreTheDenseOnesToo) {
  // Collapsed patches: zero normals (deformed-normal, edge and axis fallbacks) and coinciding
  // anchors next to ordinary vertices, so the sparse path takes every fallback branch.
  const test::TestMesh grid = test::make_grid(20, 20, 0.25f, test::Faces::triangles);
  std::vector<Vec3> pose = test::jitter(grid.positions, 0.01f, 2);
  for (uint32_t j = 8; j < 12; ++j) {
    for (uint32_t i = 8; i < 12; ++i) {
      pose[j * 21 + i] = pose[10 * 21 + 10];
    }
  }
  for (uint32_t i = 2; i < 6; ++i) {
    pose[3 * 21 + i] = Vec3(pose[3 * 21 + i].x, pose[3 * 21 + 2].y, 0.0f);  // a collinear row
  }
  const BindData data = tangent_space::bind(grid.topology, grid.positions);
  Scratch scratch;
  std::vector<Frame> frames(grid.topology.vertex_count);
  const FrameStats stats =
      compute_frames(grid.topology, data, RelaxSettings{0, 0.5f}, pose, frames, scratch);
  ASSERT_GT(stats.fallback_total(), 0u);  // the pose really exercises the fallbacks
  test::TestMesh posed = grid;
  expect_sparse_equals_dense(posed, pose, "collapsed grid");
}

TEST(Region, BitIdenticalWithOneAndTwoThreads) {
  const test::TestMesh tube = test::make_tube(200, 64, 0.5f, 6.0f, test::Faces::triangles);
  const BindData data = tangent_space::bind(tube.topology, tube.positions);
  const std::vector<Vec3> pose =
      test::jitter(test::bend_positions(tube.positions, {3.0f, 150 * degree, 1}), 0.01f, 9);
  std::vector<uint32_t> targets;
  for (uint32_t v = 3000; v < 9000; v += 2) {
    targets.push_back(v);
  }
  const Region region = build_region(tube.topology, data, 10, targets);
  std::vector<Frame> one(targets.size()), two(targets.size());
  FrameStats stats_one, stats_two;
  tbb::task_arena(1).execute([&] {
    Scratch scratch;
    stats_one = compute_frames_at(tube.topology, data, {}, region, targets, pose, one, scratch);
  });
  tbb::task_arena(2).execute([&] {
    Scratch scratch;
    stats_two = compute_frames_at(tube.topology, data, {}, region, targets, pose, two, scratch);
  });
  EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(Frame)), 0);
  EXPECT_EQ(std::memcmp(&stats_one, &stats_two, sizeof(FrameStats)), 0);
}

TEST(Region, AddOffsetsAddsTheDenseFramesTimesTheOffsetsAndTouchesNothingElse) {
  const test::TestMesh tube = test::make_tube(40, 24, 0.5f, 6.0f);
  const BindData data = tangent_space::bind(tube.topology, tube.positions);
  const std::vector<Vec3> pose = test::bend_positions(tube.positions, {3.0f, 90 * degree, 1});
  const std::vector<Frame> dense = dense_frames(tube.topology, data, {}, pose);
  std::vector<uint32_t> targets;
  std::vector<Vec3> offsets;
  for (uint32_t v = 400; v < 600; v += 3) {
    targets.push_back(v);
    offsets.push_back(Vec3(0.01f * static_cast<float>(v % 7), -0.02f, 0.03f));
  }
  const Region region = build_region(tube.topology, data, 10, targets);
  const Vec3 untouched(-7.0f, 8.0f, 9.0f);
  std::vector<Vec3> displayed(pose.size(), untouched);
  Scratch scratch;
  add_offsets_at(tube.topology, data, {}, region, targets, offsets, pose, displayed, scratch);
  size_t i = 0;
  for (uint32_t v = 0; v < pose.size(); ++v) {
    if (i < targets.size() && targets[i] == v) {
      const Vec3 expected = pose[v] + offset_to_world(dense[v], offsets[i]);
      EXPECT_EQ(std::memcmp(&displayed[v], &expected, sizeof(Vec3)), 0) << "vertex " << v;
      ++i;
    } else {
      EXPECT_EQ(displayed[v], untouched) << "vertex " << v;
    }
  }
  // A hand-computed case: the identity frame maps (1, 2, 3) to itself.
  EXPECT_EQ(offset_to_world(Frame{}, Vec3(1, 2, 3)), Vec3(1, 2, 3));
  EXPECT_EQ(offset_to_world(Frame{{0, 1, 0}, {-1, 0, 0}, {0, 0, 1}}, Vec3(1, 2, 3)),
            Vec3(-2, 1, 3));
}

TEST(Region, GrowsWithTheEditNotWithTheMesh) {
  // One vertex in the middle of a small and of a large grid: the same region size. On the large
  // grid the passes stay lists (far below the dense threshold) and are nested, pass by pass.
  auto region_of_centre = [](uint32_t cells, uint32_t iterations) {
    const test::TestMesh grid = test::make_grid(cells, cells, 1.0f / static_cast<float>(cells));
    const BindData data = tangent_space::bind(grid.topology, grid.positions);
    const uint32_t centre = (cells / 2) * (cells + 1) + cells / 2;
    return build_region(grid.topology, data, iterations, std::vector<uint32_t>{centre});
  };
  const Region small = region_of_centre(60, 10);
  const Region large = region_of_centre(300, 10);
  EXPECT_EQ(small.relaxed_vertex_updates(), large.relaxed_vertex_updates());
  ASSERT_EQ(large.passes->pass_dense.size(), 10u);
  for (uint32_t pass = 0; pass < 10; ++pass) {
    EXPECT_EQ(large.passes->pass_dense[pass], 0);
    const std::vector<uint32_t> vertices = large.pass_vertices(pass);
    EXPECT_TRUE(std::is_sorted(vertices.begin(), vertices.end()));
    if (pass + 1 < 10) {
      const std::vector<uint32_t> next = large.pass_vertices(pass + 1);
      EXPECT_TRUE(std::includes(vertices.begin(), vertices.end(), next.begin(), next.end()))
          << "pass " << pass;
      EXPECT_GT(vertices.size(), next.size());  // each earlier pass reads one ring more
    }
  }
  // On a quad grid one edge ring adds the four axis neighbours: a diamond. The last pass holds
  // the two triangle rings of the centre, each earlier pass a diamond one step larger, so the
  // first pass (9 steps more) is at least the diamond of radius 9 (2*9*10 + 1 = 181 vertices).
  EXPECT_GE(large.pass_vertices(0).size(), 181u);
  // Stored as runs of consecutive indices: a diamond of radius 9 or more on a grid numbered row
  // by row is one run per row it crosses (19 rows or more), never one run per vertex.
  EXPECT_GE(large.passes->pass_offsets[1] - large.passes->pass_offsets[0], 19u);
  EXPECT_LT(large.passes->pass_offsets[1] - large.passes->pass_offsets[0], 40u);
  EXPECT_LT(large.relaxed_vertex_updates(), 10u * 1000u);  // of 906,010 for dense passes
  // Every vertex a target: every pass dense, no lists.
  const test::TestMesh grid = test::make_grid(10, 10);
  const BindData data = tangent_space::bind(grid.topology, grid.positions);
  std::vector<uint32_t> all(grid.topology.vertex_count);
  for (uint32_t v = 0; v < all.size(); ++v) {
    all[v] = v;
  }
  const Region dense = build_region(grid.topology, data, 4, all);
  EXPECT_EQ(dense.passes->pass_runs.size(), 0u);
  EXPECT_EQ(std::count(dense.passes->pass_dense.begin(), dense.passes->pass_dense.end(), 1), 4);
  EXPECT_EQ(dense.relaxed_vertex_updates(), 4u * 121u);
  // No relax: no passes at all.
  EXPECT_EQ(build_region(grid.topology, data, 0, all).pass_count(), 0u);
}

TEST(Region, EveryPassHoldsWhatTheNextOneAndTheFramesRead) {
  // Structure, checked independently of the frame arithmetic: the last pass holds the corners
  // of the triangles around every target and around every target's neighbours (the edge-normal
  // fallback reads those), and every earlier pass holds the next pass plus its edge ring.
  const test::TestMesh grid = test::make_grid(80, 80, 0.1f, test::Faces::triangles);
  const BindData data = tangent_space::bind(grid.topology, grid.positions);
  const std::vector<uint32_t> targets = {10 * 81 + 70, 40 * 81 + 40, 40 * 81 + 41};
  const uint32_t k = 6;
  const Region region = build_region(grid.topology, data, k, targets);
  auto pass = [&](uint32_t p) { return region.pass_vertices(p); };
  auto corners_around = [&](const std::vector<uint32_t>& vertices) {
    std::vector<uint32_t> out;
    for (const uint32_t v : vertices) {
      for (const uint32_t t : data.adjacency.incident_triangles(v)) {
        const glm::uvec3 tri = grid.topology.triangles[t];
        out.insert(out.end(), {tri.x, tri.y, tri.z});
      }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  };
  std::vector<uint32_t> rings_of_targets;
  for (const uint32_t v : targets) {
    rings_of_targets.push_back(v);
    for (const uint32_t w : data.adjacency.ring(v)) {
      rings_of_targets.push_back(w);
    }
  }
  std::sort(rings_of_targets.begin(), rings_of_targets.end());
  const std::vector<uint32_t> read_by_frames = corners_around(rings_of_targets);
  ASSERT_EQ(region.passes->pass_dense, std::vector<uint8_t>(k, 0));
  const std::vector<uint32_t> last = pass(k - 1);
  EXPECT_TRUE(
      std::includes(last.begin(), last.end(), read_by_frames.begin(), read_by_frames.end()));
  for (uint32_t p = 0; p + 1 < k; ++p) {
    std::vector<uint32_t> read = pass(p + 1);
    for (const uint32_t v : pass(p + 1)) {
      for (const uint32_t w : data.adjacency.ring(v)) {
        read.push_back(w);
      }
    }
    std::sort(read.begin(), read.end());
    read.erase(std::unique(read.begin(), read.end()), read.end());
    const std::vector<uint32_t> written = pass(p);
    EXPECT_TRUE(std::includes(written.begin(), written.end(), read.begin(), read.end()))
        << "pass " << p;
  }
}

TEST(Region, PassesAreAscendingDisjointRunsOfBoundedLength) {
  // A wide grid numbered row by row: the rows a pass covers follow one another in index order,
  // one long stretch of consecutive vertices that must be split into runs of at most
  // max_run_length (so threads can share a pass) and where the ring size changes (the border
  // vertices), and the frames stay the dense ones.
  const uint32_t columns = 1500;
  const uint32_t rows = 20;
  const test::TestMesh grid = test::make_grid(columns, rows, 0.01f, test::Faces::triangles);
  const std::vector<Vec3> pose = test::jitter(grid.positions, 0.002f, 11);
  const BindData data = tangent_space::bind(grid.topology, grid.positions);
  std::vector<uint32_t> targets;
  for (uint32_t c = 0; c <= columns; ++c) {
    targets.push_back(10 * (columns + 1) + c);  // row 10, whole
  }
  const RelaxSettings relax{3, 0.5f};
  const Region region = build_region(grid.topology, data, relax.iterations, targets);
  ASSERT_EQ(region.passes->pass_dense, std::vector<uint8_t>(3, 0));
  size_t split_runs = 0;
  for (uint32_t p = 0; p < 3; ++p) {
    uint32_t previous_end = 0;
    uint64_t covered = 0;
    for (uint32_t r = region.passes->pass_offsets[p]; r < region.passes->pass_offsets[p + 1]; ++r) {
      // (Order, bounds and ring sizes: expect_valid_runs below.)
      const VertexRun run = region.passes->pass_runs[r];
      covered += run.end - run.begin;
      if (run.degree == list_run)
        continue;
      split_runs += run.begin == previous_end && r > region.passes->pass_offsets[p] ? 1 : 0;
      previous_end = run.end;
    }
    EXPECT_EQ(covered, region.pass_vertices(p).size());
    const std::span<const VertexRun> pass_runs(
        region.passes->pass_runs.data() + region.passes->pass_offsets[p],
        region.passes->pass_runs.data() + region.passes->pass_offsets[p + 1]);
    EXPECT_GT(test::expect_valid_runs(data.adjacency, pass_runs, region.passes->pass_list), covered / 2);
  }
  // The last pass holds rows 8 to 12 (two triangle rings around row 10): 5 x 1501 consecutive
  // vertices, so at least 7 runs of which 6 continue the previous one.
  EXPECT_GE(region.passes->pass_offsets[3] - region.passes->pass_offsets[2], 7u);
  EXPECT_GT(split_runs, 0u);
  const std::vector<Frame> dense = dense_frames(grid.topology, data, relax, pose);
  std::vector<Frame> sparse(targets.size());
  Scratch scratch;
  compute_frames_at(grid.topology, data, relax, region, targets, pose, sparse, scratch);
  size_t mismatches = 0;
  for (size_t i = 0; i < targets.size(); ++i) {
    mismatches += same_bits(sparse[i], dense[targets[i]]) ? 0 : 1;
  }
  EXPECT_EQ(mismatches, 0u);
}

TEST(Region, ReusedScratchAllocatesNothing) {
  const test::TestMesh tube = test::make_tube(60, 24, 0.5f, 6.0f);
  const BindData data = tangent_space::bind(tube.topology, tube.positions);
  std::vector<uint32_t> targets = {100, 101, 102, 500, 501};
  std::vector<Vec3> offsets(targets.size(), Vec3(0.1f, 0.0f, 0.0f));
  const Region region = build_region(tube.topology, data, 10, targets);
  std::vector<Frame> frames(targets.size());
  std::vector<Vec3> displayed(tube.positions.size());
  Scratch scratch;
  compute_frames_at(tube.topology, data, {}, region, targets, tube.positions, frames, scratch);
  tbb::task_arena(1).execute([&] {
    const uint64_t before = test::allocation_count();
    compute_frames_at(tube.topology, data, {}, region, targets, tube.positions, frames, scratch);
    add_offsets_at(tube.topology, data, {}, region, targets, offsets, tube.positions, displayed,
                   scratch);
    EXPECT_EQ(test::allocation_count(), before);
  });
}

TEST(Region, RefusesBadTargetsAndMismatchedRegions) {
  const test::TestMesh grid = test::make_grid(4, 4);
  const BindData data = tangent_space::bind(grid.topology, grid.positions);
  const std::vector<uint32_t> unsorted = {3, 2};
  const std::vector<uint32_t> repeated = {2, 2};
  const std::vector<uint32_t> outside = {1, 25};
  EXPECT_THROW(build_region(grid.topology, data, 2, unsorted), std::invalid_argument);
  EXPECT_THROW(build_region(grid.topology, data, 2, repeated), std::invalid_argument);
  EXPECT_THROW(build_region(grid.topology, data, 2, outside), std::invalid_argument);
  EXPECT_THROW(build_region(grid.topology, data, max_relax_iterations + 1, {}),
               std::invalid_argument);
  const test::TestMesh other = test::make_grid(5, 4);
  EXPECT_THROW(build_region(other.topology, data, 2, {}), std::invalid_argument);

  const std::vector<uint32_t> targets = {1, 7};
  const std::vector<uint32_t> others = {1, 8};
  const Region region = build_region(grid.topology, data, 2, targets);
  std::vector<Frame> frames(2);
  Scratch scratch;
  const RelaxSettings two{2, 0.5f};
  EXPECT_NO_THROW(compute_frames_at(grid.topology, data, two, region, targets, grid.positions,
                                    frames, scratch));
  EXPECT_THROW(compute_frames_at(grid.topology, data, RelaxSettings{3, 0.5f}, region, targets,
                                 grid.positions, frames, scratch),
               std::invalid_argument);
  EXPECT_THROW(
      compute_frames_at(grid.topology, data, two, region, others, grid.positions, frames, scratch),
      std::invalid_argument);
  std::vector<Frame> too_few(1);
  EXPECT_THROW(compute_frames_at(grid.topology, data, two, region, targets, grid.positions, too_few,
                                 scratch),
               std::invalid_argument);
  std::vector<Vec3> in_place = grid.positions;
  const std::vector<Vec3> offsets(2, Vec3(0.0f));
  EXPECT_THROW(add_offsets_at(grid.topology, data, two, region, targets, offsets, in_place,
                              in_place, scratch),
               std::invalid_argument);
}

}  // namespace
}  // namespace pa::tangent_space
