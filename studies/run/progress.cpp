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

CommitProgress::CommitProgress(Progress& progress) : shared_(std::make_shared<Shared>()) {
  shared_->progress = &progress;
}

CommitProgress::~CommitProgress() {
  std::lock_guard lock(shared_->mutex);
  shared_->progress = nullptr;
}

void CommitProgress::expect(std::int64_t run, const RunSpec& spec) {
  std::lock_guard lock(shared_->mutex);
  shared_->specs[run] = &spec;
}

void CommitProgress::finished_now(std::int64_t run, const std::string& status, double wall_s,
                                  const std::string& error) {
  std::lock_guard lock(shared_->mutex);
  const auto it = shared_->specs.find(run);
  if (it == shared_->specs.end()) return;
  const RunSpec& spec = *it->second;
  shared_->specs.erase(it);
  if (shared_->progress) shared_->progress->finished(spec, status, wall_s, error);
}

CommitProgress::Callback CommitProgress::callback() const {
  return [shared = shared_](std::int64_t run, const std::string& status, const std::string& error,
                            double wall_s, bool recorded) {
    std::lock_guard lock(shared->mutex);
    const auto it = shared->specs.find(run);
    if (!shared->progress || it == shared->specs.end()) return;
    const RunSpec& spec = *it->second;
    shared->specs.erase(it);
    if (recorded)
      shared->progress->finished(spec, status, wall_s, error);
    else
      shared->progress->finished(spec, "failed", wall_s, "its results could not be written to the database");
  };
}

}  // namespace beamride::studies
