// `pointanim render`: pictures of what a layer does (docs/render.md), the host's own Embree and
// stb code (pa::render) on positions it gets from the plugin through the ABI.
#pragma once

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "command.hpp"

namespace pa::host {

// The command line of `render`, filled by CLI11.
struct RenderOptions {
  std::string scene;
  std::string input;  // click session or layer file (detected by its "format"); may be empty
  std::string out;
  std::string frames;     // --frames A:B: the range trails and the framing default cover
  std::string sheet;      // --frames-sheet A:B:STEP
  std::string trail_out;  // --trail-out PATH.svg|.png
  std::string axes;       // --frames-axes V1,V2,...
  std::string animation;
  std::string layer;  // --layer NAME: the heat map shows this layer's offset alone
  int64_t frame = 0;
  int64_t trail_vertex = 0;
  int64_t width = 0, height = 0;
  double fps = 24.0;
  double zoom = 1.0;
  bool compare = false;
  bool heat = false;
};

// Registers the `render` subcommand on `app` and runs it when it was the parsed command.
class RenderCommand final : public Command {
 public:
  explicit RenderCommand(CLI::App& app);
  RenderCommand(const RenderCommand&) = delete;
  RenderCommand& operator=(const RenderCommand&) = delete;

  bool parsed() const override { return command_->parsed(); }
  // Renders and writes the pictures; throws HostError / io::InputError like the other commands.
  int run(const GlobalOptions& global) const override;

 private:
  CLI::App* command_ = nullptr;
  RenderOptions options_;
};

}  // namespace pa::host
