// The stack half of the C ABI: pa_layer_stack_* (layers: add, find, select, rename, remove, move,
// mute, solo) and the current layer's weight keys and mask. Translates handles, indices, strings
// and errors; the logic lives in pa::deformer::Layer.
#include <cmath>
#include <cstdio>
#include <span>
#include <string>

#include "abi_support.hpp"

namespace {

using pa::plugin::decimal;
using pa::plugin::slot_of;
using pa::plugin::guarded;
using pa::plugin::require;

// `flag` must be 0 or 1 (a C int from the host).
bool flag_value(int flag, const char* what) {
  if (flag != 0 && flag != 1) {
    throw pa_abi_error(PA_ERROR_INVALID_ARGUMENT,
                       std::string(what) + " " + decimal(flag) + " is not 0 or 1");
  }
  return flag == 1;
}

}  // namespace

extern "C" {

PA_API pa_status pa_layer_stack_count(const pa_layer* layer, uint32_t* out_count) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    require(out_count, "out_count");
    *out_count = static_cast<uint32_t>(layer->layer.layer_count());
  });
}

PA_API pa_status pa_layer_stack_add(pa_layer* layer, const char* name, uint32_t* out_index) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    require(name, "name");
    const size_t index = layer->layer.add_layer(name);
    if (out_index != nullptr)
      *out_index = static_cast<uint32_t>(index);
  });
}

PA_API pa_status pa_layer_stack_find(const pa_layer* layer, const char* name, uint32_t* out_index) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    require(name, "name");
    require(out_index, "out_index");
    const auto index = layer->layer.find_layer(name);
    if (!index)
      throw pa_abi_error(PA_ERROR_NOT_FOUND, std::string("no layer named \"") + name + "\"");
    *out_index = static_cast<uint32_t>(*index);
  });
}

PA_API pa_status pa_layer_stack_select(pa_layer* layer, uint32_t index) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    layer->layer.select_layer(index);
  });
}

PA_API pa_status pa_layer_stack_current(const pa_layer* layer, uint32_t* out_index) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    require(out_index, "out_index");
    *out_index = static_cast<uint32_t>(layer->layer.current_layer());
  });
}

PA_API pa_status pa_layer_stack_name(const pa_layer* layer, uint32_t index, const char** out_name) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    require(out_name, "out_name");
    *out_name = layer->layer.stack_layer(index).name.c_str();
  });
}

PA_API pa_status pa_layer_stack_rename(pa_layer* layer, uint32_t index, const char* name) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    require(name, "name");
    layer->layer.rename_layer(index, name);
  });
}

PA_API pa_status pa_layer_stack_remove(pa_layer* layer, uint32_t index) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    layer->layer.remove_layer(index);
  });
}

PA_API pa_status pa_layer_stack_move(pa_layer* layer, uint32_t from, uint32_t to) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    layer->layer.move_layer(from, to);
  });
}

PA_API pa_status pa_layer_stack_set_mute(pa_layer* layer, uint32_t index, int mute) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    layer->layer.set_mute(index, flag_value(mute, "mute"));
  });
}

PA_API pa_status pa_layer_stack_set_solo(pa_layer* layer, uint32_t index, int solo) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    layer->layer.set_solo(index, flag_value(solo, "solo"));
  });
}

PA_API pa_status pa_layer_stack_flags(const pa_layer* layer, uint32_t index, int* out_mute,
                                      int* out_solo, int* out_active) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    const pa::deformer::StackLayer& entry = layer->layer.stack_layer(index);
    if (out_mute != nullptr)
      *out_mute = entry.mute ? 1 : 0;
    if (out_solo != nullptr)
      *out_solo = entry.solo ? 1 : 0;
    if (out_active != nullptr)
      *out_active = layer->layer.is_active(index) ? 1 : 0;
  });
}

PA_API pa_status pa_layer_stack_info(const pa_layer* layer, uint32_t index, uint32_t* out_keys,
                                     uint32_t* out_weight_keys, uint32_t* out_masked_vertices) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    const pa::deformer::StackLayer& entry = layer->layer.stack_layer(index);
    if (out_keys != nullptr)
      *out_keys = static_cast<uint32_t>(entry.track.keys().size());
    if (out_weight_keys != nullptr)
      *out_weight_keys = static_cast<uint32_t>(entry.weights.size());
    if (out_masked_vertices != nullptr)
      *out_masked_vertices = entry.masked_vertex_count();
  });
}

PA_API pa_status pa_layer_set_weight_key(pa_layer* layer, int32_t frame, double value) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    layer->layer.set_weight_key(frame, value);
  });
}

PA_API pa_status pa_layer_delete_weight_key(pa_layer* layer, int32_t frame) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    layer->layer.delete_weight_key(frame);
  });
}

PA_API pa_status pa_layer_weight_key_count(const pa_layer* layer, uint32_t* out_count) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    require(out_count, "out_count");
    *out_count = static_cast<uint32_t>(
        layer->layer.stack_layer(layer->layer.current_layer()).weights.size());
  });
}

PA_API pa_status pa_layer_weight_key_info(const pa_layer* layer, uint32_t index, int32_t* out_frame,
                                          double* out_value) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    require(out_frame, "out_frame");
    require(out_value, "out_value");
    const pa::spline::ScalarTrack& weights =
        layer->layer.stack_layer(layer->layer.current_layer()).weights;
    if (index >= weights.size()) {
      throw pa_abi_error(PA_ERROR_INVALID_ARGUMENT,
                         "weight key index " + decimal(index) + " is out of range (the layer has " +
                             decimal(static_cast<long long>(weights.size())) + " weight keys)");
    }
    *out_frame = weights.frame(index);
    *out_value = weights.value(index);
  });
}

PA_API pa_status pa_layer_weight_at(const pa_layer* layer, double frame, double* out_weight) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    require(out_weight, "out_weight");
    if (!std::isfinite(frame))
      throw pa_abi_error(PA_ERROR_INVALID_ARGUMENT, "frame is not finite");
    *out_weight = layer->layer.stack_layer(layer->layer.current_layer()).weight_at(frame);
  });
}

PA_API pa_status pa_layer_set_mask(pa_layer* layer, const float* mask) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    const uint32_t n = layer->layer.vertex_count();
    layer->layer.set_mask(mask == nullptr ? std::span<const float>()
                                          : std::span<const float>(mask, n));
  });
}

PA_API pa_status pa_layer_get_mask(const pa_layer* layer, float* out_mask) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    require(out_mask, "out_mask");
    const pa::deformer::StackLayer& entry = layer->layer.stack_layer(layer->layer.current_layer());
    for (uint32_t v = 0; v < layer->layer.vertex_count(); ++v)
      out_mask[v] = entry.mask_at(v);
  });
}

}  // extern "C"
