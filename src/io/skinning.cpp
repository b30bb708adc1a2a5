// Linear blend skinning per the glTF 2.0 specification, one independent pass per vertex.
#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <glm/mat4x4.hpp>

#include <pointanim/io.hpp>

#include "blend_skin_wide.hpp"
#include "node_transforms.hpp"

namespace pa::io {

namespace detail {

namespace {

bool wide_blend_skin_supported() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  const char* choice = std::getenv("POINTANIM_SIMD");  // "sse2": the scalar loop, to compare
  if (choice != nullptr && std::strcmp(choice, "sse2") == 0)
    return false;
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") != 0;
#else
  return false;
#endif
}

std::atomic<bool>& wide_blend_skin_switch() {
  static std::atomic<bool> enabled{wide_blend_skin_supported()};
  return enabled;
}

}  // namespace

bool wide_blend_skin_enabled() {
  return wide_blend_skin_switch().load(std::memory_order_relaxed);
}

bool enable_wide_blend_skin(bool enabled) {
  const bool granted = enabled && wide_blend_skin_supported();
  wide_blend_skin_switch().store(granted, std::memory_order_relaxed);
  return granted;
}

}  // namespace detail

namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(float), "blend_skin_wide reads positions as floats");

// A scene whose transforms are finite but so large that skinning overflows (a node scaled by
// 1e30) is bad input: refused naming the file, the vertex and the time.
void require_finite_skin(const Scene& scene, std::optional<uint32_t> animation, double time,
                         std::span<const Vec3> out) {
  std::atomic<bool> bad{false};
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, out.size(), 16384),
      [&](const tbb::blocked_range<size_t>& range) {
        for (size_t v = range.begin(); v != range.end(); ++v)
          if (!(std::isfinite(out[v].x) && std::isfinite(out[v].y) && std::isfinite(out[v].z)))
            bad.store(true, std::memory_order_relaxed);
      });
  if (!bad.load())
    return;
  for (size_t v = 0; v < out.size(); ++v) {
    if (!(std::isfinite(out[v].x) && std::isfinite(out[v].y) && std::isfinite(out[v].z))) {
      char when[64];
      std::snprintf(when, sizeof when, "%g", time);
      throw InputError(scene.source + ": skinning " +
                       (animation ? "animation " + std::to_string(*animation) + " at time " + when
                                  : std::string("the rest pose")) +
                       " puts vertex " + std::to_string(v) +
                       " at a non-finite position (node transforms too large)");
    }
  }
}

}  // namespace

SkinHint skin_hint(const Scene& scene) {
  SkinHint hint;
  if (scene.is_static() || scene.influences == 0)
    return hint;
  hint.influences = scene.influences;
  hint.joints.assign(scene.joint_indices.begin(), scene.joint_indices.end());
  hint.weights = scene.joint_weights;
  return hint;
}

std::vector<uint64_t> weld_keys(const Scene& scene) {
  if (scene.is_static() || scene.influences == 0)
    return {};
  const uint32_t influences = scene.influences;
  std::vector<uint64_t> keys(scene.vertex_count);
  std::vector<std::pair<uint16_t, float>> skin;
  for (size_t v = 0; v < scene.vertex_count; ++v) {
    skin.clear();
    for (uint32_t i = 0; i < influences; ++i) {
      const float weight = scene.joint_weights[v * influences + i];
      if (weight != 0.0f)
        skin.emplace_back(scene.joint_indices[v * influences + i], weight);
    }
    std::sort(skin.begin(), skin.end());
    uint64_t hash = 0xcbf29ce484222325ull;
    auto feed = [&hash](uint32_t value) {
      for (int b = 0; b < 4; ++b) {
        hash ^= (value >> (8 * b)) & 0xFFu;
        hash *= 0x100000001b3ull;
      }
    };
    for (const auto& [joint, weight] : skin) {
      feed(joint);
      feed(std::bit_cast<uint32_t>(weight));
    }
    keys[v] = hash;
  }
  return keys;
}

