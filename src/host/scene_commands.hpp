// `info`, `replay` and `bake` in the shape of every command (command.hpp): their options, their
// checks, and a call of run_info / run_replay / run_bake (commands.hpp).
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "command.hpp"

namespace pa::host {

// `pointanim info SCENE [STACK] [--json] [--fps N]`.
class InfoCommand final : public Command {
 public:
  explicit InfoCommand(CLI::App& app);
  bool parsed() const override { return command_->parsed(); }
  int run(const GlobalOptions& global) const override;

 private:
  CLI::App* command_ = nullptr;
  std::string scene_;
  std::string stack_;
  double fps_ = 24.0;
  bool json_ = false;
};

// The command line replay and bake share: the scene, the frame range, the outputs.
struct FrameCommandLine {
  std::string scene, input;  // input: the session (replay) or the layer file (bake)
  std::string animation, frames, pc2, mdd, obj_dir, keys_out;
  double fps = 24.0;
};

// `pointanim replay SCENE SESSION ...` (replay) and `pointanim bake SCENE KEYS ...` (bake).
class FrameCommand final : public Command {
 public:
  enum class Kind { replay, bake };
  FrameCommand(CLI::App& app, Kind kind);
  bool parsed() const override { return command_->parsed(); }
  int run(const GlobalOptions& global) const override;

 private:
  // The parsed options as run_replay / run_bake take them; throws HostError for a bad --fps.
  RunOptions validated() const;

  Kind kind_;
  CLI::App* command_ = nullptr;
  FrameCommandLine line_;
};

}  // namespace pa::host
