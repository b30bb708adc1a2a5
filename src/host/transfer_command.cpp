// `pointanim transfer`: load both scenes and the layer, call pa_layer_transfer, report what was
// matched and what fell back, and save the new layer atomically.
#include "transfer_command.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <vector>

#include <pointanim/io.hpp>

#include "host_error.hpp"
#include "plugin_handles.hpp"
#include "plugin_loader.hpp"

namespace pa::host {

namespace fs = std::filesystem;

namespace {

// At most this many unmatched vertex indices are listed in the warning.
constexpr size_t listed_vertices = 10;

MeshDescription mesh_of(const io::Scene& scene) {
  return {scene.vertex_count, scene.polygon_sizes, scene.polygon_indices};
}

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

}  // namespace

TransferCommand::TransferCommand(CLI::App& app) {
  command_ = app.add_subcommand("transfer", "map a layer onto a changed version of the model");
  command_->add_option("old_scene", old_scene_, "the scene the layer was made on")->required();
  command_->add_option("new_scene", new_scene_, "the changed scene (glTF, OBJ or PLY)")->required();
  command_->add_option("layer", layer_, "layer file made on the old scene")->required();
  command_->add_option("-o,--output", output_, "where to save the new layer file")->required();
  command_->add_option("--tolerance", tolerance_,
                       "largest distance from a new vertex to the old surface that still gets an "
                       "offset, in scene units (default: 1% of the old mesh's bounding-box "
                       "diagonal)");
}

int TransferCommand::run(const GlobalOptions& global) const {
  if (command_->count("--tolerance") != 0 && !(std::isfinite(tolerance_) && tolerance_ >= 0.0))
    throw HostError(exit_bad_input,
                    "--tolerance " + number(tolerance_) + ": must be a finite distance >= 0");
  const fs::path output = output_;
  if (fs::is_directory(output))
    throw HostError(exit_bad_input, output.string() + ": is a folder, not a layer file path");

  Plugin plugin = open_plugin(global);
  const PluginApi& api = plugin.api();
  const io::Scene old_scene = io::load_scene(old_scene_);
  const io::Scene new_scene = io::load_scene(new_scene_);

  LayerHandle source(api, mesh_of(old_scene), old_scene.source + ": the plugin refuses the mesh");
  const pa_status loaded = api.pa_layer_load_file(source.get(), layer_.c_str());
  if (loaded != PA_OK) {
    const char* reason = api.pa_layer_last_error(source.get());
    std::string message = (reason != nullptr && *reason != '\0') ? reason : status_name(loaded);
    if (message.find(layer_) == std::string::npos)
      message = layer_ + ": " + message;
    if (loaded == PA_ERROR_TOPOLOGY_MISMATCH)
      message += " (old scene " + old_scene.source + ")";
    throw HostError(exit_status_of(loaded), message);
  }

  // pa_layer_transfer maps the current layer's keys: the other layers of a stack (and masks,
  // weight keys, mute and solo) are not carried over yet, which the animator must hear of.
  uint32_t layer_count = 1;
  source.check(api.pa_layer_stack_count(source.get(), &layer_count), layer_);
  if (layer_count > 1 && !global.quiet) {
    uint32_t current = 0;
    const char* name = nullptr;
    source.check(api.pa_layer_stack_current(source.get(), &current), layer_);
    source.check(api.pa_layer_stack_name(source.get(), current, &name), layer_);
    std::cerr << "pointanim: warning: " << layer_ << ": a stack of " << layer_count
              << " layers; only the current layer '" << name
              << "' is transferred (its keys, interpolation and relax settings)\n";
  }

  LayerHandle target(api, mesh_of(new_scene), new_scene.source + ": the plugin refuses the mesh");
  // Bound so that the degenerate geometry of the new mesh is counted and reported.
  target.bind(new_scene, new_scene.source + ": the plugin cannot bind the mesh");
  uint32_t fallbacks = 0;
  target.check(api.pa_layer_fallback_count(target.get(), &fallbacks), "fallback count");

  pa_transfer_report report{};
  std::vector<uint32_t> unmatched(new_scene.vertex_count);
  target.check(api.pa_layer_transfer(source.get(), const_floats(old_scene.rest_positions),
                                     target.get(), const_floats(new_scene.rest_positions),
                                     tolerance_, &report, unmatched.data()),
               "transfer of " + layer_ + " onto " + new_scene.source);

  const pa_status saved = api.pa_layer_save_file(target.get(), output.c_str());
  if (saved != PA_OK) {
    const char* reason = api.pa_layer_last_error(target.get());
    throw HostError(exit_failure, output.string() + ": cannot save the layer: " +
                                      (reason != nullptr ? reason : status_name(saved)));
  }

  if (!global.quiet) {
    if (report.unmatched != 0) {
      std::string list;
      for (size_t i = 0; i < report.unmatched && i < listed_vertices; ++i)
        list += (i == 0 ? "" : ", ") + std::to_string(unmatched[i]);
      if (report.unmatched > listed_vertices)
        list += ", ...";
      std::cerr << "pointanim: warning: " << new_scene.source << ": " << report.unmatched << " of "
                << report.vertex_count << " vertices are farther than the tolerance "
                << number(report.tolerance) << " from the old surface and get no offset (vertices "
                << list << ")\n";
    }
    if (report.degenerate_triangles != 0)
      std::cerr << "pointanim: warning: " << old_scene.source << ": " << report.degenerate_triangles
                << " zero-area triangles, searched as their edges\n";
    if (fallbacks != 0)
      std::cerr << "pointanim: warning: " << new_scene.source << ": " << fallbacks
                << " vertices use a fallback tangent frame (isolated or degenerate 1-ring)\n";
    std::cout << "transferred " << report.keys << (report.keys == 1 ? " key" : " keys") << " onto "
              << report.vertex_count << " vertices: " << report.matched
              << " matched (largest distance " << number(report.max_distance) << "), "
              << report.unmatched << " unmatched (tolerance " << number(report.tolerance)
              << "); wrote " << output.string() << '\n';
  }
  return exit_ok;
}

}  // namespace pa::host