void skin(const Scene& scene, std::optional<uint32_t> animation, double time, std::span<Vec3> out) {
  if (out.size() != scene.vertex_count)
    throw std::invalid_argument("skin: output has " + std::to_string(out.size()) +
                                " positions for " + std::to_string(scene.vertex_count) +
                                " vertices");
  if (scene.rest_positions.size() != scene.vertex_count)
    throw std::invalid_argument("skin: the scene's rest positions do not match its vertex count");
  const size_t n = scene.vertex_count;

  if (scene.is_static()) {
    // A static mesh shows its rest pose, placed by its node (an OBJ has no node).
    glm::dmat4 placement(1.0);
    if (scene.mesh_node >= 0) {
      const auto rest_pose = detail::node_world_transforms_double(scene, std::nullopt, 0.0);
      placement = rest_pose.at(static_cast<size_t>(scene.mesh_node));
    }
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& range) {
          for (size_t v = range.begin(); v != range.end(); ++v)
            out[v] = Vec3(placement * glm::dvec4(glm::dvec3(scene.rest_positions[v]), 1.0));
        });
    require_finite_skin(scene, animation, time, out);
    return;
  }

  // Joint matrix = world transform of the joint node x its inverse bind matrix. The mesh node's
  // own transform is deliberately not applied (glTF 2.0, "Skins").
  const Skin& rig = *scene.skin;
  for (const uint32_t node : rig.joints)
    if (node >= scene.nodes.size())
      throw std::invalid_argument("skin: a joint is not a node of the scene");
  const uint32_t influences = scene.influences;
  if (scene.joint_indices.size() != n * influences || scene.joint_weights.size() != n * influences)
    throw std::invalid_argument("skin: the scene's joint arrays do not match its vertex count");
  if (rig.inverse_bind.size() != rig.joints.size())
    throw std::invalid_argument(
        "skin: the skin has a different number of joints and inverse bind matrices");
  for (const uint16_t joint : scene.joint_indices)
    if (joint >= rig.joints.size())
      throw std::invalid_argument("skin: a joint index is past the skin's joints");

  const std::vector<glm::dmat4> world =
      detail::node_world_transforms_double(scene, animation, time);
  std::vector<glm::dmat4> joint_matrix(rig.joints.size());
  for (size_t j = 0; j < rig.joints.size(); ++j)
    joint_matrix[j] = world[rig.joints[j]] * glm::dmat4(rig.inverse_bind[j]);

  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, n, 1024), [&](const tbb::blocked_range<size_t>& range) {
        for (size_t v = range.begin(); v != range.end(); ++v) {
          const glm::dvec4 rest(glm::dvec3(scene.rest_positions[v]), 1.0);
          glm::dvec3 sum(0.0);
          for (uint32_t i = 0; i < influences; ++i) {
            const double weight = scene.joint_weights[v * influences + i];
            if (weight == 0.0)
              continue;
            sum +=
                weight * glm::dvec3(joint_matrix[scene.joint_indices[v * influences + i]] * rest);
          }
          out[v] = Vec3(sum);
        }
      });
  require_finite_skin(scene, animation, time, out);
}

