// The results database schema (docs/database.md) and its migrations. PRAGMA user_version holds the
// schema version; each migration moves the file one version forward inside a transaction.
#include <sqlite3.h>

#include <string>
#include <vector>

#include "db/database.hpp"

namespace beamride::db {

namespace {

// Version 1. Every table a run owns cascades from runs, so removing a run removes its rows.
const char* kSchemaV1 = R"sql(
CREATE TABLE studies (
  id            INTEGER PRIMARY KEY,
  name          TEXT NOT NULL UNIQUE,
  kind          TEXT NOT NULL,
  description   TEXT,
  file_path     TEXT,
  file_sha256   TEXT NOT NULL,
  definition    TEXT NOT NULL,          -- the study file as canonical JSON (json_extract works)
  tool_version  TEXT NOT NULL,
  git_commit    TEXT NOT NULL,
  host          TEXT NOT NULL,
  created_at    TEXT NOT NULL,
  started_at    TEXT,
  finished_at   TEXT,
  wall_s        REAL,
  status        TEXT NOT NULL DEFAULT 'running' CHECK (status IN ('running','complete','failed','interrupted')),
  error         TEXT
);
CREATE TABLE runs (
  id            INTEGER PRIMARY KEY,
  study_id      INTEGER NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
  run_key       TEXT NOT NULL,
  run_index     INTEGER NOT NULL,
  variant       TEXT NOT NULL,
  seed          INTEGER NOT NULL,
  params        TEXT NOT NULL,          -- resolved parameters as canonical JSON
  status        TEXT NOT NULL CHECK (status IN ('running','complete','failed','interrupted')),
  error         TEXT,
  tool_version  TEXT NOT NULL,
  git_commit    TEXT NOT NULL,
  study_sha256  TEXT NOT NULL,
  host          TEXT NOT NULL,
  worker        TEXT,
  started_at    TEXT NOT NULL,
  finished_at   TEXT,
  wall_s        REAL,
  attempts      INTEGER NOT NULL DEFAULT 1,
  UNIQUE (study_id, run_key)
);
CREATE INDEX runs_study ON runs(study_id, status);
-- The run's matrix point and scalar parameters, one row each.
CREATE TABLE run_params (
  run_id        INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  name          TEXT NOT NULL,
  in_matrix     INTEGER NOT NULL,
  value         REAL,                   -- numbers and booleans
  text          TEXT,                   -- strings; arrays and objects as JSON
  PRIMARY KEY (run_id, name)
);
CREATE TABLE metrics (
  run_id        INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  name          TEXT NOT NULL,
  value         REAL,
  text          TEXT,
  PRIMARY KEY (run_id, name)
);
CREATE TABLE evaluations (
  run_id        INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  seq           INTEGER NOT NULL,
  pulse         INTEGER,
  f             REAL,
  status        TEXT NOT NULL,
  message       TEXT,
  wall_s        REAL,
  PRIMARY KEY (run_id, seq)
);
CREATE TABLE evaluation_x (
  run_id        INTEGER NOT NULL,
  seq           INTEGER NOT NULL,
  i             INTEGER NOT NULL,
  value         REAL,
  PRIMARY KEY (run_id, seq, i),
  FOREIGN KEY (run_id, seq) REFERENCES evaluations(run_id, seq) ON DELETE CASCADE
);
CREATE TABLE evaluation_extras (
  run_id        INTEGER NOT NULL,
  seq           INTEGER NOT NULL,
  name          TEXT NOT NULL,
  value         REAL,
  PRIMARY KEY (run_id, seq, name),
  FOREIGN KEY (run_id, seq) REFERENCES evaluations(run_id, seq) ON DELETE CASCADE
);
CREATE TABLE trajectory (
  run_id        INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  pulse         INTEGER NOT NULL,
  t_s REAL, x_m REAL, y_m REAL, z_m REAL, vx_mps REAL, vy_mps REAL, vz_mps REAL,
  p_radps REAL, q_radps REAL, r_radps REAL, qw REAL, qx REAL, qy REAL, qz REAL,
  lateral_offset_m REAL, angular_offset_rad REAL, beam_y_m REAL, beam_z_m REAL,
  objective REAL, evaluations INTEGER, decay_factor REAL,
  PRIMARY KEY (run_id, pulse)
);
CREATE TABLE series (
  run_id        INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  name          TEXT NOT NULL,
  i             INTEGER NOT NULL,
  t             REAL,
  value         REAL,
  PRIMARY KEY (run_id, name, i)
);
CREATE TABLE artifacts (
  id            INTEGER PRIMARY KEY,
  run_id        INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  name          TEXT NOT NULL,
  kind          TEXT NOT NULL,
  path          TEXT NOT NULL,
  description   TEXT
);
CREATE VIEW run_summary AS
  SELECT s.name AS study, s.kind, r.id AS run_id, r.run_key, r.variant, r.seed, r.status, r.error,
         r.wall_s, r.started_at, r.finished_at, r.git_commit, r.tool_version
  FROM runs r JOIN studies s ON s.id = r.study_id;
)sql";

// Version 2 (studies at scale, docs/database.md#layout-schema-version-3). The per-run tables become WITHOUT
// ROWID tables keyed by run (one b-tree each, a run's rows contiguous, no separate primary-key index); x of
// an evaluation is stored in columns x0..x3 with its dimension nx (components from 4 on in evaluation_x_rest)
// and the view evaluation_x lists every component as the table did; metrics keep their recording order in
// seq; processes that run a study register in holders with a heartbeat, and runs.holder names the one that
// claimed a run, so that several processes can share a study; metric_names lists the metric names once (the
// metrics_wide view is built from it without scanning metrics); studies.runs_expected is the study file's run
// count; metric_stats keeps n, sum, sum of squares, min and max of each metric per study and variant over the
// complete runs (the writer adds a run's metrics when it completes; complete runs are never deleted but with
// --fresh, which clears the study's statistics too), so that a study's summary takes milliseconds
// on 10^6 runs; runs_study covers the summary of runs by status and variant. Columns are appended
// at the end, so SELECT * keeps its first columns. Every table a run owns still cascades from runs.
const char* kSchemaV2 = R"sql(
DROP VIEW IF EXISTS metrics_wide;

CREATE TABLE holders (
  id            INTEGER PRIMARY KEY AUTOINCREMENT,   -- never reused: runs.holder stays unambiguous
  host          TEXT NOT NULL,
  pid           INTEGER NOT NULL,
  started_at    TEXT NOT NULL,
  heartbeat_at  REAL NOT NULL,          -- Unix time (s) of the holder's last heartbeat
  lease_s       REAL NOT NULL           -- the holder is dead once its heartbeat is older than this
);
ALTER TABLE runs ADD COLUMN holder INTEGER;          -- holders.id of the process that claimed the run
ALTER TABLE studies ADD COLUMN runs_expected INTEGER;  -- runs in the study file (all shards)

CREATE TABLE run_params_v2 (
  run_id        INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  name          TEXT NOT NULL,
  in_matrix     INTEGER NOT NULL,
  value         REAL,
  text          TEXT,
  PRIMARY KEY (run_id, name)
) WITHOUT ROWID;
INSERT INTO run_params_v2 SELECT run_id, name, in_matrix, value, text FROM run_params;
DROP TABLE run_params;
ALTER TABLE run_params_v2 RENAME TO run_params;

CREATE TABLE metrics_v2 (
  run_id        INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  name          TEXT NOT NULL,
  value         REAL,
  text          TEXT,
  seq           INTEGER NOT NULL DEFAULT 0,   -- the order in which the run recorded it
  PRIMARY KEY (run_id, name)
) WITHOUT ROWID;
INSERT INTO metrics_v2
  SELECT run_id, name, value, text, row_number() OVER (PARTITION BY run_id ORDER BY rowid) - 1 FROM metrics;
DROP TABLE metrics;
ALTER TABLE metrics_v2 RENAME TO metrics;
CREATE TABLE metric_names (name TEXT PRIMARY KEY) WITHOUT ROWID;
INSERT INTO metric_names SELECT DISTINCT name FROM metrics;
CREATE TABLE metric_stats (
  study_id      INTEGER NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
  variant       TEXT NOT NULL,
  name          TEXT NOT NULL,
  n             INTEGER NOT NULL,       -- complete runs with a numeric value
  sum           REAL NOT NULL,
  sum_sq        REAL NOT NULL,
  min           REAL,
  max           REAL,
  seq           INTEGER NOT NULL,       -- the metric's recording position (display order)
  PRIMARY KEY (study_id, variant, name)
) WITHOUT ROWID;
INSERT INTO metric_stats
  SELECT r.study_id, r.variant, m.name, count(*), total(m.value), total(m.value * m.value), min(m.value),
         max(m.value), min(m.seq)
  FROM metrics m JOIN runs r ON r.id = m.run_id WHERE r.status = 'complete' AND m.value IS NOT NULL
  GROUP BY r.study_id, r.variant, m.name;
DROP INDEX runs_study;
CREATE INDEX runs_study ON runs(study_id, status, variant, wall_s);

CREATE TABLE evaluations_v2 (
  run_id        INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  seq           INTEGER NOT NULL,
  pulse         INTEGER,
  f             REAL,
  status        TEXT NOT NULL,
  message       TEXT,
  wall_s        REAL,
  nx            INTEGER NOT NULL DEFAULT 0,   -- components of x
  x0 REAL, x1 REAL, x2 REAL, x3 REAL,         -- the first four; the others in evaluation_x_rest
  PRIMARY KEY (run_id, seq)
) WITHOUT ROWID;
CREATE TABLE evaluation_x_rest (
  run_id        INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  seq           INTEGER NOT NULL,
  i             INTEGER NOT NULL CHECK (i >= 4),
  value         REAL,
  PRIMARY KEY (run_id, seq, i)
) WITHOUT ROWID;
CREATE TABLE evaluation_extras_v2 (
  run_id        INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  seq           INTEGER NOT NULL,
  name          TEXT NOT NULL,
  value         REAL,
  PRIMARY KEY (run_id, seq, name)
) WITHOUT ROWID;
INSERT INTO evaluations_v2
  SELECT e.run_id, e.seq, e.pulse, e.f, e.status, e.message, e.wall_s, coalesce(x.n, 0), x.x0, x.x1, x.x2, x.x3
  FROM evaluations e LEFT JOIN (
    SELECT run_id, seq, max(i) + 1 AS n, max(CASE WHEN i = 0 THEN value END) AS x0,
           max(CASE WHEN i = 1 THEN value END) AS x1, max(CASE WHEN i = 2 THEN value END) AS x2,
           max(CASE WHEN i = 3 THEN value END) AS x3
    FROM evaluation_x GROUP BY run_id, seq) x ON x.run_id = e.run_id AND x.seq = e.seq
  ORDER BY e.run_id, e.seq;
INSERT INTO evaluation_x_rest SELECT run_id, seq, i, value FROM evaluation_x WHERE i >= 4;
INSERT INTO evaluation_extras_v2 SELECT run_id, seq, name, value FROM evaluation_extras;
DROP TABLE evaluation_extras;
DROP TABLE evaluation_x;
DROP TABLE evaluations;
ALTER TABLE evaluations_v2 RENAME TO evaluations;
ALTER TABLE evaluation_extras_v2 RENAME TO evaluation_extras;
CREATE VIEW evaluation_x (run_id, seq, i, value) AS
  SELECT run_id, seq, 0, x0 FROM evaluations WHERE nx > 0
  UNION ALL SELECT run_id, seq, 1, x1 FROM evaluations WHERE nx > 1
  UNION ALL SELECT run_id, seq, 2, x2 FROM evaluations WHERE nx > 2
  UNION ALL SELECT run_id, seq, 3, x3 FROM evaluations WHERE nx > 3
  UNION ALL SELECT run_id, seq, i, value FROM evaluation_x_rest;

CREATE TABLE trajectory_v2 (
  run_id        INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  pulse         INTEGER NOT NULL,
  t_s REAL, x_m REAL, y_m REAL, z_m REAL, vx_mps REAL, vy_mps REAL, vz_mps REAL,
  p_radps REAL, q_radps REAL, r_radps REAL, qw REAL, qx REAL, qy REAL, qz REAL,
  lateral_offset_m REAL, angular_offset_rad REAL, beam_y_m REAL, beam_z_m REAL,
  objective REAL, evaluations INTEGER, decay_factor REAL,
  PRIMARY KEY (run_id, pulse)
) WITHOUT ROWID;
INSERT INTO trajectory_v2 SELECT * FROM trajectory;
DROP TABLE trajectory;
ALTER TABLE trajectory_v2 RENAME TO trajectory;

CREATE TABLE series_v2 (
  run_id        INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  name          TEXT NOT NULL,
  i             INTEGER NOT NULL,
  t             REAL,
  value         REAL,
  PRIMARY KEY (run_id, name, i)
) WITHOUT ROWID;
INSERT INTO series_v2 SELECT run_id, name, i, t, value FROM series;
DROP TABLE series;
ALTER TABLE series_v2 RENAME TO series;
)sql";

