#include "studies/runner.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <mutex>

#include "db/database.hpp"
#include "db/writer.hpp"
#include "studies/executor.hpp"

namespace beamride::studies {

using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Buffers a run's rows and hands them to the writer in batches; metrics go with finish_run so
// that 'complete' lands in the same transaction as the run's last results.
class RunRecorder final : public Recorder {
 public:
  RunRecorder(db::Writer& w, std::int64_t run_id, const std::atomic<bool>* stop)
      : writer_(w), run_id_(run_id), stop_(stop) {}

  void metric(const std::string& name, double value) override { metrics_.push_back({name, value, std::nullopt}); }
  void text_metric(const std::string& name, const std::string& value) override {
    metrics_.push_back({name, std::nullopt, value});
  }
  void evaluation(const db::EvaluationRow& row) override {
    evaluations_.push_back(row);
    if (evaluations_.size() >= kBatch) writer_.add_evaluations(run_id_, std::exchange(evaluations_, {}));
  }
  void trajectory(const db::TrajectoryRow& row) override {
    trajectory_.push_back(row);
    if (trajectory_.size() >= kBatch) writer_.add_trajectory(run_id_, std::exchange(trajectory_, {}));
  }
  void series(const std::string& name, std::int64_t i, double t, double value) override {
    series_.push_back({name, i, t, value});
    if (series_.size() >= kBatch) writer_.add_series(run_id_, std::exchange(series_, {}));
  }
  void artifact(const db::ArtifactRow& row) override { artifacts_.push_back(row); }
  bool stop_requested() const override { return stop_ && stop_->load(); }

  void finish(const std::string& status, const std::string& error, double wall_s) {
    if (status == "complete") {
      if (!evaluations_.empty()) writer_.add_evaluations(run_id_, std::move(evaluations_));
      if (!trajectory_.empty()) writer_.add_trajectory(run_id_, std::move(trajectory_));
      if (!series_.empty()) writer_.add_series(run_id_, std::move(series_));
      for (auto& a : artifacts_) writer_.add_artifact(run_id_, std::move(a));
    } else {
      metrics_.clear();  // a failed run keeps what it streamed, for diagnosis, but no metrics
    }
    writer_.finish_run(run_id_, status, error, wall_s, std::move(metrics_));
  }

 private:
  static constexpr std::size_t kBatch = 2000;
  db::Writer& writer_;
  std::int64_t run_id_;
  const std::atomic<bool>* stop_;
  std::vector<db::MetricRow> metrics_;
  std::vector<db::EvaluationRow> evaluations_;
  std::vector<db::TrajectoryRow> trajectory_;
  std::vector<db::SeriesRow> series_;
  std::vector<db::ArtifactRow> artifacts_;
};

std::vector<db::ParamRow> param_rows(const RunSpec& spec) {
  std::vector<db::ParamRow> rows;
  for (const auto& [name, value] : spec.params.items()) {
    db::ParamRow r;
    r.name = name;
    r.in_matrix = spec.matrix.contains(name);
    if (value.is_number()) r.value = value.get<double>();
    else if (value.is_boolean()) r.value = value.get<bool>() ? 1.0 : 0.0;
    else if (value.is_string()) r.text = value.get<std::string>();
    else r.text = value.dump();
    rows.push_back(std::move(r));
  }
  return rows;
}

std::string run_label(const RunSpec& r) {
  std::string s = r.variant.empty() ? "" : r.variant + " ";
  for (const auto& [k, v] : r.matrix.items()) s += k + "=" + v.dump() + " ";
  return s + "seed=" + std::to_string(r.seed);
}

class Progress {
 public:
  Progress(ProgressMode mode, std::size_t total, std::size_t skipped) : total_(total), done_(skipped) {
    if (mode == ProgressMode::automatic) mode = isatty(fileno(stderr)) ? ProgressMode::bar : ProgressMode::plain;
    mode_ = mode;
    if (mode_ == ProgressMode::plain)
      fmt::print(stderr, "{} runs, {} already complete, {} to run\n", total, skipped, total - skipped);
    draw("");
  }
  void finished(const RunSpec& r, const std::string& status, double wall_s, const std::string& error) {
    std::lock_guard lock(mutex_);
    ++done_;
    if (mode_ == ProgressMode::plain) {
      fmt::print(stderr, "[{}/{}] {} {} ({:.2f} s){}\n", done_, total_, status, run_label(r), wall_s,
                 error.empty() ? "" : ": " + error);
    } else if (mode_ == ProgressMode::bar) {
      if (status != "complete") fmt::print(stderr, "\r\033[K{} {}: {}\n", status, run_label(r), error);
      draw(run_label(r));
    }
  }
  void close() {
    if (mode_ == ProgressMode::bar) fmt::print(stderr, "\n");
  }

