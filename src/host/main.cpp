// `pointanim`: the reference host's command line (docs/cli.md). Parses the arguments with CLI11,
// runs one command, and turns every failure into one message on stderr and an exit status.
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <new>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <pointanim/io.hpp>

#include "bench_command.hpp"
#include "commands.hpp"
#include "frames_report_command.hpp"
#include "host_error.hpp"
#include "render_command.hpp"
#include "transfer_command.hpp"

namespace {

using pa::host::exit_bad_input;
using pa::host::exit_failure;
using pa::host::HostError;

// --fps must be a positive finite number (frame f is at time f / fps).
void check_fps(double fps) {
  if (!std::isfinite(fps) || fps <= 0.0) {
    char text[64];
    std::snprintf(text, sizeof text, "%g", fps);
    throw HostError(exit_bad_input, std::string("--fps ") + text + ": must be a positive number");
  }
}

struct CommandLine {
  pa::host::GlobalOptions global;
  std::string plugin;
  bool version = false;

  pa::host::RunOptions run;
  std::string animation, frames, pc2, mdd, obj_dir, keys_out;
  std::string session, keys_in;
  bool json = false;
};

// The options replay and bake share, bound to `line`.
void add_run_options(CLI::App& command, CommandLine& line, bool replay) {
  command.add_option("--pc2", line.pc2, "write the displayed mesh of every frame as a PC2 cache");
  command.add_option("--mdd", line.mdd, "write it as an MDD cache (big-endian)");
  command.add_option("--obj-dir", line.obj_dir, "write one OBJ per frame (frame_NNNN.obj) here");
  if (replay)
    command.add_option("--keys", line.keys_out, "save the layer file here");
  command.add_option("--frames", line.frames, "frame range A:B (default: the whole animation)");
  command.add_option("--fps", line.run.fps, "frames per second: frame f is at time f/fps")
      ->default_val(24.0);
  command.add_option("--animation", line.animation, "animation index or name (default 0)");
}

template <class T>
std::optional<T> given(const CLI::App& command, const char* option, const std::string& value) {
  if (command.count(option) == 0)
    return std::nullopt;
  return T(value);
}

int run(int argc, char** argv) {
  CLI::App app{"pointanim: the Point Animation reference host", "pointanim"};
  CommandLine line;
  app.add_option("--plugin", line.plugin, "libpointanim.so to load (default: next to pointanim)");
  app.add_flag("--quiet,-q", line.global.quiet, "no warnings, progress bar or summary");
  app.add_flag("--version", line.version, "print the host's and the plugin's version");
  app.require_subcommand(0, 1);
  app.fallthrough();

  CLI::App* info = app.add_subcommand("info", "vertices, triangles, joints and animations");
  info->add_option("scene", line.run.scene, "glTF (.gltf/.glb) or OBJ scene")->required();
  info->add_flag("--json", line.json, "print JSON for scripts");
  info->add_option("--fps", line.run.fps, "frames per second for the frame counts")
      ->default_val(24.0);

  CLI::App* replay = app.add_subcommand("replay", "replay a click session and write the frames");
  replay->add_option("scene", line.run.scene, "glTF (.gltf/.glb) or OBJ scene")->required();
  replay->add_option("session", line.session, "click session (pointanim-session v1)")->required();
  add_run_options(*replay, line, true);

  CLI::App* bake = app.add_subcommand("bake", "evaluate a saved layer over the frame range");
  bake->add_option("scene", line.run.scene, "glTF (.gltf/.glb) or OBJ scene")->required();
  bake->add_option("keys", line.keys_in, "layer file (from replay --keys)")->required();
  add_run_options(*bake, line, false);
  const pa::host::TransferCommand transfer(app);

  const pa::host::RenderCommand render(app);
  const pa::host::BenchCommand bench(app);
  const pa::host::FramesReportCommand frames_report(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "pointanim: error: " << e.what() << "\n(pointanim --help lists the commands)\n";
    return exit_bad_input;
  }

  if (!line.plugin.empty())
    line.global.plugin = line.plugin;
  if (line.version)
    return pa::host::run_version(line.global);
  if (transfer.parsed())
    return transfer.run(line.global);

  if (render.parsed())
    return render.run(line.global);
  if (bench.parsed())
    return bench.run(line.global);
  if (frames_report.parsed())
    return frames_report.run(line.global);

  check_fps(line.run.fps);
  if (info->parsed())
    return pa::host::run_info(line.run.scene, line.run.fps, line.json);

  CLI::App* command = replay->parsed() ? replay : bake->parsed() ? bake : nullptr;
  if (command == nullptr) {
    throw HostError(exit_bad_input,
                    "a command is required: info, replay, bake, render, bench, transfer or "
                    "frames-report (see --help)");
  }
  line.run.animation = given<std::string>(*command, "--animation", line.animation);
  line.run.frames = given<std::string>(*command, "--frames", line.frames);
  line.run.outputs.pc2 = given<std::filesystem::path>(*command, "--pc2", line.pc2);
  line.run.outputs.mdd = given<std::filesystem::path>(*command, "--mdd", line.mdd);
  line.run.outputs.obj_dir = given<std::filesystem::path>(*command, "--obj-dir", line.obj_dir);
  if (command == replay) {
    return pa::host::run_replay(line.global, line.run, line.session,
                                given<std::filesystem::path>(*command, "--keys", line.keys_out));
  }
  return pa::host::run_bake(line.global, line.run, line.keys_in);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const HostError& e) {
    std::cerr << "pointanim: error: " << e.what() << '\n';
    return e.exit_status();
  } catch (const pa::io::InputError& e) {
    std::cerr << "pointanim: error: " << e.what() << '\n';
    return exit_bad_input;
  } catch (const std::bad_alloc&) {
    std::cerr << "pointanim: error: out of memory\n";
    return exit_failure;
  } catch (const std::exception& e) {
    // Output files that cannot be written and other failures that are not the input's fault.
    std::cerr << "pointanim: error: " << e.what() << '\n';
    return exit_failure;
  }
}
