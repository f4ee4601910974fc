// What the data-map builders (table_builder, ray_impulse; studies/builders for the application's)
// share: the map they start from, and how they write numbers into its provenance.
#pragma once

#include <string>

#include "core/impulse/datamap.hpp"
#include "core/vehicle/vehicle.hpp"

namespace beamride::impulse {

// A map for the vehicle (its mass, pulse energy, reference radius, moments of inertia and name) on
// axes, every value zero, made by builder, with the given meaning of a lookup outside the axes. The
// ambient state is that of the US Standard Atmosphere 1976 at altitude_m: the models (table,
// ray-impulse) are calibrated to the sea-level k_b; the cfd builder passes its pulses' altitude.
DataMap blank_map(const vehicle::Vehicle& v, const Axes& axes, std::string builder, Outside outside,
                  double altitude_m = 0.0);

// x as provenance text, with every digit (%.17g) so that it reads back to the same double.
std::string provenance_number(double x);

}  // namespace beamride::impulse
