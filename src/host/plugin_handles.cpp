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
    case PA_ERROR_INACTIVE_LAYER:
      return "inactive layer";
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
    case PA_ERROR_INACTIVE_LAYER:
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

void LayerHandle::bind(const io::Scene& scene, const std::string& context) {
  if (scene.rest_positions.size() != vertex_count_) {
    throw HostError(exit_failure, context + ": rest positions do not match the vertex count");
  }
  const std::vector<uint64_t> weld_keys = io::weld_keys(scene);
  check(api_.pa_layer_set_weld_keys(layer_, weld_keys.empty() ? nullptr : weld_keys.data()),
        context);
  const io::SkinHint skin = io::skin_hint(scene);
  check(api_.pa_layer_set_skin_hint(layer_, skin.influences,
                                    skin.joints.empty() ? nullptr : skin.joints.data(),
                                    skin.weights.empty() ? nullptr : skin.weights.data()),
        context);
  check(api_.pa_layer_bind(layer_, floats(scene.rest_positions)), context);
}

void LayerHandle::load_file(const std::string& path, const std::string& scene_source) const {
  const pa_status status = api_.pa_layer_load_file(layer_, path.c_str());
  if (status == PA_OK)
    return;
  const char* reason = api_.pa_layer_last_error(layer_);
  std::string message = (reason != nullptr && *reason != '\0') ? reason : status_name(status);
  if (message.find(path) == std::string::npos)
    message = path + ": " + message;
  if (status == PA_ERROR_TOPOLOGY_MISMATCH)
    message += " (scene " + scene_source + ")";
  throw HostError(exit_status_of(status), message);
}

void LayerHandle::evaluate(double frame, std::span<const Vec3> skinned, std::span<Vec3> displayed,
                           const std::string& context) const {
  if (skinned.size() != vertex_count_ || displayed.size() != vertex_count_) {
    throw HostError(exit_failure, context + ": position arrays do not match the vertex count");
  }
  check(api_.pa_layer_evaluate(layer_, frame, floats(skinned), floats(displayed)), context);
}

std::string LayerHandle::joint_names(const io::Scene& scene) {
  std::string names;
  if (scene.skin) {
    for (const uint32_t joint : scene.skin->joints) {
      if (joint >= scene.nodes.size())
        continue;
      if (!names.empty())
        names += ", ";
      names += scene.nodes[joint].name.empty() ? "(unnamed)" : scene.nodes[joint].name;
    }
  }
  return names.empty() ? "none" : names;
}

void LayerHandle::set_pose(const io::Scene& scene, std::optional<uint32_t> animation, double time,
                           const std::string& context) const {
  uint32_t size = 0;
  check(api_.pa_layer_pose_size(layer_, &size), context);
  if (size == 0) {
    check(api_.pa_layer_set_pose(layer_, nullptr, 0), context);
    return;
  }
  uint32_t layers = 0;
  check(api_.pa_layer_stack_count(layer_, &layers), context);
  std::vector<float> rotations;
  rotations.reserve(4 * size_t{size});
  for (uint32_t l = 0; l < layers; ++l) {
    uint32_t drivers = 0;
    check(api_.pa_layer_stack_driver_count(layer_, l, &drivers), context);
    for (uint32_t d = 0; d < drivers; ++d) {
      const char* name = nullptr;
      check(api_.pa_layer_stack_driver_name(layer_, l, d, &name), context);
      const std::optional<uint32_t> node = io::find_skin_joint(scene, name);
      if (!node) {
        const char* layer_name = nullptr;
        check(api_.pa_layer_stack_name(layer_, l, &layer_name), context);
        throw HostError(exit_bad_input, context + ": layer '" + layer_name + "' is driven by '" +
                                            name + "', which is not a " + "joint of " +
                                            scene.source +
                                            "'s skin (joints: " + joint_names(scene) + ")");
      }
      const glm::dvec4 r = io::rotation_from_rest(scene, *node, animation, time);
      for (int c = 0; c < 4; ++c)
        rotations.push_back(static_cast<float>(r[c]));
    }
  }
  check(api_.pa_layer_set_pose(layer_, rotations.data(), size), context);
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

void PickerHandle::set_camera(const camera::View& view, const std::string& context) const {
  const camera::Camera& c = view.camera;
  const double eye[3] = {c.eye.x, c.eye.y, c.eye.z};
  const double target[3] = {c.target.x, c.target.y, c.target.z};
  const double up[3] = {c.up.x, c.up.y, c.up.z};
  const pa_status status =
      c.projection == camera::Projection::orthographic
          ? api_.pa_picker_set_ortho_camera(picker_, eye, target, up, c.ortho_height, view.width,
                                            view.height)
          : api_.pa_picker_set_camera(picker_, eye, target, up, c.fov_y_deg, view.width,
                                      view.height);
  check(status, context);
}

}  // namespace pa::host
