// `pointanim transfer OLD_SCENE NEW_SCENE LAYER -o NEW_LAYER [--tolerance D]`: maps a layer made
// on one version of a model onto another (docs/cli.md, docs/reliability.md) through the plugin's
// pa_layer_transfer.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "command.hpp"

namespace pa::host {

// Registers the `transfer` subcommand on `app` and runs it when it was the parsed command.
class TransferCommand final : public Command {
 public:
  explicit TransferCommand(CLI::App& app);
  TransferCommand(const TransferCommand&) = delete;
  TransferCommand& operator=(const TransferCommand&) = delete;

  bool parsed() const override { return command_->parsed(); }
  // Runs the command; returns the exit status (throws HostError / io::InputError on failure).
  int run(const GlobalOptions& global) const override;

 private:
  CLI::App* command_ = nullptr;
  std::string old_scene_, new_scene_, layer_, output_;
  double tolerance_ = -1.0;  // negative: the plugin's default
};

}  // namespace pa::host
