// beamride run: a study's runs executed by an executor, results streamed to the single DB
// writer; complete runs are skipped (resume), failed or interrupted ones rerun.
#pragma once

#include <atomic>
#include <functional>
#include <string>

#include "studies/study.hpp"

namespace beamride::studies {

enum class ProgressMode { automatic, bar, plain, none };

struct RunOptions {
  std::string db_path = "results.db";
  unsigned jobs = 1;
  bool fresh = false;  // delete the study's previous runs first
  ProgressMode progress = ProgressMode::automatic;
  const std::atomic<bool>* stop = nullptr;  // set by the SIGINT handler
};

struct RunSummary {
  std::size_t total = 0, skipped = 0, complete = 0, failed = 0, interrupted = 0;
  double wall_s = 0;
};

RunSummary run_study(const Study& study, const RunOptions& options);

}  // namespace beamride::studies
