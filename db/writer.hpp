// The single writer of a results database (docs/database.md): one thread owns the connection and
// applies queued operations in batched transactions. Workers never touch SQLite.
//
// Consistency: a run is claimed 'running' (claim_runs / begin_run, committed before the run
// starts); its rows stream in through the queue; finish_run sets 'complete' (or 'failed' /
// 'interrupted') together with its metrics. Rows of a run that was not complete are deleted before
// it is run again, so a killed process never leaves duplicates or orphans.
//
// Several processes may run one study on one database at once (docs/database.md, run claims): each
// writer registers its process as a holder with a heartbeat, and claims runs atomically — a run
// another live holder has 'running' is left to it, a run whose holder died (its heartbeat is older
// than its lease, or its process is gone from this host) is taken over. A writer only ever writes
// the rows of runs it holds; a run taken over from it while it was stalled is counted as lost.
//
// When the database fails under the writer (a malformed page, a full disk), it marks the runs and
// studies it had started and not finished 'failed' in one last transaction (when the file still
// takes one), so that a failure never leaves them 'running', and every later call throws the error.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "db/records.hpp"

namespace beamride::db {

class Connection;
class BulkInsert;

struct StudyRecord {
  std::string name, kind, description, file_path, file_sha256;
  std::string definition;          // canonical JSON
  std::int64_t runs_expected = 0;  // runs in the study file (all shards); 0 unknown
};

struct ParamRow {
  std::string name;
  bool in_matrix = false;
  std::optional<double> value;  // numbers and booleans
  std::optional<std::string> text;
};

struct RunRecord {
  std::string run_key;
  std::int64_t index = 0;
  std::string variant;
  std::uint64_t seed = 0;
  std::string params;  // canonical JSON
  std::vector<ParamRow> param_rows;
  std::string study_sha256;
  std::string worker;
};

struct MetricRow {
  std::string name;
  std::optional<double> value;
  std::optional<std::string> text;
};

struct SeriesRow {
  std::string name;
  std::int64_t i = 0;
  double t = 0, value = 0;
};

// A run's row as a session found it when it started (id 0: no row). An attempt is (id, attempts):
// ids of deleted rows are reused, attempts only grow.
struct RunState {
  std::int64_t id = 0;
  std::string status;
  std::int64_t attempts = 0;
};

// What claiming a run gave: claimed (inserted 'running' for this process, run_id set); complete
// (nothing to do); held (another live process has it running: try again later); done (another
// process made an attempt since the session looked and it failed: this session leaves it).
enum class ClaimOutcome { claimed, complete, held, done };
struct Claim {
  ClaimOutcome outcome = ClaimOutcome::held;
  std::int64_t run_id = 0;
};

struct WriterOptions {
  double lease_s = 60;      // other processes treat this one as dead once its heartbeat is older
  double heartbeat_s = 10;  // how often the writer renews it
};

class Writer {
 public:
  explicit Writer(const std::string& path, WriterOptions options = {});
  ~Writer();  // commits what is queued, unregisters the holder and stops the thread
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Synchronous: they return once committed.
  // Registers (or re-opens) the study. A study name holds one definition: a definition other than
  // the recorded one is refused (StudyConflict, db/database.hpp) unless fresh, which replaces it. fresh
  // deletes the study's runs — only those whose key is in fresh_keys when it is given and the definition is
  // unchanged (one shard) — and is refused (DbError) while another live process holds one of them.
  // The check and the registration are one transaction, so two processes cannot both register.
  std::int64_t open_study(const StudyRecord& study, bool fresh,
                          const std::set<std::string>* fresh_keys = nullptr);
  std::map<std::string, RunState> run_states(std::int64_t study_id);       // run_key -> state
  std::map<std::string, std::string> run_statuses(std::int64_t study_id);  // run_key -> status
  // Claims runs[i] given what the session saw of it (seen[i]), all in one transaction. A row that
  // is not complete and not held by a live process is deleted (with its rows) and inserted again
  // 'running', attempts + 1; a failed row is retried only if it is the one the session saw.
  std::vector<Claim> claim_runs(std::int64_t study_id, const std::vector<RunRecord>& runs,
                                const std::vector<RunState>& seen);
  // Claims one run whatever its previous attempt; throws DbError if it is complete or held.
  std::int64_t begin_run(std::int64_t study_id, const RunRecord& run);
  void flush();

