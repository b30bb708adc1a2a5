// The three commands of docs/cli.md, separated from the argument parsing in main.cpp.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "frame_outputs.hpp"

namespace pa::host {

// Options every command shares.
struct GlobalOptions {
  std::optional<std::filesystem::path> plugin;  // --plugin; default: next to the executable
  bool quiet = false;                           // --quiet: no warnings, progress or summary
};

class Plugin;  // plugin_loader.hpp

// The plugin of --plugin (default: next to the executable); throws HostError with exit status 2
// naming the library and the reason when it cannot be used.
Plugin open_plugin(const GlobalOptions& global);

// Options of the frame-writing commands.
struct RunOptions {
  std::filesystem::path scene;
  double fps = 24.0;
  std::optional<std::string> animation;  // --animation index or name
  std::optional<std::string> frames;     // --frames A:B
  OutputPaths outputs;
};

// `pointanim info SCENE [STACK] [--json] [--fps N]`: prints the scene's counts and animations,
// and with a stack file (or a layer file) its layers: name, keys, weight keys, masked vertices,
// mute and solo.
int run_info(const GlobalOptions& global, const std::filesystem::path& scene,
             const std::optional<std::filesystem::path>& stack, double fps, bool json);

// `pointanim replay SCENE SESSION ...`: replays the session, writes the frames and --keys.
int run_replay(const GlobalOptions& global, const RunOptions& run,
               const std::filesystem::path& session,
               const std::optional<std::filesystem::path>& keys_out);

// `pointanim bake SCENE KEYS ...`: loads a saved layer and writes the frames.
int run_bake(const GlobalOptions& global, const RunOptions& run, const std::filesystem::path& keys);

// Prints the host's and (when it loads) the plugin's version.
int run_version(const GlobalOptions& global);

}  // namespace pa::host
