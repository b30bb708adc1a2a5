// The host's failure type: a message for stderr and the exit status it maps to.
#pragma once

#include <stdexcept>
#include <string>

namespace pa::host {

// Exit statuses of the command line (docs/cli.md).
inline constexpr int exit_ok = 0;
inline constexpr int exit_failure = 1;    // could not write an output, or an internal error
inline constexpr int exit_bad_input = 2;  // scene, session, keys, options, plugin

class HostError : public std::runtime_error {
 public:
  HostError(int exit_status, const std::string& message)
      : std::runtime_error(message), exit_status_(exit_status) {}
  int exit_status() const { return exit_status_; }

 private:
  int exit_status_;
};

}  // namespace pa::host
