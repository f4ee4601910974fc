// beamride.run and beamride.validate: `beamride run` and `beamride validate` (studies/cli/cmd_run.cpp)
// through load_study/parse_study and run_study, Ctrl-C mapped to the runner's stop request.
#include <pybind11/stl.h>

#include <unistd.h>

#include <cstdio>
#include <optional>
#include <thread>

#include "db/database.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/study.hpp"
#include "studies/python/bridge.hpp"
#include "studies/run/runner.hpp"

namespace beamride::python {

namespace {

// A study file's path or a study as a dict (its hash is that of its JSON text).
studies::Study load(const py::object& study, std::size_t max_runs) {
  if (py::isinstance<py::str>(study)) return studies::load_study(study.cast<std::string>(), {max_runs});
  if (!py::isinstance<py::dict>(study))
    throw studies::InputError("study", studies::InputIssue{"", "a dict or the path of a study file",
                                                           py::str(py::type::of(study)).cast<std::string>()});
  const std::string text = to_json_text(study);
  return studies::parse_study(to_json(study, "study"), "study", studies::sha256_hex(text), {max_runs});
}

studies::ProgressMode progress_mode(const std::optional<std::string>& progress) {
  // None: the command line's bar where stderr is a terminal, nothing otherwise (a notebook, a test)
  if (!progress) return isatty(STDERR_FILENO) ? studies::ProgressMode::bar : studies::ProgressMode::none;
  if (*progress == "auto") return studies::ProgressMode::automatic;
  if (*progress == "bar") return studies::ProgressMode::bar;
  if (*progress == "plain") return studies::ProgressMode::plain;
  if (*progress == "none") return studies::ProgressMode::none;
  throw studies::InputError("beamride.run", studies::InputIssue{"progress", "None, auto, bar, plain or none",
                                                                "'" + *progress + "'"});
}

struct RunResult {
  std::string study, db;
  studies::RunSummary s;
};

RunResult run(const py::object& study, const std::string& db_path, std::optional<int> jobs, bool fresh,
              std::optional<int> cores, const std::optional<std::string>& progress, std::size_t max_runs) {
  const studies::ProgressMode mode = progress_mode(progress);
  if (jobs && (*jobs < 1 || *jobs > 4096))
    throw studies::InputError("beamride.run", studies::InputIssue{"jobs", "None (one per core) or 1 to 4096",
                                                                  std::to_string(*jobs)});
  if (cores && (*cores < 1 || *cores > 4096))
    throw studies::InputError("beamride.run", studies::InputIssue{"cores", "None (every core) or 1 to 4096",
                                                                  std::to_string(*cores)});
  const studies::Study s = load(study, max_runs);  // all validation before the database is touched
  studies::RunOptions opt;
  opt.db_path = db_path;
  opt.jobs = jobs ? static_cast<unsigned>(*jobs) : std::max(1u, std::thread::hardware_concurrency());
  opt.cores = cores ? static_cast<unsigned>(*cores) : 0;
  opt.fresh = fresh;
  opt.progress = mode;
  RunResult out{s.name, db_path, {}};
  run_interruptible([&](const std::atomic<bool>& stop) {
    opt.stop = &stop;
    try {
      out.s = studies::run_study(s, opt);
    } catch (const db::BadDatabaseFile& e) {  // refused before anything was written
      throw studies::InputError(
          db_path, studies::InputIssue{"db", "a beamride results database or a new file", e.what()});
    } catch (const db::StudyConflict& e) {  // another definition under the same name: nothing written
      throw studies::InputError(
          s.source_path,
          studies::InputIssue{"/name", "a name not recorded with another definition (fresh=True replaces it)",
                              e.what()});
    }
  });
  return out;
}

}  // namespace

void register_study(py::module_& m) {
  py::class_<RunResult>(m, "RunSummary", "What beamride.run did (the line `beamride run` prints at its end)")
      .def_readonly("study", &RunResult::study)
      .def_readonly("db", &RunResult::db)
      .def_property_readonly("total", [](const RunResult& r) { return r.s.total; })
      .def_property_readonly("complete", [](const RunResult& r) { return r.s.complete; })
      .def_property_readonly("skipped", [](const RunResult& r) { return r.s.skipped; })
      .def_property_readonly("failed", [](const RunResult& r) { return r.s.failed; })
      .def_property_readonly("interrupted", [](const RunResult& r) { return r.s.interrupted; })
      .def_property_readonly("elsewhere", [](const RunResult& r) { return r.s.elsewhere; })
      .def_property_readonly("lost", [](const RunResult& r) { return r.s.lost; })
      .def_property_readonly("wall_s", [](const RunResult& r) { return r.s.wall_s; })
      .def("__repr__", [](const RunResult& r) {
        return "RunSummary(study='" + r.study + "', total=" + std::to_string(r.s.total) +
               ", complete=" + std::to_string(r.s.complete) + ", skipped=" + std::to_string(r.s.skipped) +
               ", failed=" + std::to_string(r.s.failed) + ", interrupted=" + std::to_string(r.s.interrupted) +
               ")";
      });
  m.def("run", &run, py::arg("study"), py::arg("db") = "results.db", py::arg("jobs") = py::none(),
        py::arg("fresh") = false, py::arg("cores") = py::none(), py::arg("progress") = py::none(),
        py::arg("max_runs") = studies::kDefaultMaxRuns,
        "Run a study (a dict or a file) into the results database, as `beamride run`: complete runs are "
        "skipped; Ctrl-C stops the runs in progress (recorded interrupted, resumed by the next run) and "
        "raises KeyboardInterrupt");
  m.def(
      "validate",
      [](const py::object& study, std::size_t max_runs) {
        const studies::Study s = load(study, max_runs);
        return py::dict(py::arg("name") = s.name, py::arg("kind") = s.kind, py::arg("runs") = s.runs.size());
      },
      py::arg("study"), py::arg("max_runs") = studies::kDefaultMaxRuns,
      "Check a study (a dict or a file) as `beamride validate`: its name, kind and number of runs, or "
      "InputError");
}

}  // namespace beamride::python
