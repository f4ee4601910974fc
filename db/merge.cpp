#include "db/merge.hpp"

#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>
#include <map>

#include "db/database.hpp"
#include "db/query.hpp"

namespace beamride::db {

namespace {

namespace fs = std::filesystem;

// How complete a run is; the larger wins.
const char* kRank =
    "CASE %s WHEN 'complete' THEN 3 WHEN 'failed' THEN 2 WHEN 'interrupted' THEN 1 ELSE 0 END";

std::string rank(const std::string& column) {
  std::string s = kRank;
  return s.replace(s.find("%s"), 2, column);
}

std::string quote(const std::string& text) {
  std::string out = "'";
  for (char ch : text) out += ch == '\'' ? std::string("''") : std::string(1, ch);
  return out + "'";
}

int user_version(const ReadOnlyDatabase& db) {
  return static_cast<int>(std::get<std::int64_t>(db.query("PRAGMA user_version").rows.at(0).at(0)));
}

// The studies (name -> file hash) of a database, checked to be a beamride database this version reads.
std::map<std::string, std::string> studies_of(const std::string& path, int& version) {
  ReadOnlyDatabase db(path);
  version = user_version(db);
  if (version > schema_version())
    throw MergeRefused("'" + path + "' was written by a newer beamride (schema version " +
                       std::to_string(version) + "): upgrade beamride");
  std::map<std::string, std::string> out;
  for (const auto& row : db.query("SELECT name, file_sha256 FROM studies").rows)
    out[to_text(row[0])] = to_text(row[1]);
  return out;
}

// A copy of an older database, migrated, removed when done.
struct MigratedCopy {
  std::string path;
  explicit MigratedCopy(const std::string& source) {
    path = (fs::temp_directory_path() / ("beamride-merge-" + std::to_string(::getpid()) + "-" +
                                         std::to_string(std::hash<std::string>{}(source)) + ".db"))
               .string();
    fs::remove(path);
    {
      sqlite3* src = nullptr;
      const int rc = sqlite3_open_v2(source.c_str(), &src, SQLITE_OPEN_READONLY, nullptr);
      if (rc == SQLITE_OK) disable_fts3_tokenizer(src);
      char* err = nullptr;
      if (rc != SQLITE_OK ||
          sqlite3_exec(src, ("VACUUM INTO " + quote(path)).c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
        const std::string msg = err ? err : src ? sqlite3_errmsg(src) : "out of memory";
        sqlite3_free(err);
        sqlite3_close(src);
        throw DbError("cannot copy '" + source + "' to migrate it: " + msg);
      }
      sqlite3_close(src);
    }
    Connection c(path);
    migrate(c);
  }
  ~MigratedCopy() {
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path + suffix);
  }
};

std::int64_t scalar(Connection& c, const std::string& sql) {
  Statement s(c.handle(), sql);
  s.step();
  return s.column_int(0);
}

// The evaluation cache of src (db/schema.cpp, version 3): entries OUT lacks are copied under new ids,
// an entry OUT has already (same cache_key) is kept; temp.cache_map maps every src id to OUT's, so
// the cache_entry extras of the runs taken can be renumbered.
void merge_cache(Connection& c) {
  c.exec("DROP TABLE IF EXISTS temp.cache_map");
  c.exec("CREATE TEMP TABLE cache_map (src_id INTEGER PRIMARY KEY, dst_id INTEGER)");
  const std::int64_t base = scalar(c, "SELECT coalesce(max(id), 0) FROM main.evaluation_cache");
  c.exec("INSERT INTO temp.cache_map SELECT s.id, " + std::to_string(base) +
         " + row_number() OVER (ORDER BY s.id) FROM src.evaluation_cache s WHERE s.cache_key NOT IN (SELECT "
         "cache_key FROM main.evaluation_cache)");
  c.exec(
      "INSERT INTO main.evaluation_cache (id, cache_key, kind, inputs, code_version, status, message, "
      "wall_s, "
      "study, run_key, host, created_at, computations) SELECT m.dst_id, s.cache_key, s.kind, s.inputs, "
      "s.code_version, s.status, s.message, s.wall_s, s.study, s.run_key, s.host, s.created_at, "
      "s.computations FROM temp.cache_map m JOIN src.evaluation_cache s ON s.id = m.src_id ORDER BY "
      "m.dst_id");
  c.exec(
      "INSERT INTO main.evaluation_cache_values (entry_id, name, value) SELECT m.dst_id, v.name, v.value "
      "FROM "
      "temp.cache_map m JOIN src.evaluation_cache_values v ON v.entry_id = m.src_id");
  c.exec(
      "INSERT INTO main.evaluation_cache_series (entry_id, name, i, t, value) SELECT m.dst_id, v.name, v.i, "
      "v.t, v.value FROM temp.cache_map m JOIN src.evaluation_cache_series v ON v.entry_id = m.src_id");
  c.exec(
      "INSERT INTO temp.cache_map SELECT s.id, m.id FROM src.evaluation_cache s JOIN main.evaluation_cache m "
      "ON m.cache_key = s.cache_key WHERE s.id NOT IN (SELECT src_id FROM temp.cache_map)");
}

// Merges the attached database `src` into main, in the caller's transaction.
void merge_one(Connection& c, const std::string& source, MergeSummary& sum) {
  // Studies: new ones copied, known ones mapped by name.
  c.exec("DROP TABLE IF EXISTS temp.study_map");
  c.exec("CREATE TEMP TABLE study_map (src INTEGER PRIMARY KEY, dst INTEGER)");
  c.exec(
      "INSERT INTO main.studies (name, kind, description, file_path, file_sha256, definition, tool_version, "
      "git_commit, host, created_at, started_at, finished_at, wall_s, status, error, runs_expected) SELECT "
      "name, "
      "kind, description, file_path, file_sha256, definition, tool_version, git_commit, host, created_at, "
      "started_at, "
      "finished_at, wall_s, status, error, runs_expected FROM src.studies WHERE name NOT IN (SELECT name "
      "FROM "
      "main.studies)");
  c.exec(
      "INSERT INTO temp.study_map SELECT s.id, m.id FROM src.studies s JOIN main.studies m ON m.name = "
      "s.name");
  c.exec(
      "UPDATE main.studies AS m SET started_at = min(coalesce(m.started_at, s.started_at), "
      "coalesce(s.started_at, "
      "m.started_at)), finished_at = max(coalesce(m.finished_at, s.finished_at), coalesce(s.finished_at, "
      "m.finished_at)), wall_s = max(coalesce(m.wall_s, s.wall_s), coalesce(s.wall_s, m.wall_s)), "
      "runs_expected = coalesce(m.runs_expected, "
      "s.runs_expected) FROM src.studies s WHERE s.name = m.name");

  // The runs of src that are more complete than OUT's of the same key (or that OUT lacks).
  c.exec("DROP TABLE IF EXISTS temp.pick");
  c.exec("CREATE TEMP TABLE pick (src_id INTEGER PRIMARY KEY, replaced INTEGER)");
  c.exec(
      "INSERT INTO temp.pick SELECT r.id, m.id FROM src.runs r JOIN temp.study_map sm ON sm.src = "
      "r.study_id LEFT JOIN main.runs m ON m.study_id = sm.dst AND m.run_key = r.run_key WHERE m.id IS NULL "
      "OR " +
      rank("r.status") + " > " + rank("m.status"));
  const std::int64_t candidates =
      scalar(c, "SELECT count(*) FROM src.runs r JOIN temp.study_map sm ON sm.src = r.study_id");
  const std::int64_t picked = scalar(c, "SELECT count(*) FROM temp.pick");
  const std::int64_t replaced = scalar(c, "SELECT count(*) FROM temp.pick WHERE replaced IS NOT NULL");
  sum.runs_added += static_cast<std::size_t>(picked - replaced);
  sum.runs_replaced += static_cast<std::size_t>(replaced);
  sum.runs_kept += static_cast<std::size_t>(candidates - picked);
  if (picked == 0) return;
  // Their rows go with them: this connection enforces foreign keys (ON DELETE CASCADE).
  c.exec("DELETE FROM main.runs WHERE id IN (SELECT replaced FROM temp.pick WHERE replaced IS NOT NULL)");
  const std::int64_t base = scalar(c, "SELECT coalesce(max(id), 0) FROM main.runs");
  c.exec("DROP TABLE IF EXISTS temp.idmap");
  c.exec("CREATE TEMP TABLE idmap (src_id INTEGER PRIMARY KEY, dst_id INTEGER)");
  c.exec("INSERT INTO temp.idmap SELECT src_id, " + std::to_string(base) +
         " + row_number() OVER (ORDER BY src_id) FROM temp.pick");

  c.exec(
      "INSERT INTO main.runs (id, study_id, run_key, run_index, variant, seed, params, status, error, "
      "tool_version, "
      "git_commit, study_sha256, host, worker, started_at, finished_at, wall_s, attempts, holder) SELECT "
      "p.dst_id, "
      "sm.dst, r.run_key, r.run_index, r.variant, r.seed, r.params, CASE r.status WHEN 'running' THEN "
      "'interrupted' "
      "ELSE r.status END, CASE r.status WHEN 'running' THEN " +
      quote("running in " + source + " when it was merged") +
      " ELSE r.error END, r.tool_version, r.git_commit, r.study_sha256, r.host, r.worker, r.started_at, "
      "r.finished_at, r.wall_s, r.attempts, NULL FROM temp.idmap p JOIN src.runs r ON r.id = p.src_id JOIN "
      "temp.study_map sm ON sm.src = r.study_id");
  // Every row the picked runs own, renumbered: each table of run_tables() with all its columns but
  // run_id and a table's own row id (both migrated to this version, so the columns are the same).
  for (const char* table : run_tables()) {
    std::string cols, prefixed;
    Statement info(c.handle(), "SELECT name FROM pragma_table_info(?1, 'main') ORDER BY cid");
    info.bind(1, table);
    while (info.step()) {
      const std::string col = info.column_text(0);
      if (col == "run_id" || col == "id") continue;
      cols += (cols.empty() ? "" : ", ") + col;
      prefixed += (prefixed.empty() ? "" : ", ") + std::string("x.") + col;
    }
    c.exec(std::string("INSERT INTO main.") + table + " (run_id, " + cols + ") SELECT p.dst_id, " + prefixed +
           " FROM temp.idmap p JOIN src." + table + " x ON x.run_id = p.src_id ORDER BY p.dst_id");
  }
  // An evaluation's cache_entry extra names an evaluation_cache row: OUT's id of the same entry.
  c.exec(
      "UPDATE main.evaluation_extras AS x SET value = m.dst_id FROM temp.cache_map m WHERE x.name = "
      "'cache_entry' AND x.value = m.src_id AND x.run_id IN (SELECT dst_id FROM temp.idmap)");
  c.exec("INSERT OR IGNORE INTO main.metric_names SELECT name FROM src.metric_names");
  // The statistics of the complete runs taken (a run replaced in OUT was never complete, so it had
  // added nothing to them).
  c.exec(
      std::string(
          "INSERT INTO main.metric_stats (study_id, variant, name, n, sum, sum_sq, min, max, seq) SELECT "
          "r.study_id, r.variant, m.name, count(*), total(m.value), total(m.value * m.value), min(m.value), "
          "max(m.value), min(m.seq) FROM temp.idmap p JOIN main.runs r ON r.id = p.dst_id JOIN main.metrics "
          "m ON "
          "m.run_id = r.id WHERE r.status = 'complete' AND m.value IS NOT NULL GROUP BY r.study_id, "
          "r.variant, "
          "m.name ORDER BY 1, 2, 3") +
      kMetricStatsAccumulate);
}

// Each merged study's status from its runs.
void recompute_status(Connection& c) {
  c.exec(
      "UPDATE main.studies AS s SET status = CASE WHEN n.complete = coalesce(s.runs_expected, n.total) AND "
      "n.complete "
      "= n.total THEN 'complete' WHEN n.complete + n.failed = coalesce(s.runs_expected, n.total) AND "
      "n.complete + "
      "n.failed = n.total THEN 'failed' ELSE 'interrupted' END, error = CASE WHEN n.failed > 0 THEN n.failed "
      "|| ' of "
      "' || coalesce(s.runs_expected, n.total) || ' runs failed' WHEN n.complete < coalesce(s.runs_expected, "
      "n.total) THEN (coalesce(s.runs_expected, n.total) - n.complete) || ' of ' || "
      "coalesce(s.runs_expected, "
      "n.total) || ' runs not complete' END FROM (SELECT study_id, count(*) AS total, sum(status = "
      "'complete') AS "
      "complete, sum(status = 'failed') AS failed FROM main.runs GROUP BY study_id) n WHERE n.study_id = "
      "s.id AND "
      "s.id IN (SELECT dst FROM temp.study_map)");
}

// The URI that attaches an input read-only. A database on read-only media (its directory cannot be
// written, so no -shm can be made) without a -wal file has every row in the main file: immutable
// reads it without the -shm, as ReadOnlyDatabase does.
std::string input_uri(const std::string& path) {
  const std::string abs = fs::absolute(path).string();
  const bool read_only_dir = ::access(fs::path(abs).parent_path().c_str(), W_OK) != 0;
  std::error_code ec;
  return file_uri(abs, read_only_dir && !fs::exists(path + "-wal", ec) ? "immutable=1" : "mode=ro");
}

void merge_into(Connection& c, const std::vector<std::string>& inputs, const std::vector<int>& versions,
                MergeSummary& sum) {
  migrate(c);
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    std::unique_ptr<MigratedCopy> copy;
    if (versions[k] < schema_version()) copy = std::make_unique<MigratedCopy>(inputs[k]);
    c.exec("ATTACH DATABASE " +
           quote(copy ? file_uri(fs::absolute(copy->path).string(), "mode=ro") : input_uri(inputs[k])) +
           " AS src");
    try {
      c.exec("BEGIN IMMEDIATE");
      merge_cache(c);
      merge_one(c, inputs[k], sum);
      recompute_status(c);
      refresh_metrics_view(c);
      c.exec("COMMIT");
    } catch (...) {
      c.rollback();
      try {
        c.exec("DETACH DATABASE src");
      } catch (...) {  // the error being handled is the one to report
      }
      throw;
    }
    c.exec("DETACH DATABASE src");
  }
  sum.studies = static_cast<std::size_t>(scalar(c, "SELECT count(*) FROM studies"));
  sum.total = static_cast<std::size_t>(scalar(c, "SELECT count(*) FROM runs"));
  sum.complete = static_cast<std::size_t>(scalar(c, "SELECT count(*) FROM runs WHERE status = 'complete'"));
}

}  // namespace

