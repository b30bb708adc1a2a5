// The fold sweep of issue 13: two-bone tubes bent, twisted, and both, from rest to 170 degrees;
// blend zones of half-width 0.2, 0.5 and 0.8 of the radius; quad and triangle meshes, regular and
// irregular (jittered, random diagonals, random vertex order), unwelded and seamed. Unit offsets
// along the frame's z, x and a diagonal are keyed at every vertex at rest and at 90 degrees and
// replayed over the whole sweep through the layer's own frames (pa::deformer::Layer::frames).
//
// What must hold (the limits, pa::host::max_*):
// - flip: the world offset never turns more than 90 degrees away from the keyed offset turned by
//   the vertex's blended joint rotation slerp(I, R(f) R(k)^-1, w) (w: the child weight);
// - jump: it never turns more than 25 degrees between consecutive frames (3.47 degrees of bend);
// - co-located vertices (unwelded and seamed meshes) never separate by more than 1e-6 of the
//   size, keyed as one point by a stroke.
// Every rig prints one line (the binary prints the whole table at its end); a rig over a limit
// fails. An ideal frame (the reference rotation applied to the rest frame) passes every rig:
// FoldSweepOracle. These tests carry the ctest label `frames`.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/quaternion.hpp>

#include <pointanim/deformer.hpp>

#include "frames_report.hpp"
#include "layer_frame_source.hpp"
#include "test_meshes.hpp"

