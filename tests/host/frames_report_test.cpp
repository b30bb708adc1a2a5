// The frame measurements of src/host/frames_report.hpp on hand-made cases: angles, the polar
// rotation, weld groups, the perturbation, flips and jumps of frames that turn rigidly or flip,
// and the skinned reference on the committed arm.
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include <pointanim/io.hpp>

#include "frames_report.hpp"

namespace pa::host {
namespace {

constexpr double pi = std::numbers::pi;

glm::dmat3 rotation_z(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return glm::dmat3(c, s, 0, -s, c, 0, 0, 0, 1);  // columns
}

double largest_entry_difference(const glm::dmat3& a, const glm::dmat3& b) {
  double largest = 0.0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      largest = std::max(largest, std::fabs(a[c][r] - b[c][r]));
  return largest;
}

TEST(FramesReport, AnglesInDegrees) {
  EXPECT_DOUBLE_EQ(angle_degrees({1, 0, 0}, {0, 2, 0}), 90.0);
  EXPECT_DOUBLE_EQ(angle_degrees({1, 0, 0}, {-3, 0, 0}), 180.0);
  EXPECT_DOUBLE_EQ(angle_degrees({0, 0, 1}, {0, 0, 1}), 0.0);
  // Accurate near 0, where acos of a dot product is not: 1e-7 rad.
  EXPECT_NEAR(angle_degrees({1, 0, 0}, {1, 1e-7, 0}), 1e-7 * 180.0 / pi, 1e-15);
  EXPECT_EQ(angle_degrees({0, 0, 0}, {1, 0, 0}), 0.0);
}

TEST(FramesReport, PolarRotationOfRotationTimesStretch) {
  const glm::dmat3 r = rotation_z(0.7) * glm::dmat3(1, 0, 0, 0, std::cos(0.3), std::sin(0.3), 0,
                                                    -std::sin(0.3), std::cos(0.3));
  const glm::dmat3 stretch(3.0, 0.5, 0.0, 0.5, 0.2, 0.1, 0.0, 0.1, 7.0);  // symmetric, PD
  const glm::dmat3 found = polar_rotation(r * stretch);
  EXPECT_LT(largest_entry_difference(found, r), 1e-12);
  EXPECT_NEAR(glm::determinant(found), 1.0, 1e-12);
  // Scale alone is no rotation; a singular matrix falls back to the identity.
  EXPECT_LT(largest_entry_difference(polar_rotation(glm::dmat3(1e-3)), glm::dmat3(1.0)), 1e-12);
  EXPECT_EQ(polar_rotation(glm::dmat3(0.0)), glm::dmat3(1.0));
}

TEST(FramesReport, WeldGroupsShareAPositionAndAMoveKey) {
  const std::vector<Vec3> rest = {{0, 0, 0}, {1, 0, 0}, {-0.0f, 0, 0}, {1, 0, 0}, {1, 0, 0}};
  const std::vector<uint32_t> by_position = weld_representatives(rest);
  EXPECT_EQ(by_position, (std::vector<uint32_t>{0, 1, 0, 1, 1}));  // -0 is +0
  EXPECT_EQ(welded_vertex_count(by_position), 3u);
  const std::vector<uint64_t> keys = {5, 5, 5, 9, 5};  // vertex 3 moves with another joint
  EXPECT_EQ(weld_representatives(rest, keys), (std::vector<uint32_t>{0, 1, 0, 3, 1}));
  EXPECT_THROW(weld_representatives(rest, std::vector<uint64_t>(2)), std::invalid_argument);
}

TEST(FramesReport, PerturbationIsBoundedAndReproducible) {
  const std::vector<Vec3> positions(100, Vec3(1.0f, 2.0f, 3.0f));
  const std::vector<Vec3> moved = perturbed(positions, 1e-3, 42);
  EXPECT_EQ(moved, perturbed(positions, 1e-3, 42));
  EXPECT_NE(moved, perturbed(positions, 1e-3, 43));
  for (size_t v = 0; v < moved.size(); ++v) {
    const glm::dvec3 d = glm::dvec3(moved[v]) - glm::dvec3(positions[v]);
    EXPECT_LE(std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)}), 1e-3 * (1 + 1e-6));
  }
  EXPECT_NE(moved[0], moved[1]);
  EXPECT_GT(largest_difference(moved, positions).distance, 1e-4);
}

