// beamride run STUDY.json [--db F] [--jobs N] [--cores N] [--fresh] [--shard K/N]
//              [--progress auto|bar|plain|none]
// beamride validate STUDY.json
#include <fmt/core.h>

#include <atomic>
#include <charconv>
#include <csignal>
#include <thread>

#include "db/database.hpp"
#include "studies/cli/commands.hpp"
#include "studies/cli/format.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/study.hpp"
#include "studies/run/runner.hpp"

namespace beamride::cli {

namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_interrupt(int) {
  g_stop.store(true);
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C kills at once; the database stays consistent
}

studies::ProgressMode parse_progress(const std::string& s) {
  if (s == "auto") return studies::ProgressMode::automatic;
  if (s == "bar") return studies::ProgressMode::bar;
  if (s == "plain") return studies::ProgressMode::plain;
  if (s == "none") return studies::ProgressMode::none;
  throw studies::InputError("command line",
                            studies::InputIssue{"--progress", "auto, bar, plain or none", "'" + s + "'"});
}

// More threads than this is a typing error, not a machine.
constexpr int kMaxJobs = 4096;

void add_max_runs_option(CLI::App* cmd, std::size_t& max_runs) {
  cmd->add_option("--max-runs", max_runs,
                  "refuse a study that expands to more runs than this (its memory estimate must also fit)")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            // CLI::PositiveNumber's message would print its range up to the largest double.
            std::size_t n = 0;
            const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
            if (ec == std::errc{} && end == v.data() + v.size() && n >= 1) return "";
            return "expected a whole number of runs, at least 1; found '" + v + "'";
          },
          "N >= 1"));
}

// "K/N" with 0 <= K < N.
studies::Shard parse_shard(const std::string& s) {
  const auto bad = [&] {
    return studies::InputError(
        "command line", studies::InputIssue{"--shard", "K/N with 0 <= K < N (e.g. 0/8)", "'" + s + "'"});
  };
  const auto slash = s.find('/');
  if (slash == std::string::npos) throw bad();
  auto whole = [&](const std::string& t, unsigned& v) {
    if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos) throw bad();
    v = static_cast<unsigned>(std::stoul(t));
  };
  studies::Shard shard;
  whole(s.substr(0, slash), shard.index);
  whole(s.substr(slash + 1), shard.count);
  if (shard.count == 0 || shard.index >= shard.count) throw bad();
  return shard;
}

}  // namespace

void add_run_command(CLI::App& app, Action& action) {
  struct Options {
    std::string study, db = "results.db", progress = "auto", shard = "0/1";
    int jobs = 0, cores = 0;
    std::size_t max_runs = studies::kDefaultMaxRuns;
    bool fresh = false;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("run", "Run a study into the results database (complete runs are skipped)");
  cmd->add_option("study", o->study, "study file (JSON)")->required();
  cmd->add_option("--db", o->db, "results database")->capture_default_str();
  cmd->add_option("--jobs,-j", o->jobs, "runs at once (default: the number of cores)");
  cmd->add_option("--cores", o->cores,
                  "cores shared by the runs' parallel evaluations and flow-solver threads (default: this "
                  "machine's; under mpirun: per rank)");
  cmd->add_flag("--fresh", o->fresh, "delete this study's previous runs first");
  cmd->add_option("--shard", o->shard,
                  "run only slice K of N (0 <= K < N) of the study's runs, by run key (job arrays)");
  cmd->add_option("--progress", o->progress, "auto, bar, plain or none")->capture_default_str();
  add_max_runs_option(cmd, o->max_runs);
  cmd->callback([o, &action] {
    action = [o] {
      const auto mode = parse_progress(o->progress);
      const auto shard = parse_shard(o->shard);
      if (o->jobs < 0 || o->jobs > kMaxJobs)
        throw studies::InputError(
            "command line",
            studies::InputIssue{"--jobs",
                                "a number from 1 to " + std::to_string(kMaxJobs) + " (0: one per core)",
                                std::to_string(o->jobs)});
      if (o->cores < 0 || o->cores > kMaxJobs)
        throw studies::InputError(
            "command line",
            studies::InputIssue{"--cores",
                                "a number from 1 to " + std::to_string(kMaxJobs) + " (0: every core)",
                                std::to_string(o->cores)});
      // all validation before the DB is touched
      const studies::Study study = studies::load_study(o->study, {o->max_runs});
      // Under mpirun the ranks share the study: rank 0 schedules and writes, the others run.
      const bool distributed = studies::mpi_world_size() > 1;
      require_output_directory(o->db, "--db");
      studies::RunOptions opt;
      opt.db_path = o->db;
      opt.jobs =
          o->jobs > 0 ? static_cast<unsigned>(o->jobs) : std::max(1u, std::thread::hardware_concurrency());
      opt.cores = static_cast<unsigned>(o->cores);
      opt.fresh = o->fresh;
      opt.shard = shard;
      opt.progress = mode;
      opt.stop = &g_stop;
      std::signal(SIGINT, on_interrupt);
      std::signal(SIGTERM, on_interrupt);
      studies::RunSummary s;
      try {
        s = distributed ? studies::run_study_mpi(study, opt) : studies::run_study(study, opt);
      } catch (const db::BadDatabaseFile& e) {  // refused before anything was written
        throw studies::InputError(
            o->db, studies::InputIssue{"--db", "a beamride results database or a new file", e.what()});
      } catch (const db::StudyConflict& e) {  // another definition under the same name: nothing written
        throw studies::InputError(
            o->study,
            studies::InputIssue{
                "/name", "a name not recorded with another definition (--fresh replaces the recorded one)",
                e.what()});
      } catch (const db::RequestRefused& e) {
        throw studies::InputError(
            o->db, studies::InputIssue{"--fresh", "no other process running the study", e.what()});
      }
      if (distributed && studies::mpi_rank() != 0) return 0;
      if (mode != studies::ProgressMode::none)
        fmt::print(stderr,
                   "study {}{}: {} runs, {} complete now, {} skipped (already complete), {} failed, {} "
                   "interrupted{}{}; {:.2f} s -> {}\n",
                   study.name, shard.count > 1 ? fmt::format(" shard {}/{}", shard.index, shard.count) : "",
                   s.total, s.complete, s.skipped, s.failed, s.interrupted,
                   s.elsewhere ? fmt::format(", {} done by another process", s.elsewhere) : "",
                   s.lost ? fmt::format(", {} taken over by another process", s.lost) : "", s.wall_s, o->db);
      if (s.interrupted) return 130;
      return s.failed ? 1 : 0;
    };
  });
}

void add_validate_command(CLI::App& app, Action& action) {
  struct Options {
    std::string study;
    std::size_t max_runs = studies::kDefaultMaxRuns;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("validate", "Check a study file against its schema without running it");
  cmd->add_option("study", o->study, "study file (JSON)")->required();
  add_max_runs_option(cmd, o->max_runs);
  cmd->callback([o, &action] {
    action = [o] {
      const auto s = studies::load_study(o->study, {o->max_runs});
      fmt::print("{}: valid {} study '{}', {} runs\n", o->study, s.kind, s.name, s.runs.size());
      return 0;
    };
  });
}

}  // namespace beamride::cli
