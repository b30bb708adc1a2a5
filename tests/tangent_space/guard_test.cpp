// Welds, small pieces and the fold guard (docs/tangent-space.md, "Welds, small pieces and the
// fold guard"): what each promises, checked on generated meshes against values computed here.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include <pointanim/tangent_space.hpp>

#include "patch_field.hpp"
#include "relax.hpp"
#include "test_meshes.hpp"

namespace pa::tangent_space {
namespace {

using test::TestMesh;

float angle_degrees(Vec3 a, Vec3 b) {
  const float c = glm::dot(glm::normalize(a), glm::normalize(b));
  return std::acos(std::fmax(-1.0f, std::fmin(1.0f, c))) * 57.2957795f;
}

std::vector<Frame> frames_of(const TestMesh& mesh, const BindData& bind_data,
                             std::span<const Vec3> deformed, FrameStats* stats = nullptr) {
  std::vector<Frame> frames(mesh.positions.size());
  Scratch scratch;
  const FrameStats s =
      compute_frames(mesh.topology, bind_data, RelaxSettings{}, deformed, frames, scratch);
  if (stats != nullptr)
    *stats = s;
  return frames;
}

TEST(FitRotation, RecoversAKnownRotationFromVolumeAndPlanarClouds) {
  const glm::dquat truth = glm::angleAxis(2.5, glm::normalize(glm::dvec3(0.3, -0.5, 0.8)));
  const glm::dvec3 points[5] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, -1, 0.5}, {0.2, 0.3, -1}};
  for (const bool planar : {false, true}) {
    double m[3][3] = {};
    for (glm::dvec3 p : points) {
      if (planar)
        p.z = 0.0;
      const glm::dvec3 b = truth * p;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          m[i][j] += p[i] * b[j];
    }
    glm::dquat fitted;
    ASSERT_TRUE(detail::fit_rotation(m, fitted)) << (planar ? "planar" : "volume");
    EXPECT_NEAR(std::fabs(glm::dot(fitted, truth)), 1.0, 1e-9) << (planar ? "planar" : "volume");
  }
  double zero[3][3] = {};
  glm::dquat none;
  EXPECT_FALSE(detail::fit_rotation(zero, none));
}

// The four-lane fit gives fit_rotation's bits, fitted flags and eigenvalues lane by lane, for
// rotated volume, planar, collinear and noisy clouds, zero and non-finite matrices, with and
// without an upper bound, in groups of 1 to 4.
// Planted: the Newton loop stopping every lane when the first converges fails it.
TEST(FitRotation, TheFourLaneFitGivesFitRotationsBits) {
  if (!detail::wide_simd_enabled())
    GTEST_SKIP() << "no AVX2 here";
  uint32_t seed = 777u;
  auto uniform = [&seed] {
    seed = seed * 1664525u + 1013904223u;
    return static_cast<double>(seed >> 8) / 16777216.0 - 0.5;
  };
  std::vector<std::array<double, 9>> matrices;
  std::vector<double> bounds;
  for (int i = 0; i < 400; ++i) {
    const int kind = i % 8;
    const glm::dquat turn = glm::angleAxis(
        6.0 * uniform(), glm::normalize(glm::dvec3(uniform(), uniform(), uniform()) + 1e-3));
    std::array<double, 9> m{};
    double rest = 0.0, moved = 0.0;
    for (int k = 0; k < 6; ++k) {
      glm::dvec3 p(uniform(), uniform(), uniform());
      if (kind == 1)
        p.z = 0.0;  // planar
      if (kind == 2)
        p = glm::dvec3(1.0, 0.5, -0.25) * uniform();  // collinear
      glm::dvec3 b = turn * p;
      if (kind == 3)
        b += 0.2 * glm::dvec3(uniform(), uniform(), uniform());  // not rigid
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          m[3 * r + c] += p[r] * b[c];
      rest += glm::dot(p, p);
      moved += glm::dot(b, b);
    }
    if (kind == 4)
      m.fill(0.0);
    if (kind == 5)
      m[4] = std::numeric_limits<double>::infinity();
    matrices.push_back(m);
    bounds.push_back(kind % 2 == 0 ? 0.5 * (rest + moved) : 0.0);
  }
  uint32_t fitted_count = 0;
  for (size_t first = 0, count = 1; first < matrices.size();
       first += count, count = count % 4 + 1) {
    count = std::min(count, matrices.size() - first);
    double m[4][9], bound[4], q[4][4], lambda[4];
    for (size_t j = 0; j < count; ++j) {
      std::copy(matrices[first + j].begin(), matrices[first + j].end(), m[j]);
      bound[j] = bounds[first + j];
    }
    const uint32_t fitted =
        detail::fit_rotations4(m, bound, static_cast<uint32_t>(count), q, lambda);
    for (size_t j = 0; j < count; ++j) {
      double single[3][3];
      std::copy(m[j], m[j] + 9, &single[0][0]);
      glm::dquat expected;
      double expected_lambda = 0.0;
      const bool ok = detail::fit_rotation(single, expected, expected_lambda, bound[j]);
      ASSERT_EQ(((fitted >> j) & 1u) != 0, ok) << "matrix " << first + j;
      if (!ok)
        continue;
      ++fitted_count;
      ASSERT_EQ(std::memcmp(&lambda[j], &expected_lambda, sizeof(double)), 0) << first + j;
      const double expected_q[4] = {expected.w, expected.x, expected.y, expected.z};
      ASSERT_EQ(std::memcmp(q[j], expected_q, sizeof(expected_q)), 0) << "matrix " << first + j;
    }
  }
  EXPECT_GT(fitted_count, matrices.size() / 2);
}

