// Closest points on a triangle surface: an Embree BVH over the triangles and rtcPointQuery with
// a callback that computes the exact closest point of each candidate triangle in double.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <pointanim/transfer.hpp>

#include "embree_scene.hpp"

namespace pa::transfer {
namespace {

using DVec3 = glm::dvec3;

struct Barycentric {
  double weights[3];
  double distance2;
};

// Closest point on segment p -> q as weights of (p, q).
void closest_on_segment(const DVec3& p, const DVec3& q, const DVec3& x, double& wp, double& wq) {
  const DVec3 d = q - p;
  const double length2 = glm::dot(d, d);
  const double t = length2 > 0.0 ? std::clamp(glm::dot(x - p, d) / length2, 0.0, 1.0) : 0.0;
  wp = 1.0 - t;
  wq = t;
}

// The closest point of a zero-area triangle: the nearest point of its three edges.
Barycentric closest_on_edges(const DVec3& a, const DVec3& b, const DVec3& c, const DVec3& x) {
  Barycentric best{{1.0, 0.0, 0.0}, std::numeric_limits<double>::infinity()};
  const DVec3 corners[3] = {a, b, c};
  for (int e = 0; e < 3; ++e) {
    const int i = e, j = (e + 1) % 3;
    double wi = 0.0, wj = 0.0;
    closest_on_segment(corners[i], corners[j], x, wi, wj);
    const DVec3 point = wi * corners[i] + wj * corners[j];
    const double distance2 = glm::dot(point - x, point - x);
    if (distance2 < best.distance2) {
      best.distance2 = distance2;
      best.weights[0] = best.weights[1] = best.weights[2] = 0.0;
      best.weights[i] = wi;
      best.weights[j] = wj;
    }
  }
  return best;
}

// Closest point of triangle (a, b, c) to x by its Voronoi regions (vertex, edge, face): the
// corner and edge regions give exact weights (1, 0, 0) and (1 - t, t, 0).
Barycentric closest_on_triangle(const DVec3& a, const DVec3& b, const DVec3& c, const DVec3& x) {
  const DVec3 ab = b - a, ac = c - a, ax = x - a;
  const double d1 = glm::dot(ab, ax), d2 = glm::dot(ac, ax);
  if (d1 <= 0.0 && d2 <= 0.0)
    return {{1.0, 0.0, 0.0}, glm::dot(ax, ax)};
  const DVec3 bx = x - b;
  const double d3 = glm::dot(ab, bx), d4 = glm::dot(ac, bx);
  if (d3 >= 0.0 && d4 <= d3)
    return {{0.0, 1.0, 0.0}, glm::dot(bx, bx)};
  const DVec3 cx = x - c;
  const double d5 = glm::dot(ab, cx), d6 = glm::dot(ac, cx);
  if (d6 >= 0.0 && d5 <= d6)
    return {{0.0, 0.0, 1.0}, glm::dot(cx, cx)};

  auto with_distance = [&](double wa, double wb, double wc) {
    const DVec3 point = wa * a + wb * b + wc * c;
    return Barycentric{{wa, wb, wc}, glm::dot(point - x, point - x)};
  };
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double t = d1 / (d1 - d3);
    return with_distance(1.0 - t, t, 0.0);
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double t = d2 / (d2 - d6);
    return with_distance(1.0 - t, 0.0, t);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return with_distance(0.0, 1.0 - t, t);
  }
  const double denominator = va + vb + vc;
  const double wb = vb / denominator, wc = vc / denominator;
  return with_distance(1.0 - wb - wc, wb, wc);
}

}  // namespace

struct SurfaceQuery::Impl {
  embree::Device device;
  std::optional<embree::TriangleScene> scene;
  std::vector<DVec3> positions;
  std::vector<glm::uvec3> triangles;
  std::vector<uint8_t> degenerate;
};

