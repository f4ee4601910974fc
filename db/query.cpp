#include "db/query.hpp"

#include <sqlite3.h>
#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <set>

#include "db/database.hpp"

namespace beamride::db {

namespace {

// PRAGMAs that read with an argument (PRAGMA table_info(runs)); any other PRAGMA with an
// argument is an assignment and refused.
const std::set<std::string> kReadPragmasWithArgument = {
    "table_info",       "table_xinfo",       "index_list",      "index_info",  "index_xinfo",
    "foreign_key_list", "foreign_key_check", "integrity_check", "quick_check", "table_list"};

int authorize(void*, int action, const char* a1, const char* a2, const char*, const char*) {
  switch (action) {
    case SQLITE_READ:
    case SQLITE_SELECT:
    case SQLITE_FUNCTION:
    case SQLITE_RECURSIVE:
      return SQLITE_OK;
    case SQLITE_PRAGMA: {
      if (!a2) return SQLITE_OK;
      std::string name = a1 ? a1 : "";
      for (auto& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      return kReadPragmasWithArgument.count(name) ? SQLITE_OK : SQLITE_DENY;
    }
    default:
      return SQLITE_DENY;  // INSERT, UPDATE, DELETE, CREATE, DROP, ALTER, ATTACH, DETACH, transactions, …
  }
}

}  // namespace

double to_double(const Value& v) {
  if (std::holds_alternative<double>(v)) return std::get<double>(v);
  if (std::holds_alternative<std::int64_t>(v)) return static_cast<double>(std::get<std::int64_t>(v));
  return std::nan("");
}

std::string to_text(const Value& v) {
  struct Visitor {
    std::string operator()(std::nullptr_t) const { return ""; }
    std::string operator()(std::int64_t x) const { return std::to_string(x); }
    std::string operator()(double x) const {
      if (!std::isfinite(x)) return std::isnan(x) ? "nan" : (x > 0 ? "inf" : "-inf");
      char buf[64];
      auto res = std::to_chars(buf, buf + sizeof buf, x);
      return std::string(buf, res.ptr);
    }
    std::string operator()(const std::string& s) const { return s; }
  };
  return std::visit(Visitor{}, v);
}

int QueryResult::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  return -1;
}

std::string file_uri(const std::string& path, const char* query) {
  static const char* hex = "0123456789ABCDEF";
  std::string out = "file:";
  for (unsigned char c : path) {
    if (std::isalnum(c) || c == '/' || c == '-' || c == '_' || c == '.' || c == '~')
      out += static_cast<char>(c);
    else
      out += {'%', hex[c >> 4], hex[c & 15]};
  }
  return out + "?" + query;
}

void disable_fts3_tokenizer(sqlite3* db) {
  sqlite3_db_config(db, SQLITE_DBCONFIG_ENABLE_FTS3_TOKENIZER, 0, nullptr);
}

namespace {

sqlite3* open_read_only(const std::string& path, bool immutable) {
  sqlite3* db = nullptr;
  const int rc = immutable ? sqlite3_open_v2(file_uri(path, "immutable=1").c_str(), &db,
                                             SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr)
                           : sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  if (rc != SQLITE_OK) {
    const std::string msg = db ? sqlite3_errmsg(db) : "out of memory";
    const int code = db ? sqlite3_errcode(db) : SQLITE_NOMEM;
    sqlite3_close(db);
    throw BadDatabaseFile("cannot open results database '" + path + "': " + msg, code);
  }
  sqlite3_busy_timeout(db, 10000);
  disable_fts3_tokenizer(db);
  return db;
}

}  // namespace

ReadOnlyDatabase::ReadOnlyDatabase(const std::string& path) : path_(path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw BadDatabaseFile("cannot open results database '" + path + "': " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw BadDatabaseFile("'" + path + "' is not a file (a results database is one)");
  db_ = open_read_only(path, false);
  DatabaseIdentity id;
  try {
    id = identify_database(db_, path);
  } catch (const DbError& e) {
    sqlite3_close(db_);
    db_ = nullptr;
    // A WAL database needs its -shm file; in a directory we cannot write, SQLite cannot create it.
    // Without a -wal file every row is in the main file, and opening it immutable reads it without
    // the -shm (and without locks: nothing can write there anyway).
    const bool no_wal = ::stat((path + "-wal").c_str(), &st) != 0;
    if (!(e.code == SQLITE_CANTOPEN || e.code == SQLITE_READONLY) || !no_wal) throw;
    db_ = open_read_only(path, true);
    try {
      id = identify_database(db_, path);
    } catch (...) {
      sqlite3_close(db_);
      db_ = nullptr;
      throw;
    }
  }
  try {
    require_results_database(id, path, false);
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
  sqlite3_set_authorizer(db_, authorize, nullptr);
}

ReadOnlyDatabase::~ReadOnlyDatabase() {
  sqlite3_close(db_);
}

QueryResult ReadOnlyDatabase::query(const std::string& sql, const std::vector<Value>& params) const {
  QueryResult out;
  stream(
      sql, params, [&](const std::vector<std::string>& columns) { out.columns = columns; },
      [&](std::vector<Value>& row) { out.rows.push_back(std::move(row)); });
  return out;
}

void ReadOnlyDatabase::stream(const std::string& sql, const std::vector<Value>& params,
                              const std::function<void(const std::vector<std::string>&)>& on_columns,
                              const std::function<void(std::vector<Value>&)>& on_row) const {
  sqlite3_stmt* raw = nullptr;
  const char* tail = nullptr;
  const int rc = sqlite3_prepare_v2(db_, sql.c_str(), static_cast<int>(sql.size()), &raw, &tail);
  if (rc == SQLITE_AUTH)
    throw QueryRefused("refused: queries may only read (" + std::string(sqlite3_errmsg(db_)) + ")");
  if (rc != SQLITE_OK) throw DbError(std::string("SQL error: ") + sqlite3_errmsg(db_));
  std::unique_ptr<sqlite3_stmt, int (*)(sqlite3_stmt*)> stmt(raw, sqlite3_finalize);
  if (!stmt) throw DbError("SQL error: empty statement");
  for (const char* p = tail; p && *p; ++p)
    if (!std::isspace(static_cast<unsigned char>(*p)) && *p != ';')
      throw QueryRefused("refused: one statement per query");
  // SQLite reports most PRAGMAs as writing even when they only read; for those the authorizer
  // decides (an assignment is refused) and the connection is read-only anyway.
  std::size_t first = sql.find_first_not_of(" \t\r\n");
  std::string head = first == std::string::npos ? "" : sql.substr(first, 6);
  for (auto& ch : head) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  if (head != "PRAGMA" && !sqlite3_stmt_readonly(stmt.get()))
    throw QueryRefused("refused: queries may only read");
  for (std::size_t i = 0; i < params.size(); ++i) {
    const int idx = static_cast<int>(i + 1);
    std::visit(
        [&](const auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, std::nullptr_t>)
            sqlite3_bind_null(stmt.get(), idx);
          else if constexpr (std::is_same_v<T, std::int64_t>)
            sqlite3_bind_int64(stmt.get(), idx, v);
          else if constexpr (std::is_same_v<T, double>)
            sqlite3_bind_double(stmt.get(), idx, v);
          else
            sqlite3_bind_text(stmt.get(), idx, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
        },
        params[i]);
  }
  const int n = sqlite3_column_count(stmt.get());
  std::vector<std::string> columns;
  for (int i = 0; i < n; ++i) columns.emplace_back(sqlite3_column_name(stmt.get(), i));
  on_columns(columns);
  std::vector<Value> row;
  for (;;) {
    const int s = sqlite3_step(stmt.get());
    if (s == SQLITE_DONE) break;
    if (s != SQLITE_ROW) throw DbError(std::string("SQL error: ") + sqlite3_errmsg(db_));
    row.clear();
    row.reserve(n);
    for (int i = 0; i < n; ++i) {
      switch (sqlite3_column_type(stmt.get(), i)) {
        case SQLITE_INTEGER:
          row.emplace_back(static_cast<std::int64_t>(sqlite3_column_int64(stmt.get(), i)));
          break;
        case SQLITE_FLOAT:
          row.emplace_back(sqlite3_column_double(stmt.get(), i));
          break;
        case SQLITE_NULL:
          row.emplace_back(nullptr);
          break;
        default: {
          const auto* t = reinterpret_cast<const char*>(sqlite3_column_text(stmt.get(), i));
          row.emplace_back(std::string(t ? t : "", sqlite3_column_bytes(stmt.get(), i)));
        }
      }
    }
    on_row(row);
  }
}

}  // namespace beamride::db
