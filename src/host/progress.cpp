// The terminal progress bar.
#include "progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace pa::host {

namespace {
constexpr auto delay_before_showing = std::chrono::seconds(1);
constexpr auto redraw_interval = std::chrono::milliseconds(100);
constexpr int bar_width = 30;
}  // namespace

bool stderr_is_terminal() {
  return ::isatty(STDERR_FILENO) == 1;
}

Progress::Progress(std::string label, uint64_t total, bool enabled)
    : label_(std::move(label)),
      total_(total),
      active_(enabled && total > 0 && stderr_is_terminal()),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() {
  finish();
}

void Progress::advance() {
  ++done_;
  if (!active_)
    return;
  const auto now = std::chrono::steady_clock::now();
  if (now - start_ < delay_before_showing)
    return;
  if (drawn_ && now - last_draw_ < redraw_interval && done_ < total_)
    return;
  last_draw_ = now;
  draw();
}

void Progress::draw() {
  const uint64_t shown = done_ < total_ ? done_ : total_;
  const int filled = static_cast<int>(bar_width * shown / total_);
  std::string bar(static_cast<size_t>(filled), '#');
  bar.append(static_cast<size_t>(bar_width - filled), '.');
  std::fprintf(stderr, "\r%s [%s] %llu/%llu", label_.c_str(), bar.c_str(),
               static_cast<unsigned long long>(shown), static_cast<unsigned long long>(total_));
  std::fflush(stderr);
  drawn_ = true;
}

void Progress::finish() {
  if (drawn_) {
    // Erase the line so that later messages start clean.
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
    drawn_ = false;
  }
  active_ = false;
}

}  // namespace pa::host
