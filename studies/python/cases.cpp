// beamride.pulse, .aero, .optics, .scaling: the cases of `beamride pulse | aero | optics | scaling`
// (studies/cli/cmd_*.cpp) through the same case builders, returned instead of written.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <optional>
#include <vector>

#include "core/coupling/aero.hpp"
#include "core/coupling/pulse.hpp"
#include "db/query.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/input_file.hpp"
#include "studies/files/pulse_constants.hpp"
#include "studies/files/scaling_table.hpp"
#include "studies/files/schemas.hpp"
#include "studies/files/validator.hpp"
#include "studies/files/vehicle_file.hpp"
#include "studies/kinds/aero/aero_case.hpp"
#include "studies/kinds/optics/optics_case.hpp"
#include "studies/kinds/optics/optics_summary.hpp"
#include "studies/kinds/single_pulse/pulse_case.hpp"
#include "studies/python/bridge.hpp"

namespace beamride::python {

namespace {

// A case given as a dict, or as the path of a case file: the document and the name its errors carry.
nlohmann::json case_document(const py::object& c, const std::string& what, std::string& source) {
  if (py::isinstance<py::str>(c)) {
    source = c.cast<std::string>();
    return studies::load_json_file(source);
  }
  if (!py::isinstance<py::dict>(c))
    throw studies::InputError(what, studies::InputIssue{"", "a dict or the path of a case file",
                                                        py::str(py::type::of(c)).cast<std::string>()});
  source = what;
  return to_json(c, source);
}

// Columns of equal length as a dict of numpy arrays, filled by row(i, values).
template <class Row>
py::dict columns(const std::vector<std::string>& names, std::size_t n, Row&& row) {
  std::vector<py::array_t<double>> arrays;
  std::vector<double*> data;
  for (std::size_t k = 0; k < names.size(); ++k) {
    arrays.emplace_back(static_cast<py::ssize_t>(n));
    data.push_back(arrays.back().mutable_data());
  }
  std::vector<double> values(names.size());
  for (std::size_t i = 0; i < n; ++i) {
    row(i, values);
    for (std::size_t k = 0; k < names.size(); ++k) data[k][i] = values[k];
  }
  py::dict d;
  for (std::size_t k = 0; k < names.size(); ++k) d[names[k].c_str()] = arrays[k];
  return d;
}

py::dict pulse(const py::object& case_) {
  std::string source;
  const nlohmann::json doc = case_document(case_, "pulse case", source);
  studies::validate_or_throw(studies::embedded_schema("single_pulse.schema.json"), doc, source);
  const studies::PulseCase c = studies::pulse_case_from_params(doc, source);
  coupling::PulseResult r;
  run_interruptible([&](const std::atomic<bool>& stop) {
    r = coupling::run_pulse(c.setup, [&stop] { return stop.load(); });
  });
  // the columns of history.csv (docs/coupling.md)
  const std::vector<std::string> names = studies::pulse_history_columns(c.setup.geometry);
  py::dict history = columns(names, r.history.size(), [&](std::size_t i, std::vector<double>& v) {
    studies::pulse_history_row(c.setup.geometry, r, i, v);
  });
  py::dict out(py::arg("summary") = from_json(studies::pulse_summary(c, r)), py::arg("history") = history);
  if (c.setup.wall_bins > 0) {  // the columns of wall_impulse.csv
    py::list part, bin, coordinate, lo, hi, area, jx, jy, jz, per_area;
    for (const studies::WallImpulseRow& w :
         studies::wall_impulse_rows(c.setup.geometry, r, c.setup.wall_bins)) {
      part.append(vehicle::to_string(w.bin.part)), bin.append(w.bin.bin);
      coordinate.append(w.bin.along_station ? "s" : "r"), lo.append(w.bin.lo_m), hi.append(w.bin.hi_m);
      area.append(w.bin.area_m2), jx.append(w.impulse_Ns.x()), jy.append(w.impulse_Ns.y());
      jz.append(w.impulse_Ns.z()), per_area.append(w.impulse_x_per_area_Nsm2);
    }
    out["wall_impulse"] =
        py::dict(py::arg("part") = part, py::arg("bin") = bin, py::arg("coordinate") = coordinate,
                 py::arg("lo_m") = lo, py::arg("hi_m") = hi, py::arg("area_m2") = area,
                 py::arg("impulse_x_Ns") = jx, py::arg("impulse_y_Ns") = jy, py::arg("impulse_z_Ns") = jz,
                 py::arg("impulse_x_per_area_Nsm2") = per_area);
  }
  return out;
}

py::dict aero(const py::object& case_) {
  std::string source;
  const nlohmann::json doc = case_document(case_, "aero case", source);
  studies::validate_or_throw(studies::embedded_schema("aero.schema.json"), doc, source);
  const studies::AeroCase c = studies::aero_case_from_params(doc, source);
  nlohmann::json summaries = nlohmann::json::array();
  std::vector<studies::AeroPoint> points;
  py::list histories;
  for (double m : c.mach)
    for (double a : c.alpha_deg) {
      coupling::AeroResult r;
      run_interruptible([&](const std::atomic<bool>& stop) {
        r = coupling::run_aero(c.point(m, a), [&stop] { return stop.load(); });
      });
      summaries.push_back(studies::aero_summary(c, m, a, r));
      points.push_back(studies::aero_point(summaries.back()));
      // the columns of history-<n>.csv (docs/aero.md)
      histories.append(columns({"iteration", "t_s", "density_residual", "CD", "CL", "CA", "CN", "Cm"},
                               r.history.size(), [&](std::size_t i, std::vector<double>& v) {
                                 const coupling::AeroSample& x = r.history[i];
                                 v = {static_cast<double>(x.iteration),
                                      x.t_s,
                                      x.density_residual,
                                      x.c.drag,
                                      x.c.lift,
                                      x.c.axial,
                                      x.c.normal,
                                      x.c.pitching_moment};
                               }));
    }
  return py::dict(py::arg("points") = from_json(summaries), py::arg("histories") = histories,
                  py::arg("tables") = from_json(studies::aero_tables(points, c.table_mach)));
}

py::object optics(const py::object& case_) {
  std::string source;
  nlohmann::json doc = case_document(case_, "optics case", source);
  if (doc.is_object()) doc.erase("description");
  const studies::OpticsCase c = studies::parse_optics_case(doc, source);
  studies::OpticsOutcome out;
  run_interruptible([&](const std::atomic<bool>&) { out = studies::run_optics_case(c); });
  return from_json(studies::optics_summary(doc, out));
}

// `beamride scaling`: the rows of its table, one per mass.
py::dict scaling(const std::vector<double>& masses, const std::string& vehicle, std::optional<double> a,
                 std::optional<double> beta, std::optional<double> xi, std::optional<double> eps,
                 const std::optional<std::string>& from_study, const std::string& db_path, double altitude_m,
                 std::optional<double> ambient_density) {
  const std::string source = "beamride.scaling";
  if (masses.empty())
    throw studies::InputError(source, studies::InputIssue{"masses", "at least one mass in kg", "none"});
  for (const auto& [name, v] : {std::pair{"length_exponent", a},
                                {"area_exponent", beta},
                                {"inertia_exponent", xi},
                                {"energy_exponent", eps}})
    if (v && !std::isfinite(*v))
      throw studies::InputError(source,
                                studies::InputIssue{name, "a finite number", py::repr(py::float_(*v))});
  const double density =
      studies::scaling_air_density(altitude_m, ambient_density, source, "altitude_m", "ambient_density");
  auto file = studies::load_at_field("vehicle", [&] { return studies::load_vehicle(vehicle); });
  if (from_study) {
    const db::ReadOnlyDatabase db(db_path);
    const studies::PulseConstants pc = studies::pulse_constants(db, *from_study);
    file.vehicle.pulse.impulse_coupling_Ns_per_J = pc.kb_NsJ;
    file.vehicle.pulse.interaction_time_s =
        pc.interaction_time_s * std::pow(file.vehicle.pulse.energy_J / pc.reference_energy_J, 1.0 / 3.0);
  }
  vehicle::ScalingExponents e = file.vehicle.scaling;
  if (a) e.length = *a;
  if (beta) e.area = *beta;
  if (xi) e.inertia = *xi;
  if (eps) e.energy = *eps;
  const db::QueryResult t = studies::scaling_table(file.vehicle, masses, e, density, source, "masses");
  py::dict d;
  for (std::size_t k = 0; k < t.columns.size(); ++k) {
    py::array_t<double> column(static_cast<py::ssize_t>(t.rows.size()));
    for (std::size_t i = 0; i < t.rows.size(); ++i) column.mutable_data()[i] = db::to_double(t.rows[i][k]);
    d[py::str(t.columns[k])] = column;
  }
  return d;
}

}  // namespace

void register_cases(py::module_& m) {
  m.def("pulse", &pulse, py::arg("case"),
        "One coupled pulse (`beamride pulse`): {'summary': summary.json's dict, 'history': history.csv's "
        "columns as numpy arrays, and with wall_bins 'wall_impulse': wall_impulse.csv's columns as lists}");
  m.def("aero", &aero, py::arg("case"),
        "The aerodynamic coefficients of every point of an aero case (`beamride aero`): {'points': the "
        "points' summaries, 'histories': each point's march as numpy arrays, 'tables': the flight's tables}");
  m.def("optics", &optics, py::arg("case"), "One optics case (`beamride optics --format json`) as a dict");
  m.def("scaling", &scaling, py::arg("masses"), py::arg("vehicle") = "type200",
        py::arg("length_exponent") = py::none(), py::arg("area_exponent") = py::none(),
        py::arg("inertia_exponent") = py::none(), py::arg("energy_exponent") = py::none(),
        py::arg("from_study") = py::none(), py::arg("db") = "results.db", py::arg("altitude_m") = 0.0,
        py::arg("ambient_density") = py::none(),
        "The scaled vehicle quantities (`beamride scaling`), one entry of each column per mass, in the US "
        "Standard Atmosphere 1976 at altitude_m or at ambient_density (kg/m^3)");
}

}  // namespace beamride::python
