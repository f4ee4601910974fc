// Distributed runs over MPI (docs/architecture.md#parallel-and-distributed-runs, docs/database.md). Rank 0
// owns the database (the single writer), claims runs as the thread runner does and hands them out one at a
// time as workers become free; workers execute runs and stream their rows back as JSON messages, so the
// database sees exactly what the thread executor would write. A kind whose runs start tasks (pulse_design) is
// scheduled the other way round: its runs execute on rank 0 and the workers run their tasks
// (MpiTaskPool below).
//
// A worker that dies takes the job down with it (MPI without fault tolerance: mpirun then sends
// SIGTERM to the other ranks, SIGKILL a moment later). Nothing completed is lost: a run is complete
// once rank 0 has its last message, and rank 0's writer commits within milliseconds. Rank 0 polls
// (it never blocks in MPI), so on SIGTERM or SIGINT it applies the messages that have arrived,
// records the runs still in flight 'interrupted' and commits before it exits; if it is killed
// outright they stay 'running' with a dead holder. Either way the next `beamride run` redoes them.
#include "studies/run/runner.hpp"

#include <cstdio>
#include <cstdlib>

#ifdef BEAMRIDE_WITH_MPI

#include <fmt/core.h>
#include <mpi.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "db/database.hpp"
#include "db/writer.hpp"
#include "studies/files/file_cache.hpp"
#include "studies/files/input_error.hpp"
#include "studies/run/local_services.hpp"
#include "studies/run/run_recorder.hpp"
#include "studies/run/run_session.hpp"

// Ipopt's sequential MUMPS (libdmumps_seq) exports its own do-nothing C functions MPI_Comm_rank, MPI_Init and
// MPI_Finalize that return "rank 0" and do nothing; loaded before libmpi, they shadow the real ones.
// The standard profiling names PMPI_* always reach the MPI library, so those calls use them.
#define BEAMRIDE_MPI_COMM_RANK PMPI_Comm_rank
#define BEAMRIDE_MPI_FINALIZE PMPI_Finalize