void blend_skin(std::span<const Vec3> rest, const BlendSkin& skin, std::span<Vec3> out) {
  const size_t n = rest.size();
  const size_t k = skin.influences;
  if (out.size() != n)
    throw std::invalid_argument("blend_skin: " + std::to_string(out.size()) +
                                " output positions for " + std::to_string(n) + " vertices");
  if (skin.joints.size() != n * k || skin.weights.size() != n * k)
    throw std::invalid_argument("blend_skin: " + std::to_string(skin.joints.size()) +
                                " joints and " + std::to_string(skin.weights.size()) +
                                " weights for " + std::to_string(n) + " vertices of " +
                                std::to_string(k) + " influences");
  if (skin.matrices.size() % 12 != 0)
    throw std::invalid_argument("blend_skin: " + std::to_string(skin.matrices.size()) +
                                " matrix floats, not a multiple of 12");
  const size_t joint_count = skin.matrices.size() / 12;
  for (size_t i = 0; i < skin.matrices.size(); ++i)
    if (!std::isfinite(skin.matrices[i]))
      throw std::invalid_argument("blend_skin: matrix " + std::to_string(i / 12) +
                                  " is not finite");
  for (size_t i = 0; i < 12; ++i)
    if (!std::isfinite(skin.base[i]))
      throw std::invalid_argument("blend_skin: the base matrix is not finite");
  // The per-vertex inputs are checked in the parallel loop, where they are read anyway (checked
  // first in a serial pass they cost as much as the skinning: pa_skin_linear runs every frame).
  // A bad vertex is reported by the first-in-order check, as a serial pass would.
  auto vertex_error = [&](size_t v) -> std::string {
    for (size_t i = v * k; i < (v + 1) * k; ++i) {
      if (skin.joints[i] >= joint_count)
        return "blend_skin: vertex " + std::to_string(i / k) + " influence " +
               std::to_string(i % k) + " names joint " + std::to_string(skin.joints[i]) + " of " +
               std::to_string(joint_count);
      if (!(skin.weights[i] >= 0.0f && std::isfinite(skin.weights[i])))
        return "blend_skin: vertex " + std::to_string(i / k) + " influence " +
               std::to_string(i % k) + " has a negative or non-finite weight";
    }
    return {};
  };
  auto apply = [](const float* m, const glm::dvec3& p) {
    return glm::dvec3(m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3],
                      m[4] * p.x + m[5] * p.y + m[6] * p.z + m[7],
                      m[8] * p.x + m[9] * p.y + m[10] * p.z + m[11]);
  };
  std::atomic<size_t> first_bad{n};
  auto note_bad = [&first_bad](size_t v) {
    size_t seen = first_bad.load(std::memory_order_relaxed);
    while (v < seen && !first_bad.compare_exchange_weak(seen, v))
      ;
  };
  if (detail::wide_blend_skin_enabled()) {
    // Each map's columns as doubles (the scalar apply's float-to-double conversions, done once).
    std::vector<double> columns(16 * (joint_count + 1), 0.0);
    for (size_t map = 0; map <= joint_count; ++map) {
      const float* m = map < joint_count ? skin.matrices.data() + 12 * map : skin.base.data();
      for (size_t column = 0; column < 4; ++column)
        for (size_t row = 0; row < 3; ++row)
          columns[16 * map + 4 * column + row] = m[4 * row + column];
    }
    const detail::BlendSkinPass pass{
        &rest.data()->x, skin.joints.data(), skin.weights.data(),   k,
        columns.data(),  joint_count,        skin.unweighted_below, &out.data()->x};
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& range) {
          const size_t bad = detail::blend_skin_wide(pass, range.begin(), range.end());
          if (bad != range.end())
            note_bad(bad);
        });
  } else {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& range) {
          for (size_t v = range.begin(); v != range.end(); ++v) {
            bool bad =
                !(std::isfinite(rest[v].x) && std::isfinite(rest[v].y) && std::isfinite(rest[v].z));
            const glm::dvec3 p(rest[v]);
            glm::dvec3 sum(0.0);
            double total = 0.0;
            for (size_t i = 0; i < k; ++i) {
              const uint32_t joint = skin.joints[v * k + i];
              const float weight = skin.weights[v * k + i];
              bad = bad || joint >= joint_count || !(weight >= 0.0f && std::isfinite(weight));
              if (bad || weight == 0.0f)
                continue;
              sum +=
                  static_cast<double>(weight) * apply(skin.matrices.data() + 12 * size_t{joint}, p);
              total += weight;
            }
            if (bad) {
              note_bad(v);
              continue;
            }
            out[v] = total > skin.unweighted_below ? Vec3(sum / total)
                                                   : Vec3(apply(skin.base.data(), p));
          }
        });
  }
  const size_t bad = first_bad.load();
  if (bad < n) {
    // The influences are checked before the rest positions, vertex by vertex over all of them
    // (the order of the messages of a serial check of the influences first).
    for (size_t v = 0; v < n; ++v) {
      const std::string error = vertex_error(v);
      if (!error.empty())
        throw std::invalid_argument(error);
    }
    throw std::invalid_argument("blend_skin: rest position of vertex " + std::to_string(bad) +
                                " is not finite");
  }
}

