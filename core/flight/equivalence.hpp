// Dynamical equivalence of two multi-pulse flights (paper Section III.C): a scaled vehicle
// and the reference, flown with the same deterministic controller from offsets scaled by r/r0, are
// equivalent when their histories agree in the quantities the scaling theory keeps invariant —
// altitude, vertical velocity, lateral offset in units of r, angular offset — pulse by pulse.
#pragma once

#include <cstdint>
#include <vector>

#include "core/flight/flight.hpp"

namespace beamride::flight {

// A flight's history in equivalent quantities, one entry per pulse (state before the pulse).
struct EquivalentHistory {
  std::vector<double> t_s, altitude_m, vertical_velocity_mps, lateral_per_radius, angular_offset_rad;
  std::size_t size() const { return t_s.size(); }
  void add(const PulseRecord& r, double radius_m);
};

// Scales of the four terms: a difference of one scale counts 1.
struct EquivalenceScales {
  double altitude_m = 1.0;
  double velocity_mps = 0.1;
  double lateral_per_radius = 0.01;
  double angle_rad = 1.0e-3;
  double missing_pulse = 100.0;  // per pulse one history has and the other lacks (beam lost earlier)
};

struct Mismatch {
  double total = 0;  // mean over the reference's pulses of the sum of the four squared scaled terms
  double altitude = 0, velocity = 0, lateral = 0, angle = 0, missing = 0;  // the parts
};

// Smooth (a mean of squares) as long as both flights keep the same number of pulses.
Mismatch mismatch(const EquivalentHistory& flight, const EquivalentHistory& reference,
                  const EquivalenceScales& s);

}  // namespace beamride::flight
