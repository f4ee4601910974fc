#include "studies/runner.hpp"

#include <fmt/core.h>

#include <chrono>
#include <mutex>

#include "db/database.hpp"
#include "db/writer.hpp"
#include "studies/executor.hpp"
#include "studies/run_recorder.hpp"

namespace beamride::studies {

RunSummary run_study(const Study& study, const RunOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  db::Writer writer(opt.db_path);
  WriterSink sink(writer);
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
  const std::string worker = db::host_name();
  auto job = [&](const RunSpec& spec) {
    RunOutcome out;
    try {
      const std::int64_t run_id = writer.begin_run(study_id, run_record(spec, study.file_sha256, worker));
      RunRecorder rec(sink, run_id, &stop);
      out = execute_run(*study.kind_impl, spec, rec, stop);
    } catch (const std::exception& e) {  // the writer itself failed: nothing more can be recorded
      out = {"failed", std::string("results database: ") + e.what(), 0};
    }
    {
      std::lock_guard lock(mutex);
      if (out.status == "complete") ++summary.complete;
      else if (out.status == "interrupted") ++summary.interrupted;
      else ++summary.failed;
    }
    progress.finished(spec, out.status, out.wall_s, out.error);
  };
  make_thread_executor(opt.jobs)->execute(todo, job, stop);
  progress.close();
  summary.interrupted += todo.size() - summary.complete - summary.failed - summary.interrupted;
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string status = summary.interrupted ? "interrupted" : summary.failed ? "failed" : "complete";
  writer.finish_study(study_id, status,
                      summary.failed ? fmt::format("{} of {} runs failed", summary.failed, summary.total) : "",
                      summary.wall_s);
  writer.flush();
  return summary;
}

}  // namespace beamride::studies
