// Bind: per vertex, two anchors on the flattened 1-ring at the ends of the longest flattened
// world axis (docs/tangent-space.md).
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include <pointanim/tangent_space.hpp>

#include "mesh/memory.hpp"
#include "patch_field.hpp"
#include "runs.hpp"
#include "weld.hpp"

namespace pa::tangent_space {

namespace {

using Vec2 = glm::vec2;

// Anchors closer than this fraction of the ring radius L count as coinciding: their difference
// would be dominated by rounding and small vertex motions.
constexpr float coincide_tolerance = 1e-3f;
// A flattened world axis shorter than this (it is nearly the normal) has no usable direction.
constexpr float shortest_axis = 1e-3f;

float cross2(Vec2 a, Vec2 b) {
  return a.x * b.y - a.y * b.x;
}

// Closest point on the 2D triangle (a, b, c) to e, as barycentric weights and squared distance.
struct Closest {
  float distance2 = INFINITY;
  float weights[3] = {1.0f, 0.0f, 0.0f};
};

// Closest point on segment p -> q: parameter t in [0, 1] (0 for a zero-length segment).
float segment_parameter(Vec2 p, Vec2 q, Vec2 e) {
  const Vec2 d = q - p;
  const float length2 = glm::dot(d, d);
  if (!(length2 > 0.0f)) {
    return 0.0f;
  }
  return std::clamp(glm::dot(e - p, d) / length2, 0.0f, 1.0f);
}

// Inside a non-degenerate triangle the point itself; otherwise the nearest of the three edges
// (which also covers zero-area triangles without dividing by their area).
Closest closest_on_triangle(Vec2 a, Vec2 b, Vec2 c, Vec2 e) {
  const float area2 = cross2(b - a, c - a);
  if (area2 != 0.0f) {
    const float wb = cross2(e - a, c - a) / area2;
    const float wc = cross2(b - a, e - a) / area2;
    const float wa = 1.0f - wb - wc;
    if (wa >= 0.0f && wb >= 0.0f && wc >= 0.0f) {
      return Closest{0.0f, {wa, wb, wc}};
    }
  }
  Closest best;
  auto consider = [&](Vec2 p, Vec2 q, int ip, int iq) {
    const float t = segment_parameter(p, q, e);
    const Vec2 point = p + t * (q - p);
    const float distance2 = glm::dot(point - e, point - e);
    if (distance2 < best.distance2) {
      best.distance2 = distance2;
      best.weights[0] = best.weights[1] = best.weights[2] = 0.0f;
      best.weights[ip] = 1.0f - t;
      best.weights[iq] += t;
    }
  };
  consider(a, b, 0, 1);
  consider(b, c, 1, 2);
  consider(c, a, 2, 0);
  return best;
}

mesh::SurfacePoint to_surface_point(uint32_t triangle, const float weights[3]) {
  return {triangle, weights[1], weights[2]};
}

// The surface point of corner `vertex` of `triangle`.
mesh::SurfacePoint corner_point(const mesh::Topology& topology, uint32_t triangle,
                                uint32_t vertex) {
  const glm::uvec3 tri = topology.triangles[triangle];
  if (tri.x == vertex) {
    return {triangle, 0.0f, 0.0f};
  }
  return tri.y == vertex ? mesh::SurfacePoint{triangle, 1.0f, 0.0f}
                         : mesh::SurfacePoint{triangle, 0.0f, 1.0f};
}

Anchor to_anchor(const mesh::Topology& topology, const mesh::SurfacePoint& point, uint32_t vertex) {
  Anchor anchor;
  if (point.triangle == mesh::no_triangle) {
    anchor.vertices[0] = anchor.vertices[1] = anchor.vertices[2] = vertex;
    return anchor;
  }
  const glm::uvec3 tri = topology.triangles[point.triangle];
  anchor.vertices[0] = tri.x;
  anchor.vertices[1] = tri.y;
  anchor.vertices[2] = tri.z;
  // The same arithmetic as mesh::interpolate, so both forms evaluate alike.
  anchor.weights[0] = 1.0f - point.u - point.v;
  anchor.weights[1] = point.u;
  anchor.weights[2] = point.v;
  return anchor;
}

struct VertexAnchors {
  mesh::SurfacePoint positive{mesh::no_triangle, 0.0f, 0.0f};
  mesh::SurfacePoint negative{mesh::no_triangle, 0.0f, 0.0f};
  Fallback fallback = Fallback::none;
};

class VertexBinder {
 public:
  VertexBinder(const mesh::Topology& topology, const mesh::Adjacency& adjacency,
               std::span<const Vec3> rest)
      : topology_(topology), adjacency_(adjacency), rest_(rest) {}

