// Derived tables over the results database that commands and reports share.
#include <algorithm>
#include <map>
#include <stdexcept>

#include "db/query.hpp"

namespace beamride::db {

// runs: the study file's (a shard's database holds a slice of them)
const char* const kStudiesSql =
    "SELECT s.name, s.kind, s.status, max(coalesce(s.runs_expected, 0), count(r.id)) AS runs, "
    "sum(r.status = 'complete') AS complete, "
    "sum(r.status = 'failed') AS failed, s.started_at, s.finished_at, s.wall_s, s.tool_version, "
    "s.git_commit, "
    "s.file_sha256 FROM studies s LEFT JOIN runs r ON r.study_id = s.id GROUP BY s.id ORDER BY s.id";
const char* const kStudyRunsSql =
    "SELECT id AS run_id, run_key, variant, seed, status, error, wall_s, started_at, "
    "finished_at, attempts, "
    "host, git_commit FROM runs WHERE study_id = ?1 ORDER BY run_index, id";

std::int64_t study_id(const ReadOnlyDatabase& db, const std::string& name) {
  const auto r = db.query("SELECT id FROM studies WHERE name = ?1", {name});
  if (!r.rows.empty()) return std::get<std::int64_t>(r.rows[0][0]);
  std::string known;
  for (const auto& row : db.query("SELECT name FROM studies ORDER BY name").rows)
    known += (known.empty() ? "" : ", ") + to_text(row[0]);
  throw std::invalid_argument("no study named '" + name + "' in " + db.path() +
                              (known.empty() ? " (it has no studies)" : " (studies: " + known + ")"));
}

QueryResult metrics_table(const ReadOnlyDatabase& db, const std::string& study_name) {
  const std::int64_t sid = study_id(db, study_name);
  const auto runs = db.query(
      "SELECT id, variant, seed, status FROM runs WHERE study_id = ?1 ORDER BY run_index, id", {sid});
  const auto keys = db.query(
      "SELECT DISTINCT p.name FROM run_params p JOIN runs r ON r.id = p.run_id WHERE r.study_id = ?1 AND "
      "p.in_matrix = 1 ORDER BY p.name",
      {sid});
  const auto names = db.query(
      "SELECT m.name, MIN(m.seq) AS first FROM metrics m JOIN runs r ON r.id = m.run_id WHERE r.study_id = "
      "?1 "
      "GROUP BY m.name ORDER BY first",
      {sid});
  const auto params = db.query(
      "SELECT p.run_id, p.name, COALESCE(p.value, p.text) FROM run_params p JOIN runs r ON r.id = p.run_id "
      "WHERE r.study_id = ?1 AND p.in_matrix = 1",
      {sid});
  const auto values = db.query(
      "SELECT m.run_id, m.name, COALESCE(m.value, m.text) FROM metrics m JOIN runs r ON r.id = m.run_id "
      "WHERE r.study_id = ?1",
      {sid});

  QueryResult out;
  out.columns = {"run_id", "variant"};
  std::map<std::string, std::size_t> column;
  for (const auto& k : keys.rows) {
    column[to_text(k[0])] = out.columns.size();
    out.columns.push_back(to_text(k[0]));
  }
  out.columns.push_back("seed");
  out.columns.push_back("status");
  std::map<std::string, std::size_t> metric_column;
  for (const auto& n : names.rows) {
    std::string name = to_text(n[0]);
    metric_column[name] = out.columns.size();
    // A metric named like a matrix key (scaling_theory records mass_kg) shares nothing with it.
    out.columns.push_back(column.count(name) ? "metric." + name : name);
  }
  std::map<std::int64_t, std::size_t> row_of;
  for (const auto& r : runs.rows) {
    std::vector<Value> row(out.columns.size(), nullptr);
    row[0] = r[0];
    row[1] = r[1];
    row[keys.rows.size() + 2] = r[2];
    row[keys.rows.size() + 3] = r[3];
    row_of[std::get<std::int64_t>(r[0])] = out.rows.size();
    out.rows.push_back(std::move(row));
  }
  for (const auto& p : params.rows) {
    auto it = row_of.find(std::get<std::int64_t>(p[0]));
    if (it != row_of.end()) out.rows[it->second][column.at(to_text(p[1]))] = p[2];
  }
  for (const auto& v : values.rows) {
    auto it = row_of.find(std::get<std::int64_t>(v[0]));
    if (it != row_of.end()) out.rows[it->second][metric_column.at(to_text(v[1]))] = v[2];
  }
  return out;
}

QueryResult metric_columns(const ReadOnlyDatabase& db, const std::string& study_name,
                           const std::vector<std::string>& names) {
  const std::int64_t sid = study_id(db, study_name);
  QueryResult out;
  out.columns = {"run_id", "variant", "seed"};
  out.columns.insert(out.columns.end(), names.begin(), names.end());
  std::map<std::string, std::size_t> column;
  for (std::size_t i = 0; i < names.size(); ++i) column.emplace(names[i], 3 + i);
  std::map<std::int64_t, std::size_t> row_of;
  for (auto& r : db.query("SELECT id, variant, seed FROM runs WHERE study_id = ?1 AND status = 'complete' "
                          "ORDER BY run_index, id",
                          {sid})
                     .rows) {
    std::vector<Value> row(out.columns.size(), nullptr);
    std::copy(r.begin(), r.end(), row.begin());
    row_of[std::get<std::int64_t>(r[0])] = out.rows.size();
    out.rows.push_back(std::move(row));
  }
  const auto values = db.query(
      "SELECT m.run_id, m.name, COALESCE(m.value, m.text) FROM metrics m JOIN runs r ON r.id = m.run_id "
      "WHERE r.study_id = ?1 AND r.status = 'complete'",
      {sid});
  for (const auto& v : values.rows) {
    auto c = column.find(to_text(v[1]));
    auto it = row_of.find(std::get<std::int64_t>(v[0]));
    if (c != column.end() && it != row_of.end()) out.rows[it->second][c->second] = v[2];
  }
  return out;
}

QueryResult runs_summary(const ReadOnlyDatabase& db, const std::string& study_name) {
  const std::int64_t sid = study_id(db, study_name);
  // Answered from the index runs_study (study_id, status, variant, wall_s) alone.
  return db.query(
      "SELECT status, variant, count(*) AS runs, total(wall_s) AS wall_s_sum, avg(wall_s) AS wall_s_mean, "
      "max(wall_s) AS wall_s_max FROM runs INDEXED BY runs_study WHERE study_id = ?1 GROUP BY status, "
      "variant ORDER "
      "BY status, variant",
      {sid});
}

QueryResult metrics_summary(const ReadOnlyDatabase& db, const std::string& study_name) {
  const std::int64_t sid = study_id(db, study_name);
  return db.query(
      "SELECT variant, name AS metric, n, sum / n AS mean, min, max FROM metric_stats WHERE study_id = ?1 "
      "ORDER BY "
      "variant, seq, name",
      {sid});
}

}  // namespace beamride::db