namespace beamride::studies {

using nlohmann::json;

namespace {

enum class Tag : int { task = 1, stop = 2, rows = 3, finish = 4, result = 5 };  // MPI message tags
Tag tag_of(const MPI_Status& st) {
  return static_cast<Tag>(st.MPI_TAG);
}

json number(double x) {
  return std::isfinite(x) ? json(x) : json(nullptr);
}
double number(const json& j) {
  return j.is_null() ? std::nan("") : j.get<double>();
}

json numbers(const std::vector<double>& v) {
  json out = json::array();
  for (double x : v) out.push_back(number(x));
  return out;
}
std::vector<double> numbers(const json& j) {
  std::vector<double> out;
  out.reserve(j.size());
  for (const auto& x : j) out.push_back(number(x));
  return out;
}

void send(int dest, Tag tag, const json& message) {
  const std::string text = message.dump();
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, dest, static_cast<int>(tag), MPI_COMM_WORLD);
}

// Worker side: a sink that sends everything to rank 0.
class MpiSink final : public ResultSink {
 public:
  void add_evaluations(std::int64_t run, db::EvaluationBatch b) override {
    json messages = json::array(), extras = json::array();
    for (const auto& m : b.messages) messages.push_back({m.row, m.value});
    for (const auto& e : b.extras) extras.push_back({e.row, e.name, number(e.value)});
    send(0, Tag::rows,
         {{"run", run},
          {"type", "evaluations"},
          {"rows",
           {{"seq", b.seq},
            {"pulse", b.pulse},
            {"f", numbers(b.f)},
            {"wall_s", numbers(b.wall_s)},
            {"status", b.status},
            {"status_names", b.status_names},
            {"messages", messages},
            {"x_begin", b.x_begin},
            {"x", numbers(b.x)},
            {"extras", extras}}}});
  }
  void add_trajectory(std::int64_t run, std::vector<db::TrajectoryRow> rows) override {
    json out = json::array();
    for (const auto& r : rows) {
      json o = {{"pulse", r.pulse}, {"evaluations", r.evaluations}};
      for (const auto& f : db::kTrajectoryColumns) o[f.name] = number(r.*f.value);
      out.push_back(std::move(o));
    }
    send(0, Tag::rows, {{"run", run}, {"type", "trajectory"}, {"rows", out}});
  }
  void add_series(std::int64_t run, std::vector<db::SeriesRow> rows) override {
    json out = json::array();
    for (const auto& r : rows) out.push_back({r.name, r.i, number(r.t), number(r.value)});
    send(0, Tag::rows, {{"run", run}, {"type", "series"}, {"rows", out}});
  }
  void add_artifact(std::int64_t run, db::ArtifactRow row) override {
    send(0, Tag::rows,
         {{"run", run},
          {"type", "artifact"},
          {"row",
           {{"name", row.name}, {"kind", row.kind}, {"path", row.path}, {"description", row.description}}}});
  }
  void finish_run(std::int64_t run, const std::string& status, const std::string& error, double wall_s,
                  std::vector<db::MetricRow> metrics) override {
    json m = json::array();
    for (const auto& r : metrics)
      m.push_back(
          {r.name, r.value ? number(*r.value) : json(nullptr), r.text ? json(*r.text) : json(nullptr)});
    send(0, Tag::finish,
         {{"run", run}, {"status", status}, {"error", error}, {"wall_s", wall_s}, {"metrics", m}});
  }
};

// Rank 0 side: applies a worker's message to the writer.
void apply_rows(db::Writer& w, const json& msg) {
  const std::int64_t run = msg.at("run").get<std::int64_t>();
  const std::string type = msg.at("type").get<std::string>();
  if (type == "evaluations") {
    const json& j = msg.at("rows");
    db::EvaluationBatch b;
    b.seq = j.at("seq").get<std::vector<std::int64_t>>();
    b.pulse = j.at("pulse").get<std::vector<std::int64_t>>();
    b.f = numbers(j.at("f"));
    b.wall_s = numbers(j.at("wall_s"));
    b.status = j.at("status").get<std::vector<std::uint16_t>>();
    b.status_names = j.at("status_names").get<std::vector<std::string>>();
    for (const auto& m : j.at("messages"))
      b.messages.push_back({m.at(0).get<std::uint32_t>(), m.at(1).get<std::string>()});
    b.x_begin = j.at("x_begin").get<std::vector<std::uint32_t>>();
    b.x = numbers(j.at("x"));
    for (const auto& e : j.at("extras"))
      b.extras.push_back({e.at(0).get<std::uint32_t>(), e.at(1).get<std::string>(), number(e.at(2))});
    w.add_evaluations(run, std::move(b));
  } else if (type == "trajectory") {
    std::vector<db::TrajectoryRow> rows;
    for (const auto& j : msg.at("rows")) {
      db::TrajectoryRow r;
      r.pulse = j.at("pulse").get<std::int64_t>();
      r.evaluations = j.at("evaluations").get<std::int64_t>();
      for (const auto& f : db::kTrajectoryColumns) r.*f.value = number(j.at(f.name));
      rows.push_back(r);
    }
    w.add_trajectory(run, std::move(rows));
  } else if (type == "series") {
    std::vector<db::SeriesRow> rows;
    for (const auto& j : msg.at("rows"))
      rows.push_back(
          {j.at(0).get<std::string>(), j.at(1).get<std::int64_t>(), number(j.at(2)), number(j.at(3))});
    w.add_series(run, std::move(rows));
  } else if (type == "artifact") {
    const auto& j = msg.at("row");
    w.add_artifact(run, {j.at("name"), j.at("kind"), j.at("path"), j.at("description")});
  }
}

// Receives the message st describes (probed before). The receive is polled, and given up when
// `abandon` says so: a large message is copied out of the sender's memory while it is received, and
// from a rank killed in the middle of it the receive never completes ("Read -1 … errno = 3" from
// OpenMPI), so rank 0 would miss the SIGTERM and leave its runs 'running'. Abandoned: nullopt, and
// the buffer is kept (deliberately never freed: MPI may still write into it).
std::optional<json> take(const MPI_Status& st, const std::function<bool()>& abandon) {
  int count = 0;
  MPI_Get_count(&st, MPI_CHAR, &count);
  auto text = std::make_unique<std::string>(static_cast<std::size_t>(count), '\0');
  MPI_Request request;
  MPI_Irecv(text->data(), count, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, &request);
  for (int done = 0;;) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) break;
    if (abandon && abandon()) {
      (void)text.release();
      return std::nullopt;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(20));
  }
  return text->empty() ? json() : json::parse(*text);
}

