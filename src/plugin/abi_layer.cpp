// The layer half of the C ABI: pa_layer_* (except pa_layer_apply_stroke, in abi_picker.cpp).
// Translates handles, buffers and errors; the logic lives in pa::deformer.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "abi_support.hpp"

namespace {

using pa::plugin::decimal;
using pa::plugin::slot_of;
using pa::plugin::guarded;
using pa::plugin::require;
using Vec3 = pa::deformer::Vec3;
using Frame = pa::tangent_space::Frame;

// Host buffers are float x,y,z triples; glm::vec3 and Frame are exactly such packed floats.
static_assert(sizeof(Vec3) == 3 * sizeof(float) && alignof(Vec3) == alignof(float));
static_assert(sizeof(Frame) == 9 * sizeof(float) && alignof(Frame) == alignof(float));

std::span<const Vec3> positions(const float* xyz, uint32_t count) {
  return {reinterpret_cast<const Vec3*>(xyz), count};
}
std::span<Vec3> positions(float* xyz, uint32_t count) {
  return {reinterpret_cast<Vec3*>(xyz), count};
}

void require_layer(const pa_layer* layer) {
  require(layer, "layer");
}

[[noreturn]] void io_failure(const std::exception& e) {
  throw pa_abi_error(PA_ERROR_IO, e.what());
}

}  // namespace

extern "C" {

PA_API pa_status pa_layer_create(uint32_t vertex_count, const uint32_t* polygon_sizes,
                                 uint32_t polygon_count, const uint32_t* polygon_indices,
                                 pa_layer** out_layer) {
  return guarded(nullptr, [&] {
    require(out_layer, "out_layer");
    *out_layer = nullptr;
    *out_layer = new pa_layer(
        pa::plugin::topology_from_abi(vertex_count, polygon_sizes, polygon_count, polygon_indices));
  });
}

PA_API void pa_layer_destroy(pa_layer* layer) {
  delete layer;
}

PA_API const char* pa_layer_last_error(const pa_layer* layer) {
  return layer == nullptr ? pa::plugin::thread_error_c_str() : layer->error.get();
}

PA_API pa_status pa_layer_vertex_count(const pa_layer* layer, uint32_t* out_count) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    require(out_count, "out_count");
    *out_count = layer->layer.vertex_count();
  });
}

PA_API pa_status pa_layer_bind(pa_layer* layer, const float* rest_xyz) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    require(rest_xyz, "rest_xyz");
    layer->layer.bind(positions(rest_xyz, layer->layer.vertex_count()));
  });
}

PA_API pa_status pa_layer_set_weld_keys(pa_layer* layer, const uint64_t* keys) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    const uint32_t n = layer->layer.vertex_count();
    layer->layer.set_weld_keys(keys ? std::span<const uint64_t>(keys, n)
                                    : std::span<const uint64_t>());
  });
}

PA_API pa_status pa_layer_set_skin_hint(pa_layer* layer, uint32_t influences,
                                        const uint32_t* joints, const float* weights) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    if (influences == 0) {
      layer->layer.set_skin_hint(0, {}, {});
      return;
    }
    require(joints, "joints");
    require(weights, "weights");
    const size_t count = size_t{layer->layer.vertex_count()} * influences;
    layer->layer.set_skin_hint(influences, std::span<const uint32_t>(joints, count),
                               std::span<const float>(weights, count));
  });
}

PA_API pa_status pa_layer_set_mirror(pa_layer* layer, pa_mirror axis) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    const int value = static_cast<int>(axis);
    if (value < PA_MIRROR_NONE || value > PA_MIRROR_Z) {
      throw pa_abi_error(
          PA_ERROR_INVALID_ARGUMENT,
          "mirror " + decimal(value) + " is not one of PA_MIRROR_NONE (0), _X (1), _Y (2), _Z (3)");
    }
    static_assert(static_cast<int>(pa::deformer::MirrorAxis::none) == PA_MIRROR_NONE &&
                  static_cast<int>(pa::deformer::MirrorAxis::x) == PA_MIRROR_X &&
                  static_cast<int>(pa::deformer::MirrorAxis::y) == PA_MIRROR_Y &&
                  static_cast<int>(pa::deformer::MirrorAxis::z) == PA_MIRROR_Z);
    layer->layer.set_mirror(static_cast<pa::deformer::MirrorAxis>(value));
  });
}

