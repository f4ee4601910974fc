#include "studies/run/runner.hpp"

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "db/database.hpp"
#include "studies/files/file_cache.hpp"
#include "studies/run/executor.hpp"
#include "studies/run/local_services.hpp"
#include "studies/run/run_recorder.hpp"
#include "studies/run/run_session.hpp"

namespace beamride::studies {

RunSummary run_study(const Study& study, const RunOptions& opt) {
  const FileScope files;  // the files the study names are read once for all its runs
  db::Writer writer(opt.db_path, opt.writer);
  WriterSink sink(writer);
  const unsigned jobs = std::max(1u, opt.jobs);
  RunSession session(writer, study, opt, jobs);
  const RunSummary start = session.summary();
  Progress progress(opt.progress, start.total, start.skipped);
  static const std::atomic<bool> never{false};
  const std::atomic<bool>& stop = opt.stop ? *opt.stop : never;
  // Expensive evaluations: one cache for all runs; each run's tasks share its part of the cores.
  LocalEvaluationCache cache(writer);
  const unsigned cores = opt.cores ? opt.cores : std::max(1u, std::thread::hardware_concurrency());
  const std::size_t at_once =
      std::max<std::size_t>(1, std::min<std::size_t>(jobs, start.total - start.skipped));
  const unsigned run_cores = std::max(1u, static_cast<unsigned>(cores / at_once));
  CommitProgress told(progress);  // progress tells of a run once the writer has committed it
  sink.on_recorded = told.callback();
  auto job = [&](const Task& task) {
    told.expect(task.run_id, *task.spec);
    RunOutcome out;
    bool handed_over = false;  // finish_run queued: on_recorded reports the run
    try {
      RunRecorder rec(sink, task.run_id, &stop);
      std::optional<ThreadTaskPool> own;  // unless the runs share opt.task_pool
      if (!opt.task_pool) own.emplace(run_cores, stop);
      rec.set_services(&cache, opt.task_pool ? opt.task_pool : &*own);
      out = execute_run(*study.kind_impl, *task.spec, rec, stop);
      handed_over = true;
    } catch (const std::exception& e) {  // the writer itself failed: nothing more can be recorded
      out = {"failed", std::string("results database: ") + e.what(), 0};
    }
    session.count(out.status);
    if (!handed_over) told.finished_now(task.run_id, out.status, out.wall_s, out.error);
  };
  make_thread_executor(jobs)->execute([&] { return session.next(); }, job);
  try {
    writer.flush();                  // the last runs' commits, so that progress has told of every run
  } catch (const std::exception&) {  // the writer failed: session.close() reports it
  }
  progress.close();
  return session.close();
}

}  // namespace beamride::studies
