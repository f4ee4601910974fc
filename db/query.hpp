// Read-only access to a results database: the file is opened SQLITE_OPEN_READONLY and every
// statement must be read-only (sqlite3_stmt_readonly), so `beamride query` can never write.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <variant>
#include <vector>

struct sqlite3;

namespace beamride::db {

using Value = std::variant<std::nullptr_t, std::int64_t, double, std::string>;
std::string to_text(const Value& v);  // "" for NULL; shortest round-trip text for doubles
double to_double(const Value& v);     // the number (integers converted); NaN for NULL and text

struct QueryResult {
  std::vector<std::string> columns;
  std::vector<std::vector<Value>> rows;
  int column(const std::string& name) const;  // -1 when absent
};

// "file:" URI of a path with a query ("mode=ro", "immutable=1"), for sqlite3_open_v2 with
// SQLITE_OPEN_URI or ATTACH (RFC 3986 escapes).
std::string file_uri(const std::string& path, const char* query);

// Every connection the project opens calls this first: fts3_tokenizer() would hand SQL a pointer
// into the process (and, with two arguments, take one), https://sqlite.org/fts3.html#f3tknzr.
void disable_fts3_tokenizer(sqlite3* db);

class ReadOnlyDatabase {
 public:
  // Throws BadDatabaseFile (db/database.hpp) for a missing file, a directory, a file that is not an
  // SQLite database or not beamride's (application_id), or an empty one. A database whose
  // directory is read-only (no -shm can be made) is opened immutable when it has no -wal file.
  explicit ReadOnlyDatabase(const std::string& path);
  ~ReadOnlyDatabase();
  ReadOnlyDatabase(const ReadOnlyDatabase&) = delete;
  ReadOnlyDatabase& operator=(const ReadOnlyDatabase&) = delete;

  // Runs one read-only statement with positional parameters (?1, ?2, …). A statement that would
  // write (INSERT, UPDATE, DELETE, DROP, ATTACH, PRAGMA assignments, …) throws QueryRefused.
  QueryResult query(const std::string& sql, const std::vector<Value>& params = {}) const;
  // The same, one row at a time: on_columns once, then on_row for each row (the vector is reused,
  // so memory stays constant whatever the number of rows).
  void stream(const std::string& sql, const std::vector<Value>& params,
              const std::function<void(const std::vector<std::string>&)>& on_columns,
              const std::function<void(std::vector<Value>&)>& on_row) const;
  const std::string& path() const { return path_; }

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
};

struct QueryRefused : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace beamride::db

namespace beamride::db {

// The study's row, or throws std::invalid_argument naming the known studies.
std::int64_t study_id(const ReadOnlyDatabase& db, const std::string& study_name);

// The statements of `beamride studies` (one row per study) and `beamride runs --study` (?1: the study's
// id from study_id; one row per run), which the Python module's Results runs too.
extern const char* const kStudiesSql;
extern const char* const kStudyRunsSql;

// One row per run of the study (run order): run_id, variant, the matrix values (one column per
// matrix key), seed, status, then one column per metric (numeric or text).
QueryResult metrics_table(const ReadOnlyDatabase& db, const std::string& study_name);

// The named metrics of a study's complete runs, one row per run in run order: run_id, variant,
// seed, then one column per name (the value, or the text of a text metric; NULL where the run has
// none). The one way reports and commands read metrics by name: callers check the names against
// their kind's declaration (db/quantities.hpp) first.
QueryResult metric_columns(const ReadOnlyDatabase& db, const std::string& study_name,
                           const std::vector<std::string>& names);

// A study's summary (`runs --summary`): one row per status and variant with the number of runs and
// their wall time (sum, mean, max). Milliseconds on 10^6 runs (an index answers it).
QueryResult runs_summary(const ReadOnlyDatabase& db, const std::string& study_name);

// The metrics of a study's complete runs (`metrics --summary`): one row per variant and numeric
// metric with n, mean, min and max, from metric_stats (kept by the writer as runs complete).
QueryResult metrics_summary(const ReadOnlyDatabase& db, const std::string& study_name);

}  // namespace beamride::db
