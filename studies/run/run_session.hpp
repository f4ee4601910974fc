// What every executor does around its runs: register the study, find the runs still to do
// (resume, and this process's shard), claim them from the database in batches, count outcomes,
// and close the study. Shared by the thread and MPI runners.
//
// Claiming (docs/database.md, *Several processes on one study*): runs are claimed for this process
// in one transaction per batch, so another process running the same study on the same database
// gets other runs; a run another live process holds is left to it and looked at again once
// everything else is done (taken over if its process died, dropped if it ended). Batches start at
// the number of workers and double while runs finish within a fraction of a second (up to 4096),
// so trivial runs cost one transaction per thousands of runs and long runs are never hoarded.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <vector>

#include "db/writer.hpp"
#include "studies/run/runner.hpp"

namespace beamride::studies {

// A run this process claimed and is to execute.
struct Task {
  const RunSpec* spec = nullptr;
  std::int64_t run_id = 0;
};

class RunSession {
 public:
  // workers: how many runs execute at once (the first batch's size).
  RunSession(db::Writer& writer, const Study& study, const RunOptions& options, std::size_t workers);
  std::int64_t study_id() const { return study_id_; }
  // The next run to execute, claimed for this process; nothing when every run of this session is
  // done (or stop is set). With wait, a run held by another live process is waited for (polled
  // every half second); without, next returns nothing while only such runs remain.
  std::optional<Task> next(bool wait = true);
  bool finished() const;                  // nothing left to claim or wait for
  void count(const std::string& status);  // complete | failed | interrupted; thread-safe
  RunSummary summary() const;
  // Releases the runs claimed and never started ('interrupted'), counts the runs never run as
  // interrupted, records the study's status and waits for the writer.
  RunSummary close();

 private:
  void claim(std::vector<const RunSpec*> specs);

  db::Writer& writer_;
  const Study& study_;
  const std::atomic<bool>* stop_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::int64_t study_id_ = 0;
  std::map<std::string, db::RunState> seen_;  // the runs' rows when the session started
  std::vector<const RunSpec*> todo_;          // not complete when the session started
  std::size_t cursor_ = 0;                    // todo_[cursor_..] not claimed yet
  std::deque<Task> ready_;                    // claimed, not started
  std::vector<const RunSpec*> waiting_;       // held by another live process
  std::chrono::steady_clock::time_point last_claim_{}, last_poll_{};
  std::size_t batch_, min_batch_;
  mutable std::mutex mutex_;
  RunSummary summary_;
};

// Shards (`--shard K/N`): run k belongs to shard K when the first 64 bits of its run key, which is
// a SHA-256 prefix, are K modulo N — a stable, even split that no completed run shifts.
bool in_shard(const std::string& run_key, const Shard& shard);

}  // namespace beamride::studies