namespace {

namespace fx = pa::test;
using pa::deformer::Layer;
using pa::deformer::WorldEdit;
using pa::host::FrameMeasurement;
using pa::host::FrameSource;
using pa::host::PoseSequence;
using pa::host::TangentFrame;
using pa::host::Vec3;
using pa::test::layer_frames;

// The tube of sample_scenes/arm: radius 0.25, length 2, a ring every 0.05 (0.2 of the radius),
// 24 segments, the elbow at x = 1 with the pivot on the axis.
constexpr float radius = 0.25f;
constexpr float tube_length = 2.0f;
constexpr float elbow_x = 1.0f;
constexpr uint32_t rings = 41;
constexpr uint32_t segments = 24;
constexpr uint32_t elbow_ring = 20;
// 49 steps of 170 / 49 = 3.47 degrees; the bent key is frame 26 (90.2 degrees).
constexpr uint32_t steps = 49;
constexpr double final_degrees = 170.0;
constexpr uint32_t bent_key = 26;
// Irregular meshes: every coordinate moved by up to a fifth of the ring spacing.
constexpr float jitter_amount = 0.2f * tube_length / (rings - 1);
// The length of the stroke keyed in the weld check (the recorded elbow fix pulls 0.1).
constexpr double offset_length = 0.4 * radius;

enum class Motion { bend, twist, bend_twist };
enum class MeshKind {
  quads,
  triangles,
  quads_irregular,
  triangles_irregular,
  triangles_unwelded,
  quads_seamed
};

struct Rig {
  Motion motion = Motion::bend;
  uint32_t half_width_percent = 20;  // of the radius
  MeshKind mesh = MeshKind::quads;
};

const char* motion_name(Motion motion) {
  switch (motion) {
    case Motion::bend:
      return "bend";
    case Motion::twist:
      return "twist";
    case Motion::bend_twist:
      return "bend_twist";
  }
  return "?";
}

const char* mesh_name(MeshKind mesh) {
  switch (mesh) {
    case MeshKind::quads:
      return "quads";
    case MeshKind::triangles:
      return "triangles";
    case MeshKind::quads_irregular:
      return "quads_irregular";
    case MeshKind::triangles_irregular:
      return "triangles_irregular";
    case MeshKind::triangles_unwelded:
      return "triangles_unwelded";
    case MeshKind::quads_seamed:
      return "quads_seamed";
  }
  return "?";
}

std::string rig_name(const Rig& rig) {
  return std::string(motion_name(rig.motion)) + "_h" + std::to_string(rig.half_width_percent) +
         "_" + mesh_name(rig.mesh);
}

// How gtest prints a rig (ctest's listing and failure messages).
void PrintTo(const Rig& rig, std::ostream* out) {
  *out << rig_name(rig);
}

bool has_co_located_vertices(MeshKind mesh) {
  return mesh == MeshKind::triangles_unwelded || mesh == MeshKind::quads_seamed;
}

fx::TestMesh make_rig_mesh(MeshKind kind) {
  const fx::TestMesh quads = fx::make_tube(rings, segments, radius, tube_length);
  auto irregular = [](fx::TestMesh mesh, uint32_t seed) {
    mesh.positions = fx::jitter(mesh.positions, jitter_amount, seed);
    return fx::permute_vertices(mesh, seed + 1).mesh;
  };
  switch (kind) {
    case MeshKind::quads:
      return quads;
    case MeshKind::triangles:
      return fx::make_tube(rings, segments, radius, tube_length, fx::Faces::triangles);
    case MeshKind::quads_irregular:
      return irregular(quads, 11);
    case MeshKind::triangles_irregular:
      return irregular(fx::triangulate_randomly(quads, 12), 13);
    case MeshKind::triangles_unwelded:
      return fx::unweld(fx::make_tube(rings, segments, radius, tube_length, fx::Faces::triangles));
    case MeshKind::quads_seamed:
      // A UV seam along segment 0 (y = +r: the inner fold of the bend) and round the elbow ring.
      return fx::split_vertices(quads, [](uint32_t polygon, uint32_t vertex) {
        const uint32_t ring = polygon / segments, segment = polygon % segments;
        const uint32_t vertex_ring = vertex / segments, vertex_segment = vertex % segments;
        return (segment == segments - 1 && vertex_segment == 0 ? 1u : 0u) +
               (ring >= elbow_ring && vertex_ring == elbow_ring ? 2u : 0u);
      });
  }
  return quads;
}

glm::dmat3 rotation_about(const glm::dvec3& axis, double angle) {
  return glm::mat3_cast(glm::angleAxis(angle, glm::normalize(axis)));
}

// The rig posed: the child bone turns about the pivot (elbow, 0, 0) by R(f); vertex weights are
// the smoothstep of the rest x over [elbow - h, elbow + h].
class TubeSweep final : public PoseSequence {
 public:
  TubeSweep(const fx::TestMesh& mesh, Motion motion, float half_width)
      : rest_(mesh.positions), motion_(motion) {
    const fx::Bend zone{elbow_x, 0.0f, 2.0f * half_width};
    weights_.resize(rest_.size());
    for (size_t v = 0; v < rest_.size(); ++v)
      weights_[v] = fx::bend_weight(zone, rest_[v].x);
  }
  uint32_t vertex_count() const override { return static_cast<uint32_t>(rest_.size()); }
  uint32_t frame_count() const override { return steps + 1; }
  void skin(uint32_t frame, std::span<Vec3> out) const override {
    const std::vector<Vec3> posed =
        fx::blend_positions(rest_, weights_, glm::mat3(child(frame)), Vec3(elbow_x, 0, 0));
    std::copy(posed.begin(), posed.end(), out.begin());
  }
  void reference(uint32_t frame, uint32_t key, std::span<glm::dmat3> out) const override {
    glm::dquat q = glm::quat_cast(child(frame) * glm::transpose(child(key)));
    if (q.w < 0.0)
      q = -q;  // the shortest way round
    const glm::dvec3 axis(q.x, q.y, q.z);
    const double sine = glm::length(axis);
    const double angle = 2.0 * std::atan2(sine, q.w);
    const glm::dmat3 whole = sine > 0.0 ? rotation_about(axis, angle) : glm::dmat3(1.0);
    for (size_t v = 0; v < out.size(); ++v) {
      const float w = weights_[v];  // outside the blend zone (most vertices) w is exactly 0 or 1
      out[v] = w == 0.0f || !(sine > 0.0) ? glm::dmat3(1.0)
               : w == 1.0f                ? whole
                                          : rotation_about(axis, w * angle);
    }
  }
  // R(f): bend about +Z, twist about the child bone's axis (+X at rest), or the twist then the
  // bend.
  glm::dmat3 child(uint32_t frame) const {
    const double angle = final_degrees * std::numbers::pi / 180.0 * frame / steps;
    const glm::dmat3 bend = rotation_about({0, 0, 1}, angle);
    const glm::dmat3 twist = rotation_about({1, 0, 0}, angle);
    switch (motion_) {
      case Motion::bend:
        return bend;
      case Motion::twist:
        return twist;
      case Motion::bend_twist:
        return bend * twist;
    }
    return bend;
  }
  // The child weight of each vertex.
  const std::vector<float>& weights() const { return weights_; }