 private:
  void draw(const std::string& last) {
    if (mode_ != ProgressMode::bar) return;
    const int width = 30;
    const int filled = total_ ? static_cast<int>(width * done_ / total_) : width;
    fmt::print(stderr, "\r\033[K[{}{}] {}/{} {}", std::string(filled, '#'), std::string(width - filled, '.'), done_,
               total_, last.substr(0, 40));
    std::fflush(stderr);
  }
  ProgressMode mode_;
  std::size_t total_, done_;
  std::mutex mutex_;
};

}  // namespace

RunSummary run_study(const Study& study, const RunOptions& opt) {
  const auto t0 = Clock::now();
  db::Writer writer(opt.db_path);
  const std::int64_t study_id = writer.open_study(
      {study.name, study.kind, study.description, study.source_path, study.file_sha256, study.definition.dump()},
      opt.fresh);
  const auto statuses = writer.run_statuses(study_id);

  RunSummary summary;
  summary.total = study.runs.size();
  std::vector<const RunSpec*> todo;
  for (const auto& r : study.runs) {
    auto it = statuses.find(r.run_key);
    if (it != statuses.end() && it->second == "complete") ++summary.skipped;
    else todo.push_back(&r);
  }

  Progress progress(opt.progress, summary.total, summary.skipped);
  std::mutex mutex;
  static const std::atomic<bool> never{false};
  const std::atomic<bool>& stop = opt.stop ? *opt.stop : never;
  auto job = [&](const RunSpec& spec) {
    const auto start = Clock::now();
    std::string status = "complete", error;
    try {
      const std::int64_t run_id = writer.begin_run(
          study_id, {spec.run_key, static_cast<std::int64_t>(spec.index), spec.variant, spec.seed, spec.params.dump(),
                     param_rows(spec), study.file_sha256, db::host_name()});
      RunRecorder rec(writer, run_id, &stop);
      try {
        if (stop.load()) throw Interrupted();
        study.kind_impl->execute(spec, rec);
        if (stop.load()) throw Interrupted();
      } catch (const Interrupted&) {
        status = "interrupted";
        error = "interrupted by the user";
      } catch (const std::exception& e) {
        status = "failed";
        error = e.what();
      }
      rec.finish(status, error, seconds_since(start));
    } catch (const std::exception& e) {  // the writer itself failed: nothing more can be recorded
      status = "failed";
      error = std::string("results database: ") + e.what();
    }
    {
      std::lock_guard lock(mutex);
      if (status == "complete") ++summary.complete;
      else if (status == "interrupted") ++summary.interrupted;
      else ++summary.failed;
    }
    progress.finished(spec, status, seconds_since(start), error);
  };
  make_thread_executor(opt.jobs)->execute(todo, job, stop);
  progress.close();
  summary.interrupted += todo.size() - summary.complete - summary.failed - summary.interrupted;
  summary.wall_s = seconds_since(t0);
  const std::string status = summary.interrupted ? "interrupted" : summary.failed ? "failed" : "complete";
  writer.finish_study(study_id, status,
                      summary.failed ? fmt::format("{} of {} runs failed", summary.failed, summary.total) : "",
                      summary.wall_s);
  writer.flush();
  return summary;
}

}  // namespace beamride::studies
