#include "studies/kinds/pulse_design/design_evaluator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace beamride::studies {

using nlohmann::json;

DesignEvaluator::DesignEvaluator(const StudyKind& kind, const RunSpec& spec, Recorder& recorder,
                                 std::string cache_kind, bool read_cache, unsigned max_parallel)
    : kind_(kind),
      spec_(spec),
      rec_(recorder),
      cache_(recorder.evaluation_cache()),
      pool_(recorder.task_pool()),
      cache_kind_(std::move(cache_kind)),
      code_version_(cache_ ? cache_->code_version() : ""),
      read_cache_(read_cache),
      max_parallel_(max_parallel) {}

std::string DesignEvaluator::key(const DesignPoint& p) const {
  return cache_key(cache_kind_, p.inputs, code_version_);
}

PointResult DesignEvaluator::from_entry(const db::CachedEvaluation& e) const {
  PointResult r;
  r.ok = e.status == "ok";
  r.message = e.message;
  r.values = e.values;
  r.series = e.series;
  r.entry_id = e.id;
  r.compute_wall_s = e.wall_s;
  // Recorded by an earlier attempt of this very run (killed, then resumed): a replay.
  r.source =
      e.study == spec_.study && e.run_key == spec_.run_key ? ResultSource::replay : ResultSource::cache;
  return r;
}

PointResult DesignEvaluator::from_task(const json& t) const {
  PointResult r;
  if (t.contains("task_error")) {
    r.message = "evaluation failed: " + t.at("task_error").get<std::string>();
    return r;
  }
  r.ok = t.at("status") == "ok";
  r.message = t.value("message", "");
  auto number = [](const json& v) {
    return v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
  };
  if (const auto values = t.find("values"); values != t.end())
    for (const auto& [name, v] : values->items()) r.values[name] = number(v);
  if (const auto series = t.find("series"); series != t.end())
    for (const auto& s : *series)
      r.series.push_back(
          {s.at(0).get<std::string>(), s.at(1).get<std::int64_t>(), number(s.at(2)), number(s.at(3))});
  r.compute_wall_s = t.value("wall_s", 0.0);
  return r;
}

void DesignEvaluator::compute(const std::vector<std::size_t>& pending, const std::vector<std::string>& keys,
                              const std::vector<DesignPoint>& points,
                              std::map<std::string, PointResult>& out) {
  if (pending.empty()) return;
  std::vector<bool> finished(pending.size(), false);
  bool interrupted = false;
  auto done = [&](std::size_t j, const json& t) {
    finished[j] = true;
    const std::string& k = keys[pending[j]];
    if (t.contains("interrupted")) {
      interrupted = true;
      if (cache_) cache_->release(k);
      return;
    }
    PointResult r = from_task(t);
    if (cache_ && !t.contains("task_error")) {
      db::CachedEvaluation e;
      e.key = k;
      e.kind = cache_kind_;
      e.inputs = points[pending[j]].inputs.dump();
      e.code_version = code_version_;
      e.status = r.ok ? "ok" : "failed";
      e.message = r.message;
      e.wall_s = r.compute_wall_s;
      e.study = spec_.study;
      e.run_key = spec_.run_key;
      e.values = r.values;
      e.series = r.series;
      r.entry_id = cache_->store(e);
      r.series.clear();  // the cache has it (with_series)
    } else if (cache_) {
      cache_->release(k);  // not a result of the point (an unexpected error): not recorded
    }
    ++computed_;
    compute_wall_s_ += r.compute_wall_s;
    memo_[k] = r;
    out[k] = std::move(r);
  };
  try {
    // At most max_parallel at once: the batch in chunks (each chunk's tasks share the pool's cores).
    const std::size_t chunk = max_parallel_ ? max_parallel_ : pending.size();
    for (std::size_t first = 0; first < pending.size(); first += chunk) {
      const std::size_t last = std::min(pending.size(), first + chunk);
      std::vector<json> tasks;
      for (std::size_t j = first; j < last; ++j) tasks.push_back(points[pending[j]].task);
      auto chunk_done = [&](std::size_t j, const json& t) { done(first + j, t); };
      if (pool_) {
        pool_->run(kind_, tasks, chunk_done);
      } else {
        const auto stop = [this] { return rec_.stop_requested(); };
        for (std::size_t j = 0; j < tasks.size(); ++j) {
          json t;
          try {
            t = kind_.run_task(tasks[j], 0, stop);
          } catch (const std::exception& e) {
            t = {{"task_error", e.what()}};
          }
          chunk_done(j, t);
        }
      }
      if (interrupted || rec_.stop_requested()) break;
    }
  } catch (...) {
    for (std::size_t j = 0; j < pending.size(); ++j)
      if (!finished[j] && cache_) cache_->release(keys[pending[j]]);
    throw;
  }
  for (std::size_t j = 0; j < pending.size(); ++j)
    if (!finished[j]) {
      interrupted = true;
      if (cache_) cache_->release(keys[pending[j]]);
    }
  if (interrupted) throw Interrupted();
}

