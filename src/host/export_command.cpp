// `pointanim export`: check the options, load the scene and the stack as bake does, call
// pa_export_gltf, print what it made.
#include "export_command.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>
#include <pointanim/io.hpp>

#include "animated_scene.hpp"
#include "host_error.hpp"
#include "plugin_handles.hpp"
#include "plugin_loader.hpp"

namespace pa::host {

namespace fs = std::filesystem;

namespace {

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

void check_glb_output(const fs::path& path) {
  std::error_code error;
  if (fs::is_directory(path, error))
    throw HostError(exit_bad_input, "--gltf " + path.string() + ": is a folder");
  const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (!fs::is_directory(parent, error))
    throw HostError(exit_bad_input,
                    "--gltf " + path.string() + ": folder " + parent.string() + " does not exist");
}

}  // namespace

ExportCommand::ExportCommand(CLI::App& app) {
  command_ = app.add_subcommand("export", "write the scene and the stack as glTF morph targets");
  command_->add_option("scene", scene_, "the skinned glTF scene (.gltf or .glb)")->required();
  command_->add_option("stack", stack_, "stack file (from replay --keys) or layer file")
      ->required();
  command_->add_option("--gltf", output_, "the .glb to write")->required();
  command_->add_option("--animation", animations_,
                       "animation index or name to export (repeatable; default: every one)");
  command_->add_option("--tolerance", tolerance_,
                       "largest distance to bake at any frame, in scene units (default: 1e-3 of "
                       "the skinned mesh's bounding-box diagonal)");
  command_->add_option("--fps", fps_, "frames per second: frame f is at time f/fps")
      ->default_val(24.0);
  command_->add_flag("--json", json_, "print JSON for scripts");
}

int ExportCommand::run(const GlobalOptions& global) const {
  if (command_->count("--tolerance") != 0 && !(std::isfinite(tolerance_) && tolerance_ > 0.0))
    throw HostError(exit_bad_input,
                    "--tolerance " + number(tolerance_) + ": must be a positive finite distance");
  if (!(std::isfinite(fps_) && fps_ > 0.0))
    throw HostError(exit_bad_input, "--fps " + number(fps_) + ": must be a positive number");
  const fs::path output = output_;
  check_glb_output(output);

  Plugin plugin = open_plugin(global);
  const PluginApi& api = plugin.api();
  const AnimatedScene scene(io::load_scene(scene_), std::nullopt, fps_);
  std::vector<uint32_t> animations;
  for (const std::string& choice : animations_)
    animations.push_back(io::find_animation(scene.scene(), choice));
  if (!global.quiet)
    for (const std::string& note : scene.scene().notes)
      std::cerr << "pointanim: warning: " << scene.source() << ": " << note << '\n';

  LayerHandle layer(api, scene.mesh(), scene.source() + ": the plugin refuses the mesh");
  layer.bind(scene.scene(), scene.source() + ": the plugin cannot bind the mesh");
  layer.load_file(stack_, scene.source());

  // The stack is on the scene's own mesh: no vertex map.
  pa_export_options options{fps_,
                            tolerance_,
                            static_cast<uint32_t>(animations.size()),
                            animations.empty() ? nullptr : animations.data(),
                            0,
                            nullptr};
  pa_export_report report{};
  layer.check(api.pa_export_gltf(layer.get(), scene_.c_str(), output.c_str(), &options, &report),
              "export of " + stack_ + " on " + scene.source() + " to " + output.string());

  std::vector<std::string> notes;
  {
    std::istringstream lines(report.notes != nullptr ? report.notes : "");
    for (std::string line; std::getline(lines, line);)
      if (!line.empty())
        notes.push_back(line);
  }
  const uint32_t added = report.key_targets + report.residual_targets;
  if (json_) {
    nlohmann::ordered_json doc;
    doc["scene"] = scene_;
    doc["stack"] = stack_;
    doc["gltf"] = output.string();
    doc["clips"] = report.clips;
    doc["frames"] = report.frames;
    doc["targets"] = added;
    doc["key_targets"] = report.key_targets;
    doc["residual_targets"] = report.residual_targets;
    doc["negated_copies"] = report.negated_copies;
    doc["sparse_targets"] = report.sparse_targets;
    doc["existing_targets"] = report.existing_targets;
    doc["support_vertices"] = report.support_vertices;
    doc["singular_vertices"] = report.singular_vertices;
    doc["singular_samples"] = report.singular_samples;
    doc["weights_interpolation"] = report.step_weights ? "STEP" : "LINEAR";
    doc["size"] = report.size;
    doc["tolerance"] = report.tolerance;
    doc["key_frame_tolerance"] = report.key_frame_tolerance;
    doc["max_error"] = report.max_error;
    doc["worst"] = {{"animation", report.worst_animation},
                    {"frame", report.worst_frame},
                    {"vertex", report.worst_vertex}};
    doc["max_regular_error"] = report.max_regular_error;
    doc["max_key_frame_error"] = report.max_key_frame_error;
    doc["file_bytes"] = report.file_bytes;
    doc["notes"] = notes;
    std::cout << doc.dump(2) << '\n';
    return exit_ok;
  }
  if (!global.quiet) {
    for (const std::string& note : notes)
      std::cerr << "pointanim: warning: " << output.string() << ": " << note << '\n';
    if (report.singular_vertices != 0)
      std::cerr << "pointanim: warning: " << output.string() << ": largest error "
                << number(report.max_error) << " at vertex " << report.worst_vertex << ", frame "
                << report.worst_frame << " of animation " << report.worst_animation << " ("
                << report.singular_samples << " vertex-frames with a near-singular skin matrix)\n";
    std::cout << "exported " << added << " morph targets (" << report.key_targets << " keys + "
              << report.residual_targets << " residual, " << report.sparse_targets
              << " sparse) over " << report.clips << (report.clips == 1 ? " clip, " : " clips, ")
              << report.frames << " frames; largest error " << number(report.max_regular_error)
              << " (tolerance " << number(report.tolerance) << "), at key frames "
              << number(report.max_key_frame_error) << " (bound "
              << number(report.key_frame_tolerance) << "); wrote " << output.string() << ", "
              << report.file_bytes << " bytes\n";
  }
  return exit_ok;
}

}  // namespace pa::host
