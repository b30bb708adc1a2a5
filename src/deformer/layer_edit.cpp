// Edits and history: world-space edits at a frame become the key there (through M(frame)^T);
// every commit is one undo step (frame, state before, state after).
#include <algorithm>
#include <numeric>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>

#include <pointanim/deformer.hpp>

#include "layer_checks.hpp"

namespace pa::deformer {
namespace {

using detail::fail;
using spline::SparseOffsets;

// `base` with the entries of `edited` (sorted, unique) inserted or replaced.
SparseOffsets overlay(const SparseOffsets& base, const SparseOffsets& edited) {
  SparseOffsets out;
  out.vertices.reserve(base.size() + edited.size());
  out.values.reserve(base.size() + edited.size());
  size_t b = 0;
  size_t e = 0;
  while (b < base.size() || e < edited.size()) {
    if (e == edited.size() || (b < base.size() && base.vertices[b] < edited.vertices[e])) {
      out.vertices.push_back(base.vertices[b]);
      out.values.push_back(base.values[b]);
      ++b;
    } else {
      if (b < base.size() && base.vertices[b] == edited.vertices[e])
        ++b;
      out.vertices.push_back(edited.vertices[e]);
      out.values.push_back(edited.values[e]);
      ++e;
    }
  }
  return out;
}

}  // namespace

void Layer::apply_edit(const WorldEdit& edit, std::span<const Vec3> skinned) {
  if (!bound_)
    fail(LayerError::Kind::not_bound, "an edit needs a bound layer (bind first)");
  detail::require_vertex_count(skinned, vertex_count(), "skinned positions");
  if (edit.vertices.size() != edit.displayed.size()) {
    fail(LayerError::Kind::invalid_argument,
         "edit at frame " + std::to_string(edit.frame) + ": " +
             std::to_string(edit.vertices.size()) + " vertices but " +
             std::to_string(edit.displayed.size()) + " displayed positions");
  }
  for (size_t i = 0; i < edit.vertices.size(); ++i) {
    if (edit.vertices[i] >= vertex_count()) {
      fail(LayerError::Kind::invalid_argument,
           "edit at frame " + std::to_string(edit.frame) + ": entry " + std::to_string(i) +
               " names vertex " + std::to_string(edit.vertices[i]) + ", the mesh has " +
               std::to_string(vertex_count()));
    }
    if (!detail::is_finite(edit.displayed[i])) {
      fail(LayerError::Kind::invalid_argument,
           "edit at frame " + std::to_string(edit.frame) + ": entry " + std::to_string(i) +
               " (vertex " + std::to_string(edit.vertices[i]) + ") is not a finite position");
    }
  }
  detail::require_finite(skinned, "skinned positions");

  // Entries in vertex order; a vertex given twice is refused rather than silently resolved.
  std::vector<uint32_t> order(edit.vertices.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(),
            [&](uint32_t a, uint32_t b) { return edit.vertices[a] < edit.vertices[b]; });
  for (size_t i = 1; i < order.size(); ++i) {
    if (edit.vertices[order[i]] == edit.vertices[order[i - 1]]) {
      fail(LayerError::Kind::invalid_argument,
           "edit at frame " + std::to_string(edit.frame) + ": vertex " +
               std::to_string(edit.vertices[order[i]]) + " is given more than once");
    }
  }

  // Frames of the edit's frame, from the skinned pose (never the displayed one), for the
  // edited vertices only.
  SparseOffsets edited;
  edited.vertices.reserve(order.size());
  for (uint32_t i : order)
    edited.vertices.push_back(edit.vertices[i]);
  std::vector<tangent_space::Frame> frames(order.size());
  frames_of(edited.vertices, skinned, frames);

  edited.values.reserve(order.size());
  for (size_t k = 0; k < order.size(); ++k) {
    const uint32_t i = order[k];
    const Vec3 delta = edit.displayed[i] - skinned[edit.vertices[i]];
    const tangent_space::Frame& m = frames[k];
    edited.values.push_back(Vec3(glm::dot(m.x, delta), glm::dot(m.y, delta), glm::dot(m.z, delta)));
  }

  weld_offsets(edited, skinned);

  HistoryStep step{edit.frame, std::nullopt, std::nullopt};
  if (const spline::Key* key = track_.find_key(edit.frame))
    step.before = key->offsets;
  // A missing key is created holding the interpolated value, so untouched vertices keep
  // exactly what they showed at this frame.
  const SparseOffsets base =
      step.before ? *step.before : track_.evaluate(edit.frame, interpolation_);
  step.after = overlay(base, edited);
  commit(std::move(step));
}

void Layer::weld_offsets(SparseOffsets& edited, std::span<const Vec3> skinned) const {
  if (group_of_.empty())
    return;
  constexpr uint32_t no_group = 0xFFFFFFFFu;
  // Per touched group: the mean of its edited members (in double, ascending vertex order).
  std::vector<std::pair<uint32_t, glm::dvec3>> sums;  // (group, sum) in order of first touch
  std::vector<uint32_t> counts;
  std::vector<uint32_t> slot_of_group;
  bool any = false;
  for (const uint32_t v : edited.vertices)
    any = any || group_of_[v] != no_group;
  if (!any)
    return;
  slot_of_group.assign(group_offsets_.size() - 1, no_group);
  for (size_t i = 0; i < edited.size(); ++i) {
    const uint32_t g = group_of_[edited.vertices[i]];
    if (g == no_group)
      continue;
    // Members skinned elsewhere at this frame do not move together (the host gave no weld keys
    // that tell them apart): they keep their own offsets.
    if (skinned[edited.vertices[i]] != skinned[group_members_[group_offsets_[g]]])
      continue;
    if (slot_of_group[g] == no_group) {
      slot_of_group[g] = static_cast<uint32_t>(sums.size());
      sums.emplace_back(g, glm::dvec3(0.0));
      counts.push_back(0);
    }
    sums[slot_of_group[g]].second += glm::dvec3(edited.values[i]);
    ++counts[slot_of_group[g]];
  }
  SparseOffsets group_values;
  for (size_t s = 0; s < sums.size(); ++s) {
    const uint32_t g = sums[s].first;
    const Vec3 mean(sums[s].second / static_cast<double>(counts[s]));
    for (uint32_t k = group_offsets_[g]; k < group_offsets_[g + 1]; ++k) {
      if (skinned[group_members_[k]] != skinned[group_members_[group_offsets_[g]]])
        continue;
      group_values.vertices.push_back(group_members_[k]);
      group_values.values.push_back(mean);
    }
  }
  std::vector<uint32_t> order(group_values.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return group_values.vertices[a] < group_values.vertices[b];
  });
  SparseOffsets sorted;
  for (const uint32_t i : order) {
    sorted.vertices.push_back(group_values.vertices[i]);
    sorted.values.push_back(group_values.values[i]);
  }
  edited = overlay(edited, sorted);
}

