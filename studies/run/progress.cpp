#include "studies/run/progress.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <cstdio>

#include "studies/run/run_recorder.hpp"

namespace beamride::studies {

Progress::Progress(ProgressMode mode, std::size_t total, std::size_t skipped)
    : total_(total), done_(skipped) {
  if (mode == ProgressMode::automatic)
    mode = isatty(fileno(stderr)) ? ProgressMode::bar : ProgressMode::plain;
  mode_ = mode;
  if (mode_ == ProgressMode::plain)
    fmt::print(stderr, "{} runs, {} already complete, {} to run\n", total, skipped, total - skipped);
  draw("");
}

void Progress::finished(const RunSpec& r, const std::string& status, double wall_s,
                        const std::string& error) {
  std::lock_guard lock(mutex_);
  ++done_;
  if (mode_ == ProgressMode::plain) {
    fmt::print(stderr, "[{}/{}] {} {} ({:.2f} s){}\n", done_, total_, status, run_label(r), wall_s,
               error.empty() ? "" : ": " + error);
  } else if (mode_ == ProgressMode::bar) {
    if (status != "complete") fmt::print(stderr, "\r\033[K{} {}: {}\n", status, run_label(r), error);
    // Redrawn at most ten times a second: a trivial study finishes thousands of runs a second.
    const auto now = std::chrono::steady_clock::now();
    if (status != "complete" || done_ == total_ || now - last_draw_ > std::chrono::milliseconds(100)) {
      last_draw_ = now;
      draw(run_label(r));
    }
  }
}

void Progress::close() {
  if (mode_ == ProgressMode::bar) fmt::print(stderr, "\n");
}

void Progress::draw(const std::string& last) {
  if (mode_ != ProgressMode::bar) return;
  const int width = 30;
  const int filled = total_ ? static_cast<int>(width * done_ / total_) : width;
  fmt::print(stderr, "\r\033[K[{}{}] {}/{} {}", std::string(filled, '#'), std::string(width - filled, '.'),
             done_, total_, last.substr(0, 40));
  std::fflush(stderr);
}

}  // namespace beamride::studies