  VertexAnchors bind(uint32_t v) const {
    const auto triangles = adjacency_.incident_triangles(v);
    if (triangles.empty()) {
      return VertexAnchors{
          {mesh::no_triangle, 0, 0}, {mesh::no_triangle, 0, 0}, Fallback::no_triangles};
    }
    // The function mesh::vertex_normals calls per vertex (the same bits), computed here rather
    // than stored: a mesh-sized array less to allocate and fill at bind.
    const Vec3 n = mesh::vertex_normal(topology_, adjacency_, rest_.data(), v);
    if (n == Vec3(0.0f)) {
      return neighbour_edge(v);
    }
    const float ring_radius = mean_flattened_edge(v, n);
    if (!(ring_radius > 0.0f)) {
      return neighbour_edge(v);
    }
    // World axes flattened along n, longest first (ties: x before y before z).
    std::array<Vec3, 3> axes;
    std::array<float, 3> lengths;
    std::array<int, 3> order = {0, 1, 2};
    for (int k = 0; k < 3; ++k) {
      Vec3 axis(0.0f);
      axis[k] = 1.0f;
      axes[k] = axis - n[k] * n;
      lengths[k] = glm::length(axes[k]);
    }
    // A stable sort of three (an insertion sort moving only past strictly shorter axes), the
    // order std::stable_sort gives, without the temporary buffer it allocates on every call.
    for (int i = 1; i < 3; ++i) {
      for (int j = i; j > 0 && lengths[order[j]] > lengths[order[j - 1]]; --j) {
        std::swap(order[j], order[j - 1]);
      }
    }
    for (int attempt = 0; attempt < 3; ++attempt) {
      const int k = order[attempt];
      if (!(lengths[k] >= shortest_axis)) {
        continue;
      }
      const Vec3 t1 = axes[k] / lengths[k];
      const Vec3 t2 = glm::cross(n, t1);
      VertexAnchors anchors;
      Vec2 positive, negative;
      closest_on_ring(v, t1, t2, ring_radius, anchors, positive, negative);
      if (glm::length(positive - negative) > coincide_tolerance * ring_radius) {
        anchors.fallback = attempt == 0 ? Fallback::none : Fallback::other_axis;
        return anchors;
      }
    }
    return neighbour_edge(v);
  }

 private:
  // Mean length of the edges to the 1-ring neighbours, flattened along n: the ring's radius.
  float mean_flattened_edge(uint32_t v, Vec3 n) const {
    const auto ring = adjacency_.ring(v);
    if (ring.empty()) {
      return 0.0f;
    }
    float sum = 0.0f;
    for (const uint32_t w : ring) {
      const Vec3 d = rest_[w] - rest_[v];
      sum += glm::length(d - glm::dot(d, n) * n);
    }
    return sum / static_cast<float>(ring.size());
  }

  // Flattened 2D coordinates of vertex q around v in the basis (t1, t2).
  Vec2 flatten(uint32_t v, uint32_t q, Vec3 t1, Vec3 t2) const {
    const Vec3 d = rest_[q] - rest_[v];
    return {glm::dot(d, t1), glm::dot(d, t2)};
  }

  // The closest points to (radius, 0) and (-radius, 0) on v's flattened incident triangles
  // (first triangle wins a tie), in 2D and as surface points. Both searches in one walk: each
  // corner is flattened once for the two (the same values either way).
  void closest_on_ring(uint32_t v, Vec3 t1, Vec3 t2, float radius, VertexAnchors& anchors,
                       Vec2& positive, Vec2& negative) const {
    const Vec2 targets[2] = {Vec2(radius, 0.0f), Vec2(-radius, 0.0f)};
    Closest best[2];
    uint32_t best_triangle[2] = {mesh::no_triangle, mesh::no_triangle};
    Vec2 best_point[2] = {Vec2(0.0f), Vec2(0.0f)};
    for (const uint32_t t : adjacency_.incident_triangles(v)) {
      const glm::uvec3 tri = topology_.triangles[t];
      const Vec2 a = flatten(v, tri.x, t1, t2);
      const Vec2 b = flatten(v, tri.y, t1, t2);
      const Vec2 c = flatten(v, tri.z, t1, t2);
      for (int side = 0; side < 2; ++side) {
        const Closest closest = closest_on_triangle(a, b, c, targets[side]);
        if (closest.distance2 < best[side].distance2) {
          best[side] = closest;
          best_triangle[side] = t;
          best_point[side] =
              closest.weights[0] * a + closest.weights[1] * b + closest.weights[2] * c;
        }
      }
    }
    anchors.positive = to_surface_point(best_triangle[0], best[0].weights);
    anchors.negative = to_surface_point(best_triangle[1], best[1].weights);
    positive = best_point[0];
    negative = best_point[1];
  }