// The next message from any worker, without blocking: rank 0 must notice SIGTERM while it waits
// (`stopped`), also in the middle of a message.
std::optional<json> poll(MPI_Status& st, const std::function<bool()>& stopped) {
  int flag = 0;
  MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
  if (!flag) return std::nullopt;
  return take(st, stopped);
}

// The next message from source, whatever its tag (a worker waits for rank 0).
json receive(MPI_Status& st, int source) {
  MPI_Probe(source, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
  return *take(st, {});
}

// The grace rank 0 gives the job once it is torn down (SIGTERM from mpirun after a rank died, or
// Ctrl-C): 300 ms from when the stop is first seen, for what the live workers still send (they stop
// on the same signal), before it records the runs in flight interrupted and commits ahead of mpirun's
// SIGKILL.
class Grace {
 public:
  explicit Grace(const RunOptions& opt) : opt_(opt) {}
  bool started() {
    if (!end_ && opt_.stop && opt_.stop->load())
      end_ = std::chrono::steady_clock::now() + std::chrono::milliseconds(300);
    return end_.has_value();
  }
  bool over() { return started() && std::chrono::steady_clock::now() > *end_; }

 private:
  const RunOptions& opt_;
  std::optional<std::chrono::steady_clock::time_point> end_;
};

// Refused before any run went out (another definition of the study, a refused --fresh, a file that
// is not a results database): the workers, all waiting for their first message, are stopped and
// meet rank 0 at the barrier, so that the job ends with rank 0's error instead of hanging.
[[noreturn]] void stop_workers_and_rethrow(int size) {
  for (int w = 1; w < size; ++w) send(w, Tag::stop, json());  // empty: eager, never blocks
  MPI_Barrier(MPI_COMM_WORLD);
  throw;
}

RunSummary schedule(const Study& study, const RunOptions& opt, int size) {
  std::optional<db::Writer> opened;
  std::optional<RunSession> opened_session;
  try {
    opened.emplace(opt.db_path, opt.writer);
    opened_session.emplace(*opened, study, opt, static_cast<std::size_t>(size - 1));
  } catch (...) {
    stop_workers_and_rethrow(size);
  }
  db::Writer& writer = *opened;
  RunSession& session = *opened_session;
  const RunSummary start = session.summary();
  Progress progress(opt.progress, start.total, start.skipped);
  CommitProgress told(progress);  // progress tells of a run once the writer has committed it
  const CommitProgress::Callback tell = told.callback();
  struct InFlight {
    const RunSpec* spec;
    std::chrono::steady_clock::time_point started;
  };
  std::map<std::int64_t, InFlight> running;  // run_id -> run
  std::set<int> idle;                        // workers waiting for a run another process holds
  auto stop_requested = [&] { return opt.stop && opt.stop->load(); };
  auto dispatch = [&](int worker) {
    if (!stop_requested())
      if (const auto task = session.next(false)) {
        running[task->run_id] = {task->spec, std::chrono::steady_clock::now()};
        told.expect(task->run_id, *task->spec);
        writer.set_worker(task->run_id, db::host_name() + "/rank" + std::to_string(worker));
        send(worker, Tag::task, {{"index", task->spec->index}, {"run", task->run_id}});
        return;
      }
    if (session.finished() || stop_requested())
      send(worker, Tag::stop, json());
    else
      idle.insert(worker);
  };
  auto apply = [&](const MPI_Status& st, const json& msg) {
    if (tag_of(st) == Tag::rows) {
      apply_rows(writer, msg);
      return;
    }
    if (tag_of(st) != Tag::finish) return;
    const std::int64_t run = msg.at("run").get<std::int64_t>();
    std::vector<db::MetricRow> metrics;
    for (const auto& m : msg.at("metrics"))
      metrics.push_back(
          {m.at(0).get<std::string>(),
           m.at(1).is_null() ? std::nullopt : std::optional<double>(m.at(1).get<double>()),
           m.at(2).is_null() ? std::nullopt : std::optional<std::string>(m.at(2).get<std::string>())});
    const std::string status = msg.at("status").get<std::string>();
    const double wall_s = msg.at("wall_s").get<double>();
    const std::string error = msg.at("error").get<std::string>();
    writer.finish_run(
        run, status, error, wall_s, std::move(metrics),
        [tell, run, status, error, wall_s](bool recorded) { tell(run, status, error, wall_s, recorded); });
    const auto it = running.find(run);
    session.count(status);
    if (it != running.end()) running.erase(it);
    dispatch(st.MPI_SOURCE);
  };
  for (int w = 1; w < size; ++w) dispatch(w);
  Grace grace(opt);
  auto nap = std::chrono::microseconds(50);
  while (!running.empty() || !idle.empty()) {
    MPI_Status st;
    if (auto msg = poll(st, [&] { return grace.over(); })) {
      apply(st, *msg);
      nap = std::chrono::microseconds(50);
      continue;
    }
    if (grace.started()) {  // torn down: what arrives within the grace, then the rest interrupted
      while (!running.empty() && !grace.over()) {
        if (auto late = poll(st, [&] { return grace.over(); }))
          apply(st, *late);
        else
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      for (const auto& [run, f] : running) {
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - f.started).count();
        writer.finish_run(run, "interrupted", "the MPI job was stopped while the run was in flight", wall,
                          {});
        session.count("interrupted");
      }
      running.clear();
      for (int w : idle) send(w, Tag::stop, json());
      idle.clear();
      break;
    }
    if (!idle.empty()) {  // runs held by another process: ask again now and then
      for (int w : std::exchange(idle, {})) dispatch(w);
    }
    std::this_thread::sleep_for(nap);
    nap = std::min(nap * 2, std::chrono::microseconds(20000));
  }
  try {
    writer.flush();                  // the last runs' commits, so that progress has told of every run
  } catch (const std::exception&) {  // the writer failed: session.close() reports it
  }
  progress.close();
  return session.close();
}

void work(const Study& study, const RunOptions& opt) {
  static const std::atomic<bool> never{false};
  const std::atomic<bool>& stop = opt.stop ? *opt.stop : never;
  MpiSink sink;
  for (;;) {
    MPI_Status st;
    const json task = receive(st, 0);
    if (tag_of(st) == Tag::stop) return;
    const RunSpec& spec = study.runs.at(task.at("index").get<std::size_t>());
    RunRecorder rec(sink, task.at("run").get<std::int64_t>(), &stop);
    execute_run(*study.kind_impl, spec, rec, stop);
    if (stop.load()) return;  // the job is being torn down: no more tasks will come
  }
}

// Kinds that start tasks (pulse_design: one coupled pulse per evaluation). Their runs execute in
// threads of rank 0 — an optimizer between its evaluations costs next to nothing — and every task
// they hand to the pool (an evaluation, a batch of the GA's children, a finite-difference gradient)
// goes to an idle worker rank, one task per rank at a time, with --cores flow-solver threads. The
// evaluation cache stays on rank 0 (LocalEvaluationCache over the single writer), so no point is
// computed twice whichever rank asks. The runs' threads queue tasks and wait; rank 0's main thread,
// the only one that calls MPI (MPI_THREAD_FUNNELED), hands them out and delivers the results, which
// travel as JSON (doubles printed to round-trip), so a run gives what the thread pool gives, bitwise.
class MpiTaskPool final : public TaskPool {
 public:
  struct Mailbox {
    std::deque<std::pair<std::size_t, json>> results;
  };
  struct Queued {
    json task;
    std::size_t index = 0;
    std::shared_ptr<Mailbox> box;
  };

  explicit MpiTaskPool(unsigned workers) : workers_(workers) {}
  unsigned width() const override { return workers_; }

  void run(const StudyKind&, const std::vector<json>& tasks,
           const std::function<void(std::size_t, const json&)>& done) override {
    if (tasks.empty()) return;
    auto box = std::make_shared<Mailbox>();
    std::unique_lock lock(mutex_);
    for (std::size_t i = 0; i < tasks.size(); ++i) queue_.push_back({tasks[i], i, box});
    for (std::size_t received = 0; received < tasks.size(); ++received) {
      ready_.wait(lock, [&] { return !box->results.empty() || closed_; });
      if (box->results.empty()) break;  // torn down: the results still out never come
      auto [i, result] = std::move(box->results.front());
      box->results.pop_front();
      lock.unlock();
      try {
        done(i, result);
      } catch (...) {  // done failed (the writer): the batch's tasks not yet handed out are dropped
        lock.lock();
        drop(box);
        throw;
      }
      lock.lock();
    }
    drop(box);
  }

  // Main thread: the next task to hand out, if any.
  std::optional<Queued> take() {
    std::lock_guard lock(mutex_);
    if (queue_.empty()) return std::nullopt;
    Queued q = std::move(queue_.front());
    queue_.pop_front();
    return q;
  }
  // Main thread: a worker's result for a task take() gave.
  void deliver(const Queued& q, json result) {
    {
      std::lock_guard lock(mutex_);
      q.box->results.emplace_back(q.index, std::move(result));
    }
    ready_.notify_all();
  }
  // Main thread: no more results will come (the job is torn down); waiting runs return.
  void close() {
    {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    ready_.notify_all();
  }

 private:
  void drop(const std::shared_ptr<Mailbox>& box) {
    std::erase_if(queue_, [&](const Queued& q) { return q.box == box; });
  }

  unsigned workers_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<Queued> queue_;
  bool closed_ = false;
};

RunSummary schedule_tasks(const Study& study, const RunOptions& opt, int size) {
  MpiTaskPool pool(static_cast<unsigned>(size - 1));
  RunOptions local = opt;
  local.task_pool = &pool;
  std::atomic<bool> finished{false};
  RunSummary summary;
  std::exception_ptr error;
  std::thread runs([&] {
    try {
      summary = run_study(study, local);
    } catch (...) {
      error = std::current_exception();
    }
    finished.store(true);
  });
  std::vector<int> idle;
  for (int w = size - 1; w >= 1; --w) idle.push_back(w);
  std::map<int, MpiTaskPool::Queued> busy;  // rank -> its task
  // Tasks go out with MPI_Isend: a task over the eager limit (a few KiB; a pulse case can be) goes by
  // rendezvous, and a blocking send to a rank that has just died never returns, so rank 0 missed the
  // SIGTERM and left its run 'running' (1 in 9 kills of Mpi.PulseDesignWhoseWorkerDies… before).
  struct Outgoing {
    std::string text;
    MPI_Request request;
  };
  std::list<Outgoing> sends;
  auto sent = [&] {
    std::erase_if(sends, [](Outgoing& o) {
      int done = 0;
      MPI_Test(&o.request, &done, MPI_STATUS_IGNORE);
      return done != 0;
    });
  };
  Grace grace(opt);
  auto nap = std::chrono::microseconds(50);
  // Until the runs are done and, unless torn down, every task handed out has come back.
  while (!finished.load() || (!busy.empty() && !grace.started())) {
    bool progressed = false;
    while (!idle.empty() && !grace.started())
      if (auto q = pool.take()) {
        sends.push_back({json{{"task", q->task}}.dump(), MPI_REQUEST_NULL});
        MPI_Isend(sends.back().text.data(), static_cast<int>(sends.back().text.size()), MPI_CHAR, idle.back(),
                  static_cast<int>(Tag::task), MPI_COMM_WORLD, &sends.back().request);
        busy.emplace(idle.back(), std::move(*q));
        idle.pop_back();
        progressed = true;
      } else {
        break;
      }
    sent();
    MPI_Status st;
    if (auto msg = poll(st, [&] { return grace.over(); })) {
      if (auto it = busy.find(st.MPI_SOURCE); it != busy.end() && tag_of(st) == Tag::result) {
        pool.deliver(it->second, std::move(msg->at("result")));
        busy.erase(it);
        idle.push_back(st.MPI_SOURCE);
      }
      progressed = true;
    }
    // Torn down: the live workers stop their tasks and answer 'interrupted'; what has not come back
    // within the grace never will, and the runs waiting for it are let go.
    if (grace.over()) pool.close();
    if (progressed) {
      nap = std::chrono::microseconds(50);
    } else {
      std::this_thread::sleep_for(nap);
      nap = std::min(nap * 2, std::chrono::microseconds(20000));
    }
  }
  runs.join();
  if (!grace.started())  // every task came back, so every send has completed
    while (!sends.empty()) sent();
  else  // torn down: a send to a dead rank may never complete, and MPI may read its buffer till the end
    new std::list<Outgoing>(std::move(sends));    // kept (deliberately never freed)
  for (int w : idle) send(w, Tag::stop, json());  // empty: eager, never blocks
  if (error) {
    // Every task came back and every worker is stopped: they wait at the barrier (a torn-down job
    // does not meet again).
    if (!grace.started()) MPI_Barrier(MPI_COMM_WORLD);
    std::rethrow_exception(error);
  }
  return summary;
}

void serve_tasks(const Study& study, const RunOptions& opt) {
  const unsigned threads = opt.cores ? opt.cores : std::max(1u, std::thread::hardware_concurrency());
  const auto stop = [&] { return opt.stop && opt.stop->load(); };
  for (;;) {
    MPI_Status st;
    const json msg = receive(st, 0);
    if (tag_of(st) == Tag::stop) return;
    send(0, Tag::result, {{"result", run_task_safely(*study.kind_impl, msg.at("task"), threads, stop)}});
    if (stop()) return;  // the job is being torn down: no more tasks will come
  }
}

void ensure_initialised() {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    std::atexit([] {
      int finalized = 0;
      MPI_Finalized(&finalized);
      if (!finalized) BEAMRIDE_MPI_FINALIZE();
    });
  }
}

}  // namespace

