// Progress of a study run on stderr: a bar on a terminal, plain lines otherwise, or nothing.
#pragma once

#include <chrono>
#include <mutex>
#include <string>

#include "studies/contract/kind.hpp"

namespace beamride::studies {

enum class ProgressMode { automatic, bar, plain, none };

class Progress {
 public:
  Progress(ProgressMode mode, std::size_t total, std::size_t skipped);
  void finished(const RunSpec& r, const std::string& status, double wall_s, const std::string& error);
  void close();

 private:
  void draw(const std::string& last);
  ProgressMode mode_;
  std::size_t total_, done_;
  std::chrono::steady_clock::time_point last_draw_{};
  std::mutex mutex_;
};

}  // namespace beamride::studies
