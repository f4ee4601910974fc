// Study kind `scaling_theory`: the scaling laws of Section III (Eqs. 14–37) evaluated for one
// mass per run; every scaled quantity is a metric. The air of t* and u_lim is the US Standard
// Atmosphere 1976 at the launch altitude (docs/models.md#one-ambient-state) unless the study names
// ambient_density_kgm3.
#include <memory>
#include <optional>

#include "core/dynamics/atmosphere.hpp"
#include "core/vehicle/scaling.hpp"
#include "studies/contract/kind.hpp"
#include "studies/contract/params.hpp"
#include "studies/files/schemas.hpp"
#include "studies/files/vehicle_file.hpp"

namespace beamride::studies {

namespace {

// The parameters of scaling_theory.schema.json (the vehicle is read by shared_vehicle_parameter);
// an absent exponent is the vehicle file's.
struct Params {
  double mass_kg = 0;
  std::optional<double> length_exponent, area_exponent, inertia_exponent, energy_exponent;
  double altitude_m = 0;                       // the launch's: the air is the atmosphere's there
  std::optional<double> ambient_density_kgm3;  // another density, named (the paper's 1.0 of Eq. 34)
  static Params from_json(const nlohmann::json& p) {
    Params r;
    read(p, "mass_kg", r.mass_kg);
    read(p, "altitude_m", r.altitude_m);
    read(p, "ambient_density_kgm3", r.ambient_density_kgm3);
    read(p, "length_exponent", r.length_exponent);
    read(p, "area_exponent", r.area_exponent);
    read(p, "inertia_exponent", r.inertia_exponent);
    read(p, "energy_exponent", r.energy_exponent);
    return r;
  }
};

class ScalingTheoryKind final : public StudyKind {
 public:
  std::string name() const override { return "scaling_theory"; }
  const nlohmann::json& schema() const override { return embedded_schema("scaling_theory.schema.json"); }
  const db::Quantities& quantities() const override {
    using namespace declare;
    static const db::Quantities q({
        number("mass_kg", "kg", "the scaled vehicle's mass m"),
        number("mass_ratio", "", "k = m/m0"),
        number("radius_m", "m", "reference radius r = k^a r0 (Eq. 14)"),
        number("area_m2", "m^2", "reference area S = k^beta S0"),
        number("energy_J", "J", "pulse energy E = k^epsilon E0 (Eq. 22)"),
        number("I{xx|yy|zz}_kgm2", "kg m^2", "principal moment of inertia I = k^xi I0"),
        number("tstar_s", "s", "characteristic time t* (Eq. 25)"),
        number("interaction_time_s", "s", "blast interaction time Delta t_b (Eq. 31)"),
        number("limit_velocity_mps", "m/s", "limit velocity u_lim (Eq. 29 with the integral of F_b = k_b E)"),
        number("drag_term_ratio", "", "Phi_d/Phi_d0 = k^(beta-1) (Eq. 37)"),
        number("thrust_term_ratio", "", "Phi_t/Phi_t0 = k^(epsilon-1) (Eq. 20)"),
        number("moment_term_ratio", "", "Phi_a/Phi_a0 = k^(epsilon+a-xi) (Eq. 21)"),
        number("length_exponent", "", "a of r = k^a r0"),
        number("area_exponent", "", "beta of S = k^beta S0"),
        number("inertia_exponent", "", "xi of I = k^xi I0"),
        number("energy_exponent", "", "epsilon of E = k^epsilon E0"),
        number("ambient_density_kgm3", "kg/m^3",
               "rho of Eqs. 25 and 34: the US Standard Atmosphere 1976 at altitude_m, or the study's"),
        number("altitude_m", "m", "the launch altitude"),
    });
    return q;
  }

  void execute(const RunSpec& spec, Recorder& rec) const override {
    const auto file = shared_vehicle_parameter(spec.params);
    const Params p = Params::from_json(spec.params);
    vehicle::ScalingExponents e = file->vehicle.scaling;
    e.length = p.length_exponent.value_or(e.length);
    e.area = p.area_exponent.value_or(e.area);
    e.inertia = p.inertia_exponent.value_or(e.inertia);
    e.energy = p.energy_exponent.value_or(e.energy);
    const double rho = p.ambient_density_kgm3.value_or(dynamics::ussa1976(p.altitude_m).density_kgm3);
    const auto s = vehicle::scale(file->vehicle, p.mass_kg, e, rho);
    rec.metric("mass_kg", s.mass_kg);
    rec.metric("mass_ratio", s.mass_ratio);
    rec.metric("radius_m", s.radius_m);
    rec.metric("area_m2", s.area_m2);
    rec.metric("energy_J", s.energy_J);
    rec.metric("Ixx_kgm2", s.inertia_kgm2[0]);
    rec.metric("Iyy_kgm2", s.inertia_kgm2[1]);
    rec.metric("Izz_kgm2", s.inertia_kgm2[2]);
    rec.metric("tstar_s", s.tstar_s);
    rec.metric("interaction_time_s", s.interaction_time_s);
    rec.metric("limit_velocity_mps", s.limit_velocity_mps);
    rec.metric("drag_term_ratio", s.drag_term_ratio);
    rec.metric("thrust_term_ratio", s.thrust_term_ratio);
    rec.metric("moment_term_ratio", s.moment_term_ratio);
    rec.metric("length_exponent", e.length);
    rec.metric("area_exponent", e.area);
    rec.metric("inertia_exponent", e.inertia);
    rec.metric("energy_exponent", e.energy);
    rec.metric("ambient_density_kgm3", rho);
    rec.metric("altitude_m", p.altitude_m);
  }
};

}  // namespace

std::unique_ptr<StudyKind> make_scaling_theory_kind() {
  return std::make_unique<ScalingTheoryKind>();
}

}  // namespace beamride::studies
