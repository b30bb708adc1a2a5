// The pose half of the C ABI: the drivers and radius of pose-driven layers, the pose that
// evaluations and edits read, and the poses of a pose layer's keys. Translates handles, strings
// and quaternions (x, y, z, w floats); the logic lives in pa::deformer::Layer.
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "abi_support.hpp"

namespace {

using pa::plugin::decimal;
using pa::plugin::slot_of;
using pa::deformer::Quat;
using pa::plugin::guarded;
using pa::plugin::require;

}  // namespace

extern "C" {

PA_API pa_status pa_layer_stack_set_drivers(pa_layer* layer, uint32_t index,
                                            const char* const* names, uint32_t count) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    if (count > 0)
      require(names, "names");
    std::vector<std::string> joints;
    joints.reserve(count);
    for (uint32_t j = 0; j < count; ++j) {
      if (names[j] == nullptr)
        throw pa_abi_error(PA_ERROR_INVALID_ARGUMENT, "names[" + decimal(j) + "] is null");
      joints.emplace_back(names[j]);
    }
    layer->layer.set_drivers(index, std::move(joints));
  });
}

PA_API pa_status pa_layer_stack_driver_count(const pa_layer* layer, uint32_t index,
                                             uint32_t* out_count) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    require(out_count, "out_count");
    const pa::deformer::StackLayer& stacked = layer->layer.stack_layer(index);
    *out_count = stacked.is_pose_driven() ? static_cast<uint32_t>(stacked.drivers.size()) : 0u;
  });
}

PA_API pa_status pa_layer_stack_driver_name(const pa_layer* layer, uint32_t index, uint32_t driver,
                                            const char** out_name) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    require(out_name, "out_name");
    const pa::deformer::StackLayer& stacked = layer->layer.stack_layer(index);
    if (driver >= stacked.drivers.size()) {
      throw pa_abi_error(PA_ERROR_INVALID_ARGUMENT,
                         "driver " + decimal(driver) + " of layer \"" + stacked.name +
                             "\" is out of range (it has " + decimal(stacked.drivers.size()) + ")");
    }
    *out_name = stacked.drivers[driver].c_str();
  });
}

PA_API pa_status pa_layer_stack_set_pose_radius(pa_layer* layer, uint32_t index, double radius) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    layer->layer.set_pose_radius(index, radius);
  });
}

PA_API pa_status pa_layer_stack_pose_radius(const pa_layer* layer, uint32_t index,
                                            double* out_radius) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    require(out_radius, "out_radius");
    *out_radius = layer->layer.stack_layer(index).pose_radius;
  });
}

PA_API pa_status pa_layer_pose_size(const pa_layer* layer, uint32_t* out_count) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    require(out_count, "out_count");
    *out_count = static_cast<uint32_t>(layer->layer.pose_size());
  });
}

PA_API pa_status pa_layer_set_pose(pa_layer* layer, const float* rotations_xyzw, uint32_t count) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    if (count > 0)
      require(rotations_xyzw, "rotations_xyzw");
    std::vector<Quat> pose;
    pose.reserve(count);
    for (uint32_t j = 0; j < count; ++j) {
      const float* q = rotations_xyzw + 4 * size_t{j};
      pose.emplace_back(q[3], q[0], q[1], q[2]);  // glm takes w first
    }
    // Checked now, so that a bad pose is refused where the host gives it.
    layer->layer.require_pose(pose);
    layer->pose = std::move(pose);
  });
}

PA_API pa_status pa_layer_key_pose(const pa_layer* layer, uint32_t index,
                                   float* out_rotations_xyzw) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    require(out_rotations_xyzw, "out_rotations_xyzw");
    const pa::deformer::StackLayer& current =
        layer->layer.stack_layer(layer->layer.current_layer());
    if (!current.is_pose_driven()) {
      throw pa_abi_error(PA_ERROR_INVALID_ARGUMENT,
                         "layer \"" + current.name + "\" is time-driven: its keys have no pose");
    }
    if (index >= current.track.keys().size()) {
      throw pa_abi_error(PA_ERROR_INVALID_ARGUMENT,
                         "key " + decimal(index) + " is out of range (layer \"" + current.name +
                             "\" has " + decimal(current.track.keys().size()) + " keys)");
    }
    const std::span<const Quat> pose = current.key_pose(index);
    for (size_t j = 0; j < pose.size(); ++j) {
      out_rotations_xyzw[4 * j + 0] = pose[j].x;
      out_rotations_xyzw[4 * j + 1] = pose[j].y;
      out_rotations_xyzw[4 * j + 2] = pose[j].z;
      out_rotations_xyzw[4 * j + 3] = pose[j].w;
    }
  });
}

}  // extern "C"
