// Thrust decay with altitude (docs/models.md#beam-optics-and-thrust-decay, paper Section II.F, Eqs. 10–11):
// the map's increments are multiplied by (ρ(h)/ρ0)^{1/2} (w0/w(h)), with the Gaussian beam radius w(h) = w0
// sqrt(1 + (h/z_R)²), z_R = π w0²/λ. The exact-capture variant (docs/models.md#beam-optics-and-thrust-decay)
// replaces w0/w by sqrt(f(w)/f(w0)), f(w) = 1 - exp(-2a²/w²) the fraction of a Gaussian beam caught by a
// mirror of radius a. The altitude part (ρ(h)/ρ0)^{1/2} may be replaced by a table of the impulse
// factor I(h)/I(0) computed with the coupled pulse (`altitude = computed`,
// docs/flight.md#thrust-decay-with-altitude), interpolated linearly between its nodes; outside the table
// there is no factor (the flight ends there).
#pragma once

#include <vector>

namespace beamride::impulse {

enum class DecayModel {
  paper,          // Eqs. 10–11: (ρ/ρ0)^{1/2} (w0/w)
  exact_capture,  // (ρ/ρ0)^{1/2} sqrt(f(w)/f(w0))
  none,           // factor 1
};
const char* to_string(DecayModel m);
DecayModel decay_model_from_string(const char* s);  // throws std::invalid_argument

double rayleigh_range_m(double waist_m, double wavelength_m);
double beam_radius_m(double waist_m, double wavelength_m, double distance_m);
// Fraction of a Gaussian beam (1/e² radius w) inside a disc of radius a.
double capture_fraction(double beam_radius_m, double catch_radius_m);

enum class AltitudeFactor {
  paper,     // (ρ(h)/ρ0)^{1/2} of Eq. 10
  computed,  // the table's I(h)/I(0)
};
const char* to_string(AltitudeFactor a);

struct AltitudeTable {
  std::vector<double> altitude_m;  // strictly increasing, starting at 0 (where the map holds)
  std::vector<double> factor;      // I(h)/I(0) > 0, 1 at h = 0
  // Throws std::invalid_argument naming the problem.
  void validate() const;
  bool covers(double altitude_m) const;
  // Linear between the nodes; throws std::out_of_range outside [altitude_m.front(), altitude_m.back()].
  double operator()(double altitude_m) const;
};

struct DecayParameters {
  DecayModel model = DecayModel::paper;
  double waist_m = 0.072;          // w0
  double wavelength_m = 1.0e-6;    // λ
  double catch_radius_m = 0.0612;  // a, for exact_capture
  double density0_kgm3 = 1.225;    // ρ0: density at which the map holds (sea level by default)
  AltitudeFactor altitude = AltitudeFactor::paper;
  AltitudeTable table;  // for AltitudeFactor::computed
};

// Factor at distance h from the laser (the altitude) with ambient density ρ(h). With a computed altitude
// factor, throws std::out_of_range when h is outside the table.
double decay_factor(const DecayParameters& p, double distance_m, double density_kgm3);

}  // namespace beamride::impulse
