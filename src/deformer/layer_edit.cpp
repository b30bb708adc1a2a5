// Edits and history: world-space edits at a frame become the key there (through M(frame)^T);
// every commit is one undo step (frame, state before, state after).
#include <algorithm>
#include <cmath>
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

void Layer::apply_edit(const WorldEdit& edit, std::span<const Vec3> skinned,
                       std::span<const Quat> pose) {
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
  require_pose(pose);
  require_current_active("an edit");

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
  // `edited` holds the stack's whole offset each vertex must show; with a mirror plane the
  // partners' reflected changes join it. What you see is made by the current layer alone
  // (docs/layer-stacks.md, "Editing is what you see").
  mirror_edit(edited, edit.frame, pose);
  solve_for_current(edited, edit.frame, pose);

  weld_offsets(edited, skinned);

  if (current().is_pose_driven()) {
    commit(pose_edit_step(edited, edit.frame, pose));
    return;
  }
  HistoryStep step;
  step.layer_id = current().id;
  step.frame = edit.frame;
  if (const spline::Key* key = current().track.find_key(edit.frame))
    step.before = key->offsets;
  // A missing key is created holding the interpolated value, so untouched vertices keep
  // exactly what they showed at this frame.
  const SparseOffsets base =
      step.before ? *step.before : current().track.evaluate(edit.frame, current().interpolation);
  step.after = overlay(base, edited);
  commit(std::move(step));
}

Layer::HistoryStep Layer::pose_edit_step(const SparseOffsets& edited, int32_t frame,
                                         std::span<const Quat> pose) const {
  const StackLayer& layer = current();
  const std::span<const Quat> stroke_pose = pose_of(pose, current_);
  // The key of this pose: the nearest within pose_match_distance.
  std::optional<size_t> found;
  double nearest = pose_match_distance;
  for (size_t k = 0; k < layer.track.keys().size(); ++k) {
    const double d = pose_distance(layer.key_pose(k), stroke_pose);
    if (d <= nearest) {
      nearest = d;
      found = k;
    }
  }
  HistoryStep step;
  step.layer_id = layer.id;
  // What the layer shows at this pose now; a new key starts from it, so that every vertex the
  // stroke leaves keeps what it showed.
  const SparseOffsets shown = layer_offsets(current_, frame, pose);
  if (found) {
    const spline::Key& key = layer.track.keys()[*found];
    step.frame = key.frame;
    step.before = key.offsets;
    const std::span<const Quat> key_pose = layer.key_pose(*found);
    step.key_pose.assign(key_pose.begin(), key_pose.end());
  } else {
    const std::vector<Quat> rest(stroke_pose.size(), Quat(1.0f, 0.0f, 0.0f, 0.0f));
    if (pose_distance(stroke_pose, rest) <= pose_match_distance) {
      fail(LayerError::Kind::invalid_argument,
           "a stroke at frame " + std::to_string(frame) + " on pose layer \"" + layer.name +
               "\" is at the rest pose of its drivers, where the layer holds no offset (pose "
               "the drivers first)");
    }
    if (layer.track.find_key(frame) != nullptr) {
      fail(LayerError::Kind::invalid_argument,
           "a stroke at frame " + std::to_string(frame) + " on pose layer \"" + layer.name +
               "\" makes a key at a new pose, but the layer's key made at frame " +
               std::to_string(frame) + " has another pose (delete it first)");
    }
    step.frame = frame;
    step.key_pose.assign(stroke_pose.begin(), stroke_pose.end());
  }
  // The key changes by what the stroke asks of the layer: for each edited vertex, the value it
  // must show minus what it shows (at a key's own pose, the key's value becomes the edited one).
  const SparseOffsets& base = found ? *step.before : shown;
  SparseOffsets changed;
  changed.vertices = edited.vertices;
  changed.values.reserve(edited.size());
  for (size_t e = 0; e < edited.size(); ++e) {
    const uint32_t v = edited.vertices[e];
    if (!found) {
      changed.values.push_back(edited.values[e]);
      continue;
    }
    changed.values.push_back(
        Vec3(glm::dvec3(base.at(v)) + glm::dvec3(edited.values[e]) - glm::dvec3(shown.at(v))));
  }
  step.after = overlay(base, changed);
  return step;
}

