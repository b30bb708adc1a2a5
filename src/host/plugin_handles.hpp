// Owning wrappers of the plugin's pa_layer and pa_picker handles: every call's status is checked
// and a failure becomes a HostError carrying the handle's own message.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include <pointanim/camera.hpp>
#include <pointanim/io.hpp>

#include "plugin_loader.hpp"

namespace pa::host {

using Vec3 = glm::vec3;

// The mesh as the ABI wants it: polygon sizes and corner indices.
struct MeshDescription {
  uint32_t vertex_count = 0;
  std::span<const uint32_t> polygon_sizes;
  std::span<const uint32_t> polygon_indices;
};

// Exit status for a failed plugin call: bad input for argument/state/parse/topology/not-found/IO
// statuses, a plain failure for the rest (out of memory, internal, not bound).
int exit_status_of(pa_status status);
// "invalid argument", "topology mismatch", ...
const char* status_name(pa_status status);

class LayerHandle {
 public:
  // pa_layer_create; `context` prefixes the message when it fails (e.g. the scene path).
  LayerHandle(const PluginApi& api, const MeshDescription& mesh, const std::string& context);
  LayerHandle(const LayerHandle&) = delete;
  LayerHandle& operator=(const LayerHandle&) = delete;
  ~LayerHandle();

  pa_layer* get() const { return layer_; }
  // Throws HostError("CONTEXT: MESSAGE") with the layer's last error when `status` is not PA_OK.
  void check(pa_status status, const std::string& context) const;

  // Binds to the scene's rest positions with its hints of what moves together: vertices weld
  // only where their skins are equal too (io::weld_keys), and the fold guard's clusters follow
  // the skin (io::skin_hint). A static scene binds on positions alone.
  void bind(const io::Scene& scene, const std::string& context);
  // Loads a stack (or layer) file; throws HostError naming the file (and `scene_source` when
  // the topology differs), with the exit status of the plugin's error.
  void load_file(const std::string& path, const std::string& scene_source) const;
  void evaluate(double frame, std::span<const Vec3> skinned, std::span<Vec3> displayed,
                const std::string& context) const;
  // Gives the plugin the stack's pose at `time` of `animation` (pa_layer_set_pose): each pose
  // layer's drivers, found by name among `scene`'s skin joints, as rotations from rest. Throws
  // HostError(exit_bad_input) naming `context`, the layer and the name when a driver is not a
  // joint of the skin.
  void set_pose(const io::Scene& scene, std::optional<uint32_t> animation, double time,
                const std::string& context) const;
  // The joint names of the scene's skin, for messages ("hip, knee, ..."; "none" without a skin).
  static std::string joint_names(const io::Scene& scene);

 private:
  const PluginApi& api_;
  pa_layer* layer_ = nullptr;
  uint32_t vertex_count_ = 0;
};

class PickerHandle {
 public:
  PickerHandle(const PluginApi& api, const MeshDescription& mesh, const std::string& context);
  PickerHandle(const PickerHandle&) = delete;
  PickerHandle& operator=(const PickerHandle&) = delete;
  ~PickerHandle();

  pa_picker* get() const { return picker_; }
  void check(pa_status status, const std::string& context) const;
  // pa_picker_set_camera or pa_picker_set_ortho_camera, as the view's projection says; checked.
  void set_camera(const camera::View& view, const std::string& context) const;

 private:
  const PluginApi& api_;
  pa_picker* picker_ = nullptr;
};

// Flat float views of Vec3 arrays, as the ABI takes them.
const float* floats(std::span<const Vec3> positions);
float* floats(std::span<Vec3> positions);
inline const float* const_floats(const std::vector<Vec3>& positions) {
  return floats(std::span<const Vec3>(positions));
}

}  // namespace pa::host
