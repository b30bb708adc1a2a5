// Topology change: a layer made on one version of a model mapped onto another (vertices
// reordered, mesh partly remeshed, parts added or removed). For each new rest vertex the
// closest point on the old rest surface (an Embree point query); the old tangent-space offsets
// of every key are interpolated there by barycentric weights. New vertices farther than a
// tolerance from the old surface get no offset and are reported (docs/reliability.md).
// The only module besides the picker that uses Embree; the deformer does not.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include <pointanim/deformer.hpp>
#include <pointanim/mesh.hpp>

namespace pa::transfer {

using Vec3 = glm::vec3;

// The default tolerance: this fraction of the old rest mesh's bounding-box diagonal.
inline constexpr double default_tolerance_fraction = 0.01;
// Resource limit: a transfer whose result could hold more key entries (keys x new vertices)
// than this is refused before anything is computed (16 bytes each: 4 GiB).
inline constexpr uint64_t default_max_key_entries = uint64_t{1} << 28;

struct Options {
  // Largest distance (scene units) from a new rest vertex to the old rest surface that still
  // receives an offset; nullopt: default_tolerance_fraction of the old bounding-box diagonal.
  // Must be finite and >= 0.
  std::optional<double> tolerance;
  uint64_t max_key_entries = default_max_key_entries;
};

// The closest point of one query on a triangle surface.
struct ClosestPoint {
  bool found = false;                   // false: no triangle within the query's radius
  mesh::SurfacePoint point;             // triangle and Embree barycentrics (u, v) when found
  double weights[3] = {1.0, 0.0, 0.0};  // of the triangle's corners (1-u-v, u, v), in double:
                                        // exactly (1, 0, 0) etc. when the query is a corner
  double distance = 0.0;                // from the query to the point, when found
};

// Closest points on the triangles of `topology` at `positions` (an Embree BVH built once).
class SurfaceQuery {
 public:
  // Throws std::invalid_argument on a size mismatch or non-finite positions; std::runtime_error
  // with Embree's message when Embree fails.
  SurfaceQuery(const mesh::Topology& topology, std::span<const Vec3> positions);
  ~SurfaceQuery();
  SurfaceQuery(const SurfaceQuery&) = delete;
  SurfaceQuery& operator=(const SurfaceQuery&) = delete;

  // The closest point within `radius` of `query`. Exact ties go to the lowest triangle index, so
  // the answer does not depend on Embree's traversal order. Zero-area triangles are searched as
  // their three edges. Thread-safe (const).
  ClosestPoint closest(const Vec3& query, double radius) const;

  // Triangles of the surface with zero area (searched as segments).
  uint32_t degenerate_triangles() const { return degenerate_triangles_; }
  // Length of the bounding-box diagonal of `positions`.
  double diagonal() const { return diagonal_; }

  struct Impl;

 private:
  Impl* impl_ = nullptr;
  uint32_t degenerate_triangles_ = 0;
  double diagonal_ = 0.0;
};

// What a transfer did, for hosts to report.
struct Report {
  uint32_t vertex_count = 0;          // new vertices
  uint32_t matched = 0;               // within the tolerance: they received interpolated offsets
  uint32_t unmatched = 0;             // farther: no offset
  uint32_t keys = 0;                  // keys transferred (every key of the old layer, same frames)
  uint32_t degenerate_triangles = 0;  // zero-area triangles of the old surface (searched as edges)
  double tolerance = 0.0;             // the tolerance used
  double max_distance = 0.0;          // largest distance of a matched vertex
  std::vector<uint32_t> unmatched_vertices;  // ascending
};

// Maps the keys of `source` (made on `source_rest`, its topology's rest positions) onto
// `target` (whose topology is the new mesh, `target_rest` its rest positions): replaces the
// target's keys (LayerError(invalid_argument) on bad sizes, non-finite positions or options,
// or beyond options.max_key_entries; the target is then unchanged), copies the interpolation mode
// and the relax settings, and clears the target's undo history. Deterministic with any thread
// count.
Report transfer_layer(const deformer::Layer& source, std::span<const Vec3> source_rest,
                      deformer::Layer& target, std::span<const Vec3> target_rest,
                      const Options& options = {});

}  // namespace pa::transfer