void Layer::delete_key(int32_t frame) {
  const spline::Key* key = track_.find_key(frame);
  if (key == nullptr) {
    fail(LayerError::Kind::not_found, "no key at frame " + std::to_string(frame) + " to delete");
  }
  commit(HistoryStep{frame, key->offsets, std::nullopt});
}

bool Layer::undo() {
  if (undo_stack_.empty())
    return false;
  redo_stack_.reserve(redo_stack_.size() + 1);
  HistoryStep& step = undo_stack_.back();
  apply_state(step.frame, step.before);
  redo_stack_.push_back(std::move(step));
  undo_stack_.pop_back();
  return true;
}

bool Layer::redo() {
  if (redo_stack_.empty())
    return false;
  undo_stack_.reserve(undo_stack_.size() + 1);
  HistoryStep& step = redo_stack_.back();
  apply_state(step.frame, step.after);
  undo_stack_.push_back(std::move(step));
  redo_stack_.pop_back();
  return true;
}

void Layer::apply_state(int32_t frame, const std::optional<spline::SparseOffsets>& state) {
  if (state) {
    track_.set_key(frame, *state);
  } else {
    track_.remove_key(frame);
  }
}

void Layer::commit(HistoryStep step) {
  undo_stack_.reserve(undo_stack_.size() + 1);  // so that nothing can fail after the change
  apply_state(step.frame, step.after);
  undo_stack_.push_back(std::move(step));
  redo_stack_.clear();
}

}  // namespace pa::deformer
