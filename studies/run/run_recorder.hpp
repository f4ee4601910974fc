// What the runner gives a study kind to record into: the rows go to a ResultSink, which is the
// DB writer on one machine and an MPI channel to rank 0 on many.
#pragma once

#include <atomic>
#include <string>
#include <unordered_set>
#include <vector>

#include "db/writer.hpp"
#include "studies/contract/kind.hpp"

namespace beamride::studies {

class ResultSink {
 public:
  virtual ~ResultSink() = default;
  virtual void add_evaluations(std::int64_t run_id, db::EvaluationBatch rows) = 0;
  virtual void add_trajectory(std::int64_t run_id, std::vector<db::TrajectoryRow> rows) = 0;
  virtual void add_series(std::int64_t run_id, std::vector<db::SeriesRow> rows) = 0;
  virtual void add_artifact(std::int64_t run_id, db::ArtifactRow row) = 0;
  virtual void finish_run(std::int64_t run_id, const std::string& status, const std::string& error,
                          double wall_s, std::vector<db::MetricRow> metrics) = 0;
};

class WriterSink final : public ResultSink {
 public:
  explicit WriterSink(db::Writer& w) : w_(w) {}
  void add_evaluations(std::int64_t run, db::EvaluationBatch rows) override;
  void add_trajectory(std::int64_t run, std::vector<db::TrajectoryRow> rows) override;
  void add_series(std::int64_t run, std::vector<db::SeriesRow> rows) override;
  void add_artifact(std::int64_t run, db::ArtifactRow row) override;
  void finish_run(std::int64_t run, const std::string& status, const std::string& error, double wall_s,
                  std::vector<db::MetricRow> metrics) override;
  // Told, from the writer's thread, of each finished run once its status is committed (recorded
  // true) or its transaction failed (false): progress reports a run only as it is in the file.
  std::function<void(std::int64_t run, const std::string& status, const std::string& error, double wall_s,
                     bool recorded)>
      on_recorded;

 private:
  db::Writer& w_;
};

// Buffers a run's rows and hands them to the sink in batches; metrics go with finish_run so that
// 'complete' lands in the same transaction as the run's last results.
class RunRecorder final : public Recorder {
 public:
  RunRecorder(ResultSink& sink, std::int64_t run_id, const std::atomic<bool>* stop)
      : sink_(sink), run_id_(run_id), stop_(stop) {}
  void metric(const std::string& name, double value) override;
  void text_metric(const std::string& name, const std::string& value) override;
  void evaluation(const db::EvaluationRow& row) override;
  void trajectory(const db::TrajectoryRow& row) override;
  void series(const std::string& name, std::int64_t i, double t, double value) override;
  void artifact(const db::ArtifactRow& row) override;
  bool stop_requested() const override { return stop_ && stop_->load(); }
  EvaluationCache* evaluation_cache() override { return cache_; }
  TaskPool* task_pool() override { return pool_; }
  // The services the runner offers this run (none by default).
  void set_services(EvaluationCache* cache, TaskPool* pool) {
    cache_ = cache;
    pool_ = pool;
  }
  void finish(const std::string& status, const std::string& error, double wall_s);
  // The kind whose run this records: from then on a metric or series name it does not declare
  // (StudyKind::quantities) throws std::logic_error naming the kind and the name, which fails the run.
  void enforce(const StudyKind& kind) { kind_ = &kind; }

 private:
  void check(db::Quantity::Type type, const std::string& name);
  // Rows handed to the sink at a time: big enough that the writer's transactions and the MPI
  // messages are few, small enough that a killed run loses little.
  static constexpr std::size_t kBatch = 8192;
  ResultSink& sink_;
  std::int64_t run_id_;
  const std::atomic<bool>* stop_;
  EvaluationCache* cache_ = nullptr;
  TaskPool* pool_ = nullptr;
  const StudyKind* kind_ = nullptr;
  std::unordered_set<std::string> declared_[3];  // names found declared, by db::Quantity::Type
  std::vector<db::MetricRow> metrics_;
  db::EvaluationBatch evaluations_;
  std::vector<db::TrajectoryRow> trajectory_;
  std::vector<db::SeriesRow> series_;
  std::vector<db::ArtifactRow> artifacts_;
};

struct RunOutcome {
  std::string status;  // complete | failed | interrupted
  std::string error;
  double wall_s = 0;
};

// Executes one run of a kind into its recorder and finishes it; never throws for a failing run.
RunOutcome execute_run(const StudyKind& kind, const RunSpec& spec, RunRecorder& recorder,
                       const std::atomic<bool>& stop);

// The DB record of a run about to start.
db::RunRecord run_record(const RunSpec& spec, const std::string& study_sha256, const std::string& worker);
std::string run_label(const RunSpec& spec);

}  // namespace beamride::studies
