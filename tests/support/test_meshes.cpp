// Test mesh generators: plain loops, one pass per output array.
#include "test_meshes.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include <glm/geometric.hpp>

namespace pa::test {

namespace {

// Builds the Topology of a mesh whose polygons all have `corners` corners.
mesh::Topology uniform_topology(uint32_t vertex_count, uint32_t corners,
                                const std::vector<uint32_t>& indices) {
  const std::vector<uint32_t> sizes(indices.size() / corners, corners);
  return mesh::make_topology(vertex_count, sizes, indices);
}

// Appends quad (a, b, c, d) as one polygon or as the triangles (a, b, c), (a, c, d).
void add_quad(std::vector<uint32_t>& indices, Faces faces, uint32_t a, uint32_t b, uint32_t c,
              uint32_t d) {
  if (faces == Faces::quads) {
    indices.insert(indices.end(), {a, b, c, d});
  } else {
    indices.insert(indices.end(), {a, b, c, a, c, d});
  }
}

}  // namespace

TestMesh make_grid(uint32_t nx, uint32_t ny, float cell, Faces faces) {
  if (nx == 0 || ny == 0) {
    throw std::invalid_argument("make_grid: needs at least one cell each way");
  }
  TestMesh grid;
  const uint32_t row = nx + 1;
  grid.positions.reserve(size_t{row} * (ny + 1));
  for (uint32_t j = 0; j <= ny; ++j) {
    for (uint32_t i = 0; i <= nx; ++i) {
      grid.positions.emplace_back(static_cast<float>(i) * cell, static_cast<float>(j) * cell, 0.0f);
    }
  }
  std::vector<uint32_t> indices;
  indices.reserve(size_t{nx} * ny * (faces == Faces::quads ? 4 : 6));
  for (uint32_t j = 0; j < ny; ++j) {
    for (uint32_t i = 0; i < nx; ++i) {
      const uint32_t a = j * row + i;
      add_quad(indices, faces, a, a + 1, a + row + 1, a + row);
    }
  }
  grid.topology = uniform_topology(static_cast<uint32_t>(grid.positions.size()),
                                   faces == Faces::quads ? 4 : 3, indices);
  return grid;
}

TestMesh make_tube(uint32_t rings, uint32_t segments, float radius, float length, Faces faces) {
  if (rings < 2 || segments < 3) {
    throw std::invalid_argument("make_tube: needs at least 2 rings and 3 segments");
  }
  TestMesh tube;
  tube.positions.reserve(size_t{rings} * segments);
  for (uint32_t r = 0; r < rings; ++r) {
    const float x = length * static_cast<float>(r) / static_cast<float>(rings - 1);
    for (uint32_t s = 0; s < segments; ++s) {
      const double a = 2.0 * std::numbers::pi * s / segments;
      tube.positions.emplace_back(x, radius * static_cast<float>(std::cos(a)),
                                  radius * static_cast<float>(std::sin(a)));
    }
  }
  std::vector<uint32_t> indices;
  indices.reserve(size_t{rings - 1} * segments * (faces == Faces::quads ? 4 : 6));
  for (uint32_t r = 0; r + 1 < rings; ++r) {
    for (uint32_t s = 0; s < segments; ++s) {
      const uint32_t next = (s + 1) % segments;
      add_quad(indices, faces, r * segments + s, r * segments + next, (r + 1) * segments + next,
               (r + 1) * segments + s);
    }
  }
  tube.topology = uniform_topology(static_cast<uint32_t>(tube.positions.size()),
                                   faces == Faces::quads ? 4 : 3, indices);
  return tube;
}

TestMesh make_torus(uint32_t rings, uint32_t segments, float major_radius, float minor_radius) {
  if (rings < 3 || segments < 3) {
    throw std::invalid_argument("make_torus: needs at least 3 rings and 3 segments");
  }
  TestMesh torus;
  torus.positions.reserve(size_t{rings} * segments);
  for (uint32_t r = 0; r < rings; ++r) {
    const double theta = 2.0 * std::numbers::pi * r / rings;
    for (uint32_t s = 0; s < segments; ++s) {
      const double phi = 2.0 * std::numbers::pi * s / segments;
      const double spoke = major_radius + minor_radius * std::cos(phi);
      torus.positions.emplace_back(static_cast<float>(spoke * std::cos(theta)),
                                   static_cast<float>(spoke * std::sin(theta)),
                                   static_cast<float>(minor_radius * std::sin(phi)));
    }
  }
  std::vector<uint32_t> indices;
  indices.reserve(size_t{rings} * segments * 4);
  for (uint32_t r = 0; r < rings; ++r) {
    const uint32_t r1 = (r + 1) % rings;
    for (uint32_t s = 0; s < segments; ++s) {
      const uint32_t s1 = (s + 1) % segments;
      add_quad(indices, Faces::quads, r * segments + s, r1 * segments + s, r1 * segments + s1,
               r * segments + s1);
    }
  }
  torus.topology = uniform_topology(static_cast<uint32_t>(torus.positions.size()), 4, indices);
  return torus;
}

TestMesh make_icosphere(uint32_t subdivisions, float radius) {
  if (subdivisions > 10) {
    throw std::invalid_argument("make_icosphere: at most 10 subdivisions (10M vertices)");
  }
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<glm::dvec3> points = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : points) {
    p = glm::normalize(p);
  }
  std::vector<uint32_t> indices = {0, 11, 5, 0, 5,  1,  0,  1,  7,  0,  7, 10, 0, 10, 11,
                                   1, 5,  9, 5, 11, 4,  11, 10, 2,  10, 7, 6,  7, 1,  8,
                                   3, 9,  4, 3, 4,  2,  3,  2,  6,  3,  6, 8,  3, 8,  9,
                                   4, 9,  5, 2, 4,  11, 6,  2,  10, 8,  6, 7,  9, 8,  1};
  // Orient every base face outward (cross product along its centroid).
  for (size_t f = 0; f < indices.size(); f += 3) {
    const glm::dvec3 a = points[indices[f]], b = points[indices[f + 1]], c = points[indices[f + 2]];
    if (glm::dot(glm::cross(b - a, c - a), a + b + c) < 0.0) {
      std::swap(indices[f + 1], indices[f + 2]);
    }
  }
  for (uint32_t level = 0; level < subdivisions; ++level) {
    std::unordered_map<uint64_t, uint32_t> midpoints;
    midpoints.reserve(indices.size());
    auto midpoint = [&](uint32_t a, uint32_t b) {
      const uint64_t key = (uint64_t{std::min(a, b)} << 32) | std::max(a, b);
      const auto [it, inserted] = midpoints.try_emplace(key, static_cast<uint32_t>(points.size()));
      if (inserted) {
        points.push_back(glm::normalize(points[a] + points[b]));
      }
      return it->second;
    };
    std::vector<uint32_t> next;
    next.reserve(indices.size() * 4);
    for (size_t f = 0; f < indices.size(); f += 3) {
      const uint32_t a = indices[f], b = indices[f + 1], c = indices[f + 2];
      const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    indices = std::move(next);
  }
  TestMesh sphere;
  sphere.positions.reserve(points.size());
  for (const auto& p : points) {
    sphere.positions.push_back(Vec3(p * static_cast<double>(radius)));
  }
  sphere.topology = mesh::make_triangle_topology(static_cast<uint32_t>(points.size()), indices);
  return sphere;
}

glm::mat3 rotation(Vec3 axis, float angle_radians) {
  const glm::dvec3 k = glm::normalize(glm::dvec3(axis));
  const double c = std::cos(static_cast<double>(angle_radians));
  const double s = std::sin(static_cast<double>(angle_radians));
  // Rodrigues: R = c I + s [k]x + (1 - c) k k^T, column-major (glm) columns.
  glm::dmat3 r;
  for (int col = 0; col < 3; ++col) {
    for (int row = 0; row < 3; ++row) {
      r[col][row] = (1.0 - c) * k[row] * k[col] + (row == col ? c : 0.0);
    }
  }
  r[1][0] -= s * k.z;
  r[2][0] += s * k.y;
  r[0][1] += s * k.z;
  r[2][1] -= s * k.x;
  r[0][2] -= s * k.y;
  r[1][2] += s * k.x;
  return glm::mat3(r);
}

std::vector<Vec3> rigid_transform(std::span<const Vec3> positions, const glm::mat3& rotation,
                                  Vec3 translation) {
  // In double, rounded once: the input error of rigid-invariance tests stays at half an ulp.
  const glm::dmat3 r(rotation);
  const glm::dvec3 t(translation);
  std::vector<Vec3> out(positions.size());
  for (size_t i = 0; i < positions.size(); ++i) {
    out[i] = Vec3(r * glm::dvec3(positions[i]) + t);
  }
  return out;
}

std::vector<Vec3> jitter(std::span<const Vec3> positions, float amount, uint32_t seed) {
  std::mt19937 random(seed);
  auto unit = [&random] { return static_cast<float>(random()) / 4294967296.0f * 2.0f - 1.0f; };
  std::vector<Vec3> out(positions.begin(), positions.end());
  for (Vec3& p : out) {
    p += amount * Vec3(unit(), unit(), unit());
  }
  return out;
}

float bend_weight(const Bend& bend, float x) {
  const float half = 0.5f * bend.blend_width;
  if (!(half > 0.0f)) {
    return x < bend.elbow_x ? 0.0f : 1.0f;
  }
  // Compare first so that the zone's ends give exactly 0 and 1.
  if (x <= bend.elbow_x - half) {
    return 0.0f;
  }
  if (x >= bend.elbow_x + half) {
    return 1.0f;
  }
  const float s = (x - (bend.elbow_x - half)) / bend.blend_width;
  return s * s * (3.0f - 2.0f * s);
}

glm::mat3 bend_rotation(const Bend& bend, float x) {
  return rotation(Vec3(0, 0, 1), bend_weight(bend, x) * bend.angle);
}

std::vector<Vec3> bend_positions(std::span<const Vec3> rest, const Bend& bend) {
  const glm::mat3 r = rotation(Vec3(0, 0, 1), bend.angle);
  const Vec3 pivot(bend.elbow_x, 0.0f, 0.0f);
  std::vector<Vec3> out(rest.size());
  for (size_t i = 0; i < rest.size(); ++i) {
    const float w = bend_weight(bend, rest[i].x);
    const Vec3 rotated = r * (rest[i] - pivot) + pivot;
    out[i] = w == 0.0f ? rest[i] : w == 1.0f ? rotated : (1.0f - w) * rest[i] + w * rotated;
  }
  return out;
}

PermutedMesh permute_vertices(const TestMesh& mesh, uint32_t seed) {
  const auto n = static_cast<uint32_t>(mesh.positions.size());
  PermutedMesh out;
  out.old_index.resize(n);
  std::iota(out.old_index.begin(), out.old_index.end(), 0u);
  // Fisher-Yates with the generator's raw output (std::shuffle's use of it is unspecified).
  std::mt19937 random(seed);
  for (uint32_t i = n; i > 1; --i) {
    std::swap(out.old_index[i - 1], out.old_index[random() % i]);
  }
  std::vector<uint32_t> new_index(n);
  out.mesh.positions.resize(n);
  for (uint32_t i = 0; i < n; ++i) {
    new_index[out.old_index[i]] = i;
    out.mesh.positions[i] = mesh.positions[out.old_index[i]];
  }
  const mesh::Topology& t = mesh.topology;
  std::vector<uint32_t> sizes(t.polygon_count()), indices(t.polygon_indices.size());
  for (uint32_t p = 0; p < t.polygon_count(); ++p) {
    sizes[p] = t.polygon_offsets[p + 1] - t.polygon_offsets[p];
  }
  for (size_t c = 0; c < indices.size(); ++c) {
    indices[c] = new_index[t.polygon_indices[c]];
  }
  out.mesh.topology = mesh::make_topology(n, sizes, indices);
  return out;
}

TestMesh triangulate_randomly(const TestMesh& quads, uint32_t seed) {
  const mesh::Topology& t = quads.topology;
  std::mt19937 random(seed);
  std::vector<uint32_t> indices;
  indices.reserve(size_t{t.polygon_count()} * 6);
  for (uint32_t p = 0; p < t.polygon_count(); ++p) {
    if (t.polygon_offsets[p + 1] - t.polygon_offsets[p] != 4) {
      throw std::invalid_argument("triangulate_randomly: polygon " + std::to_string(p) +
                                  " is not a quad");
    }
    const uint32_t* q = t.polygon_indices.data() + t.polygon_offsets[p];
    if (random() % 2 == 0) {
      indices.insert(indices.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
    } else {
      indices.insert(indices.end(), {q[0], q[1], q[3], q[1], q[2], q[3]});
    }
  }
  TestMesh out;
  out.positions = quads.positions;
  out.topology = uniform_topology(t.vertex_count, 3, indices);
  return out;
}

TestMesh unweld(const TestMesh& mesh) {
  const mesh::Topology& t = mesh.topology;
  TestMesh out;
  std::vector<uint32_t> sizes(t.polygon_count()), indices(t.polygon_indices.size());
  out.positions.resize(t.polygon_indices.size());
  for (uint32_t p = 0; p < t.polygon_count(); ++p) {
    sizes[p] = t.polygon_offsets[p + 1] - t.polygon_offsets[p];
  }
  for (uint32_t c = 0; c < indices.size(); ++c) {
    indices[c] = c;
    out.positions[c] = mesh.positions[t.polygon_indices[c]];
  }
  out.topology = mesh::make_topology(static_cast<uint32_t>(out.positions.size()), sizes, indices);
  return out;
}

TestMesh split_vertices(const TestMesh& mesh,
                        const std::function<uint32_t(uint32_t polygon, uint32_t vertex)>& island) {
  const mesh::Topology& t = mesh.topology;
  TestMesh out;
  out.positions = mesh.positions;
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> copies;
  std::vector<uint32_t> sizes(t.polygon_count()), indices(t.polygon_indices.size());
  for (uint32_t p = 0; p < t.polygon_count(); ++p) {
    sizes[p] = t.polygon_offsets[p + 1] - t.polygon_offsets[p];
    for (uint32_t c = t.polygon_offsets[p]; c < t.polygon_offsets[p + 1]; ++c) {
      const uint32_t v = t.polygon_indices[c];
      const uint32_t copy = island(p, v);
      if (copy == 0) {
        indices[c] = v;
        continue;
      }
      const auto [it, inserted] =
          copies.try_emplace({v, copy}, static_cast<uint32_t>(out.positions.size()));
      if (inserted) {
        out.positions.push_back(mesh.positions[v]);
      }
      indices[c] = it->second;
    }
  }
  out.topology = mesh::make_topology(static_cast<uint32_t>(out.positions.size()), sizes, indices);
  return out;
}

std::vector<Vec3> blend_positions(std::span<const Vec3> rest, std::span<const float> child_weights,
                                  const glm::mat3& child, Vec3 pivot) {
  if (rest.size() != child_weights.size()) {
    throw std::invalid_argument("blend_positions: one weight per position is needed");
  }
  const glm::dmat3 r(child);
  const glm::dvec3 c(pivot);
  std::vector<Vec3> out(rest.size());
  for (size_t i = 0; i < rest.size(); ++i) {
    const glm::dvec3 p(rest[i]);
    const double w = child_weights[i];
    out[i] = Vec3((1.0 - w) * p + w * (r * (p - c) + c));
  }
  return out;
}

}  // namespace pa::test
