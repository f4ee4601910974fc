// Output of tabular results as an aligned table, CSV (RFC 4180) or JSON (an array of row objects).
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "db/query.hpp"

namespace beamride::cli {

enum class Format { table, csv, json };
Format parse_format(const std::string& s);  // throws InputError
// An output file (the value of `flag`) must go into an existing directory and must not be a
// directory or a device itself: InputError otherwise, before any work is done.
void require_output_directory(const std::string& path, const std::string& flag);
// Writes path.tmp and renames it to path: a reader sees the old file or the whole new one.
void write_atomically(const std::string& path, const std::string& text);

// The database of a read-only command; InputError naming --db when the file is not one.
std::unique_ptr<db::ReadOnlyDatabase> open_results_database(const std::string& path);
std::string format_result(const db::QueryResult& result, Format format);

// Prints rows as they come, in constant memory: CSV and JSON at once; the table aligns its columns
// on the first kTableSample rows, and a later cell wider than its column pushes the rest of its line
// right. Output goes to the sink in pieces of ~64 KiB.
class RowPrinter {
 public:
  using Sink = std::function<void(const std::string&)>;
  static constexpr std::size_t kTableSample = 1000;
  RowPrinter(Format format, Sink sink);
  ~RowPrinter();
  void columns(const std::vector<std::string>& names);
  void row(const std::vector<db::Value>& values);
  void finish();

 private:
  void emit(const std::string& text);
  void flush_buffer();
  void table_line(const std::vector<std::string>& cells);
  void start_table();
  Format format_;
  Sink sink_;
  std::string buffer_;
  std::vector<std::string> columns_;
  std::vector<std::size_t> width_;
  std::vector<std::vector<std::string>> sample_;
  bool table_started_ = false;
  std::size_t rows_ = 0;
};
RowPrinter::Sink stdout_sink();

// A whole token as a finite number ("1.5", "-2e3") or a count ("42"): nothing for "3xyz", "", " 1",
// "1e6" as a count, or out of range.
std::optional<double> parse_number_token(const std::string& text);
std::optional<std::size_t> parse_count_token(const std::string& text);

}  // namespace beamride::cli
