// beamride run: a study's runs executed by an executor, results streamed to the single DB
// writer; complete runs are skipped (resume), failed or interrupted ones rerun.
#pragma once

#include <atomic>
#include <functional>
#include <string>

#include "db/writer.hpp"
#include "studies/contract/evaluation_services.hpp"
#include "studies/files/study.hpp"
#include "studies/run/progress.hpp"

namespace beamride::studies {

// `--shard K/N`: this process runs the runs of slice K (0 <= K < N) of the study; N = 1 is all.
struct Shard {
  unsigned index = 0, count = 1;
};

struct RunOptions {
  std::string db_path = "results.db";
  unsigned jobs = 1;
  // Cores the study may use (0 = this machine's): a run's expensive evaluations get
  // cores / min(jobs, runs to do) of them (studies/run/local_services.hpp).
  unsigned cores = 0;
  bool fresh = false;  // delete the study's previous runs first
  Shard shard;
  ProgressMode progress = ProgressMode::automatic;
  const std::atomic<bool>* stop = nullptr;  // set by the SIGINT handler
  db::WriterOptions writer;                 // lease and heartbeat
  // A pool every run shares instead of a ThreadTaskPool of its share of the cores (rank 0 of an
  // MPI run of a kind that starts tasks: the worker ranks run them). Not owned.
  TaskPool* task_pool = nullptr;
};

struct RunSummary {
  std::size_t total = 0;                                  // runs of the study (of this shard)
  std::size_t skipped = 0;                                // complete when the session started
  std::size_t complete = 0, failed = 0, interrupted = 0;  // by this process
  std::size_t elsewhere = 0;  // finished meanwhile by another process sharing the study
  std::size_t lost = 0;       // taken over by another process while this one had stalled
  double wall_s = 0;
};

// Runs the study on this machine with opt.jobs worker threads.
RunSummary run_study(const Study& study, const RunOptions& options);

// Runs the study over MPI ranks (docs/architecture.md#parallel-and-distributed-runs): rank 0 opens the
// database, schedules runs dynamically and is the only writer; ranks 1… execute runs and send their rows
// back. Every rank calls it; only rank 0's summary is meaningful. Requires an MPI build and at least 2 ranks.
RunSummary run_study_mpi(const Study& study, const RunOptions& options);
bool mpi_available();  // built with MPI
int mpi_world_size();  // 1 when not launched by mpirun (or MPI not built)
int mpi_rank();

}  // namespace beamride::studies