PA_API pa_status pa_layer_welded_count(const pa_layer* layer, uint32_t* out_count) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    require(out_count, "out_count");
    *out_count = layer->layer.welded_vertex_count();
  });
}

PA_API pa_status pa_layer_fallback_count(const pa_layer* layer, uint32_t* out_count) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    require(out_count, "out_count");
    if (!layer->layer.is_bound()) {
      throw pa_abi_error(PA_ERROR_NOT_BOUND, "fallback count: the layer is not bound (bind first)");
    }
    *out_count = layer->layer.bind_data().fallback_count;
  });
}

PA_API pa_status pa_layer_memory(const pa_layer* layer, uint64_t* out_bind_bytes,
                                 uint64_t* out_scratch_bytes, uint64_t* out_key_bytes,
                                 uint64_t* out_history_bytes) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    const pa::deformer::Layer::MemoryUsage usage = layer->layer.memory_usage();
    if (out_bind_bytes != nullptr)
      *out_bind_bytes = usage.bind_bytes;
    if (out_scratch_bytes != nullptr)
      *out_scratch_bytes = usage.scratch_bytes;
    if (out_key_bytes != nullptr)
      *out_key_bytes = usage.key_bytes;
    if (out_history_bytes != nullptr)
      *out_history_bytes = usage.history_bytes;
  });
}

PA_API pa_status pa_layer_set_relax(pa_layer* layer, uint32_t iterations, float strength) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    layer->layer.set_relax(pa::tangent_space::RelaxSettings{iterations, strength});
  });
}

PA_API pa_status pa_layer_get_relax(const pa_layer* layer, uint32_t* out_iterations,
                                    float* out_strength) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    require(out_iterations, "out_iterations");
    require(out_strength, "out_strength");
    *out_iterations = layer->layer.relax().iterations;
    *out_strength = layer->layer.relax().strength;
  });
}

PA_API pa_status pa_layer_set_interpolation(pa_layer* layer, pa_interpolation mode) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    const int value = static_cast<int>(mode);
    if (value < PA_INTERPOLATION_STEP || value > PA_INTERPOLATION_CATMULL_ROM) {
      throw pa_abi_error(PA_ERROR_INVALID_ARGUMENT,
                         "interpolation " + decimal(value) +
                             " is not one of PA_INTERPOLATION_STEP (0), _LINEAR (1), "
                             "_CATMULL_ROM (2)");
    }
    static_assert(
        static_cast<int>(pa::spline::Interpolation::step) == PA_INTERPOLATION_STEP &&
            static_cast<int>(pa::spline::Interpolation::linear) == PA_INTERPOLATION_LINEAR &&
            static_cast<int>(pa::spline::Interpolation::catmull_rom) ==
                PA_INTERPOLATION_CATMULL_ROM,
        "the casts between pa_interpolation and spline::Interpolation");
    layer->layer.set_interpolation(static_cast<pa::spline::Interpolation>(value));
  });
}

PA_API pa_status pa_layer_get_interpolation(const pa_layer* layer, pa_interpolation* out_mode) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    require(out_mode, "out_mode");
    *out_mode = static_cast<pa_interpolation>(layer->layer.interpolation());
  });
}

PA_API pa_status pa_layer_evaluate(const pa_layer* layer, double frame, const float* skinned_xyz,
                                   float* displayed_xyz) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    require(skinned_xyz, "skinned_xyz");
    require(displayed_xyz, "displayed_xyz");
    const uint32_t n = layer->layer.vertex_count();
    layer->layer.evaluate(frame, positions(skinned_xyz, n), positions(displayed_xyz, n),
                          layer->pose);
  });
}

PA_API pa_status pa_layer_evaluate_without_current(const pa_layer* layer, double frame,
                                                   const float* skinned_xyz, float* displayed_xyz) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    require(skinned_xyz, "skinned_xyz");
    require(displayed_xyz, "displayed_xyz");
    const uint32_t n = layer->layer.vertex_count();
    layer->layer.evaluate_without_current(frame, positions(skinned_xyz, n),
                                          positions(displayed_xyz, n), layer->pose);
  });
}