void transform_points(std::span<const Vec3> in, std::span<const float, 12> matrix,
                      std::span<Vec3> out) {
  if (out.size() != in.size())
    throw std::invalid_argument("transform_points: " + std::to_string(out.size()) +
                                " output points for " + std::to_string(in.size()));
  double m[12];
  for (size_t i = 0; i < 12; ++i) {
    if (!std::isfinite(matrix[i]))
      throw std::invalid_argument("transform_points: the matrix is not finite");
    m[i] = matrix[i];
  }
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, in.size(), 16384),
      [&](const tbb::blocked_range<size_t>& range) {
        for (size_t v = range.begin(); v != range.end(); ++v) {
          const double x = in[v].x, y = in[v].y, z = in[v].z;
          out[v] = Vec3(static_cast<float>(m[0] * x + m[1] * y + m[2] * z + m[3]),
                        static_cast<float>(m[4] * x + m[5] * y + m[6] * z + m[7]),
                        static_cast<float>(m[8] * x + m[9] * y + m[10] * z + m[11]));
        }
      },
      tbb::static_partitioner());  // (0.26 -> 0.21 ms on 100k points: fewer, larger tasks)
}

void blended_skin_matrices(const Scene& scene, std::optional<uint32_t> animation, double time,
                           std::span<const uint32_t> vertices, std::span<glm::dmat3> out) {
  if (out.size() != vertices.size())
    throw std::invalid_argument("blended_skin_matrices: " + std::to_string(out.size()) +
                                " matrices for " + std::to_string(vertices.size()) + " vertices");
  for (const uint32_t v : vertices)
    if (v >= scene.vertex_count)
      throw std::invalid_argument("blended_skin_matrices: vertex " + std::to_string(v) +
                                  " is past the scene's " + std::to_string(scene.vertex_count));
  if (scene.is_static()) {
    glm::dmat4 placement(1.0);
    if (scene.mesh_node >= 0)
      placement = detail::node_world_transforms_double(scene, std::nullopt, 0.0)
                      .at(static_cast<size_t>(scene.mesh_node));
    std::fill(out.begin(), out.end(), glm::dmat3(placement));
    return;
  }
  const Skin& rig = *scene.skin;
  const uint32_t influences = scene.influences;
  if (scene.joint_indices.size() != size_t{scene.vertex_count} * influences ||
      rig.inverse_bind.size() != rig.joints.size())
    throw std::invalid_argument("blended_skin_matrices: the scene's skin arrays do not agree");
  const std::vector<glm::dmat4> world =
      detail::node_world_transforms_double(scene, animation, time);
  std::vector<glm::dmat3> joint_linear(rig.joints.size());
  for (size_t j = 0; j < rig.joints.size(); ++j)
    joint_linear[j] = glm::dmat3(world.at(rig.joints[j]) * glm::dmat4(rig.inverse_bind[j]));
  tbb::parallel_for(tbb::blocked_range<size_t>(0, vertices.size(), 1024),
                    [&](const tbb::blocked_range<size_t>& range) {
                      for (size_t i = range.begin(); i != range.end(); ++i) {
                        const size_t first = size_t{vertices[i]} * influences;
                        glm::dmat3 sum(0.0);
                        for (uint32_t k = 0; k < influences; ++k) {
                          const double weight = scene.joint_weights[first + k];
                          if (weight != 0.0)
                            sum += weight * joint_linear.at(scene.joint_indices[first + k]);
                        }
                        out[i] = sum;
                      }
                    });
}

}  // namespace pa::io