 private:
  std::vector<Vec3> rest_;
  Motion motion_;
  std::vector<float> weights_;
};

// The rig's skin (parent joint 0, child joint 1 by weight) as the layer's skin hint, as a host
// that knows the skin passes it (io::skin_hint).
void set_rig_skin_hint(Layer& layer, const TubeSweep& poses) {
  std::vector<uint32_t> joints;
  std::vector<float> weights;
  for (const float w : poses.weights()) {
    joints.insert(joints.end(), {0u, 1u});
    weights.insert(weights.end(), {1.0f - w, w});
  }
  layer.set_skin_hint(2, joints, weights);
}

// ---------------------------------------------------------------- the table

struct Row {
  std::string rig;
  FrameMeasurement measurement;
};
std::vector<Row>& table() {
  static std::vector<Row> rows;
  return rows;
}

std::string where(const pa::host::Worst& worst) {
  char text[128];
  std::snprintf(text, sizeof text, "%6.1f  v%-5u f%-2u k%-2u %-8s", worst.degrees, worst.vertex,
                worst.frame, worst.key,
                std::string(pa::host::offset_directions()[worst.direction].name).c_str());
  return text;
}

void print_header() {
  std::printf("%-34s %-31s %-31s %8s %8s %8s\n", "rig", "flip deg  vertex frame key offset",
              "jump deg  vertex frame key offset", ">90 deg", ">25 deg", "weld gap");
}

void print_row(const Row& row) {
  const FrameMeasurement& m = row.measurement;
  std::printf(
      "%-34s %s %s %8llu %8llu %8.2g%s\n", row.rig.c_str(), where(m.flip).c_str(),
      where(m.jump).c_str(), static_cast<unsigned long long>(m.flips_over_limit),
      static_cast<unsigned long long>(m.jumps_over_limit), m.weld_gap,
      m.flip.degrees > pa::host::max_flip_degrees || m.jump.degrees > pa::host::max_jump_degrees
          ? "  FAIL"
          : "");
}

// Prints every rig this run measured, once, after the last test.
class TablePrinter : public ::testing::Environment {
 public:
  void TearDown() override {
    if (table().size() < 2)
      return;  // one rig (a ctest run) printed its own line already
    std::printf(
        "\nfold sweep: %zu rigs, unit offsets keyed at frames 0 and %u, %u frames of "
        "%.2f degrees\n",
        table().size(), bent_key, steps + 1, final_degrees / steps);
    print_header();
    for (const Row& row : table())
      print_row(row);
  }
};
const auto* const table_printer = ::testing::AddGlobalTestEnvironment(new TablePrinter);

void report(const std::string& rig, const FrameMeasurement& m) {
  table().push_back(Row{rig, m});
  print_header();
  print_row(table().back());
}

std::vector<Rig> all_rigs() {
  std::vector<Rig> rigs;
  for (const Motion motion : {Motion::bend, Motion::twist, Motion::bend_twist})
    for (const uint32_t half_width : {20u, 50u, 80u})
      for (const MeshKind mesh :
           {MeshKind::quads, MeshKind::triangles, MeshKind::quads_irregular,
            MeshKind::triangles_irregular, MeshKind::triangles_unwelded, MeshKind::quads_seamed})
        rigs.push_back(Rig{motion, half_width, mesh});
  return rigs;
}

std::vector<Rig> welded_rigs() {
  std::vector<Rig> rigs;
  for (const Rig& rig : all_rigs())
    if (has_co_located_vertices(rig.mesh))
      rigs.push_back(rig);
  return rigs;
}

std::string param_name(const ::testing::TestParamInfo<Rig>& info) {
  return rig_name(info.param);
}

// ---------------------------------------------------------------- the tests

class FoldSweep : public ::testing::TestWithParam<Rig> {};

TEST_P(FoldSweep, OffsetsNeitherFlipNorJump) {
  const Rig rig = GetParam();
  const fx::TestMesh mesh = make_rig_mesh(rig.mesh);
  Layer layer(mesh.topology);
  const TubeSweep poses(mesh, rig.motion, 0.01f * rig.half_width_percent * radius);
  // As hosts bind a skinned mesh: with its skin as the fold guard's hint.
  set_rig_skin_hint(layer, poses);
  layer.bind(mesh.positions);
  const std::vector<uint32_t> welded = pa::host::weld_representatives(mesh.positions);
  ASSERT_EQ(pa::host::welded_vertex_count(welded) > 0, has_co_located_vertices(rig.mesh));
  const uint32_t keys[] = {0, bent_key};
  const FrameMeasurement m = pa::host::measure_frames(poses, layer_frames(layer), welded, keys);
  report(rig_name(rig), m);
  EXPECT_LE(m.flip.degrees, pa::host::max_flip_degrees)
      << "flip at vertex " << m.flip.vertex << ", frame " << m.flip.frame << ", keyed at "
      << m.flip.key << " (" << m.flips_over_limit << " of " << m.samples << " samples over)";
  EXPECT_LE(m.jump.degrees, pa::host::max_jump_degrees)
      << "jump at vertex " << m.jump.vertex << ", frame " << m.jump.frame << ", keyed at "
      << m.jump.key << " (" << m.jumps_over_limit << " pairs over)";
  // Co-located vertices keyed as one point stay one point, whatever the stroke's length.
  const double size = pa::host::bbox_diagonal(mesh.positions);
  EXPECT_LE(m.weld_gap * offset_length, pa::host::max_crack_fraction * size)
      << "co-located vertex " << m.weld_gap_vertex << " leaves its twin at frame "
      << m.weld_gap_frame;
}

INSTANTIATE_TEST_SUITE_P(Rigs, FoldSweep, ::testing::ValuesIn(all_rigs()), param_name);

// The weld check through the layer's whole evaluation: a stroke keyed at rest or at 90 degrees
// (the same world offset for the vertices at one rest position, 0.4 r along the diagonal of the
// representative's frame) keeps them together at every frame of the sweep.
class FoldSweepWeld : public ::testing::TestWithParam<Rig> {};

TEST_P(FoldSweepWeld, CoLocatedVerticesNeverSeparate) {
  const Rig rig = GetParam();
  const fx::TestMesh mesh = make_rig_mesh(rig.mesh);
  const TubeSweep poses(mesh, rig.motion, 0.01f * rig.half_width_percent * radius);
  const std::vector<uint32_t> welded = pa::host::weld_representatives(mesh.positions);
  const double limit = pa::host::max_crack_fraction * pa::host::bbox_diagonal(mesh.positions);
  const uint32_t n = poses.vertex_count();
  std::vector<uint32_t> every_vertex(n);
  for (uint32_t v = 0; v < n; ++v)
    every_vertex[v] = v;
  std::vector<Vec3> skinned(n), displayed(n);
  std::vector<TangentFrame> frames(n);
  for (const uint32_t key : {0u, bent_key}) {
    Layer layer(mesh.topology);
    set_rig_skin_hint(layer, poses);
    layer.bind(mesh.positions);
    poses.skin(key, skinned);
    layer_frames(layer)(skinned, frames);
    const std::vector<Vec3> offsets = pa::host::keyed_world_offsets(
        frames, welded, pa::host::offset_directions()[2].tangent, offset_length);
    WorldEdit edit{static_cast<int32_t>(key), every_vertex, std::vector<Vec3>(n)};
    for (uint32_t v = 0; v < n; ++v)
      edit.displayed[v] = skinned[v] + offsets[v];
    layer.apply_edit(edit, skinned);
    pa::host::Separation worst;
    uint32_t worst_frame = 0;
    for (uint32_t f = 0; f < poses.frame_count(); ++f) {
      poses.skin(f, skinned);
      layer.evaluate(f, skinned, displayed);
      const pa::host::Separation s = pa::host::largest_separation(displayed, welded);
      if (s.distance > worst.distance) {
        worst = s;
        worst_frame = f;
      }
    }
    std::printf(
        "%-34s keyed at %2u: largest separation %.3g (%.3g of the size) at frame %u, "
        "vertices %u and %u\n",
        rig_name(rig).c_str(), key, worst.distance, worst.distance / limit * 1e-6, worst_frame,
        worst.vertex, worst.other);
    EXPECT_LE(worst.distance, limit) << "keyed at " << key << ": vertices " << worst.vertex
                                     << " and " << worst.other << " at frame " << worst_frame;
  }
}

INSTANTIATE_TEST_SUITE_P(Rigs, FoldSweepWeld, ::testing::ValuesIn(welded_rigs()), param_name);

// The limits can be met: frames that turn with the blended joint rotation (the reference of
// frame f from rest, applied to the layer's rest frames) pass every rig. For a single axis that
// is the reference itself; for bend + twist keyed at 90 degrees it is not (the rotations do not
// commute), and the sweep still passes.
TEST(FoldSweepOracle, IdealFramesPassEveryRig) {
  for (const Rig& rig : all_rigs()) {
    if (rig.mesh != MeshKind::quads && rig.mesh != MeshKind::triangles_irregular)
      continue;  // the ideal frame does not depend on the mesh: two kinds are enough
    const fx::TestMesh mesh = make_rig_mesh(rig.mesh);
    Layer layer(mesh.topology);
    layer.bind(mesh.positions);
    const TubeSweep poses(mesh, rig.motion, 0.01f * rig.half_width_percent * radius);
    const uint32_t n = poses.vertex_count();
    std::vector<std::vector<Vec3>> posed(poses.frame_count(), std::vector<Vec3>(n));
    for (uint32_t f = 0; f < poses.frame_count(); ++f)
      poses.skin(f, posed[f]);
    std::vector<TangentFrame> rest_frames(n);
    layer_frames(layer)(posed[0], rest_frames);
    const FrameSource ideal = [&](std::span<const Vec3> skinned, std::span<TangentFrame> out) {
      uint32_t frame = 0;
      while (frame < posed.size() &&
             std::memcmp(posed[frame].data(), skinned.data(), n * sizeof(Vec3)) != 0)
        ++frame;
      ASSERT_LT(frame, posed.size());
      std::vector<glm::dmat3> turn(n);
      poses.reference(frame, 0, turn);
      for (uint32_t v = 0; v < n; ++v) {
        out[v] = TangentFrame{Vec3(turn[v] * glm::dvec3(rest_frames[v].x)),
                              Vec3(turn[v] * glm::dvec3(rest_frames[v].y)),
                              Vec3(turn[v] * glm::dvec3(rest_frames[v].z))};
      }
    };
    const std::vector<uint32_t> welded = pa::host::weld_representatives(mesh.positions);
    const uint32_t keys[] = {0, bent_key};
    const FrameMeasurement m = pa::host::measure_frames(poses, ideal, welded, keys);
    std::printf("ideal frames, %-34s flip %5.1f (keyed at %2u)  jump %4.1f\n",
                rig_name(rig).c_str(), m.flip.degrees, m.flip.key, m.jump.degrees);
    EXPECT_LE(m.flip.degrees, pa::host::aim_flip_degrees) << rig_name(rig);
    EXPECT_LE(m.jump.degrees, pa::host::max_jump_degrees) << rig_name(rig);
  }
}

}  // namespace