  // Fallback anchors: the first neighbour whose rest position differs from v's (else the
  // first neighbour) and v itself, both as corners of a triangle holding that edge.
  VertexAnchors neighbour_edge(uint32_t v) const {
    const auto ring = adjacency_.ring(v);
    const auto triangles = adjacency_.incident_triangles(v);
    VertexAnchors anchors;
    anchors.fallback = Fallback::degenerate_ring;
    anchors.positive = anchors.negative = corner_point(topology_, triangles.front(), v);
    if (ring.empty()) {
      return anchors;
    }
    uint32_t chosen = ring.front();
    for (const uint32_t w : ring) {
      if (rest_[w] != rest_[v]) {
        chosen = w;
        break;
      }
    }
    // Every polygon edge lies in one of its fan triangles, so a triangle holds both ends.
    for (const uint32_t t : triangles) {
      const glm::uvec3 tri = topology_.triangles[t];
      if (tri.x == chosen || tri.y == chosen || tri.z == chosen) {
        anchors.positive = corner_point(topology_, t, chosen);
        anchors.negative = corner_point(topology_, t, v);
        break;
      }
    }
    return anchors;
  }

  const mesh::Topology& topology_;
  const mesh::Adjacency& adjacency_;
  std::span<const Vec3> rest_;
};

// The vertex nearest the centre of the bounding box (the first of equals); 0 for no vertices.
uint32_t central_vertex(std::span<const Vec3> positions) {
  if (positions.empty()) {
    return 0;
  }
  Vec3 low = positions[0], high = positions[0];
  for (const Vec3 p : positions) {
    low = glm::min(low, p);
    high = glm::max(high, p);
  }
  const Vec3 centre = 0.5f * (low + high);
  uint32_t best = 0;
  float best_distance = INFINITY;
  for (size_t v = 0; v < positions.size(); ++v) {
    const float distance = glm::dot(positions[v] - centre, positions[v] - centre);
    if (distance < best_distance) {
      best = static_cast<uint32_t>(v);
      best_distance = distance;
    }
  }
  return best;
}

}  // namespace

BindData bind(const mesh::Topology& topology, std::span<const Vec3> rest_positions) {
  return bind(topology, rest_positions, BindOptions{});
}

BindData bind(const mesh::Topology& topology, std::span<const Vec3> rest_positions,
              bool with_surface_points) {
  BindOptions options;
  options.with_surface_points = with_surface_points;
  return bind(topology, rest_positions, options);
}

BindData bind(const mesh::Topology& topology, std::span<const Vec3> rest_positions,
              const BindOptions& options) {
  if (rest_positions.size() != topology.vertex_count) {
    throw std::invalid_argument("bind: " + std::to_string(rest_positions.size()) +
                                " rest positions for a mesh of " +
                                std::to_string(topology.vertex_count) + " vertices");
  }
  for (size_t v = 0; v < rest_positions.size(); ++v) {
    const Vec3 p = rest_positions[v];
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) {
      throw std::invalid_argument("bind: rest position of vertex " + std::to_string(v) +
                                  " is not finite");
    }
  }
  if (!options.weld_keys.empty() && options.weld_keys.size() != topology.vertex_count) {
    throw std::invalid_argument("bind: " + std::to_string(options.weld_keys.size()) +
                                " weld keys for a mesh of " +
                                std::to_string(topology.vertex_count) + " vertices");
  }
  if (options.skin_influences > 0) {
    const size_t expected = size_t{topology.vertex_count} * options.skin_influences;
    if (options.skin_joints.size() != expected || options.skin_weights.size() != expected) {
      throw std::invalid_argument("bind: a skin hint of " +
                                  std::to_string(options.skin_joints.size()) + " joints and " +
                                  std::to_string(options.skin_weights.size()) + " weights for " +
                                  std::to_string(topology.vertex_count) + " vertices of " +
                                  std::to_string(options.skin_influences) + " influences");
    }
    for (size_t k = 0; k < expected; ++k) {
      if (!(options.skin_weights[k] >= 0.0f && options.skin_weights[k] <= 1.0f)) {
        throw std::invalid_argument(
            "bind: skin weight " + std::to_string(k % options.skin_influences) + " of vertex " +
            std::to_string(k / options.skin_influences) + " is not in [0, 1]");
      }
    }
  }
  if (!(options.rest_relax.strength >= 0.0f && options.rest_relax.strength <= 1.0f) ||
      options.rest_relax.iterations > max_relax_iterations) {
    throw std::invalid_argument("bind: rest relax settings out of range");
  }
  const bool with_surface_points = options.with_surface_points;
  BindData data;
  data.vertex_count = topology.vertex_count;
  data.triangle_count = static_cast<uint32_t>(topology.triangles.size());
  data.rest_relax = options.rest_relax;
  if (options.weld) {
    data.weld_representative = detail::weld_representatives(rest_positions, options.weld_keys);
    for (uint32_t v = 0; v < data.weld_representative.size(); ++v)
      data.welded_vertex_count += data.weld_representative[v] != v ? 1u : 0u;
    if (data.welded_vertex_count == 0) {
      data.weld_representative.clear();
    } else {
      data.welded_topology = std::make_shared<const mesh::Topology>(
          detail::welded_topology(topology, data.weld_representative));
    }
  }
  const mesh::Topology& frame_topology = data.welded_topology ? *data.welded_topology : topology;
  data.adjacency = mesh::build_adjacency(frame_topology);
  data.origin_vertex = central_vertex(rest_positions);

