// Study kind `datamap`: the nodes of a CFD impulse data-map as runs (docs/datamap.md, "The cfd
// builder"). The study names the map's axes; expand() turns them into one run per placement the
// symmetries leave (studies/kinds/datamap/map_study.hpp), each a coupled single pulse in 3-D at the
// study's resolution and source model, executed and recorded by the single_pulse kind (its summary
// as metrics, its histories as series). So a map build resumes after a kill, runs on threads or MPI
// ranks, and every node is a row of `runs` with its placement in `run_params`.
// `beamride datamap build --builder cfd --from-study NAME` assembles the map from the complete runs.
#include <fmt/format.h>

#include <memory>

#include "studies/contract/kind.hpp"
#include "studies/files/input_error.hpp"
#include "studies/kinds/datamap/map_study.hpp"
#include "studies/kinds/single_pulse/pulse_case.hpp"

namespace beamride::studies {

namespace {

std::string node_text(const RunSpec& spec) {
  return fmt::format("node at offset ({}, {}) m, tilt {} deg", spec.params.value("offset_y_m", 0.0),
                     spec.params.value("offset_z_m", 0.0), spec.params.value("tilt_deg", 0.0));
}

class DatamapKind final : public StudyKind {
 public:
  std::string name() const override { return "datamap"; }
  // A node is a single_pulse run: the same metrics and series.
  const db::Quantities& quantities() const override { return find_kind("single_pulse")->quantities(); }
  const nlohmann::json& schema() const override { return datamap_schema(); }

  std::vector<RunPoint> expand(const RunSpec& spec) const override {
    const std::string source = "study " + spec.study;
    if (!spec.matrix.empty())
      throw InputError(source, InputIssue{"/matrix", "no matrix (a datamap study is one map per variant)",
                                          spec.matrix.dump()});
    if (spec.seed != 1)
      throw InputError(source, InputIssue{"/seeds", "no seeds (the pulse is deterministic: each node once)",
                                          std::to_string(spec.seed)});
    const MapStudy m = map_study_from_params(spec.params, source);
    std::vector<RunPoint> points;
    for (const nlohmann::json& p : m.node_params)
      points.push_back(
          {p,
           {{"offset_y_m", p["offset_y_m"]}, {"offset_z_m", p["offset_z_m"]}, {"tilt_deg", p["tilt_deg"]}}});
    return points;
  }

  std::size_t count(const RunSpec& spec) const override {
    return map_study_node_count(spec.params, "study " + spec.study);
  }

  // A node's pulse case: the vehicle file, the beam reaching the mirror, the memory estimate. A
  // placement's problem is reported at /axes.
  void check(const RunSpec& spec) const override {
    try {
      pulse_case_from_params(spec.params, "study " + spec.study);
    } catch (const InputError& e) {
      std::vector<InputIssue> issues = e.issues();
      for (InputIssue& i : issues)
        if (i.path == "/offset_y_m") {
          i.path = "/axes";
          i.expected = "map nodes whose beam reaches the mirror";
          i.found = node_text(spec) + ": " + i.found;
        }
      throw InputError(e.source(), issues);
    }
  }

  // A node is a single_pulse run (its params are a single_pulse case): the same pulse, the same
  // metrics and series.
  void execute(const RunSpec& spec, Recorder& rec) const override {
    find_kind("single_pulse")->execute(spec, rec);
  }
};

}  // namespace

std::unique_ptr<StudyKind> make_datamap_kind() {
  return std::make_unique<DatamapKind>();
}

}  // namespace beamride::studies
