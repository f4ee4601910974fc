#include "core/impulse/decay.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace beamride::impulse {

const char* to_string(DecayModel m) {
  switch (m) {
    case DecayModel::paper:
      return "paper";
    case DecayModel::exact_capture:
      return "exact_capture";
    case DecayModel::none:
      return "none";
  }
  return "paper";
}

DecayModel decay_model_from_string(const char* s) {
  const std::string v = s;
  if (v == "paper") return DecayModel::paper;
  if (v == "exact_capture") return DecayModel::exact_capture;
  if (v == "none") return DecayModel::none;
  throw std::invalid_argument("thrust decay: model must be paper, exact_capture or none, got '" + v + "'");
}

const char* to_string(AltitudeFactor a) {
  return a == AltitudeFactor::computed ? "computed" : "paper";
}

void AltitudeTable::validate() const {
  if (altitude_m.size() < 2 || factor.size() != altitude_m.size())
    throw std::invalid_argument("altitude table: at least 2 altitudes and one factor per altitude");
  if (altitude_m.front() != 0.0)
    throw std::invalid_argument("altitude table: the first altitude must be 0 m (where the map holds)");
  for (std::size_t i = 0; i < altitude_m.size(); ++i) {
    if (!std::isfinite(altitude_m[i]) || (i > 0 && !(altitude_m[i] > altitude_m[i - 1])))
      throw std::invalid_argument("altitude table: altitudes must be finite and strictly increasing");
    if (!(factor[i] > 0) || !std::isfinite(factor[i]))
      throw std::invalid_argument("altitude table: factors must be finite and > 0");
  }
}

bool AltitudeTable::covers(double h) const {
  return !altitude_m.empty() && h >= altitude_m.front() && h <= altitude_m.back();
}

double AltitudeTable::operator()(double h) const {
  if (!covers(h))
    throw std::out_of_range("altitude table: " + std::to_string(h) + " m is outside the table's " +
                            (altitude_m.empty() ? std::string("(empty) range")
                                                : std::to_string(altitude_m.front()) + " to " +
                                                      std::to_string(altitude_m.back()) + " m"));
  const auto hi = std::upper_bound(altitude_m.begin(), altitude_m.end(), h);
  if (hi == altitude_m.end()) return factor.back();
  const std::size_t j = static_cast<std::size_t>(hi - altitude_m.begin());
  const double u = (h - altitude_m[j - 1]) / (altitude_m[j] - altitude_m[j - 1]);
  return factor[j - 1] + u * (factor[j] - factor[j - 1]);
}

double rayleigh_range_m(double waist_m, double wavelength_m) {
  return std::numbers::pi * waist_m * waist_m / wavelength_m;
}

double beam_radius_m(double waist_m, double wavelength_m, double distance_m) {
  const double zr = rayleigh_range_m(waist_m, wavelength_m);
  const double u = distance_m / zr;
  return waist_m * std::sqrt(1.0 + u * u);
}

double capture_fraction(double w, double a) {
  return -std::expm1(-2.0 * a * a / (w * w));
}

double decay_factor(const DecayParameters& p, double distance_m, double density_kgm3) {
  if (p.model == DecayModel::none) return 1.0;
  if (!(p.waist_m > 0) || !(p.wavelength_m > 0) || !(p.density0_kgm3 > 0))
    throw std::invalid_argument("thrust decay: waist, wavelength and reference density must be > 0");
  const double density = p.altitude == AltitudeFactor::computed
                             ? p.table(std::max(distance_m, 0.0))
                             : std::sqrt(std::max(density_kgm3, 0.0) / p.density0_kgm3);
  const double w = beam_radius_m(p.waist_m, p.wavelength_m, std::max(distance_m, 0.0));
  if (p.model == DecayModel::paper) return density * (p.waist_m / w);  // Eqs. 10–11
  return density *
         std::sqrt(capture_fraction(w, p.catch_radius_m) / capture_fraction(p.waist_m, p.catch_radius_m));
}

}  // namespace beamride::impulse
