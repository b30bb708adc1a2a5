// `pointanim`: the reference host's command line (docs/cli.md). A table of commands (command.hpp)
// registered on CLI11; runs the parsed one, and turns every failure into one message on stderr and
// an exit status.
#include <exception>
#include <iostream>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <pointanim/io.hpp>

#include "bench_command.hpp"
#include "commands.hpp"
#include "export_command.hpp"
#include "frames_report_command.hpp"
#include "host_error.hpp"
#include "render_command.hpp"
#include "scene_commands.hpp"
#include "transfer_command.hpp"

namespace {

using pa::host::exit_bad_input;
using pa::host::exit_failure;
using pa::host::HostError;

// Every command, in the order --help lists them; each registers its own subcommand.
using CommandList = std::vector<std::unique_ptr<pa::host::Command>>;
CommandList make_commands(CLI::App& app) {
  using pa::host::FrameCommand;
  CommandList commands;
  commands.push_back(std::make_unique<pa::host::InfoCommand>(app));
  commands.push_back(std::make_unique<FrameCommand>(app, FrameCommand::Kind::replay));
  commands.push_back(std::make_unique<FrameCommand>(app, FrameCommand::Kind::bake));
  commands.push_back(std::make_unique<pa::host::TransferCommand>(app));
  commands.push_back(std::make_unique<pa::host::RenderCommand>(app));
  commands.push_back(std::make_unique<pa::host::BenchCommand>(app));
  commands.push_back(std::make_unique<pa::host::FramesReportCommand>(app));
  commands.push_back(std::make_unique<pa::host::ExportCommand>(app));
  return commands;
}

int run(int argc, char** argv) {
  CLI::App app{"pointanim: the Point Animation reference host", "pointanim"};
  pa::host::GlobalOptions global;
  std::string plugin;
  bool version = false;
  app.add_option("--plugin", plugin, "libpointanim.so to load (default: next to pointanim)");
  app.add_flag("--quiet,-q", global.quiet, "no warnings, progress bar or summary");
  app.add_flag("--version", version, "print the host's and the plugin's version");
  app.require_subcommand(0, 1);
  app.fallthrough();
  const CommandList commands = make_commands(app);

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

  if (!plugin.empty())
    global.plugin = plugin;
  if (version)
    return pa::host::run_version(global);
  for (const auto& command : commands) {
    if (command->parsed())
      return command->run(global);
  }
  throw HostError(exit_bad_input,
                  "a command is required: info, replay, bake, render, bench, transfer, "
                  "frames-report or export (see --help)");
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
