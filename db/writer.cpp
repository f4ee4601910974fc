// The writer's thread, its queue and the rows of runs; claims, holders and studies are in
// writer_claims.cpp.
#include "db/writer.hpp"

#include <sqlite3.h>

#include <cmath>
#include <future>

#include "db/bulk_insert.hpp"
#include "db/cache.hpp"
#include "db/database.hpp"
#include "db/writer_inserts.hpp"

namespace beamride::db {

Writer::Writer(const std::string& path, WriterOptions options)
    : path_(path), options_(options), conn_(std::make_unique<Connection>(path, Connection::Use::one_thread)) {
  // A transaction of thousands of runs dirties more pages than SQLite's default 2-MB cache holds
  // (spilled pages are written to the WAL again); 16 MB keeps one in memory.
  conn_->exec("PRAGMA cache_size=-16384");
  try {
    migrate(*conn_);
    // The writer inserts rows only of runs it holds (checked per operation) and deletes runs with
    // delete_runs: SQLite's check of every row's parent would cost a fifth of each insert.
    conn_->exec("PRAGMA foreign_keys=OFF");
    inserts_ = std::make_unique<Inserts>(*conn_);
    host_ = host_name();
    register_holder(*conn_);
  } catch (const DbError& e) {
    inserts_.reset();
    // Nothing was written (the migration is one transaction); a file this writer created is
    // removed, so a full disk leaves no empty database behind.
    if (conn_->removable_after_failure(e.code, path)) {
      conn_.reset();
      remove_database_files(path);
    }
    if (dynamic_cast<const BadDatabaseFile*>(&e)) throw;
    // A file SQLite cannot read is bad input; a full disk or read-only media is a failure (exit 1).
    if (e.code == SQLITE_CORRUPT || e.code == SQLITE_NOTADB)
      throw BadDatabaseFile("results database '" + path + "': " + e.what(), e.code);
    if (environment_failure(e.code))
      throw DbError(
          std::string(environment_error(path, "cannot write", e.code).what()) + " (" + e.what() + ")",
          e.code);
    throw;
  }
  next_heartbeat_ =
      std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                             std::chrono::duration<double>(options_.heartbeat_s));
  thread_ = std::thread([this] { loop(); });
}

Writer::~Writer() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  thread_.join();
  try {
    unregister_holder(*conn_);
  } catch (...) {  // a holder left behind is dead to the others (its process is gone)
  }
  inserts_.reset();
}

void Writer::enqueue(Op op) {
  bool wake = false;
  {
    std::lock_guard lock(mutex_);
    if (error_) std::rethrow_exception(error_);
    // The writer drains the whole queue each time it wakes: it sleeps only on an empty queue, or
    // while it gathers a group commit, which a waiting caller cuts short.
    wake = queue_.empty() || op.done;
    if (op.done) ++waiting_calls_;
    queue_.push_back(std::move(op));
  }
  if (wake) cv_.notify_all();
}

template <class T>
T Writer::call(std::function<T(Connection&)> fn) {
  auto promise = std::make_shared<std::promise<void>>();
  auto result = std::make_shared<T>();
  auto future = promise->get_future();
  enqueue({[fn, result](Connection& c) { *result = fn(c); },
           [promise](std::exception_ptr e) {
             if (e)
               promise->set_exception(e);
             else
               promise->set_value();
           }});
  future.get();
  return std::move(*result);
}

template std::int64_t Writer::call<std::int64_t>(std::function<std::int64_t(Connection&)>);
template std::vector<Claim> Writer::call<std::vector<Claim>>(std::function<std::vector<Claim>(Connection&)>);
template std::map<std::string, RunState> Writer::call<std::map<std::string, RunState>>(
    std::function<std::map<std::string, RunState>(Connection&)>);

