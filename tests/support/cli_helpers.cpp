#include "tests/support/cli_helpers.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "db/writer.hpp"

extern char** environ;

namespace beamride::testing {

namespace {
std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
std::atomic<int> counter{0};

// Runs build/beamride in dir after the prefix (a program that runs it, or nothing). Its stdout and
// stderr go to files of this call's own under the temporary directory, never into dir: tests
// running at once share directories (the source tree), and one's output must not be another's.
CommandResult run_in(const std::filesystem::path& dir, const std::string& prefix,
                     const std::vector<std::string>& args) {
  const std::string stem = "beamride-cmd-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  const auto out = std::filesystem::temp_directory_path() / (stem + ".out");
  const auto err = std::filesystem::temp_directory_path() / (stem + ".err");
  std::string cmd = "cd " + quote(dir.string()) + " && " + prefix + quote(BEAMRIDE_BINARY);
  for (const auto& a : args) cmd += " " + quote(a);
  cmd += " >" + quote(out.string()) + " 2>" + quote(err.string()) + " </dev/null";
  const int raw = std::system(cmd.c_str());
  CommandResult r;
  if (WIFEXITED(raw))
    r.status = WEXITSTATUS(raw);
  else if (WIFSIGNALED(raw))
    r.status = 128 + WTERMSIG(raw);
  r.out = read_file(out);
  r.err = read_file(err);
  std::error_code ec;
  std::filesystem::remove(out, ec);
  std::filesystem::remove(err, ec);
  return r;
}
}  // namespace

TempDir::TempDir() {
  path = std::filesystem::temp_directory_path() /
         ("beamride-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::filesystem::remove_all(path);
  std::filesystem::create_directories(path);
}
TempDir::~TempDir() {
  std::filesystem::remove_all(path);
}

void write_file(const std::filesystem::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

std::string read_file(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

CommandResult run_beamride(const std::vector<std::string>& args, const std::filesystem::path& dir) {
  return run_in(dir, "", args);
}

CommandResult run_beamride_unprivileged(const std::vector<std::string>& args,
                                        const std::filesystem::path& dir) {
  return run_in(dir, ::geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : "", args);
}

namespace {
// Runs a query on a database file opened read-only, calling row(statement) for every result row.
template <class Row>
void sql_query(const std::filesystem::path& db, const std::string& sql, Row&& row) {
  sqlite3* h = nullptr;
  if (sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(h);
    throw std::runtime_error("cannot open " + db.string());
  }
  sqlite3_busy_timeout(h, 5000);
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(h, sql.c_str(), -1, &s, nullptr) != SQLITE_OK) {
    const std::string msg = sqlite3_errmsg(h);
    sqlite3_close(h);
    throw std::runtime_error(msg + " in " + sql);
  }
  while (sqlite3_step(s) == SQLITE_ROW && row(s)) {
  }
  sqlite3_finalize(s);
  sqlite3_close(h);
}
}  // namespace

long long sql_int(const std::filesystem::path& db, const std::string& sql) {
  long long v = -1;
  sql_query(db, sql, [&](sqlite3_stmt* s) {
    v = sqlite3_column_int64(s, 0);
    return false;  // the first row only
  });
  return v;
}

std::vector<std::string> sql_rows(const std::filesystem::path& db, const std::string& sql) {
  std::vector<std::string> out;
  sql_query(db, sql, [&](sqlite3_stmt* s) {
    std::string row;
    for (int i = 0; i < sqlite3_column_count(s); ++i) {
      const auto* t = sqlite3_column_text(s, i);
      row += (i ? "|" : "") + (t ? std::string(reinterpret_cast<const char*>(t)) : std::string("NULL"));
    }
    out.push_back(std::move(row));
    return true;
  });
  return out;
}

std::string sql_text(const std::filesystem::path& db, const std::string& sql) {
  std::string v;
  sql_query(db, sql, [&](sqlite3_stmt* s) {
    const auto* t = sqlite3_column_text(s, 0);
    if (t) v = reinterpret_cast<const char*>(t);
    return false;
  });
  return v;
}

pid_t spawn_beamride(const std::vector<std::string>& args, const std::filesystem::path& dir,
                     const std::string& log) {
  std::vector<std::string> argv_s = {BEAMRIDE_BINARY};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, (dir / (log + ".out")).c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&fa, 2, (dir / (log + ".err")).c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, BEAMRIDE_BINARY, &fa, nullptr, argv.data(), environ);
  std::filesystem::current_path(cwd);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("posix_spawn failed");
  return pid;
}

void wait_for_complete_runs(const std::filesystem::path& db, long long n, pid_t pid) {
  for (int i = 0; i < 6000; ++i) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) FAIL() << "the run ended before it could be interrupted";
    if (std::filesystem::exists(db)) {
      try {
        if (sql_int(db, "SELECT count(*) FROM runs WHERE status = 'complete'") >= n) return;
      } catch (const std::exception&) {  // schema not created yet
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  FAIL() << "timed out waiting for runs";
}

int wait_for_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

std::string many_masses_study(int n, const std::string& name) {
  nlohmann::json masses = nlohmann::json::array();
  for (int i = 0; i < n; ++i) masses.push_back(0.01 + 0.001 * i);
  return nlohmann::json{{"name", name},
                        {"kind", "scaling_theory"},
                        {"vehicle", "type200"},
                        {"matrix", {{"mass_kg", masses}}},
                        {"seeds", {1}}}
      .dump();
}

std::string ga_flights_study(int seeds) {
  nlohmann::json list = nlohmann::json::array();
  for (int i = 1; i <= seeds; ++i) list.push_back(i);
  return nlohmann::json{
      {"name", "flights"},
      {"kind", "flight"},
      {"vehicle", "type200"},
      {"map", "studies/vehicles/type200-linear.map.json"},
      {"initial_offset_m", {0.0, 0.005, 0.0}},
      {"stop", {{"duration_s", 1.5}}},
      {"controller", {{"kind", "optimized"}, {"optimizer", {{"kind", "ga"}, {"generations", 30}}}}},
      {"record_evaluations_every", 5},
      {"seeds", list}}
      .dump();
}

void expect_consistent(const std::filesystem::path& db) {
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM pragma_integrity_check WHERE integrity_check != 'ok'"), 0);
  EXPECT_EQ(
      sql_int(
          db,
          "SELECT count(*) FROM (SELECT run_key FROM runs GROUP BY study_id, run_key HAVING count(*) > 1)"),
      0);
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM metrics WHERE run_id NOT IN (SELECT id FROM runs)"), 0);
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM run_params WHERE run_id NOT IN (SELECT id FROM runs)"), 0);
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM pragma_foreign_key_check"), 0);
  // metric_stats is what the complete runs' metrics add up to.
  EXPECT_EQ(
      sql_int(
          db,
          "WITH a AS (SELECT r.study_id, r.variant, m.name, count(*) AS n, total(m.value) AS sum, "
          "min(m.value) "
          "AS mn, max(m.value) AS mx FROM metrics m JOIN runs r ON r.id = m.run_id WHERE r.status = "
          "'complete' "
          "AND m.value IS NOT NULL GROUP BY 1, 2, 3) SELECT (SELECT count(*) FROM a LEFT JOIN metric_stats s "
          "USING (study_id, variant, name) WHERE s.n IS NOT a.n OR s.min IS NOT a.mn OR s.max IS NOT a.mx OR "
          "abs(s.sum - a.sum) > 1e-9 * (1 + abs(a.sum))) + (SELECT count(*) FROM metric_stats) - (SELECT "
          "count(*) FROM a)"),
      0);
}

void write_pulse_sweep(const std::filesystem::path& path, bool off_axis, double mass_kg) {
  db::Writer w(path.string());
  const std::string def =
      R"({"name":"sweep","kind":"single_pulse","vehicle":"type200","resolution":"coarse"})";
  const auto sid = w.open_study({"sweep", "single_pulse", "", "sweep.json", "abc", def}, false);
  const double mass = mass_kg, kb = 1.0e-4, tau = 50e-6, e0 = 420;
  int index = 0;
  for (const double e : {100.0, 200.0}) {
    ++index;
    const auto run = w.begin_run(sid, {"k" + std::to_string(index), index, "", 1, "{}", {}, "abc", "w"});
    const double impulse = kb * e, f0 = impulse / tau, lateral = off_axis ? 0.01 : 0.0;
    std::vector<db::SeriesRow> series;
    for (int k = 0; k < 60; ++k) {
      const double t = 1e-6 * std::pow(1.15, k);
      const double ux = f0 * tau * (1 - std::exp(-t / tau)) / mass;
      series.push_back({"Fx_N", k, t, f0 * std::exp(-t / tau)});
      series.push_back({"Ux_mps", k, t, ux});
      series.push_back({"Uy_mps", k, t, lateral * ux});
      series.push_back({"r_radps", k, t, lateral * ux});
    }
    w.add_series(run, std::move(series));
    const double ux = impulse / mass, dt = 1e-3 * std::sqrt(e0 / e);
    std::vector<db::MetricRow> m = {{"energy_J", e, std::nullopt},
                                    {"mass_kg", mass, std::nullopt},
                                    {"offset_y_m", off_axis ? 0.005 : 0.0, std::nullopt},
                                    {"tilt_deg", 0.0, std::nullopt},
                                    {"impulse_x_Ns", impulse, std::nullopt},
                                    {"kb_NsJ", kb, std::nullopt},
                                    {"reference_energy_J", e0, std::nullopt},
                                    {"radius_ratio", 1.0, std::nullopt},
                                    {"interaction_time_s", dt, std::nullopt},
                                    {"interaction_time_90_s", 0.5 * dt, std::nullopt},
                                    {"tstar_s", 1e-4, std::nullopt},
                                    {"dU_x_mps", ux, std::nullopt},
                                    {"dU_y_mps", lateral * ux, std::nullopt},
                                    {"dOmega_z_radps", lateral * ux, std::nullopt},
                                    {"mode", std::nullopt, std::string("axisymmetric")},
                                    {"resolution", std::nullopt, std::string("coarse")},
                                    {"source", std::nullopt, std::string("ray")}};
    w.finish_run(run, "complete", "", 0.5, std::move(m));
  }
}

namespace {

std::vector<db::MetricRow> pulse_metrics(double cells, double energy, double kb, double dux) {
  return {{"energy_J", energy, std::nullopt},
          {"mass_kg", 0.0325, std::nullopt},
          {"inertia_exponent", 4.0 / 3.0, std::nullopt},
          {"offset_y_m", 0.0, std::nullopt},
          {"tilt_deg", 0.0, std::nullopt},
          {"cells_per_radius", cells, std::nullopt},
          {"impulse_x_Ns", kb * energy, std::nullopt},
          {"kb_NsJ", kb, std::nullopt},
          {"reference_energy_J", 420.0, std::nullopt},
          {"radius_ratio", 1.0, std::nullopt},
          {"interaction_time_s", 1e-3 * std::sqrt(420 / energy), std::nullopt},
          {"interaction_time_90_s", 0.5e-3 * std::sqrt(420 / energy), std::nullopt},
          {"tstar_s", 1e-4, std::nullopt},
          {"dU_x_mps", dux, std::nullopt},
          {"dU_y_mps", 0.0, std::nullopt},
          {"dOmega_z_radps", 0.0, std::nullopt},
          {"mode", std::nullopt, std::string("axisymmetric")},
          {"resolution", std::nullopt, std::to_string(int(cells))},
          {"source", std::nullopt, std::string("rays")}};
}

double fixture_kb(double cells) {
  const double h = 0.05 / cells;
  return kUncertaintyKb0 + kUncertaintyKbC * h * h;
}

// dU_x of the fixture's grids: 1.02, 0.99, 1.01, 0.98 m/s at 24, 32, 48, 64 cells (oscillatory).
double fixture_dux(double cells) {
  return cells == 24 ? 1.02 : cells == 32 ? 0.99 : cells == 48 ? 1.01 : cells == 64 ? 0.98 : 1.0;
}

void write_convergence(db::Writer& w, const std::string& name, const nlohmann::json& base,
                       const std::vector<int>& cells, std::size_t complete) {
  const nlohmann::json def = {
      {"name", name}, {"kind", "convergence"}, {"base_kind", "single_pulse"},
      {"case", base}, {"resolutions", cells},  {"quantities", {"kb_NsJ", "dU_x_mps"}}};
  const auto sid = w.open_study({name, "convergence", "", name + ".json", "h" + name, def.dump(), 0}, false);
  for (std::size_t k = 0; k < cells.size(); ++k) {
    nlohmann::json c = base;
    c["resolution"] = cells[k];
    const nlohmann::json params = {{"base_kind", "single_pulse"}, {"case", c}, {"lattice_shift_cells", 0.0}};
    const auto run = w.begin_run(
        sid, {name + std::to_string(k), std::int64_t(k), "", 1, params.dump(), {}, "h" + name, "w"});
    if (k >= complete) continue;  // left 'running'
    const double energy = base.value("energy_J", 420.0);
    std::vector<db::MetricRow> m =
        pulse_metrics(cells[k], energy, fixture_kb(cells[k]), fixture_dux(cells[k]));
    m.push_back({"h_m", 0.05 / cells[k], std::nullopt});
    m.push_back({"lattice_shift_cells", 0.0, std::nullopt});
    w.finish_run(run, "complete", "", 0.5, std::move(m));
  }
}

void write_sweep(db::Writer& w, const std::string& name, int cells) {
  const nlohmann::json def = {{"name", name},         {"kind", "single_pulse"},
                              {"vehicle", "type200"}, {"resolution", cells},
                              {"seeds", {1}},         {"matrix", {{"energy_J", {100, 420}}}}};
  const auto sid = w.open_study({name, "single_pulse", "", name + ".json", "h" + name, def.dump(), 0}, false);
  int index = 0;
  for (const double e : {100.0, 420.0}) {
    const nlohmann::json params = {{"vehicle", "type200"}, {"resolution", cells}, {"energy_J", e}};
    const auto run =
        w.begin_run(sid, {name + std::to_string(index), index, "", 1, params.dump(), {}, "h" + name, "w"});
    ++index;
    // the histories of write_pulse_sweep: F_x = F0 exp(-t / 50 us), dU_x its running integral
    const double impulse = fixture_kb(cells) * e, tau = 50e-6, f0 = impulse / tau;
    std::vector<db::SeriesRow> series;
    for (int k = 0; k < 60; ++k) {
      const double t = 1e-6 * std::pow(1.15, k);
      series.push_back({"Fx_N", k, t, f0 * std::exp(-t / tau)});
      series.push_back({"Ux_mps", k, t, impulse * (1 - std::exp(-t / tau)) / 0.0325});
      series.push_back({"Uy_mps", k, t, 0.0});
      series.push_back({"r_radps", k, t, 0.0});
    }
    w.add_series(run, std::move(series));
    w.finish_run(run, "complete", "", 0.5, pulse_metrics(cells, e, fixture_kb(cells), fixture_dux(cells)));
  }
}

}  // namespace

void write_uncertainty_fixture(const std::filesystem::path& path) {
  db::Writer w(path.string());
  const nlohmann::json base = {{"vehicle", "type200"}, {"mode", "axisymmetric"}, {"threads", 1}};
  write_convergence(w, "conv", base, {24, 32, 48, 64}, 4);
  write_sweep(w, "sweep", 48);
  write_sweep(w, "sweep40", 40);
  write_convergence(w, "partial", base, {24, 32}, 1);
  nlohmann::json other = base;
  other["energy_J"] = 300.0;
  write_convergence(w, "other", other, {24, 32, 48, 64}, 4);
}

}  // namespace beamride::testing
