// pa_export_gltf: the C ABI of pa::exporter (a stack as glTF morph targets).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <pointanim/exporter.hpp>

#include "abi_support.hpp"

extern "C" {

PA_API pa_status pa_export_gltf(const pa_layer* layer, const char* scene_path,
                                const char* out_glb_path, const pa_export_options* options,
                                pa_export_report* out_report) {
  return pa::plugin::guarded(layer == nullptr ? nullptr : &layer->error, [&] {
    pa::plugin::require(layer, "layer");
    pa::plugin::require(scene_path, "scene_path");
    pa::plugin::require(out_glb_path, "out_glb_path");
    pa::plugin::require(options, "options");
    pa::plugin::require(out_report, "out_report");
    if (!(std::isfinite(options->fps) && options->fps > 0.0))
      throw pa_abi_error(PA_ERROR_INVALID_ARGUMENT, "export: fps must be a positive number");
    if (std::isnan(options->tolerance) || options->tolerance == 0.0 ||
        std::isinf(options->tolerance))
      throw pa_abi_error(PA_ERROR_INVALID_ARGUMENT,
                         "export: the tolerance must be positive and finite (negative: default)");
    if (options->animation_count > 0)
      pa::plugin::require(options->animations, "options->animations");
    pa::exporter::Options exporter_options;
    exporter_options.fps = options->fps;
    if (options->tolerance > 0.0)
      exporter_options.tolerance = options->tolerance;
    exporter_options.animations.assign(options->animations,
                                       options->animations + options->animation_count);
    if (options->vertex_map_count > 0) {
      pa::plugin::require(options->layer_vertex_of, "options->layer_vertex_of");
      exporter_options.layer_vertex_of.assign(options->layer_vertex_of,
                                              options->layer_vertex_of + options->vertex_map_count);
    }
    const pa::exporter::Result result =
        pa::exporter::export_gltf(layer->layer, scene_path, exporter_options);
    pa::io::write_file_atomic(out_glb_path, result.glb);
    const pa::exporter::Report& report = result.report;
    std::string notes;
    for (const std::string& note : report.notes)
      notes += note + "\n";
    layer->export_notes.set(notes);
    pa_export_report out{};
    out.existing_targets = report.existing_targets;
    out.key_targets = report.key_targets;
    out.residual_targets = report.residual_targets;
    out.negated_copies = report.negated_copies;
    out.sparse_targets = report.sparse_targets;
    out.clips = static_cast<uint32_t>(report.clips.size());
    out.frames = report.frames;
    out.support_vertices = report.support_vertices;
    out.singular_vertices = report.singular_vertices;
    out.singular_samples = static_cast<uint32_t>(
        std::min<uint64_t>(report.singular_samples, std::numeric_limits<uint32_t>::max()));
    out.step_weights = report.step_weights ? 1 : 0;
    out.size = report.size;
    out.tolerance = report.tolerance;
    out.key_frame_tolerance = report.key_frame_tolerance;
    out.max_error = report.max_error;
    out.worst_animation = report.clips.empty() ? 0u : report.clips.at(report.worst_clip).animation;
    out.worst_frame = report.worst_frame;
    out.worst_vertex = report.worst_vertex;
    out.max_regular_error = report.max_regular_error;
    out.max_key_frame_error = report.max_key_frame_error;
    out.file_bytes = report.file_bytes;
    out.notes = layer->export_notes.get();
    *out_report = out;
  });
}

}  // extern "C"
