#include "studies/run/run_recorder.hpp"

#include <chrono>

namespace beamride::studies {

void WriterSink::add_evaluations(std::int64_t run, db::EvaluationBatch rows) {
  w_.add_evaluations(run, std::move(rows));
}
void WriterSink::add_trajectory(std::int64_t run, std::vector<db::TrajectoryRow> rows) {
  w_.add_trajectory(run, std::move(rows));
}
void WriterSink::add_series(std::int64_t run, std::vector<db::SeriesRow> rows) {
  w_.add_series(run, std::move(rows));
}
void WriterSink::add_artifact(std::int64_t run, db::ArtifactRow row) {
  w_.add_artifact(run, std::move(row));
}
void WriterSink::finish_run(std::int64_t run, const std::string& status, const std::string& error,
                            double wall_s, std::vector<db::MetricRow> metrics) {
  if (!on_recorded) return w_.finish_run(run, status, error, wall_s, std::move(metrics));
  w_.finish_run(run, status, error, wall_s, std::move(metrics),
                // a copy: the writer's thread may call it after this sink is gone
                [told = on_recorded, run, status, error, wall_s](bool recorded) {
                  told(run, status, error, wall_s, recorded);
                });
}

void RunRecorder::check(db::Quantity::Type type, const std::string& name) {
  if (!kind_) return;
  auto& known = declared_[static_cast<int>(type)];
  if (known.count(name)) return;
  if (!kind_->quantities().find(type, name))
    throw std::logic_error("study kind " + kind_->name() + " records " +
                           (type == db::Quantity::Type::series ? "series" : db::to_string(type) + " metric") +
                           " '" + name + "', which it does not declare (StudyKind::quantities)");
  known.insert(name);
}

void RunRecorder::metric(const std::string& name, double value) {
  check(db::Quantity::Type::number, name);
  metrics_.push_back({name, value, std::nullopt});
}
void RunRecorder::text_metric(const std::string& name, const std::string& value) {
  check(db::Quantity::Type::text, name);
  metrics_.push_back({name, std::nullopt, value});
}
void RunRecorder::evaluation(const db::EvaluationRow& row) {
  if (evaluations_.empty()) evaluations_.reserve(kBatch, row.x.size());
  evaluations_.add(row);
  if (evaluations_.size() >= kBatch) sink_.add_evaluations(run_id_, std::exchange(evaluations_, {}));
}
void RunRecorder::trajectory(const db::TrajectoryRow& row) {
  trajectory_.push_back(row);
  if (trajectory_.size() >= kBatch) sink_.add_trajectory(run_id_, std::exchange(trajectory_, {}));
}
void RunRecorder::series(const std::string& name, std::int64_t i, double t, double value) {
  if (series_.empty() || series_.back().name != name) check(db::Quantity::Type::series, name);
  series_.push_back({name, i, t, value});
  if (series_.size() >= kBatch) sink_.add_series(run_id_, std::exchange(series_, {}));
}
void RunRecorder::artifact(const db::ArtifactRow& row) {
  artifacts_.push_back(row);
}

void RunRecorder::finish(const std::string& status, const std::string& error, double wall_s) {
  if (status == "complete") {
    if (!evaluations_.empty()) sink_.add_evaluations(run_id_, std::exchange(evaluations_, {}));
    if (!trajectory_.empty()) sink_.add_trajectory(run_id_, std::move(trajectory_));
    if (!series_.empty()) sink_.add_series(run_id_, std::move(series_));
    for (auto& a : artifacts_) sink_.add_artifact(run_id_, std::move(a));
  } else {
    metrics_.clear();  // a failed run keeps what it streamed, for diagnosis, but no metrics
  }
  sink_.finish_run(run_id_, status, error, wall_s, std::move(metrics_));
}

RunOutcome execute_run(const StudyKind& kind, const RunSpec& spec, RunRecorder& rec,
                       const std::atomic<bool>& stop) {
  const auto start = std::chrono::steady_clock::now();
  RunOutcome out{"complete", "", 0};
  rec.enforce(kind);
  try {
    if (stop.load()) throw Interrupted();
    kind.execute(spec, rec);
    if (stop.load()) throw Interrupted();
  } catch (const Interrupted&) {
    out = {"interrupted", "interrupted (SIGINT or SIGTERM)", 0};
  } catch (const std::exception& e) {
    out = {"failed", e.what(), 0};
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  rec.finish(out.status, out.error, out.wall_s);
  return out;
}

db::RunRecord run_record(const RunSpec& spec, const std::string& study_sha256, const std::string& worker) {
  db::RunRecord r{spec.run_key,       static_cast<std::int64_t>(spec.index),
                  spec.variant,       spec.seed,
                  spec.params.dump(), {},
                  study_sha256,       worker};
  for (const auto& [name, value] : spec.params.items()) {
    db::ParamRow p;
    p.name = name;
    p.in_matrix = spec.matrix.contains(name);
    if (value.is_number())
      p.value = value.get<double>();
    else if (value.is_boolean())
      p.value = value.get<bool>() ? 1.0 : 0.0;
    else if (value.is_string())
      p.text = value.get<std::string>();
    else
      p.text = value.dump();
    r.param_rows.push_back(std::move(p));
  }
  return r;
}

std::string run_label(const RunSpec& r) {
  std::string s = r.variant.empty() ? "" : r.variant + " ";
  for (const auto& [k, v] : r.matrix.items()) s += k + "=" + v.dump() + " ";
  return s + "seed=" + std::to_string(r.seed);
}

}  // namespace beamride::studies
