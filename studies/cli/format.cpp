#include "studies/cli/format.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "db/database.hpp"
#include "studies/files/input_error.hpp"

namespace beamride::cli {

Format parse_format(const std::string& s) {
  if (s == "table") return Format::table;
  if (s == "csv") return Format::csv;
  if (s == "json") return Format::json;
  throw studies::InputError("command line",
                            studies::InputIssue{"--format", "table, csv or json", "'" + s + "'"});
}

void require_output_directory(const std::string& path, const std::string& flag) {
  const auto bad = [&](const std::string& found) {
    return studies::InputError("command line",
                               studies::InputIssue{flag, "a file in an existing directory", found});
  };
  if (path.empty()) throw bad("an empty file name");
  std::error_code ec;
  const auto dir = std::filesystem::absolute(path, ec).parent_path();
  if (ec) throw bad("'" + path + "' (" + ec.message() + ")");
  if (!std::filesystem::is_directory(dir, ec)) throw bad("no directory " + dir.string());
  const auto status = std::filesystem::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) throw bad("'" + path + "' (" + ec.message() + ")");
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    throw bad("'" + path + "', which is " +
              (std::filesystem::is_directory(status) ? "a directory" : "not a regular file"));
}

std::unique_ptr<db::ReadOnlyDatabase> open_results_database(const std::string& path) {
  try {
    return std::make_unique<db::ReadOnlyDatabase>(path);
  } catch (const db::BadDatabaseFile& e) {
    throw studies::InputError(path,
                              studies::InputIssue{"--db", "an existing beamride results database", e.what()});
  }
}

std::optional<double> parse_number_token(const std::string& text) {
  double x = 0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, x);
  if (text.empty() || r.ec != std::errc() || r.ptr != end || !std::isfinite(x)) return std::nullopt;
  return x;
}

std::optional<std::size_t> parse_count_token(const std::string& text) {
  std::size_t n = 0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, n);
  if (text.empty() || r.ec != std::errc() || r.ptr != end) return std::nullopt;
  return n;
}

namespace {

std::string cell_text(const db::Value& v, bool for_table) {
  if (for_table && std::holds_alternative<double>(v)) {
    const double x = std::get<double>(v);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", x);
    return buf;
  }
  return db::to_text(v);
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

RowPrinter::RowPrinter(Format format, Sink sink) : format_(format), sink_(std::move(sink)) {}

RowPrinter::~RowPrinter() = default;

void RowPrinter::emit(const std::string& text) {
  buffer_ += text;
  if (buffer_.size() >= 1 << 16) flush_buffer();
}

void RowPrinter::flush_buffer() {
  if (!buffer_.empty()) sink_(buffer_);
  buffer_.clear();
}

void RowPrinter::columns(const std::vector<std::string>& names) {
  columns_ = names;
  if (format_ == Format::csv) {
    std::string line;
    for (std::size_t i = 0; i < names.size(); ++i) line += (i ? "," : "") + csv_field(names[i]);
    emit(line + "\n");
  } else if (format_ == Format::json) {
    emit("[");
  } else {
    width_.resize(names.size());
    for (std::size_t i = 0; i < names.size(); ++i) width_[i] = names[i].size();
  }
}

void RowPrinter::table_line(const std::vector<std::string>& cells) {
  std::string line;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    line += cells[i];
    if (i + 1 < cells.size())
      line += std::string(width_[i] > cells[i].size() ? width_[i] - cells[i].size() + 2 : 2, ' ');
  }
  emit(line + "\n");
}

void RowPrinter::start_table() {
  table_started_ = true;
  table_line(columns_);
  std::vector<std::string> rule;
  for (auto w : width_) rule.push_back(std::string(w, '-'));
  table_line(rule);
  for (const auto& cells : sample_) table_line(cells);
  sample_.clear();
  sample_.shrink_to_fit();
}

void RowPrinter::row(const std::vector<db::Value>& values) {
  ++rows_;
  if (format_ == Format::csv) {
    std::string line;
    for (std::size_t i = 0; i < values.size(); ++i)
      line += (i ? "," : "") + csv_field(db::to_text(values[i]));
    emit(line + "\n");
    return;
  }
  if (format_ == Format::json) {
    nlohmann::json o = nlohmann::json::object();
    for (std::size_t i = 0; i < columns_.size() && i < values.size(); ++i) {
      std::visit(
          [&](const auto& v) {
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, std::nullptr_t>)
              o[columns_[i]] = nullptr;
            else if constexpr (std::is_same_v<T, double>) {
              if (std::isfinite(v))
                o[columns_[i]] = v;
              else
                o[columns_[i]] = nullptr;
            } else
              o[columns_[i]] = v;
          },
          values[i]);
    }
    // The layout of nlohmann's dump(2) of the whole array, one row at a time.
    std::string text = o.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
    std::string indented = rows_ == 1 ? "\n  " : ",\n  ";
    for (char c : text) {
      indented += c;
      if (c == '\n') indented += "  ";
    }
    emit(indented);
    return;
  }
  std::vector<std::string> cells;
  for (std::size_t i = 0; i < values.size() && i < columns_.size(); ++i)
    cells.push_back(cell_text(values[i], true));
  if (table_started_) {
    table_line(cells);
    return;
  }
  for (std::size_t i = 0; i < cells.size(); ++i) width_[i] = std::max(width_[i], cells[i].size());
  sample_.push_back(std::move(cells));
  if (sample_.size() >= kTableSample) start_table();
}

void RowPrinter::finish() {
  if (format_ == Format::json) emit(rows_ ? "\n]\n" : "]\n");
  if (format_ == Format::table) {
    if (!table_started_) start_table();
    if (rows_ == 0) emit("(no rows)\n");
  }
  flush_buffer();
}

std::string format_result(const db::QueryResult& r, Format format) {
  std::string out;
  RowPrinter p(format, [&](const std::string& text) { out += text; });
  p.columns(r.columns);
  for (const auto& row : r.rows) p.row(row);
  p.finish();
  return out;
}

RowPrinter::Sink stdout_sink() {
  return [](const std::string& text) { std::fwrite(text.data(), 1, text.size(), stdout); };
}

}  // namespace beamride::cli
