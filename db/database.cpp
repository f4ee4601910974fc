#include "db/database.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>

#include "db/fault_vfs.hpp"

namespace beamride::db {

namespace {
[[noreturn]] void fail(sqlite3* db, const std::string& what) {
  throw DbError(what + ": " + (db ? sqlite3_errmsg(db) : "out of memory"),
                db ? sqlite3_errcode(db) : SQLITE_NOMEM);
}

// One integer from a statement on a raw handle; BadDatabaseFile when SQLite cannot read the file.
std::int64_t read_int(sqlite3* db, const std::string& path, const char* sql) {
  sqlite3_stmt* s = nullptr;
  int rc = sqlite3_prepare_v2(db, sql, -1, &s, nullptr);
  if (rc == SQLITE_OK) rc = sqlite3_step(s);
  const std::int64_t v = rc == SQLITE_ROW ? sqlite3_column_int64(s, 0) : 0;
  const std::string msg = sqlite3_errmsg(db);
  const int code = sqlite3_errcode(db);
  sqlite3_finalize(s);
  if (rc != SQLITE_ROW && environment_failure(code)) throw environment_error(path, "cannot read", code);
  if (rc != SQLITE_ROW)
    throw BadDatabaseFile("'" + path + "' cannot be read as an SQLite database: " + msg, code);
  return v;
}

// Why `p` cannot be written, or "" when it can (or does not exist).
std::string not_writable(const std::filesystem::path& p) {
  if (::access(p.c_str(), F_OK) != 0 || ::access(p.c_str(), W_OK) == 0) return "";
  return std::strerror(errno);
}
}  // namespace

bool environment_failure(int sqlite_code) {
  switch (sqlite_code & 0xff) {
    case SQLITE_FULL:
    case SQLITE_IOERR:
    case SQLITE_READONLY:
    case SQLITE_CANTOPEN:
    case SQLITE_PERM:
    case SQLITE_NOMEM:
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
    case SQLITE_PROTOCOL:
      return true;
    default:
      return false;
  }
}

DbError environment_error(const std::string& path, const std::string& what, int sqlite_code) {
  std::string msg = what + " results database '" + path + "': " + sqlite3_errstr(sqlite_code);
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir = fs::absolute(path, ec).parent_path();
  // A WAL database needs its -wal and -shm files beside it: a directory that cannot be written is
  // read-only media for it even when the file itself could be.
  if (const std::string why = not_writable(path); !why.empty())
    msg += " (the file is read-only: " + why + ")";
  else if (const std::string why_dir = not_writable(dir); !why_dir.empty())
    msg += " (its directory " + dir.string() + " is read-only: " + why_dir + ")";
  return DbError(msg, sqlite_code & 0xff);
}

bool may_remove_created(int sqlite_code) {
  const int primary = sqlite_code & 0xff;
  return primary != SQLITE_BUSY && primary != SQLITE_LOCKED;
}

bool create_exclusively(const std::string& path, bool uri) {
  std::error_code ec;
  if (uri && path.rfind("file:", 0) == 0) return !std::filesystem::exists(path, ec) && !ec;
  // O_EXCL: of two processes creating the file at once exactly one is its creator; SQLite opens the
  // empty file as a new database.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

bool holds_nothing(sqlite3* db, const std::string& path) {
  if (!db) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    return !ec && size == 0;
  }
  sqlite3_stmt* s = nullptr;
  bool empty = false;
  if (sqlite3_prepare_v2(db, "SELECT count(*) FROM sqlite_master", -1, &s, nullptr) == SQLITE_OK &&
      sqlite3_step(s) == SQLITE_ROW)
    empty = sqlite3_column_int64(s, 0) == 0;
  sqlite3_finalize(s);
  return empty;
}

void remove_database_files(const std::string& path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::filesystem::remove(path + suffix, ec);
}

DatabaseIdentity identify_database(sqlite3* db, const std::string& path) {
  DatabaseIdentity id;
  id.application_id = static_cast<std::int32_t>(read_int(db, path, "PRAGMA application_id"));
  id.user_version = static_cast<int>(read_int(db, path, "PRAGMA user_version"));
  id.objects = read_int(db, path, "SELECT count(*) FROM sqlite_master");
  id.beamride_tables =
      read_int(db, path,
               "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name IN ('studies', 'runs')") ==
      2;
  return id;
}

void require_results_database(const DatabaseIdentity& id, const std::string& path, bool allow_empty) {
  if (id.application_id == kApplicationId) return;
  if (id.application_id == 0 && id.objects == 0) {
    if (allow_empty) return;
    throw BadDatabaseFile("'" + path + "' is not a beamride results database (it holds no tables)");
  }
  // Files written before beamride set its application_id: version >= 1 with its tables.
  if (id.application_id == 0 && id.user_version >= 1 && id.beamride_tables) return;
  char hex[16];
  std::snprintf(hex, sizeof hex, "0x%08x", static_cast<unsigned>(id.application_id));
  // A writer would create its tables in the file; a reader only opens it (read-only) and changes nothing.
  throw BadDatabaseFile(
      "'" + path + "' is an SQLite database of another program, not a beamride results " +
      "database (application_id " + hex + ", " + std::to_string(id.objects) +
      " schema objects, no beamride tables): " +
      (allow_empty ? "refusing to add beamride's tables to it" : "opened read-only, nothing was changed"));
}

Statement::Statement(sqlite3* db, const std::string& sql) : db_(db) {
  if (sqlite3_prepare_v2(db, sql.c_str(), static_cast<int>(sql.size()), &stmt_, nullptr) != SQLITE_OK)
    fail(db, "cannot prepare '" + sql.substr(0, 80) + "'");
}
Statement::~Statement() {
  sqlite3_finalize(stmt_);
}

Statement& Statement::bind(int i, std::int64_t v) {
  sqlite3_bind_int64(stmt_, i, v);
  return *this;
}
Statement& Statement::bind(int i, double v) {
  if (std::isfinite(v))
    sqlite3_bind_double(stmt_, i, v);
  else
    sqlite3_bind_null(stmt_, i);
  return *this;
}
Statement& Statement::bind(int i, const std::string& v) {
  sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  return *this;
}
Statement& Statement::bind(int i, std::nullptr_t) {
  sqlite3_bind_null(stmt_, i);
  return *this;
}
Statement& Statement::bind(int i, const Value& v) {
  std::visit([&](const auto& x) { bind(i, x); }, v);
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  const std::string msg = sqlite3_errmsg(db_);
  sqlite3_reset(stmt_);
  throw DbError("SQLite: " + msg, rc & 0xff);
}
void Statement::run() {
  while (step()) {
  }
  reset();
}
void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}
std::int64_t Statement::column_int(int i) const {
  return sqlite3_column_int64(stmt_, i);
}
double Statement::column_double(int i) const {
  return sqlite3_column_double(stmt_, i);
}
std::string Statement::column_text(int i) const {
  const auto* p = sqlite3_column_text(stmt_, i);
  return p ? std::string(reinterpret_cast<const char*>(p), sqlite3_column_bytes(stmt_, i)) : std::string();
}
bool Statement::column_null(int i) const {
  return sqlite3_column_type(stmt_, i) == SQLITE_NULL;
}
Value Statement::column_value(int i) const {
  switch (sqlite3_column_type(stmt_, i)) {
    case SQLITE_INTEGER:
      return column_int(i);
    case SQLITE_FLOAT:
      return column_double(i);
    case SQLITE_NULL:
      return nullptr;
    default:
      return column_text(i);
  }
}
int Statement::column_count() const {
  return sqlite3_column_count(stmt_);
}
std::string Statement::column_name(int i) const {
  return sqlite3_column_name(stmt_, i);
}

