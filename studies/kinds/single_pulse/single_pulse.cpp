// Study kind `single_pulse`: one coupled pulse per run (core/coupling/pulse.hpp, docs/coupling.md) —
// the flow solver on the immersed lightcraft driving the 6-DOF body. A matrix over mass_kg, energy_J,
// offsets, tilt, resolution or source model gives the paper's Fig. 1 (increments against t* for
// three masses) and Fig. 2 (impulse and interaction time against energy, k_b and Δt_b0).
// Metrics: the pulse's summary (increments, impulse, interaction time, energy, cost); series: the
// force, moment, velocity and rate histories against time, and the pressure on the symmetry plane at
// kPlaneTimesTstar (plane_p_Pa_1..4, i = tile index, t = the picture's time) on tiles of at most
// 60 x 60 (plane_x_m, plane_y_m: the tiles' centres; tiles without fluid are left out).
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/coupling/flow_plane.hpp"
#include "studies/contract/kind.hpp"
#include "studies/files/schemas.hpp"
#include "studies/kinds/single_pulse/pulse_case.hpp"

namespace beamride::studies {

namespace {

// The blast in the cavity, leaving it, at the shroud, and after (t* is the blast's time to cross the
// reference radius, docs/coupling.md).
constexpr double kPlaneTimesTstar[] = {0.0, 0.5, 1.0, 2.0};
constexpr int kPlaneTiles = 60;

// The pressure of the symmetry plane at picture `index` (coupling::plane_tiles: the block's cells
// nearest z = 0, the forest's at z = 0; the (x, r) plane of an axisymmetric pulse), on tiles of at most
// kPlaneTiles across either direction.
void record_plane(const std::vector<coupling::PlaneTile>& tiles, double t_s, int index, Recorder& rec) {
  const std::string name = "plane_p_Pa_" + std::to_string(index + 1);
  for (const coupling::PlaneTile& t : tiles) {
    rec.series(name, t.index, t_s, t.p_Pa);
    if (index == 0) {
      rec.series("plane_x_m", t.index, 0.0, t.x_m);
      rec.series("plane_y_m", t.index, 0.0, t.y_m);
    }
  }
}

class SinglePulseKind final : public StudyKind {
 public:
  std::string name() const override { return "single_pulse"; }
  const db::Quantities& quantities() const override {
    static const db::Quantities q = [] {
      std::vector<db::Quantity> list = pulse_summary_quantities();
      for (const db::Quantity& s : pulse_series_quantities()) list.push_back(s);
      // the pressure on the symmetry plane at the picture times (the report's heatmaps)
      list.push_back(declare::series("plane_p_Pa_{n}", "Pa",
                                     "pressure on the symmetry plane at picture n (i = tile, t = its time)"));
      list.push_back(declare::series("plane_x_m", "m", "axial centre of each tile of the symmetry plane"));
      list.push_back(declare::series("plane_y_m", "m", "lateral (radial) centre of each tile of the plane"));
      return db::Quantities(std::move(list));
    }();
    return q;
  }
  const nlohmann::json& schema() const override { return embedded_schema("single_pulse.schema.json"); }

  // The vehicle file, the placement (the beam must reach the mirror) and the memory estimate.
  void check(const RunSpec& spec) const override {
    pulse_case_from_params(spec.params, "study " + spec.study);
  }

  void execute(const RunSpec& spec, Recorder& rec) const override {
    const PulseCase c = pulse_case_from_params(spec.params, "study " + spec.study);
    coupling::PulseResult r;
    try {
      coupling::FlowSnapshots plane;
      plane.times_tstar.assign(std::begin(kPlaneTimesTstar), std::end(kPlaneTimesTstar));
      plane.take = [&](cfd::Solver& solver, double t_s, int k) {
        record_plane(coupling::plane_tiles(solver, kPlaneTiles), t_s, k, rec);
      };
      plane.take_forest = [&](cfd::AmrSolver& solver, double t_s, int k) {
        record_plane(coupling::plane_tiles(solver, c.setup.solver.gamma, kPlaneTiles), t_s, k, rec);
      };
      r = run_pulse_case(
          c, [&] { return rec.stop_requested(); }, plane);
    } catch (const coupling::PulseStopped&) {
      throw Interrupted();
    }
    const nlohmann::json s = pulse_summary(c, r);
    for (const auto& [key, value] : s.items()) {
      if (value.is_string())
        rec.text_metric(key, value.get<std::string>());
      else
        for_each_pulse_number({{key, value}},
                              [&](const std::string& name, double v) { rec.metric(name, v); });
    }
    record_histories(c, r, rec);
  }

 private:
  static void record_histories(const PulseCase& c, const coupling::PulseResult& r, Recorder& rec) {
    const std::size_t n = r.history.size();
    for (std::size_t k = 0; k < n; ++k) {
      if (k % c.history_every != 0 && k + 1 != n) continue;
      const coupling::PulseSample& h = r.history[k];
      const auto i = static_cast<std::int64_t>(k);
      static const char* f[3] = {"Fx_N", "Fy_N", "Fz_N"};
      static const char* m[3] = {"Mx_Nm", "My_Nm", "Mz_Nm"};
      static const char* u[3] = {"Ux_mps", "Uy_mps", "Uz_mps"};
      static const char* w[3] = {"p_radps", "q_radps", "r_radps"};
      for (int a = 0; a < 3; ++a) {
        rec.series(f[a], i, h.t_s, h.force_N[a]);
        rec.series(m[a], i, h.t_s, h.moment_Nm[a]);
        rec.series(u[a], i, h.t_s, h.velocity_mps[a]);
        rec.series(w[a], i, h.t_s, h.rates_radps[a]);
      }
    }
  }
};

}  // namespace

std::unique_ptr<StudyKind> make_single_pulse_kind() {
  return std::make_unique<SinglePulseKind>();
}

}  // namespace beamride::studies