bool mpi_available() {
  return true;
}

int mpi_world_size() {
  // Only processes started by an MPI launcher use MPI; a plain `beamride run` never initialises it.
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "MPI_LOCALNRANKS"})
    if (const char* s = std::getenv(v)) {
      ensure_initialised();
      int size = 1;
      MPI_Comm_size(MPI_COMM_WORLD, &size);
      (void)s;
      return size;
    }
  return 1;
}

int mpi_rank() {
  if (mpi_world_size() == 1) return 0;
  int rank = 0;
  BEAMRIDE_MPI_COMM_RANK(MPI_COMM_WORLD, &rank);
  return rank;
}

RunSummary run_study_mpi(const Study& study, const RunOptions& opt) {
  const int size = mpi_world_size();
  if (size < 2)
    throw std::invalid_argument("an MPI run needs at least 2 ranks (rank 0 schedules and writes)");
  const FileScope files;  // the files the study names are read once for all its runs
  RunSummary summary;
  const bool tasks = study.kind_impl->starts_tasks();
  if (mpi_rank() == 0) {
    try {
      summary = tasks ? schedule_tasks(study, opt, size) : schedule(study, opt, size);
    } catch (const std::exception& e) {
      // The workers wait for rank 0's next message, which will not come (a full disk, a database
      // that is not one): the job ends here, with the exit status main would give.
      // Refused input (a file that is not a results database, another definition under the study's
      // name, --fresh while another process runs it) is exit 2, as without MPI; anything else 1.
      const bool refused = dynamic_cast<const db::BadDatabaseFile*>(&e) ||
                           dynamic_cast<const db::StudyConflict*>(&e) ||
                           dynamic_cast<const db::RequestRefused*>(&e) || dynamic_cast<const InputError*>(&e);
      fmt::print(stderr, "{}{}\n", refused ? "invalid input: " : "error: ", e.what());
      std::fflush(stderr);
      MPI_Abort(MPI_COMM_WORLD, refused ? 2 : 1);
    }
  } else if (tasks)
    serve_tasks(study, opt);
  else
    work(study, opt);
  // A stopped job does not meet again (ranks may be gone); mpirun ends it.
  if (!(opt.stop && opt.stop->load())) MPI_Barrier(MPI_COMM_WORLD);
  return summary;
}

}  // namespace beamride::studies

#else

namespace beamride::studies {
bool mpi_available() {
  return false;
}
int mpi_world_size() {
  return 1;
}
int mpi_rank() {
  return 0;
}
RunSummary run_study_mpi(const Study&, const RunOptions&) {
  throw std::runtime_error("this beamride was built without MPI (BEAMRIDE_WITH_MPI=OFF)");
}
}  // namespace beamride::studies

#endif
