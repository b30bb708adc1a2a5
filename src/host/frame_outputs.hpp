// The per-frame flow of a run: skin, evaluate through the layer, collect, then write every
// requested output whole (PC2, MDD, one OBJ per frame) once the last frame is done.
#pragma once

#include <filesystem>
#include <optional>

#include "animated_scene.hpp"
#include "plugin_handles.hpp"

namespace pa::host {

struct OutputPaths {
  std::optional<std::filesystem::path> pc2;
  std::optional<std::filesystem::path> mdd;
  std::optional<std::filesystem::path> obj_dir;
  bool any_frames() const { return pc2 || mdd || obj_dir; }
};

// Refuses outputs that cannot be written before any work is done: a missing parent folder, a
// folder where a file is wanted or the reverse. Throws HostError(exit_bad_input) naming the
// option. `keys` is --keys, checked the same way.
void check_output_paths(const OutputPaths& outputs,
                        const std::optional<std::filesystem::path>& keys);

// The OBJ file of `frame` inside --obj-dir: frame_0007.obj (four digits or more, "-" before
// negative frames).
std::filesystem::path obj_file_name(int32_t frame);

// Evaluates every frame of `range` (skinned at frame / fps, then pa_layer_evaluate) and stages
// the outputs in `batch` (the caller commits them with its other outputs); nothing is staged
// unless every frame succeeded. Returns the frames evaluated.
uint32_t write_frames(const AnimatedScene& scene, const LayerHandle& layer, FrameRange range,
                      const OutputPaths& outputs, bool show_progress, io::AtomicBatch& batch);

}  // namespace pa::host