// Two co-located vertices and a third, all turning rigidly about +Z by 10 degrees per frame.
class TurningSequence final : public PoseSequence {
 public:
  uint32_t vertex_count() const override { return 3; }
  uint32_t frame_count() const override { return 8; }
  void skin(uint32_t frame, std::span<Vec3> out) const override {
    const glm::dmat3 r = turn(frame);
    out[0] = out[1] = Vec3(r * glm::dvec3(1, 0, 0));
    out[2] = Vec3(r * glm::dvec3(0, 1, 0));
  }
  void reference(uint32_t frame, uint32_t key, std::span<glm::dmat3> out) const override {
    for (glm::dmat3& m : out)
      m = turn(frame) * glm::transpose(turn(key));
  }
  static glm::dmat3 turn(uint32_t frame) { return rotation_z(10.0 * pi / 180.0 * frame); }
};

// Frames that turn with the sequence; `flip_vertex` turns upside down (z and y negated, still
// right-handed) at frames >= 5, and vertex 1 starts a quarter turn off about z.
FrameSource turning_frames(uint32_t flip_vertex) {
  return [flip_vertex](std::span<const Vec3> skinned, std::span<TangentFrame> out) {
    // The frame number, recovered from vertex 2's position (at (-sin a, cos a, 0)).
    const double angle = std::atan2(-static_cast<double>(skinned[2].x), skinned[2].y);
    const auto frame = static_cast<uint32_t>(std::lround(angle / (10.0 * pi / 180.0)));
    const glm::dmat3 r = TurningSequence::turn(frame);
    for (uint32_t v = 0; v < out.size(); ++v) {
      glm::dmat3 m = r;
      if (v == 1)
        m = r * rotation_z(0.5 * pi);
      if (v == flip_vertex && frame >= 5)
        m = m * glm::dmat3(1, 0, 0, 0, -1, 0, 0, 0, -1);
      out[v] = TangentFrame{Vec3(m[0]), Vec3(m[1]), Vec3(m[2])};
    }
  };
}

TEST(FramesReport, RigidFramesNeitherFlipNorJumpMoreThanTheyTurn) {
  const TurningSequence poses;
  const std::vector<uint32_t> welded = {0, 0, 2};
  const uint32_t keys[] = {0, 3};
  const FrameMeasurement m = measure_frames(poses, turning_frames(99), welded, keys);
  EXPECT_EQ(m.samples, 3u * 8u * 2u * 3u);
  EXPECT_LT(m.flip.degrees, 1e-5);
  EXPECT_EQ(m.flips_over_limit, 0u);
  // The x offset turns 10 degrees a frame (z does not turn about z).
  EXPECT_NEAR(m.jump.degrees, 10.0, 1e-5);
  EXPECT_NEAR(m.reference_turn.degrees, 10.0, 1e-9);
  EXPECT_EQ(m.jumps_over_limit, 0u);
  EXPECT_LT(m.excess_jump.degrees, 1e-5);  // all of it is the skeleton's turn
  // Vertex 1 is keyed with vertex 0's world offsets, so it stays with it although its own frame
  // is a quarter turn off: the brush treats them as one point.
  EXPECT_EQ(m.welded_vertices, 1u);
  EXPECT_LT(m.weld_gap, 1e-6);
}

TEST(FramesReport, AFlippedFrameIsAFlipAndAJumpAtItsFrame) {
  const TurningSequence poses;
  const std::vector<uint32_t> welded = {0, 0, 2};
  const uint32_t keys[] = {0};
  const FrameMeasurement m = measure_frames(poses, turning_frames(2), welded, keys);
  EXPECT_NEAR(m.flip.degrees, 180.0, 1e-4);
  EXPECT_EQ(m.flip.vertex, 2u);
  EXPECT_EQ(m.flip.frame, 5u);
  EXPECT_EQ(offset_directions()[m.flip.direction].name, "z");
  EXPECT_NEAR(m.jump.degrees, 180.0, 1e-4);
  EXPECT_EQ(m.jump.frame, 5u);
  EXPECT_NEAR(m.excess_jump.degrees, 180.0, 1e-4);
  EXPECT_EQ(m.excess_jumps_over_limit, 2u);
  // z and y flip for frames 5, 6, 7; x never does; the diagonal (1,1,1) goes to (1,-1,-1).
  EXPECT_EQ(m.flips_over_limit, 3u * 2u);
  EXPECT_EQ(m.jumps_over_limit, 2u);  // z and the diagonal, once each
  EXPECT_LT(m.weld_gap, 1e-6);
  EXPECT_LT(m.vertex_flip[0].degrees, 1e-5);
  EXPECT_LT(m.vertex_flip[1].degrees, 1e-5);

  const std::vector<uint32_t> regions = {1, 1, 0};
  const std::vector<RegionWorst> by_region = worst_by_region(m, regions, 3);
  EXPECT_EQ(by_region[0].vertices, 1u);
  EXPECT_EQ(by_region[0].flip.vertex, 2u);
  EXPECT_NEAR(by_region[0].flip.degrees, 180.0, 1e-4);
  EXPECT_EQ(by_region[1].vertices, 2u);
  EXPECT_LT(by_region[1].flip.degrees, 1e-5);
  EXPECT_EQ(by_region[2].vertices, 0u);
  EXPECT_THROW(measure_frames(poses, turning_frames(2), welded, std::vector<uint32_t>{8}),
               std::invalid_argument);
}

