// The four-lane per-frame code (src/tangent_space/simd.hpp, relax.cpp, frames.cpp) against the
// scalar formulas of docs/tangent-space.md, written out here one coordinate at a time: the same
// bits for every degree (the unrolled 4 and 6 and the general loop), far from the origin, and for
// normals that need the tiny/huge rescaling of normalize_or_zero.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <pointanim/tangent_space.hpp>

#include "relax.hpp"
#include "runs.hpp"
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


bool same_bits(Vec3 a, Vec3 b) {
  return std::memcmp(&a, &b, sizeof(Vec3)) == 0;
}

// relax_positions as docs/tangent-space.md states it, scalar: relative to the origin vertex's
// deformed position, dx = 0; dx += q.x - p.x; x' = (p.x - o.x) + (strength / degree) * dx.
std::vector<Vec3> scalar_relax(const BindData& data, const RelaxSettings& relax,
                               const std::vector<Vec3>& deformed) {
  std::vector<Vec3> source = deformed;
  Vec3 origin = deformed[data.origin_vertex];
  const mesh::Adjacency& a = data.adjacency;
  for (uint32_t pass = 0; pass < relax.iterations; ++pass) {
    std::vector<Vec3> target(source.size());
    for (uint32_t v = 0; v < source.size(); ++v) {
      const Vec3 p = source[v];
      const uint32_t first = a.neighbour_offsets[v], last = a.neighbour_offsets[v + 1];
      if (first == last) {
        target[v] = p - origin;
        continue;
      }
      float dx = 0.0f, dy = 0.0f, dz = 0.0f;
      for (uint32_t k = first; k < last; ++k) {
        const Vec3 q = source[a.neighbours[k]];
        dx += q.x - p.x;
        dy += q.y - p.y;
        dz += q.z - p.z;
      }
      const float step = relax.strength / static_cast<float>(last - first);
      target[v] = Vec3((p.x - origin.x) + step * dx, (p.y - origin.y) + step * dy,
                       (p.z - origin.z) + step * dz);
    }
    source = target;
    origin = Vec3(0.0f);
  }
  return source;
}

// The x axis of the docs: the anchors relative to v, made orthogonal to z, normalised.
Vec3 scalar_x(const Anchor& plus, const Anchor& minus, const std::vector<Vec3>& p, uint32_t v,
              Vec3 z) {
  auto offset = [&](const Anchor& anchor) {
    return anchor.weights[0] * (p[anchor.vertices[0]] - p[v]) +
           anchor.weights[1] * (p[anchor.vertices[1]] - p[v]) +
           anchor.weights[2] * (p[anchor.vertices[2]] - p[v]);
  };
  const Vec3 d = offset(plus) - offset(minus);
  return mesh::normalize_or_zero(d - glm::dot(d, z) * z);
}

// A triangle tube with a fan polygon closing one end (a vertex of degree 24) and a quad strip
// (degree 4) attached: every code path of the relax loop.
test::TestMesh mixed_mesh() {
  test::TestMesh tube = test::make_tube(12, 24, 0.5f, 3.0f, test::Faces::triangles);
  std::vector<uint32_t> sizes(tube.topology.polygon_count(), 3);
  std::vector<uint32_t> indices = tube.topology.polygon_indices;
  const auto centre = static_cast<uint32_t>(tube.positions.size());
  tube.positions.push_back(Vec3(-0.2f, 0.0f, 0.0f));
  for (uint32_t s = 0; s < 24; ++s) {
    sizes.push_back(3);
    indices.insert(indices.end(), {centre, (s + 1) % 24, s});
  }
  tube.topology = mesh::make_topology(static_cast<uint32_t>(tube.positions.size()), sizes, indices);
  return tube;
}