MergeSummary merge_databases(const std::string& out, const std::vector<std::string>& inputs) {
  // Everything is checked before OUT is touched.
  std::map<std::string, std::pair<std::string, std::string>> hashes;  // study -> (hash, where)
  auto check = [&](const std::string& path, const std::map<std::string, std::string>& studies) {
    for (const auto& [name, hash] : studies) {
      auto [it, inserted] = hashes.emplace(name, std::make_pair(hash, path));
      if (!inserted && it->second.first != hash)
        throw MergeRefused("study '" + name + "' has study-file hash " + hash.substr(0, 12) + "… in '" +
                           path + "' but " + it->second.first.substr(0, 12) + "… in '" + it->second.second +
                           "': only databases of the same study file merge");
    }
  };
  const bool out_exists = fs::exists(out);
  int version = 0;
  if (out_exists) check(out, studies_of(out, version));
  std::vector<int> versions;
  for (const auto& in : inputs) {
    if (out_exists && fs::equivalent(in, out)) throw MergeRefused("'" + in + "' is the output database");
    check(in, studies_of(in, version));
    versions.push_back(version);
  }

  MergeSummary sum;
  auto c = std::make_unique<Connection>(out, Connection::Use::shared, true);
  try {
    merge_into(*c, inputs, versions, sum);
  } catch (const DbError& e) {
    // An OUT this merge created is removed whole (the inputs still hold every row); a full disk or
    // read-only media is named with OUT's path.
    const bool created = c->created() && may_remove_created(e.code);
    c.reset();
    if (created) remove_database_files(out);
    if (environment_failure(e.code) && !dynamic_cast<const BadDatabaseFile*>(&e))
      throw DbError(
          std::string(environment_error(out, "cannot merge into", e.code).what()) + " (" + e.what() + ")",
          e.code);
    throw;
  } catch (...) {
    const bool created = c->created();
    c.reset();
    if (created) remove_database_files(out);
    throw;
  }
  return sum;
}

}  // namespace beamride::db
