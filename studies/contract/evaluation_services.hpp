// What the runner offers a kind whose evaluations are expensive (docs/pulse_design.md): the
// results database's evaluation cache, read and written without touching SQLite, and a pool that
// runs independent evaluations at once on threads or MPI ranks. A kind finds them through its
// Recorder (Recorder::evaluation_cache, Recorder::task_pool); both may be absent (nullptr), and
// the kind then computes everything itself, one evaluation at a time.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "db/records.hpp"

namespace beamride::studies {

class StudyKind;

// The evaluation cache (table evaluation_cache): results by key, shared by every run of every
// study of the database. A key is the SHA-256 of the canonical JSON {kind, inputs, code_version}
// (cache_key), so a changed input or another build of beamride is a miss.
//
// One computation per key: lookup() of a key nobody holds claims it for the caller, who computes
// it and then store()s it or release()s it; a concurrent lookup of a claimed key answers busy, and
// wait() blocks until the holder is done. A caller waits only while holding no claim of its own
// (look everything up, compute the claimed keys, then wait for the busy ones), so two runs that
// want each other's points cannot deadlock.
class EvaluationCache {
 public:
  enum class State { hit, claimed, busy };
  struct Lookup {
    State state = State::claimed;
    std::optional<db::CachedEvaluation> entry;  // with hit
  };
  virtual ~EvaluationCache() = default;
  // Tool version and git commit of this binary, part of every key.
  virtual std::string code_version() const = 0;
  virtual Lookup lookup(const std::string& key, bool with_series) = 0;
  // As lookup, but while the key is busy it waits: the answer is hit or claimed.
  virtual Lookup wait(const std::string& key, bool with_series) = 0;
  // Records an entry whose key the caller claimed (committed when it returns) and releases the
  // claim; returns the entry's id.
  virtual std::int64_t store(const db::CachedEvaluation& entry) = 0;
  // Gives up a claim without a result (an interrupted computation).
  virtual void release(const std::string& key) = 0;
};

// SHA-256 hex of the canonical JSON {"kind": kind, "inputs": inputs, "code_version": code_version}.
std::string cache_key(const std::string& kind, const nlohmann::json& inputs, const std::string& code_version);

// Runs independent tasks of a kind at once: a task is JSON that the kind's run_task() turns into a
// result (so that it can travel to another MPI rank). The pool gives each task its share of the
// cores as flow-solver threads (docs/pulse_design.md, "Parallel evaluations").
class TaskPool {
 public:
  virtual ~TaskPool() = default;
  // Tasks that can run at once: threads of this process, or MPI ranks.
  virtual unsigned width() const = 0;
  // Runs every task; done(i, result) is called on the calling thread as task i ends, in any order.
  // A task that throws gives the result {"task_error": message}. Returns when all have ended.
  virtual void run(const StudyKind& kind, const std::vector<nlohmann::json>& tasks,
                   const std::function<void(std::size_t, const nlohmann::json&)>& done) = 0;
};

}  // namespace beamride::studies
