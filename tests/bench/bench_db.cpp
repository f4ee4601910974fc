// Study machinery at scale (docs/database.md): the writer's throughput for evaluations
// (2-D x) and for runs, the end-to-end overhead of a trivial study — a 30,000-run
// scaling_theory study loaded, validated, run and recorded — per run, the cost of recording every
// evaluation of a GA flight, and the summaries of a 10^6-run study. Wall time (UseRealTime): the
// writer works on its own thread.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include "db/database.hpp"
#include "db/query.hpp"
#include "db/writer.hpp"
#include "studies/files/study.hpp"
#include "studies/run/runner.hpp"

namespace {

using namespace beamride;
namespace fs = std::filesystem;

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("beamride-bench-" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
  std::string db(const std::string& name) const {
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path / (name + suffix));
    return (path / name).string();
  }
};

db::StudyRecord study_record() {
  return {"bench", "flight", "", "bench.json", "0", "{}", 1};
}

db::RunRecord run_record(std::int64_t i) {
  db::RunRecord r;
  r.run_key = "key" + std::to_string(i);
  r.index = i;
  r.variant = "v";
  r.seed = 1;
  r.params = "{\"mass_kg\":" + std::to_string(i) + "}";
  r.param_rows = {{"mass_kg", true, static_cast<double>(i), std::nullopt}};
  r.study_sha256 = "0";
  r.worker = "bench";
  return r;
}

// Every evaluation of a flight's optimizer: 2-D x, one pulse per 800 evaluations, handed to the
// writer in the recorder's batches.
void BM_WriterEvaluations(benchmark::State& st) {
  TempDir dir;
  const std::int64_t per_run = st.range(0);
  std::int64_t total = 0;
  for (auto _ : st) {
    const std::string path = dir.db("evaluations.db");
    {
      db::Writer w(path);
      const auto sid = w.open_study(study_record(), false);
      const auto run = w.begin_run(sid, run_record(0));
      db::EvaluationRow row;
      row.x = {0, 0};
      db::EvaluationBatch batch;
      for (std::int64_t k = 0; k < per_run; ++k) {
        row.seq = k;
        row.pulse = k / 800;
        row.f = 0.1 + 1e-7 * static_cast<double>(k);
        row.wall_s = 2.9e-6;
        row.x[0] = 1e-3 * std::sin(static_cast<double>(k));
        row.x[1] = 1e-3 * std::cos(static_cast<double>(k));
        batch.add(row);
        if (batch.size() == 8192) w.add_evaluations(run, std::exchange(batch, {}));
      }
      w.add_evaluations(run, std::move(batch));
      w.finish_run(run, "complete", "", 0, {});
    }  // committed, checkpointed and closed
    total += per_run;
    st.PauseTiming();
    st.counters["bytes_per_evaluation"] =
        static_cast<double>(fs::file_size(path)) / static_cast<double>(per_run);
    st.ResumeTiming();
  }
  st.SetItemsProcessed(total);
}
BENCHMARK(BM_WriterEvaluations)
    ->Arg(1000000)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(3);

// Runs claimed in batches and finished with 18 metrics each (a scaling_theory run's rows).
void BM_WriterRuns(benchmark::State& st) {
  TempDir dir;
  const std::int64_t runs = st.range(0);
  for (auto _ : st) {
    db::Writer w(dir.db("runs.db"));
    const auto sid = w.open_study(study_record(), false);
    for (std::int64_t first = 0; first < runs; first += 1024) {
      std::vector<db::RunRecord> records;
      for (std::int64_t i = first; i < std::min(runs, first + 1024); ++i) records.push_back(run_record(i));
      const auto claims = w.claim_runs(sid, records, std::vector<db::RunState>(records.size()));
      for (const auto& c : claims) {
        std::vector<db::MetricRow> metrics;
        for (int m = 0; m < 18; ++m)
          metrics.push_back({"metric_" + std::to_string(m), 1.0 + m, std::nullopt});
        w.finish_run(c.run_id, "complete", "", 1e-6, std::move(metrics));
      }
    }
    w.finish_study(sid, "complete", "", 0);
    w.flush();
  }
  st.SetItemsProcessed(runs * static_cast<std::int64_t>(st.iterations()));
}
BENCHMARK(BM_WriterRuns)
    ->Arg(30000)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(3);

