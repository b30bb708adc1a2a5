// Test mesh generators shared by every module's tests and benchmarks (library pa_test_support):
// grids, tubes, a torus, an icosphere, rigid transforms and a two-bone style elbow bend.
// Every generator is O(vertices) and fine at a million vertices.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include <pointanim/mesh.hpp>

namespace pa::test {

using Vec3 = glm::vec3;

struct TestMesh {
  mesh::Topology topology;
  std::vector<Vec3> positions;
};

enum class Faces { quads, triangles };

// nx x ny cells in the XY plane: vertex (i, j) has index j * (nx + 1) + i and position
// (i * cell, j * cell, 0). Faces are counter-clockwise seen from +Z (normals +Z); with
// Faces::triangles each cell is split along its (i, j)-(i+1, j+1) diagonal. Cell (i, j) is
// polygon j * nx + i (triangles: 2 * (j * nx + i) and the next).
TestMesh make_grid(uint32_t nx, uint32_t ny, float cell = 1.0f, Faces faces = Faces::quads);

// Open tube (no caps) along +X from x = 0 to x = length: `rings` (>= 2) rings of `segments`
// (>= 3) vertices; vertex (r, s) has index r * segments + s and position
// (length * r / (rings - 1), radius * cos(a), radius * sin(a)) with a = 2 pi s / segments.
// Normals point outward; Faces::triangles splits every quad along its (r, s)-(r+1, s+1) diagonal.
TestMesh make_tube(uint32_t rings, uint32_t segments, float radius, float length,
                   Faces faces = Faces::quads);

// Closed quad torus around +Z: `rings` (>= 3) around the major circle, `segments` (>= 3)
// around the tube; vertex (r, s) = r * segments + s; every vertex has valence 4, no boundary.
TestMesh make_torus(uint32_t rings, uint32_t segments, float major_radius, float minor_radius);

// Closed triangle sphere: an icosahedron subdivided `subdivisions` times (each triangle into
// four, midpoints pushed to the sphere); 10 * 4^s + 2 vertices, outward normals.
TestMesh make_icosphere(uint32_t subdivisions, float radius = 1.0f);

// Rotation by angle_radians about `axis` (normalised here), right-handed.
glm::mat3 rotation(Vec3 axis, float angle_radians);

// rotation * p + translation for every position (computed in double, rounded once).
std::vector<Vec3> rigid_transform(std::span<const Vec3> positions, const glm::mat3& rotation,
                                  Vec3 translation);

// Positions moved by a reproducible random offset of up to `amount` per coordinate.
std::vector<Vec3> jitter(std::span<const Vec3> positions, float amount, uint32_t seed);

// An elbow like two-bone linear blend skinning: bone 0 stays put, bone 1 rotates by `angle`
// about the axis parallel to +Z through (elbow_x, 0, 0); a vertex at rest x gets
// (1 - w) * p + w * R(angle) * p with w = smoothstep over [elbow_x - blend_width / 2,
// elbow_x + blend_width / 2] (a step when blend_width is 0).
struct Bend {
  float elbow_x = 0.0f;
  float angle = 0.0f;
  float blend_width = 0.0f;
};

// The bone-1 weight w of a vertex at rest x.
float bend_weight(const Bend& bend, float x);

// The rigid transport of a vertex at rest x: rotation about +Z by w(x) * angle (what an ideal
// deformer would do to its normal; the linear blend itself is not rigid inside the zone).
glm::mat3 bend_rotation(const Bend& bend, float x);

// The bent positions (the linear blend above) of rest positions.
std::vector<Vec3> bend_positions(std::span<const Vec3> rest, const Bend& bend);

// ---- Variants of a mesh (the fold sweep's irregular, unwelded and seamed rigs)

// The same surface with its vertices in a reproducible random order: vertex i of the result is
// vertex old_index[i] of `mesh`; polygons keep their order and corner order.
struct PermutedMesh {
  TestMesh mesh;
  std::vector<uint32_t> old_index;
};
PermutedMesh permute_vertices(const TestMesh& mesh, uint32_t seed);

// A quad mesh split into triangles along a reproducible random diagonal per quad: (a, b, c, d)
// gives (a, b, c), (a, c, d) or (a, b, d), (b, c, d). Throws std::invalid_argument for a polygon
// that is not a quad.
TestMesh triangulate_randomly(const TestMesh& quads, uint32_t seed);

// Every polygon with its own corner vertices (as an exporter writes flat-shaded faces): one
// vertex per corner, in corner order, at its original position.
TestMesh unweld(const TestMesh& mesh);

// Splits vertices along seams: corner vertex v of polygon p uses copy island(p, v) of v, where
// copy 0 is v itself and every other (v, island) pair becomes a new vertex at v's position,
// appended in the order of first use (as exporters split vertices at UV seams).
TestMesh split_vertices(const TestMesh& mesh,
                        const std::function<uint32_t(uint32_t polygon, uint32_t vertex)>& island);

// Two-bone linear blend skinning with a rigid child transform: bone 0 stays put, bone 1 applies
// `child` about `pivot`; vertex i gets (1 - w_i) p + w_i (child (p - pivot) + pivot), computed in
// double and rounded once. Throws std::invalid_argument when the sizes differ.
std::vector<Vec3> blend_positions(std::span<const Vec3> rest, std::span<const float> child_weights,
                                  const glm::mat3& child, Vec3 pivot);

}  // namespace pa::test
