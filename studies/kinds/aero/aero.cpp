// Study kind `aero`: the aerodynamic coefficients of the non-spinning lightcraft, one flow in a free
// stream per run (core/coupling/aero.hpp, docs/aero.md). The study names lists of Mach numbers and angles of
// attack; expand() turns them into one run per (mach, alpha_deg) point, so a long study resumes after
// a kill and runs on threads or MPI ranks, and every point is a row of `runs` with its Mach number
// and angle in `run_params`. Metrics: the point's summary (coefficients, their band over the
// averaging window, free stream, march, cost); series: the density residual (steady) and C_D, C_N,
// C_m against the iteration or the time step (t: the iteration, or the flow time). `beamride aero
// --from-study NAME` writes the flight's tables from its runs.
#include <fmt/format.h>

#include <memory>

#include "studies/contract/kind.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/schemas.hpp"
#include "studies/kinds/aero/aero_case.hpp"
#include "studies/kinds/flow_block.hpp"
#include "studies/kinds/single_pulse/pulse_case.hpp"  // for_each_pulse_number

namespace beamride::studies {

namespace {

class AeroKind final : public StudyKind {
 public:
  std::string name() const override { return "aero"; }
  // aero_summary's numbers (as for_each_pulse_number names them) and texts, and the march's series.
  const db::Quantities& quantities() const override {
    using namespace declare;
    static const db::Quantities q({
        text("vehicle", "the vehicle file's name"),
        number("mach", "", "free-stream Mach number"),
        number("alpha_deg", "deg", "angle of attack"),
        text("resolution", "the resolution preset, or the cells per radius"),
        number("cells_per_radius", "", "cells per reference radius"),
        text("mode", "the discretisation: axisymmetric or 3d"),
        text("method", "steady march or time-accurate"),
        number("viscous", "", "1 for the viscous equations, else 0"),
        text("turbulence", "the turbulence model"),
        number("{CD|CL|CA|CN|Cm}", "",
               "drag, lift, axial, normal and pitching-moment coefficient (averaged)"),
        number("{CD|CL|CN|Cm}_band", "", "the coefficient's spread over the averaging window"),
        number("{CD|CN|Cm}_last", "", "the coefficient at the last iteration or step"),
        number("averaged_iterations", "", "iterations or steps in the averaging window"),
        number("averaged_time_s", "s", "flow time of the averaging window (time-accurate)"),
        number("steps", "", "time steps (time-accurate)"),
        number("flow_time_s", "s", "flow time at the end (time-accurate)"),
        number("reached_end", "", "1 when the march reached its end time (time-accurate)"),
        number("force_{x|y|z}_N", "N", "aerodynamic force (body axes)"),
        number("moment_{x|y|z}_Nm", "N m", "aerodynamic moment about the centre of mass"),
        number("speed_mps", "m/s", "free-stream speed"),
        number("dynamic_pressure_Pa", "Pa", "free-stream dynamic pressure"),
        number("reynolds", "", "Reynolds number on the reference length"),
        number("reference_area_m2", "m^2", "reference area of the coefficients"),
        number("reference_length_m", "m", "reference length of the moment coefficient"),
        number("ambient_density_kgm3", "kg/m^3", "ambient density"),
        number("ambient_pressure_Pa", "Pa", "ambient pressure"),
        number("converged", "", "1 when the steady march converged (0 for a time average)"),
        number("iterations", "", "iterations of the steady march"),
        number("rejected_iterations", "", "iterations the steady march rejected"),
        number("residual_drop", "", "density residual drop of the steady march"),
        number("cells", "", "cells of the flow block"),
        number("grid_{x|y|z}", "", "cells along each axis"),
        number("spacing_m", "m", "cell size"),
        number("solid_cells", "", "cells inside the vehicle"),
        number("wall_faces", "", "faces on the vehicle's walls (staircase walls)"),
        text("walls", "the walls of the solids: staircase or cut_cell"),
        number("cut_cells", "", "cut-cell walls: the cells the walls cut"),
        number("threads", "", "flow-solver threads"),
        number("wall_s", "s", "wall time of the point"),
        number("cell_updates_per_s", "1/s", "cell updates per second of wall time"),
        series("density_residual", "", "density residual of the steady march; t: the iteration"),
        series("{CD|CN|Cm}", "", "the coefficient against the iteration or step; t: iteration or flow time"),
    });
    return q;
  }
  const nlohmann::json& schema() const override { return embedded_schema("aero.schema.json"); }

  std::vector<RunPoint> expand(const RunSpec& spec) const override {
    const std::string source = "study " + spec.study;
    if (spec.seed != 1)
      throw InputError(source, InputIssue{"/seeds", "no seeds (the flow is deterministic: each point once)",
                                          std::to_string(spec.seed)});
    const AeroCase c = aero_case_from_params(spec.params, source);
    std::vector<RunPoint> points;
    for (double m : c.mach)
      for (double a : c.alpha_deg) {
        nlohmann::json p = spec.params;
        p["mach"] = m;
        p["alpha_deg"] = a;
        p.erase("table_mach");  // a point has one Mach number; the tables are the study's
        // the case's discretisation, which a lone angle of 0 would not choose
        if (c.base.mode == coupling::PulseMode::three_d && a == 0.0) p["mode"] = "3d";
        points.push_back({p, {{"mach", m}, {"alpha_deg", a}}});
      }
    return points;
  }

  // one run per (mach, alpha_deg): the lengths of the two lists (a number is a list of one)
  std::size_t count(const RunSpec& spec) const override {
    const auto size = [&](const char* key) {
      const nlohmann::json& v = spec.params.at(key);
      return v.is_array() ? v.size() : std::size_t{1};
    };
    return size("mach") * size("alpha_deg");
  }

  void check(const RunSpec& spec) const override {
    aero_case_from_params(spec.params, "study " + spec.study);
  }

  void execute(const RunSpec& spec, Recorder& rec) const override {
    const AeroCase c = aero_case_from_params(spec.params, "study " + spec.study);
    const double mach = c.mach.front(), alpha = c.alpha_deg.front();
    coupling::AeroResult r;
    try {
      r = refusing_thin_cut_cells("study " + spec.study, [&] {
        return coupling::run_aero(c.point(mach, alpha), [&] { return rec.stop_requested(); });
      });
    } catch (const coupling::PulseStopped&) {
      throw Interrupted();
    }
    const nlohmann::json s = aero_summary(c, mach, alpha, r);
    for (const auto& [key, value] : s.items())
      if (value.is_string()) rec.text_metric(key, value.get<std::string>());
    for_each_pulse_number(s, [&](const std::string& name, double v) { rec.metric(name, v); });
    const std::size_t n = r.history.size();
    for (std::size_t k = 0; k < n; ++k) {
      if (k % c.history_every != 0 && k + 1 != n) continue;
      const coupling::AeroSample& h = r.history[k];
      const auto i = static_cast<std::int64_t>(h.iteration);
      if (c.base.method == coupling::AeroMethod::steady)
        rec.series("density_residual", i, h.t_s, h.density_residual);
      rec.series("CD", i, h.t_s, h.c.drag);
      rec.series("CN", i, h.t_s, h.c.normal);
      rec.series("Cm", i, h.t_s, h.c.pitching_moment);
    }
  }
};

}  // namespace

std::unique_ptr<StudyKind> make_aero_kind() {
  return std::make_unique<AeroKind>();
}

}  // namespace beamride::studies