// Version 3: the evaluation cache (docs/pulse_design.md#the-evaluation-cache). Results of expensive
// evaluations (a coupled pulse of seconds to minutes) kept by key. An entry belongs to no run: a resumed run,
// a rerun, another variant or another study reads it instead of computing the same point again. IF NOT
// EXISTS: a database written by a pre-release build whose cache was numbered version 2 has these tables
// already under user_version 2 (see design_era_v2()).
const char* kSchemaV3 = R"sql(
CREATE TABLE IF NOT EXISTS evaluation_cache (
  id            INTEGER PRIMARY KEY,
  cache_key     TEXT NOT NULL UNIQUE,   -- SHA-256 of the canonical JSON {kind, inputs, code_version}
  kind          TEXT NOT NULL,          -- what was computed (coupled_pulse)
  inputs        TEXT NOT NULL,          -- canonical JSON of everything the result depends on
  code_version  TEXT NOT NULL,          -- tool version and git commit of the binary that computed it
  status        TEXT NOT NULL CHECK (status IN ('ok','failed')),
  message       TEXT,
  wall_s        REAL,
  study         TEXT,                   -- provenance: the study and run that computed it
  run_key       TEXT,
  host          TEXT NOT NULL,
  created_at    TEXT NOT NULL,
  computations  INTEGER NOT NULL DEFAULT 1  -- more than 1: computed again while recorded (a waste)
);
CREATE TABLE IF NOT EXISTS evaluation_cache_values (
  entry_id      INTEGER NOT NULL REFERENCES evaluation_cache(id) ON DELETE CASCADE,
  name          TEXT NOT NULL,
  value         REAL,
  PRIMARY KEY (entry_id, name)
);
CREATE TABLE IF NOT EXISTS evaluation_cache_series (
  entry_id      INTEGER NOT NULL REFERENCES evaluation_cache(id) ON DELETE CASCADE,
  name          TEXT NOT NULL,
  i             INTEGER NOT NULL,
  t             REAL,
  value         REAL,
  PRIMARY KEY (entry_id, name, i)
);
)sql";

