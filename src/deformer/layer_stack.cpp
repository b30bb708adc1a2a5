// The stack of a Layer: layers added, named, ordered, muted and soloed (settings, not history),
// and the current layer's weight keys and mask (undo steps, as edits are).
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include <pointanim/deformer.hpp>

#include "layer_checks.hpp"

namespace pa::deformer {

using detail::fail;

uint32_t StackLayer::masked_vertex_count() const {
  return static_cast<uint32_t>(
      std::count_if(mask.begin(), mask.end(), [](float m) { return m < 1.0f; }));
}

const StackLayer& Layer::stack_layer(size_t index) const {
  if (index >= layers_.size()) {
    fail(LayerError::Kind::invalid_argument, "layer index " + std::to_string(index) +
                                                 " is out of range (the stack has " +
                                                 std::to_string(layers_.size()) + " layers)");
  }
  return layers_[index];
}

std::optional<size_t> Layer::find_layer(std::string_view name) const {
  for (size_t l = 0; l < layers_.size(); ++l)
    if (layers_[l].name == name)
      return l;
  return std::nullopt;
}

void Layer::check_new_name(const std::string& name, std::optional<size_t> except) const {
  if (name.empty())
    fail(LayerError::Kind::invalid_argument, "a layer name must not be empty");
  const std::optional<size_t> found = find_layer(name);
  if (found && found != except)
    fail(LayerError::Kind::invalid_argument,
         "the stack already has a layer named \"" + name + "\"");
}

size_t Layer::add_layer(std::string name) {
  check_new_name(name, std::nullopt);
  StackLayer layer;
  layer.name = std::move(name);
  layer.id = next_layer_id_;
  layers_.push_back(std::move(layer));
  ++next_layer_id_;
  current_ = layers_.size() - 1;
  return current_;
}

void Layer::select_layer(size_t index) {
  stack_layer(index);  // the range check
  current_ = index;
}

void Layer::rename_layer(size_t index, std::string name) {
  stack_layer(index);
  check_new_name(name, index);
  layers_[index].name = std::move(name);
}

void Layer::remove_layer(size_t index) {
  stack_layer(index);
  if (layers_.size() == 1)
    fail(LayerError::Kind::invalid_argument, "the last layer of a stack cannot be removed");
  const uint32_t id = layers_[index].id;
  // Its steps describe keys that are gone: undoing them would have nothing to act on.
  for (std::vector<HistoryStep>* stack : {&undo_stack_, &redo_stack_}) {
    stack->erase(std::remove_if(stack->begin(), stack->end(),
                                [id](const HistoryStep& step) { return step.layer_id == id; }),
                 stack->end());
  }
  layers_.erase(layers_.begin() + static_cast<std::ptrdiff_t>(index));
  if (current_ > index || (current_ == index && current_ > 0))
    --current_;
}

void Layer::move_layer(size_t from, size_t to) {
  stack_layer(from);
  stack_layer(to);
  const uint32_t current_id = layers_[current_].id;
  StackLayer moved = std::move(layers_[from]);
  layers_.erase(layers_.begin() + static_cast<std::ptrdiff_t>(from));
  layers_.insert(layers_.begin() + static_cast<std::ptrdiff_t>(to), std::move(moved));
  for (size_t l = 0; l < layers_.size(); ++l)
    if (layers_[l].id == current_id)
      current_ = l;
}

void Layer::set_mute(size_t index, bool mute) {
  stack_layer(index);
  layers_[index].mute = mute;
}

void Layer::set_solo(size_t index, bool solo) {
  stack_layer(index);
  layers_[index].solo = solo;
}

bool Layer::is_active(size_t index) const {
  const StackLayer& layer = stack_layer(index);
  if (layer.mute)
    return false;
  if (layer.solo)
    return true;
  return std::none_of(layers_.begin(), layers_.end(), [](const StackLayer& l) { return l.solo; });
}

void Layer::require_current_active(const char* what) const {
  if (!is_active(current_)) {
    fail(LayerError::Kind::inactive_layer,
         std::string(what) + " on layer \"" + current().name + "\", which is " +
             (current().mute ? "muted" : "not solo while another layer is") + ": ignored");
  }
}

void Layer::set_weight_key(int32_t frame, double value) {
  if (!std::isfinite(value)) {
    fail(LayerError::Kind::invalid_argument,
         "weight key at frame " + std::to_string(frame) + ": the value is not finite");
  }
  require_current_active("a weight key");
  HistoryStep step;
  step.what = HistoryStep::What::weight;
  step.layer_id = current().id;
  step.frame = frame;
  step.weight_before = current().weights.find_key(frame);
  step.weight_after = value;
  commit(std::move(step));
}

void Layer::delete_weight_key(int32_t frame) {
  const std::optional<double> before = current().weights.find_key(frame);
  if (!before) {
    fail(LayerError::Kind::not_found, "layer \"" + current().name +
                                          "\" has no weight key at frame " + std::to_string(frame) +
                                          " to delete");
  }
  require_current_active("a weight key deletion");
  HistoryStep step;
  step.what = HistoryStep::What::weight;
  step.layer_id = current().id;
  step.frame = frame;
  step.weight_before = before;
  commit(std::move(step));
}

void Layer::set_mask(std::span<const float> mask) {
  if (!mask.empty())
    detail::require_vertex_count(mask, vertex_count(), "mask");
  for (size_t v = 0; v < mask.size(); ++v) {
    if (!(mask[v] >= 0.0f && mask[v] <= 1.0f)) {
      fail(LayerError::Kind::invalid_argument,
           "mask: the value of vertex " + std::to_string(v) + " is not in [0, 1]");
    }
  }
  HistoryStep step;
  step.what = HistoryStep::What::mask;
  step.layer_id = current().id;
  const StackLayer& layer = current();
  for (uint32_t v = 0; v < vertex_count(); ++v) {
    const float before = layer.mask_at(v);
    const float after = mask.empty() ? 1.0f : mask[v];
    if (before == after)
      continue;
    step.mask_vertices.push_back(v);
    step.mask_before.push_back(before);
    step.mask_after.push_back(after);
  }
  commit(std::move(step));
}

void Layer::paint_mask(std::span<const uint32_t> vertices, std::span<const float> weights,
                       bool unmask) {
  if (vertices.size() != weights.size()) {
    fail(LayerError::Kind::invalid_argument, "mask stroke: " + std::to_string(vertices.size()) +
                                                 " vertices but " + std::to_string(weights.size()) +
                                                 " weights");
  }
  for (size_t i = 0; i < vertices.size(); ++i) {
    if (vertices[i] >= vertex_count() || (i > 0 && vertices[i] <= vertices[i - 1])) {
      fail(LayerError::Kind::invalid_argument,
           "mask stroke: entry " + std::to_string(i) + " (vertex " + std::to_string(vertices[i]) +
               ") is out of range or not ascending; the mesh has " +
               std::to_string(vertex_count()) + " vertices");
    }
    if (!std::isfinite(weights[i])) {
      fail(LayerError::Kind::invalid_argument,
           "mask stroke: the weight of vertex " + std::to_string(vertices[i]) + " is not finite");
    }
  }
  require_current_active("a mask stroke");
  HistoryStep step;
  step.what = HistoryStep::What::mask;
  step.layer_id = current().id;
  step.mask_vertices.assign(vertices.begin(), vertices.end());
  step.mask_before.reserve(vertices.size());
  step.mask_after.reserve(vertices.size());
  for (size_t i = 0; i < vertices.size(); ++i) {
    const float m = current().mask_at(vertices[i]);
    const double w = weights[i];
    const double painted = unmask ? m + (1.0 - m) * w : m * (1.0 - w);
    step.mask_before.push_back(m);
    step.mask_after.push_back(static_cast<float>(std::clamp(painted, 0.0, 1.0)));
  }
  commit(std::move(step));
}

}  // namespace pa::deformer