void Writer::loop() {
  for (;;) {
    std::deque<Op> batch;
    bool beat = false;
    {
      std::unique_lock lock(mutex_);
      cv_.wait_until(lock, next_heartbeat_, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty() && stopping_) return;
      // Group commit: asynchronous rows wait up to kGroupCommit after the previous commit, so that
      // a stream of small operations (finished trivial runs) becomes few large transactions — each
      // commit rewrites the b-trees' hot pages into the WAL.
      const auto deadline = last_commit_ + kGroupCommit;
      cv_.wait_until(lock, deadline,
                     [&] { return stopping_ || waiting_calls_ > 0 || queue_.size() >= kGroupOps; });
      batch.swap(queue_);
      waiting_calls_ = 0;
      beat = std::chrono::steady_clock::now() >= next_heartbeat_;
    }
    if (batch.empty() && !beat) continue;
    // A synchronous call runs in a savepoint, so that its failure (a refused claim) fails only its
    // caller; a failed asynchronous write is fatal (rows would be missing): every later call
    // rethrows it.
    std::vector<std::exception_ptr> failed(batch.size());
    std::exception_ptr fatal;
    try {
      conn_->exec("BEGIN IMMEDIATE");
      if (beat) heartbeat(*conn_);
      for (std::size_t k = 0; k < batch.size(); ++k) {
        if (!batch[k].done) {
          batch[k].apply(*conn_);
          continue;
        }
        conn_->exec("SAVEPOINT call");
        const std::size_t pending_before = pending_.size();
        try {
          batch[k].apply(*conn_);
          conn_->exec("RELEASE call");
        } catch (...) {
          failed[k] = std::current_exception();
          pending_.resize(pending_before);  // what the call recorded was rolled back with it
          if (sqlite3_get_autocommit(conn_->handle())) throw;  // SQLite ended the transaction itself
          conn_->exec("ROLLBACK TO call");
          conn_->exec("RELEASE call");
        }
      }
      flush_stats(*conn_);
      conn_->exec("COMMIT");
      last_commit_ = std::chrono::steady_clock::now();
      for (const auto& [change, id] : pending_) {
        if (change == Change::study_opened)
          open_studies_.insert(id);
        else
          open_studies_.erase(id);
      }
      pending_.clear();
    } catch (...) {
      fatal = std::current_exception();
      pending_.clear();
      conn_->rollback();
      // A full disk or read-only media names the database.
      try {
        std::rethrow_exception(fatal);
      } catch (const DbError& e) {
        if (environment_failure(e.code))
          fatal = std::make_exception_ptr(DbError(
              std::string(environment_error(path_, "cannot write", e.code).what()) + " (" + e.what() + ")",
              e.code));
      } catch (...) {
      }
      std::string message = "unknown error";
      try {
        std::rethrow_exception(fatal);
      } catch (const std::exception& e) {
        message = e.what();
      } catch (...) {
      }
      mark_failed(message);
      std::lock_guard lock(mutex_);
      error_ = fatal;
    }
    if (beat && !fatal)
      next_heartbeat_ =
          std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                 std::chrono::duration<double>(options_.heartbeat_s));
    for (std::size_t k = 0; k < batch.size(); ++k) {
      if (batch[k].done) batch[k].done(fatal ? fatal : failed[k]);
      if (batch[k].committed) batch[k].committed(!fatal);
    }
  }
}

void Writer::mark_failed(const std::string& message) {
  // The runs this writer holds 'running' (claimed by it, not finished) and the studies it opened
  // and did not finish (unless another process still runs some of their runs).
  const std::string error = "results database failed: " + message;
  try {
    conn_->exec("BEGIN IMMEDIATE");
    conn_
        ->prepare(
            "UPDATE runs SET status = 'failed', error = ?2, finished_at = ?3 WHERE holder = ?1 AND status = "
            "'running'")
        .bind(1, holder_)
        .bind(2, error)
        .bind(3, utc_now())
        .run();
    Statement& s = conn_->prepare(
        "UPDATE studies SET status = 'failed', error = ?2, finished_at = ?3 WHERE id = ?1 AND status = "
        "'running' AND NOT EXISTS (SELECT 1 FROM runs WHERE study_id = ?1 AND status = 'running' AND holder "
        "!= ?4)");
    for (std::int64_t id : open_studies_)
      s.bind(1, id).bind(2, error).bind(3, utc_now()).bind(4, holder_).run();
    conn_->exec("COMMIT");
    open_studies_.clear();
  } catch (...) {  // the file takes no more transactions: nothing else can be done from here
    try {
      conn_->exec("ROLLBACK");
    } catch (...) {
    }
  }
}