// Planted: welds ignoring the keys (every co-located vertex one point) failed the keyed half.
TEST(Weld, CoLocatedCornersShareOneFrameUnlessTheirKeysDiffer) {
  const TestMesh tube = test::unweld(test::make_tube(12, 10, 0.5f, 3.0f));
  const BindData welded = tangent_space::bind(tube.topology, tube.positions);
  EXPECT_GT(welded.welded_vertex_count, tube.positions.size() / 2);
  const std::vector<Vec3> bent = test::bend_positions(tube.positions, test::Bend{1.5f, 1.2f, 1.0f});
  const std::vector<Frame> frames = frames_of(tube, welded, bent);
  for (uint32_t v = 0; v < tube.positions.size(); ++v) {
    const uint32_t r = welded.frame_vertex(v);
    ASSERT_EQ(std::memcmp(&frames[v], &frames[r], sizeof(Frame)), 0) << "vertex " << v;
  }
  // Keys that differ per polygon (every corner its own key) weld nothing.
  std::vector<uint64_t> keys(tube.positions.size());
  for (uint32_t v = 0; v < keys.size(); ++v)
    keys[v] = v;
  BindOptions options;
  options.weld_keys = keys;
  const BindData apart = tangent_space::bind(tube.topology, tube.positions, options);
  EXPECT_EQ(apart.welded_vertex_count, 0u);
  EXPECT_TRUE(apart.weld_representative.empty());
}