const std::vector<const char*> kMigrations = {kSchemaV1, kSchemaV2, kSchemaV3};

// A pre-release build numbered its evaluation cache version 2 before the layout above became
// version 2: such a file says user_version 2 but has the
// version-1 tables plus the cache (no holders table). It is migrated as version 1; version 3 then
// finds its cache tables in place.
bool design_era_v2(Connection& c) {
  Statement s(
      c.handle(),
      "SELECT (SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'evaluation_cache'),"
      " (SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'holders')");
  s.step();
  return s.column_int(0) == 1 && s.column_int(1) == 0;
}

}  // namespace

int schema_version() {
  return static_cast<int>(kMigrations.size());
}

void migrate(Connection& c) {
  // The version is read inside the write transaction, so two processes opening a new file at
  // once cannot both apply the same migration.
  c.exec("BEGIN IMMEDIATE");
  try {
    int current = 0;
    {
      Statement v(c.handle(), "PRAGMA user_version");
      v.step();
      current = static_cast<int>(v.column_int(0));
    }  // finalized: DROP TABLE refuses to run while a statement is active
    if (current == 2 && design_era_v2(c)) current = 1;
    if (current > schema_version())
      throw BadDatabaseFile("the results database has schema version " + std::to_string(current) +
                            ", newer than this beamride (" + std::to_string(schema_version()) +
                            "): upgrade beamride");
    for (int next = current; next < schema_version(); ++next) c.exec(kMigrations[next]);
    if (current < schema_version()) c.exec("PRAGMA user_version=" + std::to_string(schema_version()));
    // Marks the file as beamride's (new files, and files made before the id was set).
    Statement id(c.handle(), "PRAGMA application_id");
    id.step();
    const bool mark = id.column_int(0) != kApplicationId;
    id.reset();
    if (mark) c.exec("PRAGMA application_id=" + std::to_string(kApplicationId));
    refresh_metrics_view(c);
    c.exec("COMMIT");
  } catch (...) {
    c.rollback();
    throw;
  }
}

