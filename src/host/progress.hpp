// A progress bar on stderr, only when stderr is a terminal and only once a run has taken more
// than a second (short runs and redirected output never see it).
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace pa::host {

class Progress {
 public:
  // `enabled` false (e.g. --quiet) silences it; it is also silent when stderr is not a tty.
  Progress(std::string label, uint64_t total, bool enabled);
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  ~Progress();

  // One more unit done.
  void advance();
  // Clears the bar's line if it was ever drawn.
  void finish();

 private:
  void draw();

  std::string label_;
  uint64_t total_;
  uint64_t done_ = 0;
  bool active_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

// True when stderr is a terminal.
bool stderr_is_terminal();

}  // namespace pa::host
