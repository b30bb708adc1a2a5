// `pointanim frames-report SCENE [--animation I|NAME] [--fps N] [--json]`: per joint region, how
// far unit offsets keyed at the clip's first frame turn away from the skeleton's rotation (flip)
// and between consecutive frames (jump), with the plugin's own frames (docs/cli.md).
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "command.hpp"

namespace pa::host {

// Registers the `frames-report` subcommand on `app` and runs it when it was the parsed command.
class FramesReportCommand final : public Command {
 public:
  explicit FramesReportCommand(CLI::App& app);
  FramesReportCommand(const FramesReportCommand&) = delete;
  FramesReportCommand& operator=(const FramesReportCommand&) = delete;

  bool parsed() const override { return command_->parsed(); }
  // Measures and prints the report (one JSON object with --json); throws HostError /
  // io::InputError like the other commands (bad scenes and options are exit status 2).
  int run(const GlobalOptions& global) const override;

 private:
  CLI::App* command_ = nullptr;
  std::string scene_;
  std::string animation_;  // empty: animation 0
  double fps_ = 24.0;
  bool json_ = false;
};

}  // namespace pa::host