Connection::Connection(const std::string& path, Use use, bool uri) {
  install_fault_vfs_from_environment();
  created_ = create_exclusively(path, uri);
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE |
                    (use == Use::one_thread ? SQLITE_OPEN_NOMUTEX : 0) | (uri ? SQLITE_OPEN_URI : 0);
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    const int code = db_ ? sqlite3_errcode(db_) : SQLITE_NOMEM;
    sqlite3_close(db_);
    db_ = nullptr;
    if (created_ && may_remove_created(code) && holds_nothing(nullptr, path)) remove_database_files(path);
    if (environment_failure(code)) throw environment_error(path, "cannot open", code);
    throw BadDatabaseFile("cannot open results database '" + path + "': " + msg, code);
  }
  sqlite3_busy_timeout(db_, kBusyTimeoutMs);
  disable_fts3_tokenizer(db_);
  try {
    // Before anything is written (journal_mode=WAL rewrites the header): is the file ours?
    require_results_database(identify_database(db_, path), path, true);
    set_wal_mode();
    exec("PRAGMA synchronous=NORMAL");
    exec("PRAGMA foreign_keys=ON");
  } catch (const DbError& e) {
    const bool remove = removable_after_failure(e.code, path);
    sqlite3_close(db_);
    db_ = nullptr;
    if (remove) remove_database_files(path);
    if (dynamic_cast<const BadDatabaseFile*>(&e)) throw;
    if (environment_failure(e.code)) throw environment_error(path, "cannot write", e.code);
    throw BadDatabaseFile("results database '" + path + "': " + e.what(), e.code);
  }
}
// journal_mode=WAL takes an exclusive lock without SQLite's busy handler when another process opens
// the new file at the same instant (it returns SQLITE_BUSY at once): retried for the busy timeout.
void Connection::set_wal_mode() {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(kBusyTimeoutMs);
  for (int wait_ms = 1;; wait_ms = std::min(2 * wait_ms, 100)) {
    try {
      exec("PRAGMA journal_mode=WAL");
      return;
    } catch (const DbError& e) {
      if ((e.code & 0xff) != SQLITE_BUSY || std::chrono::steady_clock::now() > give_up) throw;
    }
    sqlite3_sleep(wait_ms);
  }
}

bool Connection::removable_after_failure(int sqlite_code, const std::string& path) const {
  return created_ && may_remove_created(sqlite_code) && holds_nothing(db_, path);
}

Connection::~Connection() {
  cache_.clear();
  sqlite3_close(db_);
}

void Connection::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw DbError("SQLite: " + msg + " in '" + sql.substr(0, 80) + "'", sqlite3_errcode(db_));
  }
}

void Connection::rollback() noexcept {
  if (!sqlite3_get_autocommit(db_)) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
}

Statement& Connection::prepare(const std::string& sql) {
  auto& slot = cache_[sql];
  if (!slot) slot = std::make_unique<Statement>(db_, sql);
  return *slot;
}

std::int64_t Connection::last_insert_id() const {
  return sqlite3_last_insert_rowid(db_);
}
int Connection::changes() const {
  return sqlite3_changes(db_);
}

std::string utc_now() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string host_name() {
  static const std::string name = [] {  // asked once per process: every run and cache row records it
    char buf[256] = {0};
    if (gethostname(buf, sizeof buf - 1) != 0) return std::string("unknown");
    return std::string(buf);
  }();
  return name;
}

}  // namespace beamride::db