void Layer::solve_for_current(SparseOffsets& edited, int32_t frame,
                              std::span<const Quat> pose) const {
  // The other active layers' weighted, masked offsets at `frame` (at most a few layers).
  struct Other {
    SparseOffsets offsets;
    double weight;
    const StackLayer* layer;
  };
  std::vector<Other> others;
  for (size_t l = 0; l < layers_.size(); ++l) {
    if (l == current_ || layers_[l].track.empty() || !is_active(l))
      continue;
    const double weight = layers_[l].weight_at(frame);
    if (weight == 0.0)
      continue;
    others.push_back({layer_offsets(l, frame, pose), weight, &layers_[l]});
  }
  const StackLayer& layer = current();
  const double weight = layer.weight_at(frame);
  // The current layer alone at weight 1 without a mask: the stack's offset is the layer's, as
  // it always was for one layer (bit for bit).
  if (others.empty() && weight == 1.0 && layer.mask.empty())
    return;
  SparseOffsets solved;
  solved.vertices.reserve(edited.size());
  solved.values.reserve(edited.size());
  for (size_t e = 0; e < edited.size(); ++e) {
    const uint32_t v = edited.vertices[e];
    const double factor = weight * static_cast<double>(layer.mask_at(v));
    if (std::abs(factor) < min_edit_factor)
      continue;  // this layer cannot show a change here: the vertex stays as it was
    glm::dvec3 rest = glm::dvec3(edited.values[e]);
    for (const Other& other : others)
      rest -= other.weight * static_cast<double>(other.layer->mask_at(v)) *
              glm::dvec3(other.offsets.at(v));
    solved.vertices.push_back(v);
    solved.values.push_back(Vec3(rest / factor));
  }
  edited = std::move(solved);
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
  const spline::Key* key = current().track.find_key(frame);
  if (key == nullptr) {
    fail(LayerError::Kind::not_found, "no key at frame " + std::to_string(frame) + " to delete");
  }
  require_current_active("a key deletion");
  HistoryStep step;
  step.layer_id = current().id;
  step.frame = frame;
  step.before = key->offsets;
  if (current().is_pose_driven()) {
    const auto index = static_cast<size_t>(key - current().track.keys().data());
    const std::span<const Quat> key_pose = current().key_pose(index);
    step.key_pose.assign(key_pose.begin(), key_pose.end());
  }
  commit(std::move(step));
}

bool Layer::undo() {
  if (undo_stack_.empty())
    return false;
  redo_stack_.reserve(redo_stack_.size() + 1);
  HistoryStep& step = undo_stack_.back();
  apply_state(step, false);
  redo_stack_.push_back(std::move(step));
  undo_stack_.pop_back();
  return true;
}

bool Layer::redo() {
  if (redo_stack_.empty())
    return false;
  undo_stack_.reserve(undo_stack_.size() + 1);
  HistoryStep& step = redo_stack_.back();
  apply_state(step, true);
  undo_stack_.push_back(std::move(step));
  redo_stack_.pop_back();
  return true;
}

void Layer::apply_state(const HistoryStep& step, bool after) {
  // remove_layer drops a layer's steps, so the layer is there.
  StackLayer* layer = nullptr;
  for (StackLayer& candidate : layers_)
    if (candidate.id == step.layer_id)
      layer = &candidate;
  if (layer == nullptr)
    return;
  switch (step.what) {
    case HistoryStep::What::key: {
      const std::optional<SparseOffsets>& state = after ? step.after : step.before;
      if (layer->is_pose_driven())
        set_pose_key(*layer, step.frame, state, step.key_pose);
      else if (state)
        layer->track.set_key(step.frame, *state);
      else
        layer->track.remove_key(step.frame);
      break;
    }
    case HistoryStep::What::weight: {
      const std::optional<double>& state = after ? step.weight_after : step.weight_before;
      if (state)
        layer->weights.set_key(step.frame, *state);
      else
        layer->weights.remove_key(step.frame);
      break;
    }
    case HistoryStep::What::mask: {
      if (step.mask_vertices.empty())
        break;
      // The mask becomes per-vertex storage on its first painted value.
      if (layer->mask.empty())
        layer->mask.assign(vertex_count(), 1.0f);
      const std::vector<float>& values = after ? step.mask_after : step.mask_before;
      for (size_t i = 0; i < step.mask_vertices.size(); ++i)
        layer->mask[step.mask_vertices[i]] = values[i];
      break;
    }
  }
}

void Layer::commit(HistoryStep step) {
  undo_stack_.reserve(undo_stack_.size() + 1);  // so that nothing can fail after the change
  if (step.what == HistoryStep::What::mask && current().mask.empty() && !step.mask_vertices.empty())
    current().mask.assign(vertex_count(), 1.0f);  // may throw: before anything changed
  apply_state(step, true);
  undo_stack_.push_back(std::move(step));
  redo_stack_.clear();
}

}  // namespace pa::deformer