std::vector<PointResult> DesignEvaluator::evaluate(const std::vector<DesignPoint>& points) {
  if (rec_.stop_requested()) throw Interrupted();
  std::vector<std::string> keys;
  for (const auto& p : points) keys.push_back(key(p));
  std::map<std::string, PointResult> found;
  std::set<std::string> pending;
  std::vector<std::size_t> claimed, busy;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::string& k = keys[i];
    if (found.count(k) || pending.count(k)) continue;  // the same point twice in the batch
    if (auto m = memo_.find(k); m != memo_.end()) {
      found[k] = m->second;
      found[k].source = ResultSource::cache;
      continue;
    }
    pending.insert(k);
    if (!cache_) {
      claimed.push_back(i);
      continue;
    }
    EvaluationCache::Lookup l = cache_->lookup(k, false);
    if (!read_cache_) {
      // cache: false computes every point, except those this very run recorded before it was killed:
      // a resumed run replays them (docs/pulse_design.md), as with the cache.
      if (l.state == EvaluationCache::State::hit && from_entry(*l.entry).source == ResultSource::replay) {
        found[k] = from_entry(*l.entry);
        memo_[k] = found[k];
        pending.erase(k);
      } else {
        claimed.push_back(i);
      }
      continue;
    }
    if (l.state == EvaluationCache::State::hit) {
      found[k] = from_entry(*l.entry);
      memo_[k] = found[k];
      pending.erase(k);
    } else if (l.state == EvaluationCache::State::claimed) {
      claimed.push_back(i);
    } else {
      busy.push_back(i);
    }
  }
  compute(claimed, keys, points, found);  // on an exception it releases its claims (busy ones are not held)
  // Points another run was computing: wait for them now that this run holds no claim.
  for (std::size_t i : busy) {
    EvaluationCache::Lookup l = cache_->wait(keys[i], false);
    if (l.state == EvaluationCache::State::hit) {
      found[keys[i]] = from_entry(*l.entry);
      memo_[keys[i]] = found[keys[i]];
    } else {
      compute({i}, keys, points, found);  // its holder gave it up
    }
  }
  std::vector<PointResult> out;
  std::set<std::string> first;
  for (std::size_t i = 0; i < points.size(); ++i) {
    PointResult r = found.at(keys[i]);
    const bool repeat = !first.insert(keys[i]).second;
    if (repeat) r.source = ResultSource::cache;  // the batch's second copy of a point
    if (r.source == ResultSource::cache) ++hits_;
    if (r.source == ResultSource::replay) ++replayed_, ++hits_;
    out.push_back(std::move(r));
  }
  return out;
}

PointResult DesignEvaluator::with_series(const DesignPoint& point) {
  const std::string k = key(point);
  if (cache_) {
    EvaluationCache::Lookup l = cache_->wait(k, true);
    if (l.state == EvaluationCache::State::hit) return from_entry(*l.entry);
    cache_->release(k);
  }
  auto m = memo_.find(k);
  if (m == memo_.end()) throw std::logic_error("design point not evaluated before");
  return m->second;
}

}  // namespace beamride::studies