TEST(FramesReport, CoLocatedVerticesWhoseFramesDisagreeSeparate) {
  // Vertex 1 (welded to 0) turns upside down from frame 5: its x offset (its frame's -y after
  // the quarter turn) goes the other way, 2 unit offsets away from vertex 0's.
  const TurningSequence poses;
  const std::vector<uint32_t> welded = {0, 0, 2};
  const uint32_t keys[] = {0};
  const FrameMeasurement m = measure_frames(poses, turning_frames(1), welded, keys);
  EXPECT_NEAR(m.weld_gap, 2.0, 1e-5);
  EXPECT_EQ(m.weld_gap_vertex, 1u);
  EXPECT_EQ(m.weld_gap_frame, 5u);
  EXPECT_EQ(m.flip.vertex, 1u);
}

TEST(FramesReport, KeyedWorldOffsetsFollowTheRepresentative) {
  const std::vector<TangentFrame> frames = {
      TangentFrame{}, TangentFrame{Vec3(0, 1, 0), Vec3(-1, 0, 0), Vec3(0, 0, 1)}};
  const std::vector<uint32_t> welded = {0, 0};
  const std::vector<Vec3> offsets = keyed_world_offsets(frames, welded, {1, 0, 0}, 0.5);
  EXPECT_EQ(offsets[0], Vec3(0.5f, 0, 0));
  EXPECT_EQ(offsets[1], Vec3(0.5f, 0, 0));
  const std::vector<Vec3> apart = {Vec3(0), Vec3(0, 3, 4)};
  const Separation s = largest_separation(apart, welded);
  EXPECT_DOUBLE_EQ(s.distance, 5.0);
  EXPECT_EQ(s.vertex, 1u);
  EXPECT_EQ(s.other, 0u);
}

TEST(FramesReport, SkinnedReferenceOfTheArmIsTheForearmTurn) {
  const io::Scene scene = io::load_scene(PA_SOURCE_DIR "/sample_scenes/arm/arm.gltf");
  const uint32_t bend90 = io::find_animation(scene, "bend90");
  const SkinnedSequence poses(scene, bend90, 24.0, 0, 48);
  ASSERT_EQ(poses.frame_count(), 49u);
  std::vector<glm::dmat3> reference(scene.vertex_count);
  poses.reference(48, 0, reference);
  const std::vector<uint32_t> dominant = dominant_joints(scene);
  uint32_t checked = 0;
  for (uint32_t v = 0; v < scene.vertex_count; ++v) {
    const Vec3 p = scene.rest_positions[v];
    if (p.x < 0.5f) {  // upper arm only: no turn
      EXPECT_LT(largest_entry_difference(reference[v], glm::dmat3(1.0)), 1e-6) << v;
      EXPECT_EQ(joint_name(scene, dominant[v]), "upper");
      ++checked;
    } else if (p.x > 1.5f) {  // forearm only: a quarter turn about +Z at frame 48
      EXPECT_LT(largest_entry_difference(reference[v], rotation_z(0.5 * pi)), 1e-6) << v;
      EXPECT_EQ(joint_name(scene, dominant[v]), "forearm");
      ++checked;
    }
    EXPECT_NEAR(glm::determinant(reference[v]), 1.0, 1e-9);
  }
  EXPECT_GT(checked, 400u);
  poses.reference(17, 17, reference);
  for (const glm::dmat3& m : reference)
    EXPECT_LT(largest_entry_difference(m, glm::dmat3(1.0)), 1e-9);
  io::Scene unskinned;
  unskinned.source = "static.obj";
  EXPECT_THROW(SkinnedSequence(unskinned, std::nullopt, 24.0, 0, 0), io::InputError);
}

}  // namespace
}  // namespace pa::host
