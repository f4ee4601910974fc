// Evaluations of design points that cost seconds to minutes each (docs/pulse_design.md): each
// point is looked up in the evaluation cache first (a hit costs nothing and says where it came
// from), the points nobody has computed yet are claimed and computed at once on the runner's task
// pool, and every result is recorded in the cache as soon as it is known — so a killed run loses
// only the evaluations in flight, and its rerun replays the others.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "studies/contract/kind.hpp"

namespace beamride::studies {

// A point: what its result depends on (the cache key's inputs) and the task that computes it.
struct DesignPoint {
  nlohmann::json inputs;
  nlohmann::json task;
};

enum class ResultSource { computed, cache, replay };

struct PointResult {
  bool ok = false;
  std::string message;  // why it failed
  std::map<std::string, double> values;
  std::vector<db::CachedEvaluation::Sample> series;  // only from with_series()
  std::int64_t entry_id = 0;                         // its evaluation_cache row (0: no cache)
  ResultSource source = ResultSource::computed;
  double compute_wall_s = 0;  // what computing it took (here or where it was recorded)
};

class DesignEvaluator {
 public:
  // cache_kind: the `kind` of the cache entries (what is computed, e.g. "coupled_pulse").
  // read_cache: false computes every point (and still records it). max_parallel: tasks at once at
  // most (0 = the pool's width).
  DesignEvaluator(const StudyKind& kind, const RunSpec& spec, Recorder& recorder, std::string cache_kind,
                  bool read_cache, unsigned max_parallel);

  // The results in the order of points. Throws Interrupted when the run is stopped.
  std::vector<PointResult> evaluate(const std::vector<DesignPoint>& points);
  // A point evaluated before, with its series (from the cache, or from this run's memory).
  PointResult with_series(const DesignPoint& point);

  std::uint64_t computed() const { return computed_; }
  std::uint64_t cache_hits() const { return hits_; }
  std::uint64_t replayed() const { return replayed_; }
  double compute_wall_s() const { return compute_wall_s_; }
  std::string key(const DesignPoint& point) const;

 private:
  PointResult from_entry(const db::CachedEvaluation& e) const;
  PointResult from_task(const nlohmann::json& result) const;
  // Computes the claimed keys of `pending` (indices into keys/points) on the pool; results to out.
  void compute(const std::vector<std::size_t>& pending, const std::vector<std::string>& keys,
               const std::vector<DesignPoint>& points, std::map<std::string, PointResult>& out);

  const StudyKind& kind_;
  const RunSpec& spec_;
  Recorder& rec_;
  EvaluationCache* cache_;
  TaskPool* pool_;
  std::string cache_kind_, code_version_;
  bool read_cache_;
  unsigned max_parallel_;
  std::map<std::string, PointResult> memo_;  // every result of this attempt, by key
  std::uint64_t computed_ = 0, hits_ = 0, replayed_ = 0;
  double compute_wall_s_ = 0;
};

}  // namespace beamride::studies