const char* const kMetricStatsAccumulate =
    " ON CONFLICT (study_id, variant, name) DO UPDATE SET n = n + excluded.n, sum = sum + excluded.sum, "
    "sum_sq = "
    "sum_sq + excluded.sum_sq, min = min(min, excluded.min), max = max(max, excluded.max), seq = min(seq, "
    "excluded.seq)";

const std::vector<const char*>& run_tables() {
  static const std::vector<const char*> tables = {
      "run_params",        "metrics",    "evaluations", "evaluation_x_rest",
      "evaluation_extras", "trajectory", "series",      "artifacts"};
  return tables;
}

void delete_runs(Connection& c, const std::string& where, std::int64_t id) {
  for (const char* table : run_tables())
    c.prepare(std::string("DELETE FROM ") + table + " WHERE run_id IN (SELECT id FROM runs WHERE " + where +
              ")")
        .bind(1, id)
        .run();
  c.prepare("DELETE FROM runs WHERE " + where).bind(1, id).run();
}

void refresh_metrics_view(Connection& c) {
  std::string cols;
  {
    Statement s(c.handle(), "SELECT name FROM metric_names ORDER BY name");
    while (s.step()) {
      std::string name = s.column_text(0);
      std::string quoted_lit, quoted_id;
      for (char ch : name) {
        quoted_lit += ch == '\'' ? std::string("''") : std::string(1, ch);
        quoted_id += ch == '"' ? std::string("\"\"") : std::string(1, ch);
      }
      cols += ",\n  MAX(CASE WHEN m.name = '" + quoted_lit + "' THEN COALESCE(m.value, m.text) END) AS \"" +
              quoted_id + "\"";
    }
  }
  const std::string sql =
      "CREATE VIEW metrics_wide AS SELECT s.name AS study, r.id AS run_id, r.variant, r.seed, r.status" +
      cols +
      "\nFROM runs r JOIN studies s ON s.id = r.study_id LEFT JOIN metrics m ON m.run_id = r.id GROUP BY "
      "r.id";
  {
    // Unchanged names: leave the view (recreating it changes the schema under other connections).
    Statement s(c.handle(), "SELECT sql FROM sqlite_master WHERE type = 'view' AND name = 'metrics_wide'");
    if (s.step() && s.column_text(0) == sql) return;
  }
  c.exec("DROP VIEW IF EXISTS metrics_wide");
  c.exec(sql);
}

}  // namespace beamride::db