// The whole of `beamride run` for a trivial study: the file read, validated and expanded (30,000
// run keys), every run executed (scaling theory: ~1 µs of work) and recorded.
void BM_TrivialStudy(benchmark::State& st) {
  TempDir dir;
  const std::int64_t runs = st.range(0);
  const std::string file = (dir.path / "trivial.json").string();
  {
    std::ofstream out(file);
    out << R"({"name": "trivial", "kind": "scaling_theory", "vehicle": "type200", "matrix": {"mass_kg": [)";
    for (std::int64_t i = 0; i < runs; ++i) out << (i ? "," : "") << 0.01 + 1e-4 * static_cast<double>(i);
    out << "]}, \"seeds\": [1]}";
  }
  for (auto _ : st) {
    studies::RunOptions opt;
    opt.db_path = dir.db("trivial.db");
    opt.jobs = std::max(1u, std::thread::hardware_concurrency());
    opt.progress = studies::ProgressMode::none;
    const studies::Study study = studies::load_study(file);
    const auto summary = studies::run_study(study, opt);
    if (summary.complete != static_cast<std::size_t>(runs)) st.SkipWithError("not every run completed");
  }
  st.SetItemsProcessed(runs * static_cast<std::int64_t>(st.iterations()));
  // Seconds per run, printed with an SI prefix (33.3u = 33.3 µs).
  st.counters["s_per_run"] =
      benchmark::Counter(static_cast<double>(runs * static_cast<std::int64_t>(st.iterations())),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_TrivialStudy)
    ->Arg(30000)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(3);

// The 32.5-g GA flight to 100 m (paper-fig3's lightest vehicle; 840,180 evaluations) run through
// run_study with record_evaluations_every = the argument: 0 records none, 100 one pulse in 100, 1
// every evaluation. The overhead of recording is the difference to Arg(0), in real and process CPU
// time (the writer's thread included); bytes_per_evaluation is the closed file's size over the
// evaluations it holds.
void BM_FlightRecording(benchmark::State& st) {
  TempDir dir;
  const std::int64_t every = st.range(0);
  const std::string file = (dir.path / "flight.json").string();
  {
    std::ofstream out(file);
    out << R"({"name": "flight", "kind": "flight", "vehicle": "type200", "map": "studies/vehicles/type200-linear.map.json",
      "matrix": {"mass_kg": [0.0325]}, "initial_offset_m": [0.0, 0.005, 0.0], "scale_offsets": true,
      "stop": {"altitude_m": 100, "duration_s": 120},
      "controller": {"kind": "optimized", "objective": "paper", "optimizer": {"kind": "ga"}},
      "record_evaluations_every": )"
        << every << R"(, "seeds": [1]})";
  }
  std::int64_t evaluations = 0;
  double bytes = 0;
  for (auto _ : st) {
    studies::RunOptions opt;
    opt.db_path = dir.db("flight.db");
    opt.jobs = 1;
    opt.progress = studies::ProgressMode::none;
    const auto summary = studies::run_study(studies::load_study(file), opt);
    if (summary.complete != 1) st.SkipWithError("the flight did not complete");
    st.PauseTiming();
    evaluations = std::get<std::int64_t>(
        db::ReadOnlyDatabase(opt.db_path).query("SELECT count(*) FROM evaluations").rows.at(0).at(0));
    bytes = static_cast<double>(fs::file_size(opt.db_path));
    st.ResumeTiming();
  }
  st.counters["evaluations"] = static_cast<double>(evaluations);
  if (evaluations > 0) st.counters["bytes_per_evaluation"] = bytes / static_cast<double>(evaluations);
}
BENCHMARK(BM_FlightRecording)
    ->ArgName("record_evaluations_every")
    ->Arg(0)
    ->Arg(100)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(3);

// Summaries of a study of 10^6 runs: the database is written once by `run_study` (a scaling_theory
// study of 10^6 masses, about two minutes) and kept as bench/million.db beside this program.
std::string million_runs_db() {
  static const std::string path = [] {
    const fs::path db = fs::canonical("/proc/self/exe").parent_path() / "million.db";
    try {
      db::ReadOnlyDatabase existing(db.string());
      const auto v = existing.query("PRAGMA user_version").rows.at(0).at(0);
      const auto n = existing.query("SELECT count(*) FROM runs WHERE status = 'complete'").rows.at(0).at(0);
      if (std::get<std::int64_t>(v) == db::schema_version() && std::get<std::int64_t>(n) == 1000000)
        return db.string();
    } catch (const std::exception&) {
    }
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(db.string() + suffix);
    const fs::path file = db.parent_path() / "million.json";
    {
      std::ofstream out(file);
      out << R"({"name": "million", "kind": "scaling_theory", "vehicle": "type200", "matrix": {"mass_kg": [)";
      out.precision(12);  // the default 6 digits made neighbouring masses equal (runs must differ)
      for (int i = 0; i < 1000000; ++i) out << (i ? "," : "") << 0.01 + 1e-5 * i;
      out << "]}, \"seeds\": [1]}";
    }
    studies::RunOptions opt;
    opt.db_path = db.string();
    opt.jobs = std::max(1u, std::thread::hardware_concurrency());
    opt.progress = studies::ProgressMode::none;
    studies::run_study(studies::load_study(file.string(), {.max_runs = 1000000}),
                       opt);  // above the default cap
    fs::remove(file);
    return db.string();
  }();
  return path;
}

void BM_SummaryOfAMillionRuns(benchmark::State& st) {
  const std::string path = million_runs_db();
  const int which = static_cast<int>(st.range(0));
  std::size_t rows = 0;
  for (auto _ : st) {
    db::ReadOnlyDatabase d(path);  // as the command does: open, answer, close
    db::QueryResult r;
    switch (which) {
      case 0:  // beamride studies
        r = d.query(
            "SELECT s.name, s.kind, s.status, count(r.id) AS runs, sum(r.status = 'complete') AS complete, "
            "sum(r.status = 'failed') AS failed FROM studies s LEFT JOIN runs r ON r.study_id = s.id GROUP "
            "BY s.id");
        break;
      case 1:
        r = db::runs_summary(d, "million");
        break;  // beamride runs --summary
      case 2:
        r = db::metrics_summary(d, "million");
        break;  // beamride metrics --summary
      case 3:   // beamride query: runs by status
        r = d.query(
            "SELECT status, count(*) FROM runs WHERE study_id = (SELECT id FROM studies WHERE name = "
            "'million') "
            "GROUP BY status");
        break;
    }
    rows = r.rows.size();
  }
  st.counters["rows"] = static_cast<double>(rows);
}
BENCHMARK(BM_SummaryOfAMillionRuns)
    ->ArgName("studies_runs_metrics_query")
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