namespace {

// One query's state, reached from Embree's callback through userPtr.
struct QueryState {
  const SurfaceQuery::Impl* impl;
  DVec3 x;
  double limit2;  // the tolerance squared: farther candidates are not taken
  double slack;   // added to the shrunk radius so that exact ties are still visited
  bool found = false;
  uint32_t triangle = 0;
  Barycentric best{{1.0, 0.0, 0.0}, std::numeric_limits<double>::infinity()};
};

bool visit_triangle(RTCPointQueryFunctionArguments* args) {
  auto* state = static_cast<QueryState*>(args->userPtr);
  const uint32_t t = args->primID;
  const glm::uvec3 tri = state->impl->triangles[t];
  const DVec3& a = state->impl->positions[tri.x];
  const DVec3& b = state->impl->positions[tri.y];
  const DVec3& c = state->impl->positions[tri.z];
  const Barycentric candidate = state->impl->degenerate[t] != 0
                                    ? closest_on_edges(a, b, c, state->x)
                                    : closest_on_triangle(a, b, c, state->x);
  if (!(candidate.distance2 <= state->limit2))
    return false;
  const bool better = !state->found || candidate.distance2 < state->best.distance2 ||
                      (candidate.distance2 == state->best.distance2 && t < state->triangle);
  if (!better)
    return false;
  state->found = true;
  state->triangle = t;
  state->best = candidate;
  const float shrunk = static_cast<float>(std::sqrt(candidate.distance2) + state->slack);
  if (shrunk < args->query->radius) {
    args->query->radius = shrunk;
    return true;
  }
  return false;
}

}  // namespace

SurfaceQuery::SurfaceQuery(const mesh::Topology& topology, std::span<const Vec3> positions) {
  if (positions.size() != topology.vertex_count)
    throw std::invalid_argument("surface query: " + std::to_string(positions.size()) +
                                " positions for a mesh of " +
                                std::to_string(topology.vertex_count) + " vertices");
  auto impl = std::make_unique<Impl>();
  impl->positions.reserve(positions.size());
  DVec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (size_t v = 0; v < positions.size(); ++v) {
    const Vec3& p = positions[v];
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
      throw std::invalid_argument("surface query: vertex " + std::to_string(v) +
                                  " is not a finite position");
    impl->positions.emplace_back(p);
    lo = glm::min(lo, DVec3(p));
    hi = glm::max(hi, DVec3(p));
  }
  diagonal_ = positions.empty() ? 0.0 : glm::length(hi - lo);
  impl->triangles = topology.triangles;
  impl->degenerate.resize(impl->triangles.size());
  for (size_t t = 0; t < impl->triangles.size(); ++t) {
    const glm::uvec3 tri = impl->triangles[t];
    const DVec3 n = glm::cross(impl->positions[tri.y] - impl->positions[tri.x],
                               impl->positions[tri.z] - impl->positions[tri.x]);
    if (!(glm::dot(n, n) > 0.0)) {
      impl->degenerate[t] = 1;
      ++degenerate_triangles_;
    }
  }

  // Point queries only: no robust ray flags; a high-quality BVH, built once.
  impl->scene.emplace(impl->device,
                      embree::SceneSettings{RTC_SCENE_FLAG_NONE, RTC_BUILD_QUALITY_HIGH,
                                            RTC_BUILD_QUALITY_MEDIUM, false},
                      impl->triangles, positions);
  impl_ = impl.release();
}

SurfaceQuery::~SurfaceQuery() {
  delete impl_;
}

ClosestPoint SurfaceQuery::closest(const Vec3& query, double radius) const {
  ClosestPoint result;
  if (impl_->triangles.empty() || !(radius >= 0.0))
    return result;
  QueryState state{impl_, DVec3(query), radius * radius, 0.0};
  // Embree culls in float: pad the radius by a few float ulps of the scene's scale so that a
  // candidate at exactly `radius`, or tied with the best, is still visited (the double test in
  // visit_triangle decides).
  state.slack = 1e-6 * (diagonal_ + glm::length(DVec3(query))) + 1e-30;
  RTCPointQuery point;
  point.x = query.x;
  point.y = query.y;
  point.z = query.z;
  point.time = 0.0f;
  point.radius = static_cast<float>(std::min(radius + state.slack, 1e30));
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(impl_->scene->get(), &point, &context, visit_triangle, &state);
  if (!state.found)
    return result;
  result.found = true;
  result.point.triangle = state.triangle;
  result.point.u = static_cast<float>(state.best.weights[1]);
  result.point.v = static_cast<float>(state.best.weights[2]);
  std::copy(std::begin(state.best.weights), std::end(state.best.weights), result.weights);
  result.distance = std::sqrt(state.best.distance2);
  return result;
}

}  // namespace pa::transfer
