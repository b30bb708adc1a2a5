// The plugin as the host sees it: libpointanim.so opened with dlopen and every entry point of
// pointanim.h looked up by name into a table. The host never links the plugin.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

#include <pointanim/pointanim.h>

namespace pa::host {

// Every function of pointanim.h, in header order (X-macro: one list for the table and the lookup).
#define PA_HOST_PLUGIN_FUNCTIONS(X)    \
  X(pa_abi_version)                    \
  X(pa_version_string)                 \
  X(pa_last_error)                     \
  X(pa_free)                           \
  X(pa_set_thread_count)               \
  X(pa_thread_count)                   \
  X(pa_skin_linear)                    \
  X(pa_transform_points)               \
  X(pa_layer_create)                   \
  X(pa_layer_destroy)                  \
  X(pa_layer_last_error)               \
  X(pa_layer_vertex_count)             \
  X(pa_layer_bind)                     \
  X(pa_layer_set_weld_keys)            \
  X(pa_layer_set_skin_hint)            \
  X(pa_layer_set_mirror)               \
  X(pa_layer_welded_count)             \
  X(pa_layer_fallback_count)           \
  X(pa_layer_memory)                   \
  X(pa_layer_set_relax)                \
  X(pa_layer_get_relax)                \
  X(pa_layer_set_interpolation)        \
  X(pa_layer_get_interpolation)        \
  X(pa_layer_evaluate)                 \
  X(pa_layer_evaluate_without_current) \
  X(pa_layer_frames)                   \
  X(pa_layer_set_displayed)            \
  X(pa_layer_key_count)                \
  X(pa_layer_key_info)                 \
  X(pa_layer_delete_key)               \
  X(pa_layer_undo)                     \
  X(pa_layer_redo)                     \
  X(pa_layer_save_file)                \
  X(pa_layer_load_file)                \
  X(pa_layer_save_memory)              \
  X(pa_layer_load_memory)              \
  X(pa_layer_stack_count)              \
  X(pa_layer_stack_add)                \
  X(pa_layer_stack_find)               \
  X(pa_layer_stack_select)             \
  X(pa_layer_stack_current)            \
  X(pa_layer_stack_name)               \
  X(pa_layer_stack_rename)             \
  X(pa_layer_stack_remove)             \
  X(pa_layer_stack_move)               \
  X(pa_layer_stack_set_mute)           \
  X(pa_layer_stack_set_solo)           \
  X(pa_layer_stack_flags)              \
  X(pa_layer_stack_info)               \
  X(pa_layer_stack_set_drivers)        \
  X(pa_layer_stack_driver_count)       \
  X(pa_layer_stack_driver_name)        \
  X(pa_layer_stack_set_pose_radius)    \
  X(pa_layer_stack_pose_radius)        \
  X(pa_layer_pose_size)                \
  X(pa_layer_set_pose)                 \
  X(pa_layer_key_pose)                 \
  X(pa_layer_set_weight_key)           \
  X(pa_layer_delete_weight_key)        \
  X(pa_layer_weight_key_count)         \
  X(pa_layer_weight_key_info)          \
  X(pa_layer_weight_at)                \
  X(pa_layer_set_mask)                 \
  X(pa_layer_get_mask)                 \
  X(pa_layer_transfer)                 \
  X(pa_export_gltf)                    \
  X(pa_picker_create)                  \
  X(pa_picker_destroy)                 \
  X(pa_picker_last_error)              \
  X(pa_picker_set_mesh)                \
  X(pa_picker_set_camera)              \
  X(pa_picker_set_ortho_camera)        \
  X(pa_picker_ray)                     \
  X(pa_picker_ray_origin)              \
  X(pa_picker_pick)                    \
  X(pa_picker_set_brush)               \
  X(pa_picker_press)                   \
  X(pa_picker_drag)                    \
  X(pa_picker_release)                 \
  X(pa_picker_result_count)            \
  X(pa_picker_result_get)              \
  X(pa_picker_result_weights)          \
  X(pa_layer_apply_stroke)

// The function table: one pointer per ABI function, named like the function.
struct PluginApi {
#define PA_HOST_DECLARE_POINTER(name) decltype(&::name) name = nullptr;
  PA_HOST_PLUGIN_FUNCTIONS(PA_HOST_DECLARE_POINTER)
#undef PA_HOST_DECLARE_POINTER
};

// The plugin could not be used: missing library, missing symbol, or another ABI version.
class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// libpointanim.so in the folder of the running executable (/proc/self/exe).
std::filesystem::path default_plugin_path();

// An opened plugin; closes the library when destroyed. Move-only.
class Plugin {
 public:
  // Opens `path`, looks up every ABI function and checks pa_abi_version() == PA_ABI_VERSION.
  // Throws PluginError naming the path and the missing symbol or the versions.
  static Plugin open(const std::filesystem::path& path);

  Plugin(Plugin&& other) noexcept;
  Plugin& operator=(Plugin&& other) noexcept;
  Plugin(const Plugin&) = delete;
  Plugin& operator=(const Plugin&) = delete;
  ~Plugin();

  const PluginApi& api() const { return api_; }
  const std::filesystem::path& path() const { return path_; }
  // The library's own version string ("major.minor.patch").
  std::string version() const;

 private:
  Plugin(void* handle, PluginApi api, std::filesystem::path path)
      : handle_(handle), api_(api), path_(std::move(path)) {}
  void* handle_ = nullptr;
  PluginApi api_;
  std::filesystem::path path_;
};

}  // namespace pa::host