TEST(SimdFrames, RelaxNormalsAndAnchorsAreTheScalarFormulasBitForBit) {
  test::TestMesh mesh = mixed_mesh();
  std::mt19937 random(3);
  std::vector<Vec3> pose = mesh.positions;
  for (Vec3& p : pose) {
    p += Vec3(1000.0f, -250.0f, 40.0f) +  // far from the origin: the local origin matters
         0.01f * Vec3(static_cast<float>(random() % 1000) / 1000.0f,
                      static_cast<float>(random() % 1000) / 1000.0f,
                      static_cast<float>(random() % 1000) / 1000.0f);
  }
  const BindData data = tangent_space::bind(mesh.topology, mesh.positions, thesis_options());
  bool degree_4 = false, degree_6 = false, other = false;
  for (uint32_t v = 0; v < pose.size(); ++v) {
    const uint32_t degree =
        data.adjacency.neighbour_offsets[v + 1] - data.adjacency.neighbour_offsets[v];
    degree_4 |= degree == 4;
    degree_6 |= degree == 6;
    other |= degree != 4 && degree != 6;
  }
  ASSERT_TRUE(degree_6 && other);  // the end rings of the tube have 4: checked below
  ASSERT_TRUE(degree_4);
  for (const RelaxSettings relax :
       {RelaxSettings{1, 0.5f}, RelaxSettings{}, RelaxSettings{7, 1.0f}}) {
    const std::vector<Vec3> relaxed = scalar_relax(data, relax, pose);
    std::vector<Frame> frames(pose.size());
    Scratch scratch;
    const FrameStats stats = compute_frames(mesh.topology, data, relax, pose, frames, scratch);
    ASSERT_EQ(stats.fallback_total(), 0u);
    size_t z_mismatches = 0, x_mismatches = 0;
    for (uint32_t v = 0; v < pose.size(); ++v) {
      const Vec3 z = mesh::vertex_normal(mesh.topology, data.adjacency, relaxed.data(), v);
      z_mismatches += same_bits(frames[v].z, z) ? 0 : 1;
      const Vec3 x = scalar_x(data.anchor_positive[v], data.anchor_negative[v], relaxed, v, z);
      x_mismatches += same_bits(frames[v].x, x) ? 0 : 1;
    }
    EXPECT_EQ(z_mismatches, 0u) << relax.iterations << " iterations";
    EXPECT_EQ(x_mismatches, 0u) << relax.iterations << " iterations";
  }
}

// The mesh with vertex v renumbered new_index[v] (triangles kept).
test::TestMesh renumbered(const test::TestMesh& mesh, const std::vector<uint32_t>& new_index) {
  const uint32_t n = mesh.topology.vertex_count;
  std::vector<uint32_t> sizes, indices;
  for (const glm::uvec3& t : mesh.topology.triangles) {
    sizes.push_back(3);
    indices.insert(indices.end(), {new_index[t.x], new_index[t.y], new_index[t.z]});
  }
  test::TestMesh out;
  out.topology = mesh::make_topology(n, sizes, indices);
  out.positions.resize(n);
  for (uint32_t v = 0; v < n; ++v) {
    out.positions[new_index[v]] = mesh.positions[v];
  }
  return out;
}

// The mesh in random vertex order: consecutive vertices then have unrelated fans of unequal
// sizes.
test::TestMesh shuffled(const test::TestMesh& mesh, uint32_t seed) {
  std::vector<uint32_t> new_index(mesh.topology.vertex_count);
  for (uint32_t v = 0; v < new_index.size(); ++v) {
    new_index[v] = v;
  }
  std::mt19937 random(seed);
  std::shuffle(new_index.begin(), new_index.end(), random);
  return renumbered(mesh, new_index);
}

// Restores the relax loop choice a test changed.
class WideRelaxChoice {
 public:
  WideRelaxChoice() : saved_(detail::wide_simd_enabled()) {}
  ~WideRelaxChoice() { detail::enable_wide_simd(saved_); }
  WideRelaxChoice(const WideRelaxChoice&) = delete;
  WideRelaxChoice& operator=(const WideRelaxChoice&) = delete;

 private:
  bool saved_;
};

// A tube whose last vertex has swapped numbers with one 11 places before it, on the same end
// ring: the last two vertices are no longer neighbours, and (the ring being one run of an even
// 24 vertices) they are a pair of the two-vertex loop.
test::TestMesh tube_with_last_vertex_moved() {
  const test::TestMesh tube = test::make_tube(41, 24, 0.5f, 3.0f, test::Faces::triangles);
  const uint32_t n = tube.topology.vertex_count;
  std::vector<uint32_t> new_index(n);
  for (uint32_t v = 0; v < n; ++v) {
    new_index[v] = v;
  }
  std::swap(new_index[n - 1], new_index[n - 12]);
  return renumbered(tube, new_index);
}

