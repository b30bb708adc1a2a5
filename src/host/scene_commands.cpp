// The options and checks of `info`, `replay` and `bake` (docs/cli.md).
#include "scene_commands.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "host_error.hpp"

namespace pa::host {
namespace {

// --fps must be a positive finite number (frame f is at time f / fps).
void check_fps(double fps) {
  if (!std::isfinite(fps) || fps <= 0.0) {
    char text[64];
    std::snprintf(text, sizeof text, "%g", fps);
    throw HostError(exit_bad_input, std::string("--fps ") + text + ": must be a positive number");
  }
}

template <class T>
std::optional<T> given(const CLI::App& command, const char* option, const std::string& value) {
  if (command.count(option) == 0)
    return std::nullopt;
  return T(value);
}

constexpr const char* scene_help = "glTF (.gltf/.glb), OBJ or PLY scene";

}  // namespace

InfoCommand::InfoCommand(CLI::App& app)
    : command_(app.add_subcommand("info", "vertices, triangles, joints and animations")) {
  command_->add_option("scene", scene_, scene_help)->required();
  command_->add_option("stack", stack_,
                       "stack file (from replay --keys) to list the layers of, on this scene");
  command_->add_flag("--json", json_, "print JSON for scripts");
  command_->add_option("--fps", fps_, "frames per second for the frame counts")->default_val(24.0);
}

int InfoCommand::run(const GlobalOptions& global) const {
  check_fps(fps_);
  return run_info(global, scene_, given<std::filesystem::path>(*command_, "stack", stack_), fps_,
                  json_);
}

FrameCommand::FrameCommand(CLI::App& app, Kind kind)
    : kind_(kind),
      command_(kind == Kind::replay
                   ? app.add_subcommand("replay", "replay a click session and write the frames")
                   : app.add_subcommand("bake", "evaluate a saved stack over the frame range")) {
  command_->add_option("scene", line_.scene, scene_help)->required();
  if (kind == Kind::replay)
    command_->add_option("session", line_.input, "click session (pointanim-session v1)")
        ->required();
  else
    command_->add_option("keys", line_.input, "stack file (from replay --keys) or layer file")
        ->required();
  command_->add_option("--pc2", line_.pc2,
                       "write the displayed mesh of every frame as a PC2 cache");
  command_->add_option("--mdd", line_.mdd, "write it as an MDD cache (big-endian)");
  command_->add_option("--obj-dir", line_.obj_dir, "write one OBJ per frame (frame_NNNN.obj) here");
  if (kind == Kind::replay)
    command_->add_option("--keys", line_.keys_out, "save the stack file here");
  command_->add_option("--frames", line_.frames, "frame range A:B (default: the whole animation)");
  command_->add_option("--fps", line_.fps, "frames per second: frame f is at time f/fps")
      ->default_val(24.0);
  command_->add_option("--animation", line_.animation, "animation index or name (default 0)");
}

RunOptions FrameCommand::validated() const {
  check_fps(line_.fps);
  RunOptions run;
  run.scene = line_.scene;
  run.fps = line_.fps;
  run.animation = given<std::string>(*command_, "--animation", line_.animation);
  run.frames = given<std::string>(*command_, "--frames", line_.frames);
  run.outputs.pc2 = given<std::filesystem::path>(*command_, "--pc2", line_.pc2);
  run.outputs.mdd = given<std::filesystem::path>(*command_, "--mdd", line_.mdd);
  run.outputs.obj_dir = given<std::filesystem::path>(*command_, "--obj-dir", line_.obj_dir);
  return run;
}

int FrameCommand::run(const GlobalOptions& global) const {
  const RunOptions run = validated();
  if (kind_ == Kind::replay) {
    return run_replay(global, run, line_.input,
                      given<std::filesystem::path>(*command_, "--keys", line_.keys_out));
  }
  return run_bake(global, run, line_.input);
}

}  // namespace pa::host