// A lone triangle far from the origin beside a large piece: unrelaxed, its frame is its own
// plane (ten passes at 0.5 would have shrunk it by 0.25^10 into rounding noise).
// Planted: keep_small_pieces ignored (the triangle relaxed) failed the normal check.
TEST(SmallPieces, ALoneTriangleKeepsItsOwnNormal) {
  TestMesh mesh = test::make_tube(20, 12, 0.5f, 3.0f);
  const auto base = static_cast<uint32_t>(mesh.positions.size());
  mesh.positions.push_back(Vec3(1000.0f, 0.0f, 0.0f));
  mesh.positions.push_back(Vec3(1000.01f, 0.0f, 0.0f));
  mesh.positions.push_back(Vec3(1000.0f, 0.01f, 0.001f));
  std::vector<uint32_t> sizes, corners;
  for (uint32_t p = 0; p < mesh.topology.polygon_count(); ++p) {
    sizes.push_back(mesh.topology.polygon_offsets[p + 1] - mesh.topology.polygon_offsets[p]);
    for (uint32_t c = mesh.topology.polygon_offsets[p]; c < mesh.topology.polygon_offsets[p + 1];
         ++c)
      corners.push_back(mesh.topology.polygon_indices[c]);
  }
  sizes.push_back(3);
  corners.insert(corners.end(), {base, base + 1, base + 2});
  mesh.topology = mesh::make_topology(base + 3, sizes, corners);
  const BindData data = tangent_space::bind(mesh.topology, mesh.positions);
  EXPECT_EQ(data.small_piece_vertex_count, 3u);
  const Vec3 normal = glm::normalize(glm::cross(mesh.positions[base + 1] - mesh.positions[base],
                                                mesh.positions[base + 2] - mesh.positions[base]));
  const std::vector<Frame> frames = frames_of(mesh, data, mesh.positions);
  for (uint32_t v = base; v < base + 3; ++v)
    EXPECT_LT(angle_degrees(frames[v].z, normal), 0.01f) << "vertex " << v;
}

// Rigid motion is exact with the guard on (it compares rotations of rigid patches, which turn
// with the mesh), and the guard leaves a rigidly moved mesh alone.
TEST(FoldGuard, RigidMotionTurnsEveryFrameWithTheMesh) {
  const TestMesh tube = test::make_tube(30, 16, 0.5f, 4.0f, test::Faces::triangles);
  const BindData data = tangent_space::bind(tube.topology, tube.positions);
  ASSERT_NE(data.patch_field, nullptr);
  FrameStats rest_stats, moved_stats;
  const std::vector<Frame> rest = frames_of(tube, data, tube.positions, &rest_stats);
  const glm::mat3 r = test::rotation(Vec3(0.2f, 1.0f, -0.4f), 2.2f);
  const std::vector<Vec3> moved = test::rigid_transform(tube.positions, r, Vec3(3, -1, 7));
  const std::vector<Frame> turned = frames_of(tube, data, moved, &moved_stats);
  EXPECT_EQ(rest_stats.guard_turned, 0u);
  EXPECT_EQ(moved_stats.guard_turned, 0u);
  for (size_t v = 0; v < rest.size(); ++v) {
    EXPECT_LT(glm::length(turned[v].x - r * rest[v].x), 2e-5f) << v;
    EXPECT_LT(glm::length(turned[v].z - r * rest[v].z), 2e-5f) << v;
  }
}

// In a deep linear-blend fold the surface frame flips; the guard keeps the inner elbow's
// normal on the side of the rigidly carried rest normal. Planted: guard_frame returning `kept`
// always failed with the thesis's 180-degree flips.
TEST(FoldGuard, TheInnerElbowOfADeepBendDoesNotFlip) {
  const TestMesh tube = test::make_tube(41, 16, 0.25f, 2.0f);
  const BindData data = tangent_space::bind(tube.topology, tube.positions);
  const std::vector<Frame> rest = frames_of(tube, data, tube.positions);
  const test::Bend bend{1.0f, 160.0f * 3.14159265f / 180.0f, 0.25f};
  FrameStats stats;
  const std::vector<Frame> bent =
      frames_of(tube, data, test::bend_positions(tube.positions, bend), &stats);
  EXPECT_GT(stats.guard_turned, 0u);
  float worst = 0.0f;
  for (size_t v = 0; v < rest.size(); ++v) {
    const Vec3 carried = test::bend_rotation(bend, tube.positions[v].x) * rest[v].z;
    worst = std::fmax(worst, angle_degrees(bent[v].z, carried));
  }
  EXPECT_LT(worst, 90.0f);
}

