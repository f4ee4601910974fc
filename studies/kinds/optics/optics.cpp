// Study kind `optics`: one ray trace of the beam through the lightcraft's optics per run
// (core/optics/ray_tracer.hpp) at the run's offset and tilt, with the energy balance, the blast
// source and the energy along the focal ring, and optionally the ray-impulse increments there
// (core/impulse/ray_impulse.hpp). Matrix over offset_y_m / offset_z_m / tilt_deg to map them.
#include <cmath>
#include <memory>
#include <numbers>

#include "studies/contract/kind.hpp"
#include "studies/files/schemas.hpp"
#include "studies/kinds/optics/optics_case.hpp"

namespace beamride::studies {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

class OpticsKind final : public StudyKind {
 public:
  std::string name() const override { return "optics"; }
  const nlohmann::json& schema() const override { return embedded_schema("optics.schema.json"); }
  const db::Quantities& quantities() const override {
    using namespace declare;
    static const db::Quantities q({
        number("beam_offset_{y|z}_m", "m", "the beam axis's offset from the vehicle's axis"),
        number("beam_tilt_deg", "deg", "the beam's tilt"),
        number("beam_energy_J", "J", "the pulse's energy in the beam"),
        number("captured_fraction", "", "share of the beam energy the mirror brings to the focal ring"),
        number("deposited_J", "J", "energy deposited in the blast source"),
        number("{unabsorbed|missed|shadowed|escaped}_J", "J",
               "energy lost: not absorbed, missing the mirror, shadowed by the shroud, escaping the ring"),
        number("energy_balance_error_J", "J", "deposited + lost - beam energy (0 up to rounding)"),
        number("rays", "", "rays traced"),
        number("rays_captured", "", "rays that reached the focal ring"),
        number("trace_wall_s", "s", "wall time of the trace"),
        number("focal_ring_radius_m", "m", "the focal ring's radius"),
        number("focal_ring_x_m", "m", "the focal ring's axial station"),
        number("source_{x|y|z}_m", "m", "the blast source's centroid (when energy was captured)"),
        number("source_r_m", "m", "the source centroid's distance from the axis"),
        number("source_azimuth_deg", "deg", "the source centroid's azimuth"),
        number("source_energy_density_Jm3", "J/m^3", "the source's energy density"),
        number("dU_{x|y|z}_mps", "m/s", "ray-impulse velocity increment (when the case asks for it)"),
        number("dOmega_{y|z}_radps", "rad/s", "ray-impulse angular-rate increment"),
        number("impulse_calibration_K", "", "the impulse calibration constant K"),
        series("ring_energy_J", "J",
               "energy per azimuthal bin of the focal ring; t: the bin's azimuth (deg)"),
        series("ring_source_{r|x}_m", "m",
               "the ring source's radius and axial station; t: its azimuth (deg)"),
    });
    return q;
  }

  void check(const RunSpec& spec) const override {
    optics_case_from_params(spec.params, "study " + spec.study);
  }

  void execute(const RunSpec& spec, Recorder& rec) const override {
    const OpticsCase c = optics_case_from_params(spec.params, "study " + spec.study);
    const OpticsOutcome out = run_optics_case(c);
    const optics::TraceResult& tr = out.trace;

    rec.metric("beam_offset_y_m", c.placement.offset_y_m);
    rec.metric("beam_offset_z_m", c.placement.offset_z_m);
    rec.metric("beam_tilt_deg", c.placement.tilt_rad / kDeg);
    rec.metric("beam_energy_J", tr.beam_energy_J);
    rec.metric("captured_fraction", tr.captured_fraction());
    rec.metric("deposited_J", tr.deposited_J);
    rec.metric("unabsorbed_J", tr.unabsorbed_J);
    rec.metric("missed_J", tr.missed_J);
    rec.metric("shadowed_J", tr.shadowed_J);
    rec.metric("escaped_J", tr.escaped_J);
    rec.metric("energy_balance_error_J", tr.deposition.total_energy() + tr.lost_J() - tr.beam_energy_J);
    rec.metric("rays", tr.rays);
    rec.metric("rays_captured", tr.rays_captured);
    rec.metric("trace_wall_s", out.trace_wall_s);
    rec.metric("focal_ring_radius_m", c.geometry.focal_ring_radius_m);
    rec.metric("focal_ring_x_m", c.geometry.body_x(0.0));
    if (tr.deposited_J > 0) {
      const auto& src = tr.source.position;
      rec.metric("source_x_m", src.x());
      rec.metric("source_y_m", src.y());
      rec.metric("source_z_m", src.z());
      rec.metric("source_r_m", std::hypot(src.y(), src.z()));
      rec.metric("source_azimuth_deg", tr.source.azimuth_rad / kDeg);
      rec.metric("source_energy_density_Jm3", tr.source.energy_density_Jm3);
    }
    const auto& grid = tr.deposition;
    for (int j = 0; j < grid.nphi; ++j)
      rec.series("ring_energy_J", j, (j + 0.5) * grid.dphi() / kDeg, tr.ring_energy_J[j]);
    for (std::size_t k = 0; k < tr.ring_sources.size(); ++k) {
      const auto& rs = tr.ring_sources[k];
      const auto i = static_cast<std::int64_t>(k);
      rec.series("ring_source_r_m", i, rs.azimuth_rad / kDeg, std::hypot(rs.position.y(), rs.position.z()));
      rec.series("ring_source_x_m", i, rs.azimuth_rad / kDeg, rs.position.x());
    }
    if (out.increment) {
      rec.metric("dU_x_mps", out.increment->dU_mps[0]);
      rec.metric("dU_y_mps", out.increment->dU_mps[1]);
      rec.metric("dU_z_mps", out.increment->dU_mps[2]);
      rec.metric("dOmega_y_radps", out.increment->dOmega_radps[1]);
      rec.metric("dOmega_z_radps", out.increment->dOmega_radps[2]);
      rec.metric("impulse_calibration_K", out.calibration_K);
    }
  }
};

}  // namespace

std::unique_ptr<StudyKind> make_optics_kind() {
  return std::make_unique<OpticsKind>();
}

}  // namespace beamride::studies