  const uint32_t n = topology.vertex_count;
  mesh::resize_advised(data.anchor_positive, n);
  mesh::resize_advised(data.anchor_negative, n);
  if (with_surface_points) {
    data.anchor_positive_points.resize(n);
    data.anchor_negative_points.resize(n);
  }
  data.fallback.resize(n);
  const VertexBinder binder(frame_topology, data.adjacency, rest_positions);
  tbb::parallel_for(
      tbb::blocked_range<uint32_t>(0, n, 1024),
      [&](const tbb::blocked_range<uint32_t>& range) {
        for (uint32_t v = range.begin(); v != range.end(); ++v) {
          if (data.frame_vertex(v) != v) {
            // Takes its representative's frame; its own anchors are never read.
            data.anchor_positive[v] =
                to_anchor(frame_topology, mesh::SurfacePoint{mesh::no_triangle, 0.0f, 0.0f}, v);
            data.anchor_negative[v] = data.anchor_positive[v];
            data.fallback[v] = Fallback::none;
            continue;
          }
          const VertexAnchors anchors = binder.bind(v);
          if (with_surface_points) {
            data.anchor_positive_points[v] = anchors.positive;
            data.anchor_negative_points[v] = anchors.negative;
          }
          data.anchor_positive[v] = to_anchor(frame_topology, anchors.positive, v);
          data.anchor_negative[v] = to_anchor(frame_topology, anchors.negative, v);
          data.fallback[v] = anchors.fallback;
        }
      },
      tbb::static_partitioner());
  if (with_surface_points && !data.weld_representative.empty()) {
    for (uint32_t v = 0; v < n; ++v) {
      data.anchor_positive_points[v] = data.anchor_positive_points[data.frame_vertex(v)];
      data.anchor_negative_points[v] = data.anchor_negative_points[data.frame_vertex(v)];
    }
  }
  data.fallback_count = static_cast<uint32_t>(
      n - std::count(data.fallback.begin(), data.fallback.end(), Fallback::none));
  // The guard's clusters need the true rings of small pieces too.
  std::optional<mesh::Adjacency> full_adjacency;
  if (options.fold_guard && options.keep_small_pieces)
    full_adjacency = data.adjacency;
  if (options.keep_small_pieces)
    data.small_piece_vertex_count = detail::unlink_small_pieces(data.adjacency);
  {
    auto relax_runs = std::make_shared<detail::RelaxRuns>();
    detail::RunBuilder runs(relax_runs->runs);
    for (uint32_t v = 0; v < n; ++v) {
      runs.append(v, detail::RunBuilder::run_degree(data.adjacency, v));
    }
    runs.finish();
    relax_runs->runs.shrink_to_fit();
    data.relax_runs = std::move(relax_runs);
  }
  if (options.fold_guard && n > 0) {
    std::vector<Frame> rest_frames(n);
    Scratch scratch;
    compute_frames(topology, data, options.rest_relax, rest_positions, rest_frames, scratch);
    data.patch_field = std::make_shared<const detail::PatchField>(
        detail::build_patch_field(frame_topology, full_adjacency ? *full_adjacency : data.adjacency,
                                  data, rest_positions, rest_frames, detail::skin_hint(options)));
  }
  return data;
}

}  // namespace pa::tangent_space
