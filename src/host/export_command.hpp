// `pointanim export SCENE STACK --gltf OUT.glb [--animation I|NAME ...] [--tolerance D]
// [--fps N] [--json]`: the stack as glTF morph targets through the plugin's pa_export_gltf
// (docs/export.md, docs/cli.md).
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "command.hpp"

namespace pa::host {

// Registers the `export` subcommand on `app` and runs it when it was the parsed command.
class ExportCommand final : public Command {
 public:
  explicit ExportCommand(CLI::App& app);
  ExportCommand(const ExportCommand&) = delete;
  ExportCommand& operator=(const ExportCommand&) = delete;

  bool parsed() const override { return command_->parsed(); }
  // Runs the command; returns the exit status (throws HostError / io::InputError on failure).
  int run(const GlobalOptions& global) const override;

 private:
  CLI::App* command_ = nullptr;
  std::string scene_, stack_, output_;
  std::vector<std::string> animations_;
  double tolerance_ = -1.0;  // negative: the plugin's default
  double fps_ = 24.0;
  bool json_ = false;
};

}  // namespace pa::host
