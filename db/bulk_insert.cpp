#include "db/bulk_insert.hpp"

#include <sqlite3.h>

#include <cmath>
#include <stdexcept>

#include "db/database.hpp"

namespace beamride::db {

BulkInsert::BulkInsert(Connection& c, std::string head, int columns, int max_rows)
    : c_(c),
      head_(std::move(head)),
      columns_(columns),
      max_rows_(std::max(1, std::min(max_rows, 32000 / columns))) {
  cells_.reserve(static_cast<std::size_t>(columns_ * max_rows_));
  statements_.resize(static_cast<std::size_t>(max_rows_) + 1);
}

BulkInsert::~BulkInsert() = default;

BulkInsert& BulkInsert::add(std::int64_t v) {
  cells_.push_back({Cell::integer, v, 0, {}});
  return *this;
}
BulkInsert& BulkInsert::add(double v) {
  if (std::isfinite(v))
    cells_.push_back({Cell::real, 0, v, {}});
  else
    cells_.push_back({});
  return *this;
}
BulkInsert& BulkInsert::add(std::string_view v) {
  cells_.push_back({Cell::text, 0, 0, v});
  return *this;
}
BulkInsert& BulkInsert::add(std::nullptr_t) {
  cells_.push_back({});
  return *this;
}

void BulkInsert::end_row() {
  if (cells_.size() != static_cast<std::size_t>(columns_ * (pending_rows_ + 1)))
    throw std::logic_error("BulkInsert: a row of " + head_ + " has the wrong number of values");
  if (++pending_rows_ == max_rows_) execute(pending_rows_);
}

void BulkInsert::flush() {
  if (pending_rows_ > 0) execute(pending_rows_);
}

Statement& BulkInsert::statement(int rows) {
  auto& slot = statements_[static_cast<std::size_t>(rows)];
  if (!slot) {
    std::string sql = head_ + " VALUES ";
    std::string row = "(";
    for (int i = 0; i < columns_; ++i) row += i ? ",?" : "?";
    row += ")";
    for (int r = 0; r < rows; ++r) sql += (r ? "," : "") + row;
    slot = std::make_unique<Statement>(c_.handle(), sql);
  }
  return *slot;
}

void BulkInsert::execute(int rows) {
  Statement& st = statement(rows);
  sqlite3_stmt* h = st.handle();
  for (std::size_t k = 0; k < cells_.size(); ++k) {
    const Cell& cell = cells_[k];
    const int idx = static_cast<int>(k) + 1;
    switch (cell.type) {
      case Cell::null:
        sqlite3_bind_null(h, idx);
        break;
      case Cell::integer:
        sqlite3_bind_int64(h, idx, cell.i);
        break;
      case Cell::real:
        sqlite3_bind_double(h, idx, cell.d);
        break;
      case Cell::text:
        sqlite3_bind_text(h, idx, cell.s.data(), static_cast<int>(cell.s.size()), SQLITE_STATIC);
        break;
    }
  }
  cells_.clear();
  pending_rows_ = 0;
  st.step();  // throws (after resetting) on a constraint violation
  sqlite3_reset(h);
  rows_written_ += static_cast<std::size_t>(rows);
}

}  // namespace beamride::db