TEST(SimdRelax, TwoVertexAndFourLaneLoopsAreTheScalarFormulaBitForBit) {
  // Tubes of 41 rings of 23 and 24 segments: uniform runs of odd and even length (the two-vertex
  // loop leaves the last vertex of an odd run to the four-lane one), degree 6 inside and 4 on the
  // end rings. The first pass reads the caller's positions, which end with the last vertex: the
  // pairs whose rings hold it, and the pair of the last two vertices when they are not
  // neighbours (the third tube), must not read past it (ASan checks the exact-size `pose`).
  const WideRelaxChoice restore;
  bool odd_run = false, even_run = false;
  for (const test::TestMesh& tube : {test::make_tube(41, 23, 0.5f, 3.0f, test::Faces::triangles),
                                     test::make_tube(41, 24, 0.5f, 3.0f, test::Faces::triangles),
                                     tube_with_last_vertex_moved()}) {
    const auto vertices = static_cast<uint32_t>(tube.positions.size());  // (names the case)
    const BindData data = tangent_space::bind(tube.topology, tube.positions, thesis_options());
    for (const VertexRun& run : data.relax_runs->runs) {
      if (run.degree == 6) {
        odd_run |= (run.end - run.begin) % 2 == 1;
        even_run |= (run.end - run.begin) % 2 == 0;
      }
    }
    std::mt19937 random(vertices);
    std::vector<Vec3> pose = tube.positions;
    for (Vec3& p : pose) {
      p = 3.0f * p + Vec3(-40.0f, 7.0f, 900.0f) +
          0.05f * Vec3(static_cast<float>(random() % 1000) / 1000.0f,
                       static_cast<float>(random() % 1000) / 1000.0f,
                       static_cast<float>(random() % 1000) / 1000.0f);
    }
    const RelaxSettings relax{10, 0.7f};
    const std::vector<Vec3> expected = scalar_relax(data, relax, pose);
    for (const bool wide : {false, true}) {
      const bool granted = detail::enable_wide_simd(wide);
      if (wide && !granted) {
        GTEST_SKIP() << "this processor has no AVX2: only the four-lane loop was compared";
      }
      Scratch scratch;
      scratch.relaxed.resize(pose.size() + 1);
      scratch.relaxed_next.resize(pose.size() + 1);
      const std::span<const Vec3> relaxed = relax_positions(data, relax, nullptr, pose, scratch);
      ASSERT_EQ(relaxed.size(), expected.size());
      size_t mismatches = 0;
      for (size_t v = 0; v < expected.size(); ++v) {
        mismatches += same_bits(relaxed[v], expected[v]) ? 0 : 1;
      }
      EXPECT_EQ(mismatches, 0u) << vertices << " vertices, wide loop " << wide;
    }
  }
  EXPECT_TRUE(odd_run && even_run) << "the tubes should have degree-6 runs of both parities";
}

bool same_bits(const Frame& a, const Frame& b) {
  return std::memcmp(&a, &b, sizeof(Frame)) == 0;
}

bool same_counts(const FrameStats& a, const FrameStats& b) {
  return a.zero_normal == b.zero_normal && a.normal_from_deformed == b.normal_from_deformed &&
         a.normal_from_edges == b.normal_from_edges && a.normal_from_axis == b.normal_from_axis &&
         a.degenerate_x == b.degenerate_x && a.x_from_edge == b.x_from_edge &&
         a.x_from_perpendicular == b.x_from_perpendicular && a.isolated == b.isolated;
}

