// Study kind `convergence`: solution verification of one base case (a single_pulse or an aero case)
// by the grid-convergence index of Celik et al. (J. Fluids Eng. 130, 078001, 2008), docs/convergence.md.
// expand() makes one run per (resolution, lattice shift): the base case at that many cells per
// radius, its lattice shifted along the axis by a fraction of a cell (the aft margin of a pulse, the
// downstream margin of an aero case, grown by shift / cells per radius). A run is the base kind's run
// with its metrics (not its series: the histories are the base kind's business) plus h_m, the grid
// spacing, and lattice_shift_cells. The GCI itself is derived from the complete runs' metrics by
// db/grid_convergence.hpp, for `beamride convergence --from-study NAME` and the report.
#include <fmt/format.h>

#include <memory>
#include <set>

#include "core/coupling/pulse.hpp"
#include "optimizers/nearest_names.hpp"
#include "studies/contract/kind.hpp"
#include "studies/contract/params.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/schemas.hpp"
#include "studies/kinds/convergence/convergence_study.hpp"

namespace beamride::studies {

ConvergenceParams ConvergenceParams::from_json(const nlohmann::json& p) {
  ConvergenceParams r;
  read(p, "base_kind", r.base_kind);
  read(p, "case", r.base_case);
  read(p, "resolutions", r.resolutions);
  read(p, "lattice_shifts", r.lattice_shifts);
  read(p, "quantities", r.quantities);
  return r;
}

std::vector<std::string> declared_number_names(const db::Quantities& q) {
  std::vector<std::string> names;
  for (const db::Quantity& d : q.list()) {
    if (d.type != db::Quantity::Type::number) continue;
    // one name per alternative of a {a|b|c} group (a name has at most one); {n} and {name} stay
    const auto open = d.name.find('{'), close = d.name.find('}');
    if (open == std::string::npos || close == std::string::npos ||
        d.name.find('|', open) == std::string::npos || d.name.find('|', open) > close) {
      names.push_back(d.name);
      continue;
    }
    const std::string head = d.name.substr(0, open), tail = d.name.substr(close + 1);
    std::string alternatives = d.name.substr(open + 1, close - open - 1);
    for (std::size_t start = 0;;) {
      const auto bar = alternatives.find('|', start);
      names.push_back(head + alternatives.substr(start, bar - start) + tail);
      if (bar == std::string::npos) break;
      start = bar + 1;
    }
  }
  return names;
}

std::vector<int> convergence_cells(const ConvergenceParams& p, const std::string& source) {
  std::vector<int> cells;
  std::vector<InputIssue> issues;
  for (std::size_t k = 0; k < p.resolutions.size(); ++k) {
    const nlohmann::json& v = p.resolutions[k];
    cells.push_back(v.is_string() ? coupling::cells_per_radius(v.get<std::string>()) : v.get<int>());
    if (k > 0 && cells[k] <= cells[k - 1])
      issues.push_back(
          {fmt::format("/resolutions/{}", k),
           fmt::format("more cells per radius than the grid before ({}): strictly increasing", cells[k - 1]),
           fmt::format("{} ({} cells per radius)", v.dump(), cells[k])});
  }
  if (!issues.empty()) throw InputError(source, issues);
  return cells;
}

void check_convergence_quantities(const ConvergenceParams& p, const std::string& source) {
  const StudyKind* base = find_kind(p.base_kind);
  const std::vector<std::string> names = declared_number_names(base->quantities());
  std::vector<InputIssue> issues;
  for (std::size_t k = 0; k < p.quantities.size(); ++k) {
    const std::string& q = p.quantities[k];
    if (base->quantities().find(db::Quantity::Type::number, q)) continue;
    const bool text = base->quantities().find(db::Quantity::Type::text, q) != nullptr;
    issues.push_back(
        {fmt::format("/quantities/{}", k),
         "a numeric metric of kind " + p.base_kind + " (beamride metrics --describe " + p.base_kind + ")",
         "'" + q + "'" + (text ? " (a text metric)" : opt::did_you_mean(q, names))});
  }
  if (!issues.empty()) throw InputError(source, issues);
}

namespace {

// The margin whose growth shifts the lattice against the vehicle along the axis: the box starts that
// many reference radii behind the vehicle (core/coupling/pulse_grid.cpp, core/coupling/aero.cpp).
const char* shift_margin(const std::string& base_kind) {
  return base_kind == "aero" ? "downstream" : "aft";
}

// Forwards a base kind's metrics; its series, evaluations, trajectories and artifacts are left out
// (not declared by this kind). Remembers the grid spacing.
class MetricsOnly final : public Recorder {
 public:
  explicit MetricsOnly(Recorder& to) : to_(to) {}
  void metric(const std::string& name, double value) override {
    if (name == "spacing_m") spacing_m = value;
    to_.metric(name, value);
  }
  void text_metric(const std::string& name, const std::string& value) override {
    to_.text_metric(name, value);
  }
  void evaluation(const db::EvaluationRow&) override {}
  void trajectory(const db::TrajectoryRow&) override {}
  void series(const std::string&, std::int64_t, double, double) override {}
  void artifact(const db::ArtifactRow&) override {}
  bool stop_requested() const override { return to_.stop_requested(); }
  double spacing_m = 0;

