// A thin RAII layer over the SQLite C API: a connection, cached prepared statements, and
// transactions. Used by the single writer (db/writer.hpp) and by the read-only queries.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "db/query.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace beamride::db {

struct DbError : std::runtime_error {
  using std::runtime_error::runtime_error;
  DbError(const std::string& what, int sqlite_code) : std::runtime_error(what), code(sqlite_code) {}
  int code = 0;  // SQLite's primary result code when known (SQLITE_CORRUPT, SQLITE_NOTADB, …)
};

// The file named as a results database cannot be one: a directory, not an SQLite file, another
// program's SQLite database, an unreadable or malformed file. Bad input (exit status 2): nothing
// was written to it.
struct BadDatabaseFile : DbError {
  using DbError::DbError;
};

// The study's name is recorded with another definition than the one opened (Writer::open_study
// without fresh). Bad input (exit status 2): nothing was written.
struct StudyConflict : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// SQLite could not write or read for a reason of the machine, not of the file's contents: a full
// disk (SQLITE_FULL), an I/O error, read-only media, permissions, a lock, memory. A run or command
// failure (exit status 1), never bad input.
bool environment_failure(int sqlite_code);
// The DbError for such a failure on `path`: the path, SQLite's reason and, when the file or its
// directory cannot be written, that it is read-only and why.
DbError environment_error(const std::string& path, const std::string& what, int sqlite_code);

// Removes a database file with its -wal, -shm and -journal files (a database this process created
// and could not finish creating: nothing of it is left).
void remove_database_files(const std::string& path);
// Whether a file this process created may be removed after a failure with this code: not after
// SQLITE_BUSY or SQLITE_LOCKED, which mean that another process has the file open (it may have
// created it an instant after this one looked) and is writing to it.
bool may_remove_created(int sqlite_code);
// Creates the empty file `path` if it does not exist, atomically (O_EXCL): whether this call created
// it. A URI name ("file:…") is only looked up.
bool create_exclusively(const std::string& path, bool uri);
// Whether the database holds no schema object (nothing any process wrote to it): through the open
// handle `db`, or, without one, by the file's size (0).
bool holds_nothing(sqlite3* db, const std::string& path);

// A request the database refuses in its present state (--fresh while another process runs the
// study): bad usage (exit status 2); nothing was changed.
struct RequestRefused : DbError {
  using DbError::DbError;
};

// PRAGMA application_id of a beamride results database ("brid"), set when the file is created.
// A non-empty SQLite file with another id (and without beamride's tables, for files made before the
// id existed) belongs to another program and is refused.
inline constexpr std::int32_t kApplicationId = 0x62726964;

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, std::int64_t v);
  Statement& bind(int i, int v) { return bind(i, static_cast<std::int64_t>(v)); }
  Statement& bind(int i, double v);  // NaN and infinities are stored as NULL
  Statement& bind(int i, const std::string& v);
  Statement& bind(int i, const char* v) { return bind(i, std::string(v)); }
  Statement& bind(int i, std::nullptr_t);
  Statement& bind(int i, const Value& v);
  bool step();  // true while a row is available; throws on error
  void run();   // step to completion and reset
  void reset();
  std::int64_t column_int(int i) const;
  double column_double(int i) const;
  std::string column_text(int i) const;
  bool column_null(int i) const;
  Value column_value(int i) const;
  int column_count() const;
  std::string column_name(int i) const;
  sqlite3_stmt* handle() const { return stmt_; }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

class Connection {
 public:
  // Opens or creates the file read-write, WAL mode, foreign keys on, busy timeout. Throws
  // BadDatabaseFile, before changing anything, for a file that is not empty and not a beamride
  // results database (see kApplicationId), or that SQLite cannot read as one; DbError for a failure
  // of the machine (environment_failure: a full disk, read-only media). A file the constructor
  // created is removed when it fails. one_thread: the
  // connection is used by one thread at a time (the writer's), so SQLite's per-call mutex is off.
  enum class Use { shared, one_thread };
  // uri: names like "file:x.db?mode=ro" are URIs (ATTACH of a read-only input).
  explicit Connection(const std::string& path, Use use = Use::shared, bool uri = false);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  void exec(const std::string& sql);
  // Rolls back the open transaction, if any: SQLite has rolled it back itself after some errors
  // (SQLITE_FULL, SQLITE_IOERR), when a ROLLBACK would fail and hide the error being handled.
  void rollback() noexcept;
  Statement& prepare(const std::string& sql);  // cached for the connection's lifetime
  std::int64_t last_insert_id() const;
  int changes() const;  // rows changed by the last INSERT, UPDATE or DELETE
  sqlite3* handle() const { return db_; }
  bool created() const { return created_; }  // this connection created the file (O_EXCL)
  // Whether the file may be removed after a failure with this code: this connection created it, the
  // code is not another process's lock (may_remove_created) and no process has written to it yet.
  bool removable_after_failure(int sqlite_code, const std::string& path) const;
  static constexpr int kBusyTimeoutMs = 10000;

 private:
  void set_wal_mode();
  sqlite3* db_ = nullptr;
  bool created_ = false;
  std::map<std::string, std::unique_ptr<Statement>> cache_;
};

// What a file holds, read without changing it; and the check that it is (or may become) a results
// database: BadDatabaseFile otherwise. allow_empty: an empty file (a new database) passes — the
// writer's check (a reader's message says it opened the file read-only).
struct DatabaseIdentity {
  std::int32_t application_id = 0;
  int user_version = 0;
  std::int64_t objects = 0;      // rows of sqlite_master
  bool beamride_tables = false;  // studies and runs exist
};
DatabaseIdentity identify_database(sqlite3* db, const std::string& path);
void require_results_database(const DatabaseIdentity& id, const std::string& path, bool allow_empty);

// Creates the schema or migrates it to the current version (PRAGMA user_version), and sets
// PRAGMA application_id to kApplicationId.
// Throws for a file written by a newer beamride.
void migrate(Connection& c);
int schema_version();

// Recreates the view metrics_wide: one row per run, one column per metric name.
void refresh_metrics_view(Connection& c);

// The upsert that adds partial statistics (n, sum, sum_sq, min, max, seq as `excluded`) to a
// metric_stats row: the writer's per-batch statistics and merge's per-input ones.
extern const char* const kMetricStatsAccumulate;

// The tables whose rows belong to a run (run_id REFERENCES runs ON DELETE CASCADE).
const std::vector<const char*>& run_tables();
// Deletes the runs `where` selects ("id = ?1", "study_id = ?1") with every row they own, binding
// `id` to ?1, whether or not the connection enforces foreign keys (the writer's does not: it only
// writes rows of runs it holds, and checking every row's parent costs a fifth of an insert).
void delete_runs(Connection& c, const std::string& where, std::int64_t id);

std::string utc_now();  // ISO 8601, e.g. 2026-12-12T17:30:05Z
std::string host_name();

}  // namespace beamride::db
