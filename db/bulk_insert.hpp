// Multi-row prepared INSERTs for the single writer: rows are bound into
// `INSERT … VALUES (…), (…), …` statements of up to max_rows rows, each row count prepared once
// and kept for the object's lifetime. One statement of 64 rows costs about a third of 64
// one-row statements (the per-statement work of sqlite3_step and sqlite3_reset is paid once).
//
// Usage: add() `columns` values per row, end_row(), and flush() before the bound strings go out of
// scope (text is bound without a copy) and before any other statement reads the table.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace beamride::db {

class Connection;
class Statement;

class BulkInsert {
 public:
  // head: "INSERT INTO t (a, b, c)" or "INSERT OR REPLACE INTO t (a, b, c)"; columns: 3.
  BulkInsert(Connection& c, std::string head, int columns, int max_rows = 64);
  ~BulkInsert();
  BulkInsert(const BulkInsert&) = delete;
  BulkInsert& operator=(const BulkInsert&) = delete;

  BulkInsert& add(std::int64_t v);
  BulkInsert& add(double v);  // NaN and infinities are stored as NULL
  BulkInsert& add(std::string_view v);
  BulkInsert& add(std::nullptr_t);
  BulkInsert& add(const std::optional<double>& v) { return v ? add(*v) : add(nullptr); }
  BulkInsert& add(const std::optional<std::string>& v) {
    return v ? add(std::string_view(*v)) : add(nullptr);
  }
  void end_row();  // executes a full statement every max_rows rows
  void flush();    // executes the rows still pending
  std::size_t rows_written() const { return rows_written_; }

 private:
  struct Cell {
    enum Type : std::uint8_t { null, integer, real, text } type = null;
    std::int64_t i = 0;
    double d = 0;
    std::string_view s;
  };
  Statement& statement(int rows);
  void execute(int rows);

  Connection& c_;
  std::string head_;
  int columns_, max_rows_;
  std::vector<Cell> cells_;
  int pending_rows_ = 0;
  std::size_t rows_written_ = 0;
  std::vector<std::unique_ptr<Statement>> statements_;  // by row count
};

}  // namespace beamride::db