// The guard's clusters are per frame and per cluster: the sparse path and any thread count give
// the dense frames' bits.
TEST(FoldGuard, SparseAndThreadedFramesAreTheDenseBits) {
  const TestMesh tube = test::make_tube(60, 24, 0.25f, 3.0f);
  const BindData data = tangent_space::bind(tube.topology, tube.positions);
  const std::vector<Vec3> bent =
      test::bend_positions(tube.positions, test::Bend{1.5f, 150.0f * 3.14159265f / 180.0f, 0.3f});
  std::vector<Frame> one_thread;
  tbb::task_arena(1).execute([&] { one_thread = frames_of(tube, data, bent); });
  std::vector<Frame> two_threads;
  tbb::task_arena(2).execute([&] { two_threads = frames_of(tube, data, bent); });
  ASSERT_EQ(std::memcmp(one_thread.data(), two_threads.data(), one_thread.size() * sizeof(Frame)),
            0);
  std::vector<uint32_t> targets;
  for (uint32_t v = 0; v < tube.positions.size(); ++v)
    if (std::fabs(tube.positions[v].x - 1.5f) < 0.2f && v % 3 == 0)
      targets.push_back(v);
  const Region region = build_region(tube.topology, data, RelaxSettings{}.iterations, targets);
  EXPECT_LT(region.guard_sum_clusters.size(), data.patch_field->cluster_count);
  std::vector<Frame> sparse(targets.size());
  Scratch scratch;
  compute_frames_at(tube.topology, data, RelaxSettings{}, region, targets, bent, sparse, scratch);
  for (size_t i = 0; i < targets.size(); ++i)
    ASSERT_EQ(std::memcmp(&sparse[i], &one_thread[targets[i]], sizeof(Frame)), 0)
        << "vertex " << targets[i];
}

// A coarse tube skinned rigidly to three joints by x (thirds of its length), with a thin blend
// of joints 0 and 1 at the first border: the skin hint's inputs.
struct SkinnedTube {
  TestMesh tube = test::make_tube(13, 8, 0.25f, 3.0f);
  std::vector<uint32_t> joints;
  std::vector<float> weights;
  SkinnedTube() {
    for (const Vec3& p : tube.positions) {
      const uint32_t joint = p.x < 1.0f ? 0u : (p.x < 2.0f ? 1u : 2u);
      const float blend = std::fabs(p.x - 1.0f) < 0.05f ? 0.5f : 0.0f;
      joints.insert(joints.end(), {joint, joint == 0 ? 1u : joint - 1});
      weights.insert(weights.end(), {1.0f - blend, blend});
    }
  }
  BindData bind(std::span<const uint32_t> joint_indices) const {
    BindOptions options;
    options.skin_influences = 2;
    options.skin_joints = joint_indices;
    options.skin_weights = weights;
    return tangent_space::bind(tube.topology, tube.positions, options);
  }
};

