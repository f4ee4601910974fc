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
  const double density = std::sqrt(std::max(density_kgm3, 0.0) / p.density0_kgm3);
  const double w = beam_radius_m(p.waist_m, p.wavelength_m, std::max(distance_m, 0.0));
  if (p.model == DecayModel::paper) return density * (p.waist_m / w);  // Eqs. 10–11
  return density *
         std::sqrt(capture_fraction(w, p.catch_radius_m) / capture_fraction(p.waist_m, p.catch_radius_m));
}

}  // namespace beamride::impulse
