// Layer::replace_keys: a whole key track for the current layer from elsewhere (pa::transfer),
// checked before use.
#include <algorithm>
#include <string>
#include <utility>

#include <pointanim/deformer.hpp>

#include "layer_checks.hpp"

namespace pa::deformer {

void Layer::replace_keys(spline::KeyTrack track) {
  for (const spline::Key& key : track.keys()) {
    const std::string where = "replace keys: key at frame " + std::to_string(key.frame);
    const spline::SparseOffsets& offsets = key.offsets;
    if (offsets.values.size() != offsets.vertices.size())
      detail::fail(LayerError::Kind::invalid_argument,
                   where + ": " + std::to_string(offsets.values.size()) + " offsets for " +
                       std::to_string(offsets.vertices.size()) + " vertices");
    for (size_t i = 0; i < offsets.size(); ++i) {
      if (offsets.vertices[i] >= vertex_count() ||
          (i > 0 && offsets.vertices[i] <= offsets.vertices[i - 1]))
        detail::fail(LayerError::Kind::invalid_argument,
                     where + ": entry " + std::to_string(i) + " (vertex " +
                         std::to_string(offsets.vertices[i]) +
                         ") is out of range or not ascending; the mesh has " +
                         std::to_string(vertex_count()) + " vertices");
      if (!detail::is_finite(offsets.values[i]))
        detail::fail(LayerError::Kind::invalid_argument, where + ": the offset of vertex " +
                                                             std::to_string(offsets.vertices[i]) +
                                                             " is not finite");
    }
  }
  // A pose layer's keys keep their poses: the new track must name the same keys.
  if (current().is_pose_driven()) {
    const std::span<const spline::Key> old_keys = current().track.keys();
    const bool same_keys =
        std::equal(old_keys.begin(), old_keys.end(), track.keys().begin(), track.keys().end(),
                   [](const spline::Key& a, const spline::Key& b) { return a.frame == b.frame; });
    if (!same_keys)
      detail::fail(LayerError::Kind::invalid_argument,
                   "replace keys: pose layer \"" + current().name +
                       "\" takes keys made at the frames of its own keys only (their poses stay)");
  }
  current().track = std::move(track);
  undo_stack_.clear();
  redo_stack_.clear();
}

}  // namespace pa::deformer