// With a skin hint no cluster holds vertices of two dominant joints (the blend ring's ties may
// side with either), none has fewer than four vertices, and a patch gives no weight to a cluster
// that shares no skin with its own. Without it, clusters cross the joints (the hint matters).
TEST(FoldGuardSkinHint, ClustersKeepToOneJointAndPatchesToSharedSkin) {
  const SkinnedTube skinned;
  const BindData data = skinned.bind(skinned.joints);
  const detail::PatchField& field = *data.patch_field;
  auto dominant = [&](uint32_t v) {
    return skinned.weights[2 * v] >= skinned.weights[2 * v + 1] ? skinned.joints[2 * v]
                                                                : skinned.joints[2 * v + 1];
  };
  auto tied = [&](uint32_t v) { return skinned.weights[2 * v] == skinned.weights[2 * v + 1]; };
  std::vector<std::vector<uint32_t>> joints_of(field.cluster_count);
  for (uint32_t c = 0; c < field.cluster_count; ++c) {
    const uint32_t begin = field.member_offsets[c], end = field.member_offsets[c + 1];
    EXPECT_GE(end - begin, 4u) << "cluster " << c;
    for (uint32_t k = begin; k < end; ++k) {
      const uint32_t v = field.members[k];
      if (!tied(v))
        joints_of[c].push_back(dominant(v));
    }
    std::sort(joints_of[c].begin(), joints_of[c].end());
    // A cluster crosses joints only where a joint's few vertices (under four, too few for a
    // rotation) were merged into it.
    uint32_t small_parts = 0;
    for (auto at = joints_of[c].begin(); at != joints_of[c].end();) {
      const auto next = std::upper_bound(at, joints_of[c].end(), *at);
      small_parts += next - at < 4 ? 1u : 0u;
      at = next;
    }
    joints_of[c].erase(std::unique(joints_of[c].begin(), joints_of[c].end()), joints_of[c].end());
    EXPECT_LE(joints_of[c].size(), 1u + small_parts) << "cluster " << c << " crosses joints";
  }
  uint32_t zero_weights = 0;
  for (uint32_t c = 0; c < field.cluster_count; ++c) {
    for (uint32_t k = field.patch_offsets[c]; k < field.patch_offsets[c + 1]; ++k) {
      const uint32_t d = field.patch_clusters[k];
      const bool disjoint = joints_of[c].size() == 1 && joints_of[d].size() == 1 &&
                            std::abs(int(joints_of[c][0]) - int(joints_of[d][0])) == 2;
      if (disjoint) {
        EXPECT_EQ(field.patch_weights[k], 0.0f) << "clusters " << c << " and " << d;
        ++zero_weights;
      }
    }
  }
  EXPECT_GT(zero_weights, 0u);  // the patches do reach across a whole third
  const BindData plain = tangent_space::bind(skinned.tube.topology, skinned.tube.positions);
  bool crosses = false;
  const detail::PatchField& unhinted = *plain.patch_field;
  for (uint32_t c = 0; c < unhinted.cluster_count && !crosses; ++c) {
    for (uint32_t k = unhinted.member_offsets[c] + 1; k < unhinted.member_offsets[c + 1]; ++k) {
      const uint32_t a = unhinted.members[unhinted.member_offsets[c]], b = unhinted.members[k];
      crosses = crosses || (!tied(a) && !tied(b) && dominant(a) != dominant(b));
    }
  }
  EXPECT_TRUE(crosses);
}

// Hosts number joints differently (glTF joint order, Blender vertex groups): the bind data
// depends on which vertices share a joint, not on the joints' numbers.
TEST(FoldGuardSkinHint, RenumberedJointsBindTheSameField) {
  const SkinnedTube skinned;
  std::vector<uint32_t> renumbered(skinned.joints);
  for (uint32_t& j : renumbered)
    j = 7 - 3 * j;  // 0, 1, 2 -> 7, 4, 1: the order reversed too
  const BindData a = skinned.bind(skinned.joints), b = skinned.bind(renumbered);
  EXPECT_EQ(a.patch_field->members, b.patch_field->members);
  EXPECT_EQ(a.patch_field->member_offsets, b.patch_field->member_offsets);
  EXPECT_EQ(a.patch_field->patch_clusters, b.patch_field->patch_clusters);
  EXPECT_EQ(a.patch_field->patch_weights, b.patch_field->patch_weights);
}

TEST(FoldGuardSkinHint, BadHintsAreRefused) {
  const SkinnedTube skinned;
  BindOptions options;
  options.skin_influences = 2;
  options.skin_joints = skinned.joints;
  const std::vector<float> short_weights(skinned.weights.begin(), skinned.weights.end() - 1);
  options.skin_weights = short_weights;
  EXPECT_THROW(tangent_space::bind(skinned.tube.topology, skinned.tube.positions, options),
               std::invalid_argument);
  std::vector<float> heavy(skinned.weights);
  heavy[5] = 1.5f;
  options.skin_weights = heavy;
  EXPECT_THROW(tangent_space::bind(skinned.tube.topology, skinned.tube.positions, options),
               std::invalid_argument);
}

