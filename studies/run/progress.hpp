// Progress of a study run on stderr: a bar on a terminal, plain lines otherwise, or nothing.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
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

// Tells a Progress of a run once the writer has committed its status, so that a run whose last
// transaction fails (a full disk) is reported failed, never complete. The writer's thread may still
// be telling when the runner unwinds: what the callback uses is shared with it, and the destructor
// cuts the callback off from the Progress first. Both runners (threads and MPI) use it.
class CommitProgress {
 public:
  using Callback = std::function<void(std::int64_t run, const std::string& status, const std::string& error,
                                      double wall_s, bool recorded)>;
  explicit CommitProgress(Progress& progress);
  ~CommitProgress();
  CommitProgress(const CommitProgress&) = delete;
  CommitProgress& operator=(const CommitProgress&) = delete;

  void expect(std::int64_t run, const RunSpec& spec);  // the run's outcome will be told by callback()
  // The run's outcome is told now, not by the writer (it never reached the writer).
  void finished_now(std::int64_t run, const std::string& status, double wall_s, const std::string& error);
  // For the writer's thread: tells of an expected run once, "failed" when its commit failed.
  Callback callback() const;

 private:
  struct Shared {
    std::mutex mutex;
    std::map<std::int64_t, const RunSpec*> specs;
    Progress* progress = nullptr;
  };
  std::shared_ptr<Shared> shared_;
};

}  // namespace beamride::studies
