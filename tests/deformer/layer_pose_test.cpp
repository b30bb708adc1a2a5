// Pose-driven layers: the distance of poses, the Gaussian RBF over the rest pose and the key
// poses (exact at keys, zero at rest, the spec's values between, computed here on their own),
// strokes that edit or make the key of their pose, the cached factorisation following keys and
// radius, the stack file, and what a pose layer refuses.
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include <pointanim/deformer.hpp>

#include "layer_checks.hpp"
#include "stack_checksum.hpp"

namespace {

using pa::deformer::Layer;
using pa::deformer::LayerError;
using pa::deformer::Quat;
using pa::deformer::Vec3;
using pa::deformer::WorldEdit;
using pa::spline::SparseOffsets;
using pa::test::kind_of;
using Kind = LayerError::Kind;
using nlohmann::json;

using pa::test::checksum_of;

Quat turn(double degrees, Vec3 axis) {
  return glm::angleAxis(static_cast<float>(degrees * M_PI / 180.0), glm::normalize(axis));
}

const Quat identity(1.0f, 0.0f, 0.0f, 0.0f);

// The spec's formulas written out on their own (acos form, Gaussian elimination on the full
// matrix), for poses of one driver: the coefficients c_1..c_n at pose p.
double spec_distance(const Quat& a, const Quat& b) {
  const glm::dvec4 ua = glm::normalize(glm::dvec4(a.x, a.y, a.z, a.w));
  const glm::dvec4 ub = glm::normalize(glm::dvec4(b.x, b.y, b.z, b.w));
  return 2.0 * std::acos(std::min(1.0, std::abs(glm::dot(ua, ub))));
}

std::vector<double> spec_coefficients(const std::vector<Quat>& keys, const Quat& p, double sigma) {
  std::vector<Quat> nodes{identity};
  nodes.insert(nodes.end(), keys.begin(), keys.end());
  const size_t m = nodes.size();
  const auto phi = [&](double d) { return std::exp(-(d / sigma) * (d / sigma)); };
  std::vector<std::vector<double>> a(m, std::vector<double>(m + 1));
  for (size_t i = 0; i < m; ++i) {
    for (size_t j = 0; j < m; ++j)
      a[i][j] = phi(spec_distance(nodes[i], nodes[j])) + (i == j ? 1e-9 : 0.0);
    a[i][m] = phi(spec_distance(p, nodes[i]));
  }
  for (size_t k = 0; k < m; ++k) {  // Gauss-Jordan, no pivoting (the diagonal is 1 + 1e-9)
    for (size_t i = 0; i < m; ++i) {
      if (i == k)
        continue;
      const double f = a[i][k] / a[k][k];
      for (size_t j = k; j <= m; ++j)
        a[i][j] -= f * a[k][j];
    }
  }
  std::vector<double> c;
  for (size_t i = 1; i < m; ++i)
    c.push_back(a[i][m] / a[i][i]);
  return c;
}

// The tube of the deformer tests with one pose layer on top, driven by "elbow".
struct PoseScene : pa::test::BentTube {
  PoseScene() {
    layer.add_layer("corrective");
    layer.set_drivers(1, {"elbow"});
  }
  std::vector<Vec3> show(const Quat& pose, double frame = 0.0) const {
    std::vector<Vec3> out(skinned.size());
    const Quat p[] = {pose};
    layer.evaluate(frame, skinned, out, p);
    return out;
  }
  // Moves `vertices` by `delta` from what is displayed at `pose` and commits it at `frame`;
  // returns the edit (the positions the brush asked for).
  WorldEdit stroke(int32_t frame, const Quat& pose, std::vector<uint32_t> vertices, Vec3 delta) {
    const std::vector<Vec3> shown = show(pose, frame);
    WorldEdit edit{frame, std::move(vertices), {}};
    for (uint32_t v : edit.vertices)
      edit.displayed.push_back(shown[v] + delta);
    const Quat p[] = {pose};
    layer.apply_edit(edit, skinned, p);
    return edit;
  }
  SparseOffsets offsets_at(const Quat& pose) const {
    const Quat p[] = {pose};
    return layer.current_offsets(0.0, p);
  }
  const pa::deformer::StackLayer& pose_layer() const { return layer.stack_layer(1); }
};

void expect_near(const Vec3& got, const Vec3& want, double tolerance, const std::string& what) {
  EXPECT_NEAR(got.x, want.x, tolerance) << what;
  EXPECT_NEAR(got.y, want.y, tolerance) << what;
  EXPECT_NEAR(got.z, want.z, tolerance) << what;
}

TEST(PoseDistance, IsTheRotationAngleSummedInQuadratureOverDrivers) {
  const Quat a[] = {turn(30, {0, 0, 1})};
  const Quat rest[] = {identity};
  EXPECT_NEAR(pa::deformer::pose_distance(a, rest), 30 * M_PI / 180, 1e-6);
  // q and -q are one rotation.
  const Quat negated[] = {Quat(-a[0].w, -a[0].x, -a[0].y, -a[0].z)};
  EXPECT_NEAR(pa::deformer::pose_distance(a, negated), 0.0, 1e-7);
  EXPECT_EQ(pa::deformer::pose_distance(a, a), 0.0);
  const Quat two[] = {turn(30, {1, 0, 0}), turn(40, {0, 1, 0})};
  const Quat two_rest[] = {identity, identity};
  EXPECT_NEAR(pa::deformer::pose_distance(two, two_rest), 50 * M_PI / 180, 1e-6);  // 3-4-5
}

TEST(PoseLayer, AStrokeShowsWhatTheBrushMadeAndTheKeyHoldsItsPose) {
  PoseScene s;
  const Quat bent = turn(90, {0, 0, 1});
  const WorldEdit edit = s.stroke(12, bent, {10, 11, 20}, Vec3(0.1f, -0.2f, 0.05f));
  ASSERT_EQ(s.pose_layer().track.keys().size(), 1u);
  EXPECT_EQ(s.pose_layer().track.keys()[0].frame, 12);
  const std::span<const Quat> key_pose = s.pose_layer().key_pose(0);
  ASSERT_EQ(key_pose.size(), 1u);
  EXPECT_EQ(key_pose[0], bent);
  // Exact at the key's pose, whatever the frame: the layer ignores time.
  for (const double frame : {12.0, -40.0, 300.5}) {
    const std::vector<Vec3> shown = s.show(bent, frame);
    for (size_t i = 0; i < edit.vertices.size(); ++i)
      expect_near(
          shown[edit.vertices[i]], edit.displayed[i], 1e-5,
          "vertex " + std::to_string(edit.vertices[i]) + " at frame " + std::to_string(frame));
  }
  const SparseOffsets at_key = s.offsets_at(bent);
  const SparseOffsets& key = s.pose_layer().track.keys()[0].offsets;
  ASSERT_EQ(at_key.vertices, key.vertices);
  for (size_t e = 0; e < key.size(); ++e)
    expect_near(at_key.values[e], key.values[e], 1e-6, "entry " + std::to_string(e));
}

TEST(PoseLayer, VanishesAtRestAndFarFromEveryKey) {
  PoseScene s;
  s.stroke(5, turn(60, {0, 0, 1}), {10, 11, 12}, Vec3(0.2f, 0.0f, 0.0f));
  for (const Quat& far : {identity, turn(170, {1, 0, 0})}) {
    const std::vector<Vec3> shown = s.show(far);
    for (uint32_t v : {10u, 11u, 12u})
      expect_near(shown[v], s.skinned[v], 1e-6, "vertex " + std::to_string(v));
  }
}

TEST(PoseLayer, BetweenKeysItIsTheSpecsRadialBasisFunction) {
  PoseScene s;
  const Quat a = turn(45, {0, 0, 1});
  const Quat b = turn(100, {0, 0, 1});
  s.stroke(3, a, {10, 11}, Vec3(0.1f, 0.0f, 0.0f));
  s.stroke(9, b, {11, 12}, Vec3(0.0f, 0.3f, 0.0f));
  ASSERT_EQ(s.pose_layer().track.keys().size(), 2u);
  const SparseOffsets& o1 = s.pose_layer().track.keys()[0].offsets;
  const SparseOffsets& o2 = s.pose_layer().track.keys()[1].offsets;
  for (const Quat& p : {turn(70, {0, 0, 1}), turn(20, {0, 1, 0}), turn(60, {1, 1, 0}) * a}) {
    const std::vector<double> c = spec_coefficients({a, b}, p, 0.5);
    const SparseOffsets got = s.offsets_at(p);
    for (uint32_t v : {10u, 11u, 12u}) {
      const glm::dvec3 want = c[0] * glm::dvec3(o1.at(v)) + c[1] * glm::dvec3(o2.at(v));
      expect_near(got.at(v), Vec3(want), 1e-6, "vertex " + std::to_string(v));
    }
  }
  // Half way, the sum of the two keys' coefficients is well below 1 and above 0: the RBF does not
  // hold a key's value across, it blends toward the rest node's zero too.
  const std::vector<double> c = spec_coefficients({a, b}, turn(72.5, {0, 0, 1}), 0.5);
  EXPECT_GT(c[0], 0.0);
  EXPECT_GT(c[1], 0.0);
}

TEST(PoseLayer, ANewKeyHoldsTheInterpolatedValueWhereTheStrokeDoesNotReach) {
  PoseScene s;
  const Quat a = turn(40, {0, 0, 1});
  const Quat b = turn(90, {0, 0, 1});
  s.stroke(3, a, {10, 11, 12, 13}, Vec3(0.1f, 0.05f, 0.0f));
  s.stroke(9, b, {11, 12, 13, 14}, Vec3(0.0f, 0.2f, 0.1f));
  const Quat between = turn(65, {0, 0, 1});
  const std::vector<Vec3> before = s.show(between);
  s.stroke(6, between, {12}, Vec3(0.0f, 0.0f, 0.15f));
  ASSERT_EQ(s.pose_layer().track.keys().size(), 3u);
  const std::vector<Vec3> after = s.show(between);
  for (uint32_t v : {10u, 11u, 13u, 14u})
    expect_near(after[v], before[v], 1e-5, "vertex " + std::to_string(v));
  expect_near(after[12], before[12] + Vec3(0.0f, 0.0f, 0.15f), 1e-5, "vertex 12");
  // The other keys' poses still show their own keys exactly.
  const SparseOffsets at_a = s.offsets_at(a);
  expect_near(at_a.at(10), s.pose_layer().track.find_key(3)->offsets.at(10), 1e-6, "key at a");
}

TEST(PoseLayer, AStrokeAtAKeysPoseEditsThatKeyAndDeleteKeyNamesTheFrameItWasMadeAt) {
  PoseScene s;
  const Quat bent = turn(80, {0, 0, 1});
  s.stroke(7, bent, {10}, Vec3(0.1f, 0.0f, 0.0f));
  // Another frame, the same pose within 1e-4 rad: the key made at 7 changes.
  const Quat nearly = turn(80.000001 + 0.5e-4 * 180 / M_PI, {0, 0, 1});
  s.stroke(30, nearly, {10, 11}, Vec3(0.0f, 0.1f, 0.0f));
  ASSERT_EQ(s.pose_layer().track.keys().size(), 1u);
  EXPECT_EQ(s.pose_layer().track.keys()[0].frame, 7);
  // Beyond the match distance a second key is made.
  s.stroke(31, turn(80.0 + 1.0, {0, 0, 1}), {11}, Vec3(0.0f, 0.0f, 0.1f));
  ASSERT_EQ(s.pose_layer().track.keys().size(), 2u);
  EXPECT_EQ(kind_of([&] { s.layer.delete_key(30); }), Kind::not_found);
  s.layer.delete_key(7);
  ASSERT_EQ(s.pose_layer().track.keys().size(), 1u);
  EXPECT_EQ(s.pose_layer().track.keys()[0].frame, 31);
  // Undo brings the key back with its pose.
  ASSERT_TRUE(s.layer.undo());
  ASSERT_EQ(s.pose_layer().track.keys().size(), 2u);
  EXPECT_EQ(s.pose_layer().key_pose(0)[0], bent);
  const std::vector<double> c = spec_coefficients({bent, turn(81, {0, 0, 1})}, bent, 0.5);
  EXPECT_NEAR(c[0], 1.0, 1e-6);
  expect_near(s.offsets_at(bent).at(10), s.pose_layer().track.keys()[0].offsets.at(10), 1e-4,
              "after undo");
}

// The factorisation is cached: a new radius, a key made or deleted must each refactorise it.
TEST(PoseLayer, TheCachedSolveFollowsTheKeysAndTheRadius) {
  PoseScene s;
  const Quat a = turn(50, {0, 0, 1});
  const Quat b = turn(110, {0, 0, 1});
  const Quat probe = turn(75, {0, 0, 1});
  s.stroke(1, a, {10}, Vec3(0.2f, 0.0f, 0.0f));
  const auto check = [&](const std::vector<Quat>& keys, double sigma, const std::string& what) {
    const std::vector<double> c = spec_coefficients(keys, probe, sigma);
    glm::dvec3 want(0.0);
    for (size_t k = 0; k < keys.size(); ++k)
      want += c[k] * glm::dvec3(s.pose_layer().track.keys()[k].offsets.at(10));
    expect_near(s.offsets_at(probe).at(10), Vec3(want), 1e-6, what);
  };
  check({a}, 0.5, "one key");
  s.stroke(2, b, {10}, Vec3(0.0f, 0.2f, 0.0f));
  check({a, b}, 0.5, "a key made");
  s.layer.set_pose_radius(1, 1.5);
  EXPECT_EQ(s.pose_layer().pose_radius, 1.5);
  check({a, b}, 1.5, "a new radius");
  s.layer.delete_key(1);
  check({b}, 1.5, "a key deleted");
  ASSERT_TRUE(s.layer.undo());
  check({a, b}, 1.5, "the deletion undone");
}

TEST(PoseLayer, EachPoseLayerReadsItsOwnDriversFromTheStacksPose) {
  pa::test::BentTube s;
  s.layer.add_layer("elbow fix");
  s.layer.set_drivers(1, {"elbow"});
  s.layer.add_layer("time");  // a time layer between takes no rotation
  s.layer.add_layer("shoulder fix");
  s.layer.set_drivers(3, {"shoulder", "clavicle"});
  EXPECT_EQ(s.layer.pose_size(), 3u);
  EXPECT_EQ(s.layer.pose_offset(3), 1u);
  const Quat bent = turn(90, {0, 0, 1});
  const Quat raised = turn(60, {1, 0, 0});
  s.layer.select_layer(3);
  std::vector<Vec3> shown(s.skinned.size());
  const Quat pose[] = {identity, raised, bent};
  s.layer.evaluate(0.0, s.skinned, shown, pose);
  WorldEdit edit{4, {20}, {shown[20] + Vec3(0.0f, 0.3f, 0.0f)}};
  s.layer.apply_edit(edit, s.skinned, pose);
  EXPECT_EQ(s.layer.stack_layer(3).track.keys().size(), 1u);
  EXPECT_TRUE(s.layer.stack_layer(1).track.empty());
  // The elbow layer's driver leaves the shoulder layer alone: only its own rotations count.
  const Quat elbow_moved[] = {bent, raised, bent};
  s.layer.evaluate(0.0, s.skinned, shown, elbow_moved);
  expect_near(shown[20], edit.displayed[0], 1e-5, "the shoulder key at its pose");
  const Quat shoulder_at_rest[] = {bent, identity, identity};
  s.layer.evaluate(0.0, s.skinned, shown, shoulder_at_rest);
  expect_near(shown[20], s.skinned[20], 1e-6, "the shoulder drivers at rest");
}

TEST(PoseLayer, WhatYouSeeHoldsOnAWeightedPoseLayerOverATimeLayer) {
  PoseScene s;
  s.layer.select_layer(0);
  const std::vector<Vec3> skinned_only = s.show(identity);
  const WorldEdit below{
      0,
      {10, 11},
      {skinned_only[10] + Vec3(0.0f, 0.1f, 0.0f), skinned_only[11] + Vec3(0.0f, 0.1f, 0.0f)}};
  s.layer.apply_edit(below, s.skinned, std::vector<Quat>{identity});
  s.layer.select_layer(1);
  s.layer.set_weight_key(0, 0.5);
  const Quat bent = turn(70, {0, 0, 1});
  const std::vector<Vec3> before = s.show(bent, 8.0);
  s.stroke(8, bent, {11, 12}, Vec3(0.05f, 0.0f, 0.1f));
  const std::vector<Vec3> after = s.show(bent, 8.0);
  expect_near(after[11], before[11] + Vec3(0.05f, 0.0f, 0.1f), 1e-5, "vertex 11");
  expect_near(after[12], before[12] + Vec3(0.05f, 0.0f, 0.1f), 1e-5, "vertex 12");
  expect_near(after[10], before[10], 1e-6, "vertex 10");
}

TEST(PoseLayer, TheStackFileKeepsDriversRadiusAndKeyPoses) {
  PoseScene s;
  s.layer.set_pose_radius(1, 0.8);
  s.stroke(3, turn(45, {0, 0, 1}), {10, 11}, Vec3(0.1f, 0.0f, 0.0f));
  s.stroke(9, turn(95, {0, 1, 1}), {11, 12}, Vec3(0.0f, 0.3f, 0.0f));
  const std::string text = s.layer.to_json();
  pa::test::BentTube copy;
  copy.layer.load_json(text, "copy.json");
  const pa::deformer::StackLayer& loaded = copy.layer.stack_layer(1);
  EXPECT_TRUE(loaded.is_pose_driven());
  EXPECT_EQ(loaded.drivers, std::vector<std::string>{"elbow"});
  EXPECT_EQ(loaded.pose_radius, 0.8);
  EXPECT_EQ(loaded.key_poses, s.pose_layer().key_poses);
  EXPECT_EQ(copy.layer.to_json(), text);
  const Quat probe[] = {turn(70, {0, 0.5f, 1})};
  std::vector<Vec3> a(s.skinned.size()), b(s.skinned.size());
  s.layer.evaluate(0.0, s.skinned, a, probe);
  copy.layer.evaluate(0.0, copy.skinned, b, probe);
  EXPECT_TRUE(pa::test::same_bits(a, b));
  // A stack of time layers is written as before pose layers existed.
  pa::test::BentTube plain;
  EXPECT_EQ(plain.layer.to_json().find("pose"), std::string::npos);
}

TEST(PoseLayer, TheStackFileRefusesABrokenPoseLayer) {
  PoseScene s;
  s.stroke(3, turn(45, {0, 0, 1}), {10}, Vec3(0.1f, 0.0f, 0.0f));
  const json saved = json::parse(s.layer.to_json());
  // Each change resealed with a fresh checksum, so that the pose layer's own checks answer.
  const auto message = [&](const std::function<void(json&)>& change) {
    json document = saved;
    change(document);
    document["checksum"] = checksum_of(document);
    pa::test::BentTube copy;
    const std::string before = copy.layer.to_json();
    try {
      copy.layer.load_json(document.dump(), "broken.json");
    } catch (const LayerError& e) {
      EXPECT_EQ(e.kind(), Kind::parse);
      EXPECT_EQ(copy.layer.to_json(), before);  // unchanged on error
      return std::string(e.what());
    }
    ADD_FAILURE() << "loaded";
    return std::string();
  };
  const auto has = [](const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
  };
  EXPECT_TRUE(
      has(message([](json& d) { d["layers"][1]["pose_radius"] = -1.0; }), "layers[1].pose_radius"));
  EXPECT_TRUE(
      has(message([](json& d) { d["layers"][1]["driver"] = "bones"; }), "layers[1].driver"));
  EXPECT_TRUE(has(message([](json& d) { d["layers"][1]["drivers"] = json::array(); }),
                  "layers[1].drivers"));
  EXPECT_TRUE(has(message([](json& d) {
                    d["layers"][1]["drivers"] = {"elbow", "elbow"};
                  }),
                  "layers[1].drivers[1]"));
  EXPECT_TRUE(has(message([](json& d) { d["layers"][1]["keys"][0].erase("pose"); }),
                  "layers[1].keys[0]: missing member \"pose\""));
  EXPECT_TRUE(has(message([](json& d) {
                    d["layers"][1]["keys"][0]["pose"].push_back({0, 0, 0, 1});
                  }),
                  "layers[1].keys[0].pose"));
  EXPECT_TRUE(has(message([](json& d) {
                    d["layers"][1]["keys"][0]["pose"][0] = {0, 0, 0, 2};
                  }),
                  "layers[1].keys[0].pose[0]"));
}

TEST(PoseLayer, RefusesWhatItCannotUse) {
  PoseScene s;
  const Quat bent = turn(90, {0, 0, 1});
  std::vector<Vec3> out(s.skinned.size());
  // Poses: wrong count, not unit, not finite.
  EXPECT_EQ(kind_of([&] { s.layer.evaluate(0.0, s.skinned, out); }), Kind::invalid_argument);
  const Quat two[] = {bent, bent};
  EXPECT_EQ(kind_of([&] { s.layer.evaluate(0.0, s.skinned, out, two); }), Kind::invalid_argument);
  const Quat long_one[] = {Quat(1.01f, 0.0f, 0.0f, 0.0f)};
  EXPECT_EQ(kind_of([&] { s.layer.evaluate(0.0, s.skinned, out, long_one); }),
            Kind::invalid_argument);
  const Quat nearly_unit[] = {Quat(1.0009f, 0.0f, 0.0f, 0.0f)};
  s.layer.evaluate(0.0, s.skinned, out, nearly_unit);
  const Quat not_finite[] = {Quat(NAN, 0.0f, 0.0f, 0.0f)};
  EXPECT_EQ(kind_of([&] { s.layer.evaluate(0.0, s.skinned, out, not_finite); }),
            Kind::invalid_argument);
  // Radius: <= 0, not finite, or on a time layer.
  for (const double radius : {0.0, -0.5, double(NAN), double(INFINITY)})
    EXPECT_EQ(kind_of([&] { s.layer.set_pose_radius(1, radius); }), Kind::invalid_argument)
        << radius;
  EXPECT_EQ(kind_of([&] { s.layer.set_pose_radius(0, 0.5); }), Kind::invalid_argument);
  // Drivers: none, unnamed, twice, or on a layer that has keys.
  EXPECT_EQ(kind_of([&] { s.layer.set_drivers(1, {}); }), Kind::invalid_argument);
  EXPECT_EQ(kind_of([&] { s.layer.set_drivers(1, {""}); }), Kind::invalid_argument);
  EXPECT_EQ(kind_of([&] { s.layer.set_drivers(1, {"a", "a"}); }), Kind::invalid_argument);
  s.stroke(4, bent, {10}, Vec3(0.1f, 0.0f, 0.0f));
  EXPECT_EQ(kind_of([&] { s.layer.set_drivers(1, {"wrist"}); }), Kind::invalid_argument);
  // A new key at the rest pose, or at a frame that names a key of another pose.
  EXPECT_EQ(kind_of([&] { s.stroke(5, identity, {10}, Vec3(0.1f, 0.0f, 0.0f)); }),
            Kind::invalid_argument);
  EXPECT_EQ(kind_of([&] {
              s.stroke(4, turn(20, {1, 0, 0}), {10}, Vec3(0.1f, 0.0f, 0.0f));
            }),
            Kind::invalid_argument);
  EXPECT_EQ(s.pose_layer().track.keys().size(), 1u);
}

TEST(PoseLayer, NewDriversDropTheLayersKeyStepsFromTheHistory) {
  PoseScene s;
  s.stroke(4, turn(90, {0, 0, 1}), {10}, Vec3(0.1f, 0.0f, 0.0f));
  ASSERT_TRUE(s.layer.undo());
  ASSERT_TRUE(s.pose_layer().track.empty());
  s.layer.set_drivers(1, {"wrist", "elbow"});
  EXPECT_FALSE(s.layer.redo());  // the stroke named a pose of the old drivers
  EXPECT_EQ(s.layer.pose_size(), 2u);
}

}  // namespace