 private:
  Recorder& to_;
};

// A run's base spec: the case of the point (params "case").
RunSpec base_spec(const RunSpec& spec) {
  RunSpec b = spec;
  b.kind = spec.params.at("base_kind").get<std::string>();
  b.params = spec.params.at("case");
  return b;
}

class ConvergenceKind final : public StudyKind {
 public:
  std::string name() const override { return "convergence"; }
  // The base kinds' metrics (numbers and texts, once each), h_m and lattice_shift_cells.
  const db::Quantities& quantities() const override {
    static const db::Quantities q = [] {
      std::vector<db::Quantity> list = {
          declare::number("h_m", "m", "grid spacing h of the GCI: the reference radius / cells per radius"),
          declare::number("lattice_shift_cells", "",
                          "shift of the lattice against the vehicle along its axis, in cells"),
      };
      std::set<std::pair<int, std::string>> seen;
      for (const char* kind : {"single_pulse", "aero"})
        for (const db::Quantity& d : find_kind(kind)->quantities().list())
          if (d.type != db::Quantity::Type::series && seen.insert({int(d.type), d.name}).second)
            list.push_back(d);
      return db::Quantities(std::move(list));
    }();
    return q;
  }
  const nlohmann::json& schema() const override { return embedded_schema("convergence.schema.json"); }

  std::vector<RunPoint> expand(const RunSpec& spec) const override {
    const std::string source = "study " + spec.study;
    if (!spec.matrix.empty())
      throw InputError(source, InputIssue{"/matrix",
                                          "no matrix (a convergence study's runs are its resolutions "
                                          "and lattice shifts; variants give other cases)",
                                          spec.matrix.dump()});
    if (spec.seed != 1)
      throw InputError(source, InputIssue{"/seeds", "no seeds (the flow is deterministic: each grid once)",
                                          std::to_string(spec.seed)});
    const ConvergenceParams p = ConvergenceParams::from_json(spec.params);
    if (p.base_case.contains("resolution"))
      throw InputError(source, InputIssue{"/case/resolution",
                                          "no resolution in the case (the study's "
                                          "resolutions set it)",
                                          p.base_case.at("resolution").dump()});
    if (p.base_kind == "aero")
      for (const char* key : {"mach", "alpha_deg"}) {
        const nlohmann::json& v = p.base_case.at(key);
        if (v.is_array() && v.size() != 1)
          throw InputError(source, InputIssue{std::string("/case/") + key,
                                              "one value (a convergence study judges one point)", v.dump()});
      }
    check_convergence_quantities(p, source);
    const std::vector<int> cells = convergence_cells(p, source);
    const nlohmann::json& margins =
        embedded_schema(p.base_kind + ".schema.json").at("properties").at("domain").at("properties");
    const char* margin = shift_margin(p.base_kind);
    const double margin0 = p.base_case.value("domain", nlohmann::json::object())
                               .value(margin, margins.at(margin).at("default").get<double>());
    std::vector<RunPoint> points;
    for (int n : cells)
      for (double shift : p.lattice_shifts) {
        nlohmann::json c = p.base_case;
        c["resolution"] = n;
        if (shift != 0) c["domain"][margin] = margin0 + shift / n;
        points.push_back({{{"base_kind", p.base_kind}, {"case", c}, {"lattice_shift_cells", shift}},
                          {{"cells_per_radius", n}, {"lattice_shift_cells", shift}}});
      }
    return points;
  }

  std::size_t count(const RunSpec& spec) const override {
    const nlohmann::json shifts = spec.params.value("lattice_shifts", nlohmann::json::array({0}));
    return spec.params.at("resolutions").size() * shifts.size();
  }

  // The base kind's checks of the point's case (vehicle file, beam on the mirror, memory), at /case.
  void check(const RunSpec& spec) const override {
    const RunSpec b = base_spec(spec);
    try {
      find_kind(b.kind)->check(b);
    } catch (const InputError& e) {
      std::vector<InputIssue> issues = e.issues();
      for (InputIssue& i : issues) i.path = "/case" + i.path;
      throw InputError(e.source(), issues);
    }
  }

  void execute(const RunSpec& spec, Recorder& rec) const override {
    const RunSpec b = base_spec(spec);
    MetricsOnly forward(rec);
    find_kind(b.kind)->execute(b, forward);
    rec.metric("h_m", forward.spacing_m);
    rec.metric("lattice_shift_cells", spec.params.at("lattice_shift_cells").get<double>());
  }
};

}  // namespace

std::unique_ptr<StudyKind> make_convergence_kind() {
  return std::make_unique<ConvergenceKind>();
}

}  // namespace beamride::studies