PA_API pa_status pa_layer_frames(const pa_layer* layer, const float* skinned_xyz,
                                 float* frames_xyz9) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    require(skinned_xyz, "skinned_xyz");
    require(frames_xyz9, "frames_xyz9");
    const uint32_t n = layer->layer.vertex_count();
    layer->layer.frames(positions(skinned_xyz, n),
                        std::span<Frame>(reinterpret_cast<Frame*>(frames_xyz9), n));
  });
}

PA_API pa_status pa_layer_set_displayed(pa_layer* layer, int32_t frame, const float* skinned_xyz,
                                        uint32_t count, const uint32_t* vertices,
                                        const float* displayed_xyz) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    require(skinned_xyz, "skinned_xyz");
    if (count > 0) {
      require(vertices, "vertices");
      require(displayed_xyz, "displayed_xyz");
    }
    pa::deformer::WorldEdit edit;
    edit.frame = frame;
    if (count > 0) {
      edit.vertices.assign(vertices, vertices + count);
      const std::span<const Vec3> displayed = positions(displayed_xyz, count);
      edit.displayed.assign(displayed.begin(), displayed.end());
    }
    layer->layer.apply_edit(edit, positions(skinned_xyz, layer->layer.vertex_count()), layer->pose);
  });
}

PA_API pa_status pa_layer_key_count(const pa_layer* layer, uint32_t* out_count) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    require(out_count, "out_count");
    *out_count = static_cast<uint32_t>(layer->layer.track().keys().size());
  });
}

PA_API pa_status pa_layer_key_info(const pa_layer* layer, uint32_t index, int32_t* out_frame,
                                   uint32_t* out_vertex_count) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    require(out_frame, "out_frame");
    require(out_vertex_count, "out_vertex_count");
    const auto keys = layer->layer.track().keys();
    if (index >= keys.size()) {
      throw pa_abi_error(PA_ERROR_INVALID_ARGUMENT, "key index " + decimal(index) +
                                                        " is out of range (the layer has " +
                                                        decimal(keys.size()) + " keys)");
    }
    *out_frame = keys[index].frame;
    *out_vertex_count = static_cast<uint32_t>(keys[index].offsets.size());
  });
}

PA_API pa_status pa_layer_delete_key(pa_layer* layer, int32_t frame) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    layer->layer.delete_key(frame);
  });
}

PA_API pa_status pa_layer_undo(pa_layer* layer) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    if (!layer->layer.undo())
      throw pa_abi_error(PA_ERROR_NOT_FOUND, "nothing to undo");
  });
}

PA_API pa_status pa_layer_redo(pa_layer* layer) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    if (!layer->layer.redo())
      throw pa_abi_error(PA_ERROR_NOT_FOUND, "nothing to redo");
  });
}

PA_API pa_status pa_layer_save_file(const pa_layer* layer, const char* path) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    require(path, "path");
    const std::string text = layer->layer.to_json();
    // write_file_atomic reports failure as std::runtime_error; to the host that is an I/O
    // error (PA_ERROR_IO), not an internal one, so it is re-thrown with that status.
    try {
      pa::io::write_file_atomic(path, std::span<const char>(text.data(), text.size()));
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::exception& e) {
      io_failure(e);
    }
  });
}

PA_API pa_status pa_layer_load_file(pa_layer* layer, const char* path) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    require(path, "path");
    const std::string text = pa::io::read_file(path);  // InputError -> PA_ERROR_IO
    layer->layer.load_json(text, path);
  });
}

PA_API pa_status pa_layer_save_memory(const pa_layer* layer, char** out_data, size_t* out_size) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    require(out_data, "out_data");
    require(out_size, "out_size");
    *out_data = nullptr;
    *out_size = 0;
    const std::string text = layer->layer.to_json();
    // malloc, because the host frees it with pa_free (std::free).
    char* data = static_cast<char*>(std::malloc(text.size()));
    if (data == nullptr)
      throw std::bad_alloc();
    std::memcpy(data, text.data(), text.size());
    *out_data = data;
    *out_size = text.size();
  });
}

PA_API pa_status pa_layer_load_memory(pa_layer* layer, const char* data, size_t size) {
  return guarded(slot_of(layer), [&] {
    require_layer(layer);
    if (size > 0)
      require(data, "data");
    layer->layer.load_json(std::string_view(data == nullptr ? "" : data, size), "layer in memory");
  });
}

}  // extern "C"
