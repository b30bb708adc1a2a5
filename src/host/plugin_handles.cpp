// Status checking around the plugin's handles.
#include "plugin_handles.hpp"

#include "host_error.hpp"

namespace pa::host {

static_assert(sizeof(Vec3) == 3 * sizeof(float), "the ABI takes packed x,y,z float triples");

const float* floats(std::span<const Vec3> positions) {
  return reinterpret_cast<const float*>(positions.data());
}
float* floats(std::span<Vec3> positions) {
  return reinterpret_cast<float*>(positions.data());
}

const char* status_name(pa_status status) {
  switch (status) {
    case PA_OK:
      return "ok";
    case PA_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case PA_ERROR_NOT_BOUND:
      return "layer not bound";
    case PA_ERROR_NOT_FOUND:
      return "not found";
    case PA_ERROR_TOPOLOGY_MISMATCH:
      return "topology mismatch";
    case PA_ERROR_PARSE:
      return "malformed layer file";
    case PA_ERROR_IO:
      return "input/output error";
    case PA_ERROR_STATE:
      return "invalid state";
    case PA_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case PA_ERROR_INTERNAL:
      return "internal error";
  }
  return "unknown status";
}

int exit_status_of(pa_status status) {
  switch (status) {
    case PA_ERROR_INVALID_ARGUMENT:
    case PA_ERROR_NOT_FOUND:
    case PA_ERROR_TOPOLOGY_MISMATCH:
    case PA_ERROR_PARSE:
    case PA_ERROR_IO:
    case PA_ERROR_STATE:
      return exit_bad_input;
    default:
      return exit_failure;
  }
}

namespace {

[[noreturn]] void fail(pa_status status, const std::string& context, const char* message) {
  std::string text = context + ": ";
  text += (message != nullptr && *message != '\0') ? message : status_name(status);
  throw HostError(exit_status_of(status), text);
}

}  // namespace

LayerHandle::LayerHandle(const PluginApi& api, const MeshDescription& mesh,
                         const std::string& context)
    : api_(api), vertex_count_(mesh.vertex_count) {
  const pa_status status = api_.pa_layer_create(mesh.vertex_count, mesh.polygon_sizes.data(),
                                                static_cast<uint32_t>(mesh.polygon_sizes.size()),
                                                mesh.polygon_indices.data(), &layer_);
  if (status != PA_OK)
    fail(status, context, api_.pa_last_error());
}

LayerHandle::~LayerHandle() {
  api_.pa_layer_destroy(layer_);
}

void LayerHandle::check(pa_status status, const std::string& context) const {
  if (status != PA_OK)
    fail(status, context, api_.pa_layer_last_error(layer_));
}

void LayerHandle::bind(std::span<const Vec3> rest, std::span<const uint64_t> weld_keys,
                       const std::string& context) {
  if (rest.size() != vertex_count_ || (!weld_keys.empty() && weld_keys.size() != vertex_count_)) {
    throw HostError(exit_failure, context + ": rest positions do not match the vertex count");
  }
  check(api_.pa_layer_set_weld_keys(layer_, weld_keys.empty() ? nullptr : weld_keys.data()),
        context);
  check(api_.pa_layer_bind(layer_, floats(rest)), context);
}

void LayerHandle::evaluate(double frame, std::span<const Vec3> skinned, std::span<Vec3> displayed,
                           const std::string& context) const {
  if (skinned.size() != vertex_count_ || displayed.size() != vertex_count_) {
    throw HostError(exit_failure, context + ": position arrays do not match the vertex count");
  }
  check(api_.pa_layer_evaluate(layer_, frame, floats(skinned), floats(displayed)), context);
}

PickerHandle::PickerHandle(const PluginApi& api, const MeshDescription& mesh,
                           const std::string& context)
    : api_(api) {
  const pa_status status = api_.pa_picker_create(mesh.vertex_count, mesh.polygon_sizes.data(),
                                                 static_cast<uint32_t>(mesh.polygon_sizes.size()),
                                                 mesh.polygon_indices.data(), &picker_);
  if (status != PA_OK)
    fail(status, context, api_.pa_last_error());
}

PickerHandle::~PickerHandle() {
  api_.pa_picker_destroy(picker_);
}

void PickerHandle::check(pa_status status, const std::string& context) const {
  if (status != PA_OK)
    fail(status, context, api_.pa_picker_last_error(picker_));
}

void PickerHandle::set_camera(const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& up,
                              double fov_y_deg, uint32_t width, uint32_t height,
                              const std::string& context) const {
  const double eye_xyz[3] = {eye.x, eye.y, eye.z};
  const double target_xyz[3] = {target.x, target.y, target.z};
  const double up_xyz[3] = {up.x, up.y, up.z};
  check(api_.pa_picker_set_camera(picker_, eye_xyz, target_xyz, up_xyz, fov_y_deg, width, height),
        context);
}

}  // namespace pa::host
