// transfer_layer: every key of a layer interpolated at the closest old-surface point of each new
// rest vertex.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <pointanim/transfer.hpp>

namespace pa::transfer {
namespace {

using deformer::LayerError;

[[noreturn]] void refuse(const std::string& message) {
  throw LayerError(LayerError::Kind::invalid_argument, "transfer: " + message);
}

void require_positions(std::span<const Vec3> positions, uint32_t vertex_count, const char* what) {
  if (positions.size() != vertex_count)
    refuse(std::string(what) + ": " + std::to_string(positions.size()) +
           " positions given, the mesh has " + std::to_string(vertex_count) + " vertices");
  for (size_t v = 0; v < positions.size(); ++v) {
    const Vec3& p = positions[v];
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
      refuse(std::string(what) + ": vertex " + std::to_string(v) + " is not a finite position");
  }
}

// Index of vertex v in a key's ascending vertex list, or -1.
int64_t find_entry(const spline::SparseOffsets& offsets, uint32_t v) {
  const auto it = std::lower_bound(offsets.vertices.begin(), offsets.vertices.end(), v);
  if (it == offsets.vertices.end() || *it != v)
    return -1;
  return it - offsets.vertices.begin();
}

}  // namespace

Report transfer_layer(const deformer::Layer& source, std::span<const Vec3> source_rest,
                      deformer::Layer& target, std::span<const Vec3> target_rest,
                      const Options& options) {
  require_positions(source_rest, source.vertex_count(), "old rest positions");
  require_positions(target_rest, target.vertex_count(), "new rest positions");
  if (options.tolerance && !(std::isfinite(*options.tolerance) && *options.tolerance >= 0.0))
    refuse("the tolerance must be a finite distance >= 0");
  // A pose layer's keys carry poses and the target's layer its own driver: moving them is not
  // built yet, and landing them on a time layer would key them at the frames they were made at.
  for (const deformer::Layer* layer : {&source, static_cast<const deformer::Layer*>(&target)}) {
    const deformer::StackLayer& current = layer->stack_layer(layer->current_layer());
    if (current.is_pose_driven())
      refuse(std::string(layer == &source ? "the old" : "the new") + " mesh's current layer \"" +
             current.name + "\" is pose-driven: a transfer moves time-driven layers only");
  }
  const std::span<const spline::Key> keys = source.track().keys();
  // Refused up front: the result could hold one entry per key and new vertex.
  const uint64_t bound = uint64_t{keys.size()} * target.vertex_count();
  if (bound > options.max_key_entries)
    refuse(std::to_string(keys.size()) + " keys on " + std::to_string(target.vertex_count()) +
           " new vertices could need " + std::to_string(bound) + " key entries, more than the " +
           std::to_string(options.max_key_entries) + " a transfer may make (docs/reliability.md)");

  const SurfaceQuery surface(source.topology(), source_rest);
  Report report;
  report.vertex_count = target.vertex_count();
  report.keys = static_cast<uint32_t>(keys.size());
  report.degenerate_triangles = surface.degenerate_triangles();
  report.tolerance = options.tolerance.value_or(default_tolerance_fraction * surface.diagonal());

  const uint32_t n = target.vertex_count();
  std::vector<ClosestPoint> matches(n);
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, n, 1024),
                    [&](const tbb::blocked_range<uint32_t>& range) {
                      for (uint32_t v = range.begin(); v != range.end(); ++v)
                        matches[v] = surface.closest(target_rest[v], report.tolerance);
                    });
  for (uint32_t v = 0; v < n; ++v) {
    if (matches[v].found) {
      ++report.matched;
      report.max_distance = std::max(report.max_distance, matches[v].distance);
    } else {
      report.unmatched_vertices.push_back(v);
    }
  }
  report.unmatched = static_cast<uint32_t>(report.unmatched_vertices.size());

  // Per key: a new vertex gets an entry when a corner of its closest point with a nonzero weight
  // has one (absent corners count as zero); corners with weight 0 are skipped, so a vertex that
  // coincides with an old one gets that vertex's offset bit for bit.
  const mesh::Topology& old_topology = source.topology();
  spline::KeyTrack track;
  std::vector<Vec3> values(n);
  std::vector<uint8_t> present(n);
  for (const spline::Key& key : keys) {
    tbb::parallel_for(
        tbb::blocked_range<uint32_t>(0, n, 1024), [&](const tbb::blocked_range<uint32_t>& range) {
          for (uint32_t v = range.begin(); v != range.end(); ++v) {
            present[v] = 0;
            const ClosestPoint& match = matches[v];
            if (!match.found)
              continue;
            const glm::uvec3 tri = old_topology.triangles[match.point.triangle];
            const uint32_t corners[3] = {tri.x, tri.y, tri.z};
            glm::dvec3 sum(0.0);
            bool any = false;
            for (int c = 0; c < 3; ++c) {
              if (match.weights[c] == 0.0)
                continue;
              const int64_t entry = find_entry(key.offsets, corners[c]);
              if (entry < 0)
                continue;
              // The first term is taken as it is (not added to +0), so -0.0 survives.
              const glm::dvec3 term =
                  match.weights[c] * glm::dvec3(key.offsets.values[static_cast<size_t>(entry)]);
              sum = any ? sum + term : term;
              any = true;
            }
            if (any) {
              present[v] = 1;
              values[v] = Vec3(sum);
            }
          }
        });
    spline::SparseOffsets offsets;
    for (uint32_t v = 0; v < n; ++v) {
      if (present[v] != 0) {
        offsets.vertices.push_back(v);
        offsets.values.push_back(values[v]);
      }
    }
    track.set_key(key.frame, std::move(offsets));
  }

  target.replace_keys(std::move(track));
  target.set_interpolation(source.interpolation());
  target.set_relax(source.relax());
  return report;
}

}  // namespace pa::transfer
