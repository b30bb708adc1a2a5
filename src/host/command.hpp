// The one shape of every `pointanim` command: it registers its subcommand and options on the
// CLI11 app when constructed, says whether it was the one parsed, and runs (validating its options
// first). main.cpp holds a table of them.
#pragma once

#include "commands.hpp"

namespace pa::host {

class Command {
 public:
  virtual ~Command() = default;
  // Whether the command line named this command.
  virtual bool parsed() const = 0;
  // Validates the options (HostError with exit_bad_input when they are wrong), runs, and
  // returns the exit status; throws HostError / io::InputError like every command.
  virtual int run(const GlobalOptions& global) const = 0;
};

}  // namespace pa::host
