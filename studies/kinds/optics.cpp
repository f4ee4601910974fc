// Study kind `optics`: one ray trace of the beam through the lightcraft's optics per run
// (core/optics/ray_tracer.hpp) at the run's offset and tilt, with the energy balance, the blast
// source and the energy along the focal ring, and optionally the ray-impulse increments there
// (core/impulse/ray_impulse.hpp). Matrix over offset_y_m / offset_z_m / tilt_deg to map them.
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>

#include "core/impulse/ray_impulse.hpp"
#include "core/optics/ray_tracer.hpp"
#include "core/vehicle/scaling.hpp"
#include "studies/input_error.hpp"
#include "studies/kind.hpp"
#include "studies/vehicle_file.hpp"
#include "studies/vehicle_geometry.hpp"

namespace beamride::studies {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Setup {
  vehicle::Vehicle vehicle;
  vehicle::LightcraftGeometry geometry;
};

Setup setup(const nlohmann::json& p) {
  const auto file = load_vehicle(p.at("vehicle").get<std::string>());
  Setup s{file.vehicle, load_geometry(file)};
  if (p.contains("mass_kg")) {
    s.vehicle = vehicle::scaled_vehicle(file.vehicle, p.at("mass_kg").get<double>(), file.vehicle.scaling);
    s.geometry = load_geometry(file, s.vehicle.reference_radius_m);
  }
  if (p.contains("beam_profile"))
    s.vehicle.beam.profile =
        p.at("beam_profile") == "gaussian" ? vehicle::BeamProfile::gaussian : vehicle::BeamProfile::uniform;
  if (p.contains("beam_radius_m")) s.vehicle.beam.radius_m = p.at("beam_radius_m").get<double>();
  return s;
}

class OpticsKind final : public StudyKind {
 public:
  std::string name() const override { return "optics"; }
  const nlohmann::json& schema() const override { return embedded_schema("optics.schema.json"); }

  void check(const RunSpec& spec) const override {
    setup(spec.params);
    if (spec.params.value("azimuths", 64) % 2 != 0)
      throw InputError("study " + spec.study, InputIssue{"/azimuths", "an even number of rays per ring",
                                                         std::to_string(spec.params.value("azimuths", 64))});
  }

  void execute(const RunSpec& spec, Recorder& rec) const override {
    const auto& p = spec.params;
    const Setup s = setup(p);
    const optics::BeamPlacement placement{p.value("offset_y_m", 0.0), p.value("offset_z_m", 0.0),
                                          p.value("tilt_deg", 0.0) * kDeg};
    optics::TraceOptions opt;
    opt.pattern = {p.value("rings", 48), p.value("azimuths", 64)};
    opt.absorption = s.vehicle.pulse.absorption;
    const auto beam = optics::BeamSpec::from_vehicle(s.vehicle);

    const auto t0 = std::chrono::steady_clock::now();
    const optics::TraceResult tr = optics::trace(s.geometry, beam, placement, opt);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    rec.metric("beam_offset_y_m", placement.offset_y_m);
    rec.metric("beam_offset_z_m", placement.offset_z_m);
    rec.metric("beam_tilt_deg", p.value("tilt_deg", 0.0));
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
    rec.metric("trace_wall_s", wall);
    rec.metric("focal_ring_radius_m", s.geometry.focal_ring_radius_m);
    rec.metric("focal_ring_x_m", s.geometry.body_x(0.0));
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

    if (p.value("impulse", true) && !rec.stop_requested()) {
      impulse::RayImpulseOptions ro;
      ro.trace = opt;
      ro.distance_exponent = p.value("distance_exponent", ro.distance_exponent);
      const impulse::RayImpulseModel model(s.vehicle, s.geometry, ro);
      const auto inc = model.increment(placement.offset_y_m, placement.offset_z_m, placement.tilt_rad);
      rec.metric("dU_x_mps", inc.dU_mps[0]);
      rec.metric("dU_y_mps", inc.dU_mps[1]);
      rec.metric("dU_z_mps", inc.dU_mps[2]);
      rec.metric("dOmega_y_radps", inc.dOmega_radps[1]);
      rec.metric("dOmega_z_radps", inc.dOmega_radps[2]);
      rec.metric("impulse_calibration_K", model.calibration());
    }
  }
};

}  // namespace

std::unique_ptr<StudyKind> make_optics_kind() {
  return std::make_unique<OpticsKind>();
}

}  // namespace beamride::studies