void Writer::flush() {
  call<std::int64_t>([](Connection&) { return std::int64_t{0}; });
}

bool Writer::holds(Connection& c, std::int64_t run_id) {
  Statement& s = c.prepare("SELECT holder = ?2 AND status = 'running' FROM runs WHERE id = ?1");
  s.bind(1, run_id).bind(2, holder_);
  const bool ours = s.step() && s.column_int(0) == 1;
  s.reset();
  return ours;
}

void Writer::add_evaluations(std::int64_t run_id, const std::vector<EvaluationRow>& rows) {
  EvaluationBatch b;
  for (const auto& r : rows) b.add(r);
  add_evaluations(run_id, std::move(b));
}

void Writer::add_evaluations(std::int64_t run_id, EvaluationBatch rows) {
  enqueue({[this, run_id, rows = std::move(rows)](Connection& c) {
             if (!holds(c, run_id)) return;
             inserts_->evaluations(run_id, rows);
           },
           nullptr});
}

void Writer::add_trajectory(std::int64_t run_id, std::vector<TrajectoryRow> rows) {
  enqueue({[this, run_id, rows = std::move(rows)](Connection& c) {
             if (!holds(c, run_id)) return;
             BulkInsert& t = inserts_->trajectory;
             for (const auto& r : rows) {
               t.add(run_id).add(r.pulse).add(r.evaluations);
               for (const auto& col : kTrajectoryColumns) t.add(r.*col.value);
               t.end_row();
             }
             t.flush();
           },
           nullptr});
}

void Writer::add_series(std::int64_t run_id, std::vector<SeriesRow> rows) {
  enqueue({[this, run_id, rows = std::move(rows)](Connection& c) {
             if (!holds(c, run_id)) return;
             BulkInsert& s = inserts_->series;
             for (const auto& r : rows) {
               s.add(run_id).add(std::string_view(r.name)).add(r.i).add(r.t).add(r.value);
               s.end_row();
             }
             s.flush();
           },
           nullptr});
}

void Writer::add_artifact(std::int64_t run_id, ArtifactRow row) {
  enqueue({[this, run_id, row = std::move(row)](Connection& c) {
             if (!holds(c, run_id)) return;
             c.prepare(
                  "INSERT INTO artifacts (run_id, name, kind, path, description) VALUES (?1, ?2, ?3, ?4, ?5)")
                 .bind(1, run_id)
                 .bind(2, row.name)
                 .bind(3, row.kind)
                 .bind(4, row.path)
                 .bind(5, row.description)
                 .run();
           },
           nullptr});
}