  // Asynchronous, applied in order.
  void add_evaluations(std::int64_t run_id, EvaluationBatch rows);
  void add_evaluations(std::int64_t run_id, const std::vector<EvaluationRow>& rows);
  void add_trajectory(std::int64_t run_id, std::vector<TrajectoryRow> rows);
  void add_series(std::int64_t run_id, std::vector<SeriesRow> rows);
  void add_artifact(std::int64_t run_id, ArtifactRow row);
  // on_recorded (when given) is called from the writer's thread once the run's status is committed
  // (true) or its transaction failed (false): what a progress display may then call the run.
  void finish_run(std::int64_t run_id, const std::string& status, const std::string& error, double wall_s,
                  std::vector<MetricRow> metrics, std::function<void(bool recorded)> on_recorded = nullptr);
  // The worker that executes a claimed run (MPI: host/rankK), when it is not the claiming host.
  void set_worker(std::int64_t run_id, std::string worker);
  // Runs claimed but never started (the process is stopping): recorded 'interrupted'.
  void release_runs(std::vector<std::int64_t> run_ids, const std::string& reason);
  // Records the study's status; while another live process still holds runs of the study it stays
  // 'running' (the last process to finish closes it), and a 'complete' becomes 'failed' when any
  // run of the study failed.
  void finish_study(std::int64_t study_id, const std::string& status, const std::string& error,
                    double wall_s);

  // The evaluation cache (db/cache.hpp), synchronous and in the queue's order: a lookup sees every
  // entry added before it; an added entry is committed when add returns.
  std::optional<CachedEvaluation> find_cached_evaluation(const std::string& key, bool with_series);
  std::int64_t add_cached_evaluation(CachedEvaluation entry);

  const std::string& path() const { return path_; }
  std::int64_t holder_id() const { return holder_; }
  // Runs this writer held that another process took over (this one stalled past its lease).
  std::size_t lost_runs() const { return lost_.load(); }

 private:
  struct Op {
    std::function<void(Connection&)> apply;
    std::function<void(std::exception_ptr)> done;  // called after commit (nullptr) or on failure
    // Called after the commit or the failure like done, but nobody waits for it: the group commit
    // is not cut short.
    std::function<void(bool committed)> committed = nullptr;
  };
  struct Inserts;  // the prepared multi-row inserts, owned by the writer thread
  struct Holder {
    std::string host;
    std::int64_t pid = 0;
    double heartbeat_at = 0, lease_s = 0;
  };
  void enqueue(Op op);
  template <class T>
  T call(std::function<T(Connection&)> fn);
  void loop();
  void register_holder(Connection& c);
  void unregister_holder(Connection& c);
  void heartbeat(Connection& c);
  std::vector<Claim> claim(Connection& c, std::int64_t study_id, const std::vector<RunRecord>& runs,
                           const std::vector<RunState>* seen);
  bool holds(Connection& c, std::int64_t run_id);
  std::map<std::int64_t, Holder> holders(Connection& c);
  bool live(const std::map<std::int64_t, Holder>& holders, std::int64_t holder) const;
  void note_metric_names(Connection& c, const std::vector<MetricRow>& metrics);

  void mark_failed(const std::string& message);

  // The studies the committed transactions opened and did not finish (writer thread only): ops
  // record their changes in pending_, applied to the set after COMMIT and dropped on ROLLBACK. The
  // runs to mark are those this writer holds 'running'.
  enum class Change { study_opened, study_finished };
  std::vector<std::pair<Change, std::int64_t>> pending_;
  std::set<std::int64_t> open_studies_;

  std::string path_;
  WriterOptions options_;
  std::unique_ptr<Connection> conn_;
  std::unique_ptr<Inserts> inserts_;
  std::int64_t holder_ = 0;
  std::string host_;
  std::pair<std::uint64_t, std::uint64_t> file_{0, 0};  // the database file's device and inode
  std::set<std::string> metric_names_;                  // names known to be in metric_names (writer thread)
  bool metric_names_changed_ = false;
  // The writer thread's view of the runs it claimed (study, variant), and the metric statistics of
  // the runs completed in the current transaction, added to metric_stats before it commits.
  struct Stat {
    std::int64_t n = 0, seq = 0;
    double sum = 0, sum_sq = 0, min = 0, max = 0;
  };
  std::map<std::int64_t, std::pair<std::int64_t, std::string>> claimed_;
  std::map<std::tuple<std::int64_t, std::string, std::string>, Stat> stats_;
  void flush_stats(Connection& c);
  std::atomic<std::size_t> lost_{0};
  static constexpr auto kGroupCommit = std::chrono::milliseconds(50);
  static constexpr std::size_t kGroupOps = 4096;
  std::chrono::steady_clock::time_point next_heartbeat_, last_commit_{};
  std::size_t waiting_calls_ = 0;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Op> queue_;
  bool stopping_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

// Unix time in seconds (the heartbeat clock: comparable across processes and hosts).
double unix_time_s();

}  // namespace beamride::db
