// Mirrored edits (Layer::set_mirror, docs/picking.md "Mirror"): partners across a rest plane, a
// stroke's change reflected onto them in the character's own space, the plane's own vertices
// kept on it; checked on a tube centred on the plane against values computed here.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <pointanim/deformer.hpp>

#include "layer_checks.hpp"
#include "test_meshes.hpp"

namespace {

using pa::deformer::Layer;
using pa::deformer::MirrorAxis;
using pa::deformer::Vec3;
using pa::deformer::WorldEdit;
namespace fx = pa::test;

constexpr uint32_t rings = 9, segments = 8;  // ring 4 lies on the plane x = 0

// A tube along x from -2 to 2 (symmetric across x = 0: ring r mirrors ring 8 - r), bound.
struct MirrorTube {
  fx::TestMesh mesh = [] {
    fx::TestMesh m = fx::make_tube(rings, segments, 0.5f, 4.0f);
    for (Vec3& p : m.positions)
      p.x -= 2.0f;
    return m;
  }();
  Layer layer{mesh.topology};
  MirrorTube() { layer.bind(mesh.positions); }

  std::vector<Vec3> evaluate(const std::vector<Vec3>& skinned) const {
    std::vector<Vec3> out(skinned.size());
    layer.evaluate(0, skinned, out);
    return out;
  }
};

uint32_t vertex(uint32_t ring, uint32_t segment) {
  return ring * segments + segment;
}

void expect_near(const Vec3& got, const Vec3& want, const std::string& what) {
  EXPECT_NEAR(got.x, want.x, 1e-5f) << what;
  EXPECT_NEAR(got.y, want.y, 1e-5f) << what;
  EXPECT_NEAR(got.z, want.z, 1e-5f) << what;
}

TEST(LayerMirror, PartnersAreTheVerticesAtTheReflectedRestPositions) {
  MirrorTube t;
  EXPECT_TRUE(t.layer.mirror_partners().empty());
  t.layer.set_mirror(MirrorAxis::x);
  const std::vector<uint32_t>& partner = t.layer.mirror_partners();
  ASSERT_EQ(partner.size(), t.mesh.positions.size());
  for (uint32_t r = 0; r < rings; ++r)
    for (uint32_t s = 0; s < segments; ++s)
      EXPECT_EQ(partner[vertex(r, s)], vertex(rings - 1 - r, s)) << r << ", " << s;
  // Across z = 0 the tube's rings map onto themselves, segment s onto its reflection.
  t.layer.set_mirror(MirrorAxis::z);
  for (uint32_t v = 0; v < t.mesh.positions.size(); ++v) {
    const uint32_t p = t.layer.mirror_partners()[v];
    ASSERT_NE(p, Layer::no_partner) << v;
    const Vec3 a = t.mesh.positions[v], b = t.mesh.positions[p];
    EXPECT_NEAR(glm::length(b - Vec3(a.x, a.y, -a.z)), 0.0f, 1e-5f) << v;
  }
  t.layer.set_mirror(MirrorAxis::none);
  EXPECT_TRUE(t.layer.mirror_partners().empty());
}

// Posed by a rigid motion Q, a move of d on the +x side shows Q S Q^T d on the partners (the
// mirror in the character's own space, not the world's), d itself on the moved vertices, and the
// plane's vertices take the mean of their change and its reflection (they stay on the plane).
TEST(LayerMirror, AStrokeIsReflectedInTheCharactersOwnSpace) {
  MirrorTube t;
  t.layer.set_mirror(MirrorAxis::x);
  const glm::mat3 q = fx::rotation(Vec3(0.3f, 1.0f, -0.2f), 0.9f);
  const std::vector<Vec3> posed = fx::rigid_transform(t.mesh.positions, q, Vec3(1, -2, 0.5f));
  const Vec3 d(0.05f, 0.08f, -0.03f);
  WorldEdit edit{0, {vertex(6, 1), vertex(6, 2), vertex(7, 2), vertex(4, 5)}, {}};
  for (const uint32_t v : edit.vertices)
    edit.displayed.push_back(posed[v] + d);
  t.layer.apply_edit(edit, posed);
  const std::vector<Vec3> shown = t.evaluate(posed);
  const glm::mat3 s(glm::vec3(-1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1));
  const Vec3 reflected = q * (s * (glm::transpose(q) * d));
  for (const uint32_t v : {vertex(6, 1), vertex(6, 2), vertex(7, 2)}) {
    expect_near(shown[v] - posed[v], d, "moved vertex " + std::to_string(v));
    const uint32_t p = t.layer.mirror_partners()[v];
    expect_near(shown[p] - posed[p], reflected, "partner " + std::to_string(p));
  }
  const uint32_t on_plane = vertex(4, 5);
  expect_near(shown[on_plane] - posed[on_plane], 0.5f * (d + reflected), "on the plane");
  // Everything else is untouched.
  for (uint32_t v = 0; v < posed.size(); ++v) {
    if (v == on_plane || v / segments == 6 || v / segments == 7 || v / segments == 2 ||
        v / segments == 1)
      continue;
    EXPECT_EQ(shown[v], posed[v]) << v;
  }
}

// Where the stroke reaches both sides, each vertex shows its own change plus its partner's
// reflected one; one undo takes back both sides; without a mirror only the stroke shows.
TEST(LayerMirror, BothSidesAddAndOneUndoTakesThemBack) {
  MirrorTube t;
  const std::vector<Vec3>& rest = t.mesh.positions;
  const Vec3 a(0.02f, 0.0f, 0.04f), b(-0.03f, 0.05f, 0.0f);
  const uint32_t left = vertex(2, 3), right = vertex(6, 3);
  auto both = [&] { return WorldEdit{0, {left, right}, {rest[left] + a, rest[right] + b}}; };
  t.layer.apply_edit(both(), rest);
  std::vector<Vec3> shown = t.evaluate(rest);
  expect_near(shown[left] - rest[left], a, "no mirror, left");
  expect_near(shown[right] - rest[right], b, "no mirror, right");
  ASSERT_TRUE(t.layer.undo());

  t.layer.set_mirror(MirrorAxis::x);
  t.layer.apply_edit(both(), rest);
  shown = t.evaluate(rest);
  const Vec3 sa(-a.x, a.y, a.z), sb(-b.x, b.y, b.z);
  expect_near(shown[left] - rest[left], a + sb, "mirrored, left");
  expect_near(shown[right] - rest[right], b + sa, "mirrored, right");
  ASSERT_TRUE(t.layer.undo());
  EXPECT_TRUE(fx::same_bits(t.evaluate(rest), rest));
}

TEST(LayerMirror, ItSurvivesARebindAndNeedsNoBind) {
  Layer layer{fx::make_tube(rings, segments, 0.5f, 4.0f).topology};
  layer.set_mirror(MirrorAxis::y);  // before bind: partners come with it
  EXPECT_TRUE(layer.mirror_partners().empty());
  fx::TestMesh mesh = fx::make_tube(rings, segments, 0.5f, 4.0f);
  layer.bind(mesh.positions);
  ASSERT_EQ(layer.mirror_partners().size(), mesh.positions.size());
  EXPECT_EQ(layer.mirror(), MirrorAxis::y);
  EXPECT_EQ(fx::kind_of([&] { layer.set_mirror(static_cast<MirrorAxis>(7)); }),
            pa::deformer::LayerError::Kind::invalid_argument);
}

}  // namespace