TEST(SimdFrames, TwoVertexAndFourLaneFramesAreTheSameBitsAndCounts) {
  // The two-vertex frames take only the common path and hand every other pair to the four-lane
  // code: poses with collapsed patches (zero normals), non-finite positions, tiny and huge scales
  // (the rescaled normalisation), and pairs whose fans differ in size either way round (the fan,
  // the icosphere's valence-5 vertices, a random vertex order) must come out the same either way,
  // fallback counts included.
  const WideRelaxChoice restore;
  bool any_fallback = false, first_longer = false, second_longer = false;
  for (const test::TestMesh& mesh :
       {mixed_mesh(), test::make_icosphere(3), shuffled(mixed_mesh(), 4)}) {
    const BindData data = tangent_space::bind(mesh.topology, mesh.positions, thesis_options());
    const std::vector<uint32_t>& fans = data.adjacency.triangle_offsets;
    for (uint32_t v = 0; v + 1 < mesh.topology.vertex_count; v += 2) {
      first_longer |= fans[v + 1] - fans[v] > fans[v + 2] - fans[v + 1];
      second_longer |= fans[v + 1] - fans[v] < fans[v + 2] - fans[v + 1];
    }
    std::mt19937 random(9);
    std::vector<std::vector<Vec3>> poses;
    std::vector<Vec3> jittered = mesh.positions;
    for (Vec3& p : jittered) {
      p += 0.02f * Vec3(static_cast<float>(random() % 1000) / 1000.0f,
                        static_cast<float>(random() % 1000) / 1000.0f,
                        static_cast<float>(random() % 1000) / 1000.0f);
    }
    poses.push_back(jittered);
    std::vector<Vec3> collapsed = jittered;
    for (uint32_t v = 30; v < 90; ++v) {
      collapsed[v] = collapsed[30];  // a patch shrunk to a point
    }
    poses.push_back(collapsed);
    std::vector<Vec3> broken = jittered;
    broken[50].z = std::numeric_limits<float>::quiet_NaN();
    broken[140].x = std::numeric_limits<float>::infinity();
    poses.push_back(broken);
    for (const float scale : {1e-19f, 1e19f}) {
      std::vector<Vec3> scaled = jittered;
      for (Vec3& p : scaled) {
        p *= scale;
      }
      poses.push_back(scaled);
    }
    for (size_t pose = 0; pose < poses.size(); ++pose) {
      for (const RelaxSettings relax : {RelaxSettings{1, 0.5f}, RelaxSettings{}}) {
        std::vector<Frame> expected(poses[pose].size()), frames(poses[pose].size());
        Scratch scratch;
        detail::enable_wide_simd(false);
        const FrameStats expected_stats =
            compute_frames(mesh.topology, data, relax, poses[pose], expected, scratch);
        if (!detail::enable_wide_simd(true)) {
          GTEST_SKIP() << "this processor has no AVX2: nothing to compare";
        }
        const FrameStats stats =
            compute_frames(mesh.topology, data, relax, poses[pose], frames, scratch);
        any_fallback |= expected_stats.fallback_total() > 0;
        size_t mismatches = 0;
        for (size_t v = 0; v < frames.size(); ++v) {
          mismatches += same_bits(frames[v], expected[v]) ? 0 : 1;
        }
        const auto vertices = mesh.topology.vertex_count;
        EXPECT_EQ(mismatches, 0u) << vertices << " vertices, pose " << pose << ", "
                                  << relax.iterations << " iterations";
        EXPECT_TRUE(same_counts(stats, expected_stats))
            << vertices << " vertices, pose " << pose << ", " << relax.iterations << " iterations";
      }
    }
  }
  EXPECT_TRUE(any_fallback) << "the degenerate poses should reach the fallbacks";
  EXPECT_TRUE(first_longer && second_longer) << "pairs of unequal fans, both ways round";
}

TEST(SimdFrames, TinyAndHugeMeshesNormaliseLikeTheScalarCode) {
  // Without relax, z is mesh::vertex_normals of the deformed mesh: at 1e-10 (edges ~3e-11,
  // crosses ~1e-21) and 1e18 (crosses ~1e35) the sums are below 2^-60 or above 2^60, the rescaled
  // branch of normalize_or_zero, yet neither underflows nor overflows.
  const test::TestMesh sphere = test::make_icosphere(2);
  for (const float scale : {1e-10f, 1e-8f, 1.0f, 1e18f}) {
    std::vector<Vec3> pose = sphere.positions;
    for (Vec3& p : pose)
      p *= scale;
    const BindData data = tangent_space::bind(sphere.topology, pose, thesis_options());
    std::vector<Vec3> normals(pose.size());
    mesh::vertex_normals(sphere.topology, data.adjacency, pose, normals);
    std::vector<Frame> frames(pose.size());
    Scratch scratch;
    compute_frames(sphere.topology, data, RelaxSettings{0, 0.5f}, pose, frames, scratch);
    size_t mismatches = 0;
    for (size_t v = 0; v < pose.size(); ++v) {
      ASSERT_NE(normals[v], Vec3(0.0f)) << "scale " << scale << " underflowed";
      mismatches += same_bits(frames[v].z, normals[v]) ? 0 : 1;
    }
    EXPECT_EQ(mismatches, 0u) << "scale " << scale;
    EXPECT_NEAR(glm::length(frames[0].z), 1.0f, 1e-6f) << "scale " << scale;
  }
}

}  // namespace
}  // namespace pa::tangent_space
