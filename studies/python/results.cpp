// beamride.Results: a results database read through db/query's read-only connection (statement check
// and authorizer, as `beamride studies | runs | metrics | query`), tables as pandas DataFrames.
#include <pybind11/stl.h>

#include <memory>

#include "db/query.hpp"
#include "studies/files/input_error.hpp"
#include "studies/python/bridge.hpp"

namespace beamride::python {

namespace {

py::object value(const db::Value& v) {
  if (std::holds_alternative<std::int64_t>(v)) return py::int_(std::get<std::int64_t>(v));
  if (std::holds_alternative<double>(v)) return py::float_(std::get<double>(v));
  if (std::holds_alternative<std::string>(v)) return py::str(std::get<std::string>(v));
  return py::none();
}

py::object frame(const db::QueryResult& r) {
  py::list rows;
  for (const auto& row : r.rows) {
    py::list cells;
    for (const db::Value& v : row) cells.append(value(v));
    rows.append(py::tuple(cells));
  }
  return py::module_::import("pandas")
      .attr("DataFrame")
      .attr("from_records")(rows, py::arg("columns") = r.columns);
}

class Results {
 public:
  explicit Results(const std::string& path) : db_(std::make_unique<db::ReadOnlyDatabase>(path)) {}

  py::object studies() const { return frame(db_->query(db::kStudiesSql)); }  // `beamride studies`
  py::object runs(const std::string& study) const {                          // `beamride runs --study`
    return frame(db_->query(db::kStudyRunsSql, {db::study_id(*db_, study)}));
  }
  py::object metrics(const std::string& study, bool summary) const {
    return frame(summary ? db::metrics_summary(*db_, study) : db::metrics_table(*db_, study));
  }
  // {name: DataFrame(i, t, value)}
  py::dict series(std::int64_t run) const {
    check_run(run);
    const db::QueryResult names =
        db_->query("SELECT DISTINCT name FROM series WHERE run_id = ?1 ORDER BY name", {run});
    py::dict out;
    for (const auto& n : names.rows)
      out[value(n[0])] = frame(db_->query(
          "SELECT i, t, value FROM series WHERE run_id = ?1 AND name = ?2 ORDER BY i", {run, n[0]}));
    return out;
  }
  py::object trajectory(std::int64_t run) const {
    check_run(run);
    return frame(db_->query("SELECT * FROM trajectory WHERE run_id = ?1 ORDER BY pulse", {run}));
  }
  // The evaluations' rows, their x (every component, long form) and their extras (long form).
  py::tuple evaluations(std::int64_t run) const {
    check_run(run);
    return py::make_tuple(
        frame(db_->query(
            "SELECT seq, pulse, f, status, message, wall_s FROM evaluations WHERE run_id = ?1 ORDER BY seq",
            {run})),
        frame(db_->query("SELECT seq, i, value FROM evaluation_x WHERE run_id = ?1 ORDER BY seq, i", {run})),
        frame(db_->query(
            "SELECT seq, name, value FROM evaluation_extras WHERE run_id = ?1 ORDER BY seq, name", {run})));
  }
  py::object query(const std::string& sql, const std::vector<py::object>& params) const {
    std::vector<db::Value> p;
    for (const py::object& o : params) {
      if (o.is_none())
        p.emplace_back(nullptr);
      else if (py::isinstance<py::bool_>(o) || py::isinstance<py::int_>(o))
        p.emplace_back(o.cast<std::int64_t>());
      else if (py::isinstance<py::float_>(o))
        p.emplace_back(o.cast<double>());
      else
        p.emplace_back(py::str(o).cast<std::string>());
    }
    return frame(db_->query(sql, p));
  }
  const std::string& path() const { return db_->path(); }

 private:
  void check_run(std::int64_t run) const {
    if (db_->query("SELECT 1 FROM runs WHERE id = ?1", {run}).rows.empty())
      throw studies::InputError(db_->path(), studies::InputIssue{"run_id", "the id of a run in this database",
                                                                 std::to_string(run)});
  }
  std::unique_ptr<db::ReadOnlyDatabase> db_;
};

}  // namespace

void register_results(py::module_& m) {
  py::register_exception<db::QueryRefused>(m, "QueryRefused", PyExc_PermissionError);
  py::class_<Results>(m, "_Results")
      .def(py::init<const std::string&>(), py::arg("db"))
      .def("studies", &Results::studies)
      .def("runs", &Results::runs, py::arg("study"))
      .def("metrics", &Results::metrics, py::arg("study"), py::arg("summary") = false)
      .def("series", &Results::series, py::arg("run_id"))
      .def("trajectory", &Results::trajectory, py::arg("run_id"))
      .def("evaluations", &Results::evaluations, py::arg("run_id"))
      .def("query", &Results::query, py::arg("sql"), py::arg("params") = std::vector<py::object>{})
      .def_property_readonly("path", &Results::path);
}

}  // namespace beamride::python