// The eight-lane guard gives guard_frame's bits and actions lane by lane: frames turned from their
// patch frame by 0 to 30 degrees about random axes (kept, turned and replaced ones), in blocks
// of 1 to 8 lanes.
// Planted: the rest quaternion read in the wrong order, a lane's blend slots shifted, or the
// replaced bits taken from the kept mask, fails it.
TEST(FoldGuard, TheEightLaneGuardGivesGuardFramesBits) {
  if (!detail::wide_simd_enabled())
    GTEST_SKIP() << "no AVX2 here";
  const TestMesh tube = test::make_tube(41, 16, 0.25f, 2.0f, test::Faces::triangles);
  const BindData data = tangent_space::bind(tube.topology, tube.positions);
  const detail::PatchField& field = *data.patch_field;
  const std::vector<Vec3> bent =
      test::bend_positions(tube.positions, test::Bend{1.0f, 120.0f * 3.14159265f / 180.0f, 0.25f});
  Scratch scratch;
  scratch.cluster_states.resize(detail::state_stride * field.cluster_count);
  // (and the zero rotation unused blend slots name)
  scratch.cluster_rotations.resize(detail::rotation_stride * (field.cluster_count + 1));
  detail::compute_cluster_rotations(field, bent, nullptr, nullptr, scratch);
  const float* rotations = scratch.cluster_rotations.data();
  // Each vertex's patch frame: guard_frame replaces a frame turned by 90 degrees with it.
  const uint32_t n = static_cast<uint32_t>(tube.positions.size());
  std::vector<Frame> frames(n);
  uint32_t seed = 12345u;
  auto uniform = [&seed] {
    seed = seed * 1664525u + 1013904223u;
    return static_cast<float>(seed >> 8) / 16777216.0f;
  };
  for (uint32_t v = 0; v < n; ++v) {
    Frame patch{Vec3(0, 0, 1), Vec3(0, -1, 0), Vec3(1, 0, 0)};
    detail::guard_frame(field, rotations, v, patch);
    const Vec3 axis = glm::normalize(Vec3(uniform() - 0.5f, uniform() - 0.5f, uniform() - 0.5f));
    const glm::mat3 turn = test::rotation(axis, 30.0f * uniform() * 3.14159265f / 180.0f);
    frames[v] = Frame{turn * patch.x, turn * patch.y, turn * patch.z};
  }
  const detail::GuardView view = detail::guard_view(field, rotations);
  uint32_t seen[3] = {0, 0, 0};
  for (uint32_t first = 0, count = 1; first < n; first += count, count = count % 8 + 1) {
    count = std::min(count, n - first);
    uint32_t vertices[8];
    float axes[8][12] = {};  // x, y, z of each lane's frame, four floats each
    for (uint32_t j = 0; j < count; ++j) {
      vertices[j] = first + j;
      const Frame& f = frames[first + j];
      for (int c = 0; c < 3; ++c) {
        axes[j][c] = f.x[c];
        axes[j][4 + c] = f.y[c];
        axes[j][8 + c] = f.z[c];
      }
    }
    const uint32_t actions = detail::guard_frames8(view, vertices, count, &axes[0][0]);
    for (uint32_t j = 0; j < count; ++j) {
      Frame expected = frames[first + j];
      const detail::GuardAction action = detail::guard_frame(field, rotations, first + j, expected);
      const bool turned = (actions >> j) & 1u, replaced = (actions >> (8 + j)) & 1u;
      ASSERT_EQ(turned, action != detail::GuardAction::kept) << "vertex " << first + j;
      ASSERT_EQ(replaced, action == detail::GuardAction::replaced) << "vertex " << first + j;
      ++seen[static_cast<int>(action)];
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(axes[j][c], expected.x[c]) << "vertex " << first + j;
        ASSERT_EQ(axes[j][4 + c], expected.y[c]) << "vertex " << first + j;
        ASSERT_EQ(axes[j][8 + c], expected.z[c]) << "vertex " << first + j;
      }
    }
  }
  for (int action = 0; action < 3; ++action)
    EXPECT_GT(seen[action], n / 10) << "action " << action;
}

}  // namespace
}  // namespace pa::tangent_space