void Writer::finish_run(std::int64_t run_id, const std::string& status, const std::string& error,
                        double wall_s, std::vector<MetricRow> metrics,
                        std::function<void(bool)> on_recorded) {
  enqueue({[=, this, metrics = std::move(metrics)](Connection& c) {
             Statement& u = c.prepare(
                 "UPDATE runs SET status = ?2, error = ?3, wall_s = ?4, finished_at = ?5 WHERE id = ?1 AND "
                 "holder = ?6 "
                 "AND status = 'running'");
             u.bind(1, run_id).bind(2, status).bind(4, wall_s).bind(5, utc_now()).bind(6, holder_);
             if (error.empty())
               u.bind(3, nullptr);
             else
               u.bind(3, error);
             u.run();
             const auto run = claimed_.find(run_id);
             if (c.changes() == 0) {  // taken over by another process while this one stalled
               ++lost_;
               if (run != claimed_.end()) claimed_.erase(run);
               return;
             }
             // A name recorded twice keeps its last value (at its first position).
             std::vector<std::size_t> order;
             order.reserve(metrics.size());
             for (std::size_t k = 0; k < metrics.size(); ++k) {
               std::size_t j = 0;
               while (j < order.size() && metrics[order[j]].name != metrics[k].name) ++j;
               if (j == order.size())
                 order.push_back(k);
               else
                 order[j] = k;
             }
             BulkInsert& m = inserts_->metrics;
             for (std::size_t k = 0; k < order.size(); ++k) {
               const MetricRow& row = metrics[order[k]];
               m.add(run_id).add(std::string_view(row.name)).add(row.value).add(row.text);
               m.add(static_cast<std::int64_t>(k)).end_row();
             }
             m.flush();
             note_metric_names(c, metrics);
             if (run == claimed_.end()) return;
             if (status == "complete")
               for (std::size_t k = 0; k < order.size(); ++k) {
                 const MetricRow& row = metrics[order[k]];
                 if (!row.value || !std::isfinite(*row.value)) continue;
                 Stat& st = stats_[{run->second.first, run->second.second, row.name}];
                 const double v = *row.value;
                 if (st.n == 0) {
                   st.min = st.max = v;
                   st.seq = static_cast<std::int64_t>(k);
                 }
                 ++st.n;
                 st.sum += v;
                 st.sum_sq += v * v;
                 st.min = std::min(st.min, v);
                 st.max = std::max(st.max, v);
                 st.seq = std::min(st.seq, static_cast<std::int64_t>(k));
               }
             claimed_.erase(run);
           },
           nullptr, std::move(on_recorded)});
}

void Writer::set_worker(std::int64_t run_id, std::string worker) {
  enqueue({[this, run_id, worker = std::move(worker)](Connection& c) {
             c.prepare("UPDATE runs SET worker = ?2 WHERE id = ?1 AND holder = ?3")
                 .bind(1, run_id)
                 .bind(2, worker)
                 .bind(3, holder_)
                 .run();
           },
           nullptr});
}

void Writer::release_runs(std::vector<std::int64_t> run_ids, const std::string& reason) {
  enqueue({[this, run_ids = std::move(run_ids), reason](Connection& c) {
             Statement& u = c.prepare(
                 "UPDATE runs SET status = 'interrupted', error = ?2, finished_at = ?3 WHERE id = ?1 AND "
                 "holder = ?4 "
                 "AND status = 'running'");
             const std::string now = utc_now();
             for (const auto id : run_ids) u.bind(1, id).bind(2, reason).bind(3, now).bind(4, holder_).run();
           },
           nullptr});
}

void Writer::flush_stats(Connection& c) {
  if (stats_.empty()) return;
  Statement& up = c.prepare(
      std::string(
          "INSERT INTO metric_stats (study_id, variant, name, n, sum, sum_sq, min, max, seq) VALUES (?1, ?2, "
          "?3, ?4, ?5, ?6, ?7, ?8, ?9)") +
      kMetricStatsAccumulate);
  for (const auto& [key, st] : stats_) {
    up.bind(1, std::get<0>(key)).bind(2, std::get<1>(key)).bind(3, std::get<2>(key)).bind(4, st.n);
    up.bind(5, st.sum).bind(6, st.sum_sq).bind(7, st.min).bind(8, st.max).bind(9, st.seq).run();
  }
  stats_.clear();
}

void Writer::note_metric_names(Connection& c, const std::vector<MetricRow>& metrics) {
  for (const auto& m : metrics) {
    if (metric_names_.count(m.name)) continue;
    c.prepare("INSERT OR IGNORE INTO metric_names (name) VALUES (?1)").bind(1, m.name).run();
    metric_names_changed_ = metric_names_changed_ || c.changes() > 0;
    metric_names_.insert(m.name);
  }
}

std::optional<CachedEvaluation> Writer::find_cached_evaluation(const std::string& key, bool with_series) {
  return call<std::optional<CachedEvaluation>>(
      [key, with_series](Connection& c) { return db::find_cached_evaluation(c, key, with_series); });
}

std::int64_t Writer::add_cached_evaluation(CachedEvaluation entry) {
  return call<std::int64_t>(
      [entry = std::move(entry)](Connection& c) { return db::insert_cached_evaluation(c, entry); });
}

}  // namespace beamride::db
