// `pointanim bench`: what one frame of a layer costs on a scene's own animation, measured through
// the C ABI exactly as a host pays it (docs/performance.md).
#pragma once

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "command.hpp"

namespace pa::host {

// The command line of `bench`, filled by CLI11.
struct BenchOptions {
  std::string scene;
  std::string frames;     // --frames A:B (default: the animation's range)
  std::string animation;  // --animation index or name
  double fps = 24.0;
  int64_t relax = -1;   // --relax N (default: the layer's own default)
  double edited = 1.0;  // --edited FRACTION of the vertices in each synthetic layer (0: no keys)
  int64_t layers = 1;   // --layers K synthetic layers, their regions centred apart
  int64_t threads = 0;  // --threads N (0: every CPU)
  int64_t passes = 1;   // --passes N: times the frame range is replayed
  bool json = false;
};

// Registers the `bench` subcommand on `app` and runs it when it was the parsed command.
class BenchCommand final : public Command {
 public:
  explicit BenchCommand(CLI::App& app);
  BenchCommand(const BenchCommand&) = delete;
  BenchCommand& operator=(const BenchCommand&) = delete;

  bool parsed() const override { return command_->parsed(); }
  // Runs the measurements and prints them (one JSON object with --json); throws HostError /
  // io::InputError like the other commands (bad options and scenes are exit status 2).
  int run(const GlobalOptions& global) const override;

 private:
  CLI::App* command_ = nullptr;
  BenchOptions options_;
};

}  // namespace pa::host
