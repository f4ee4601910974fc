// The runner's services for expensive evaluations on one machine (studies/contract/evaluation_services.hpp):
// the evaluation cache over the single DB writer, with the claims that keep concurrent runs from
// computing the same key twice, and a pool of threads for a kind's tasks.
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <set>
#include <string>

#include "db/writer.hpp"
#include "studies/contract/kind.hpp"

namespace beamride::studies {

// The cache for every run of one `beamride run`: lookups and entries go through the writer's queue
// (so a lookup sees every entry stored before it); claims live in this process.
class LocalEvaluationCache final : public EvaluationCache {
 public:
  explicit LocalEvaluationCache(db::Writer& writer);
  std::string code_version() const override;
  Lookup lookup(const std::string& key, bool with_series) override;
  Lookup wait(const std::string& key, bool with_series) override;
  std::int64_t store(const db::CachedEvaluation& entry) override;
  void release(const std::string& key) override;

  // The steps of lookup, for rank 0 of an MPI run (which must never block): claim key unless it
  // is claimed; read an entry.
  bool try_claim(const std::string& key);
  std::optional<db::CachedEvaluation> find(const std::string& key, bool with_series);

 private:
  db::Writer& writer_;
  std::mutex mutex_;
  std::condition_variable released_;
  std::set<std::string> claimed_;
};

// How a run's cores are shared between evaluations and flow-solver threads (docs/pulse_design.md): a batch
// of n tasks on a pool of `cores` runs w = min(n, cores) at once, each with cores / w solver threads
// (the remainder to the first ones), so that all of the run's cores stay busy whether the batch is
// one evaluation or forty.
unsigned concurrent_tasks(std::size_t tasks, unsigned cores);
unsigned solver_threads(std::size_t slot, std::size_t concurrent, unsigned cores);

// Runs a batch on up to `cores` threads of this process.
class ThreadTaskPool final : public TaskPool {
 public:
  ThreadTaskPool(unsigned cores, const std::atomic<bool>& stop) : cores_(cores ? cores : 1), stop_(stop) {}
  unsigned width() const override { return cores_; }
  void run(const StudyKind& kind, const std::vector<nlohmann::json>& tasks,
           const std::function<void(std::size_t, const nlohmann::json&)>& done) override;

 private:
  unsigned cores_;
  const std::atomic<bool>& stop_;
};

// A task run by the kind, an exception turned into {"task_error": message}.
nlohmann::json run_task_safely(const StudyKind& kind, const nlohmann::json& task, unsigned threads,
                               const std::function<bool()>& stop);

}  // namespace beamride::studies
