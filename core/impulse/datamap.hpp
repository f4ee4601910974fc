// Impulse data-map (docs/datamap.md, paper Section II.E): the vehicle's velocity and angular-velocity
// increments for one pulse, tabulated against the incidence of the beam.
//
// Axes: y_m, z_m are the lateral offsets of the beam centre from the vehicle axis, measured in the
// tilt-aligned frame: the body frame rotated about body x so that the tilt (angle tilt_rad >= 0
// between the beam direction and the body axis) lies in the x–y plane with the beam's lateral
// component along +y. Rotation about x is an exact symmetry of the spinning axisymmetric vehicle,
// so every incidence maps into that frame (core/impulse/incidence.hpp rotates in and out).
// Values: ΔU (m/s) and ΔΩ (rad/s) in the same frame, for mass_kg and energy_J, at the reference
// density (before the thrust-decay factor of Eqs. 10–11).
//
// Builders (table, ray-impulse, cfd) fill a DataMap; studies/files/impulse_map_file.* reads and writes
// it as the JSON format "beamride-impulse-map/1" (docs/datamap.md).
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace beamride::impulse {

using Vec3 = std::array<double, 3>;

// Increments of one pulse: body-frame velocity (U, V, W) and body rates (P, Q, R).
struct Increment {
  Vec3 dU_mps{0, 0, 0};
  Vec3 dOmega_radps{0, 0, 0};
};
// Component c of an increment: 0-2 the velocity's (U, V, W), 3-5 the rates' (P, Q, R).
inline double component(const Increment& v, int c) {
  return c < 3 ? v.dU_mps[c] : v.dOmega_radps[c - 3];
}

// What a lookup outside the axes means.
enum class Outside {
  beam_lost,  // the vehicle no longer captures the beam: the flight ends (default)
  clamp,      // the nearest value on the boundary
  zero,       // no impulse this pulse, the flight goes on
};
const char* to_string(Outside o);
Outside outside_from_string(const std::string& s);  // throws std::invalid_argument

// How values between the nodes are found (docs/datamap.md, "Interpolation").
enum class Interpolation {
  trilinear,       // linear along each axis (default)
  monotone_cubic,  // tensor product of monotone piecewise-cubic Hermite (Fritsch–Carlson, PCHIP) curves
};
const char* to_string(Interpolation i);                         // "trilinear", "monotone_cubic"
Interpolation interpolation_from_string(const std::string& s);  // throws std::invalid_argument

// Node coordinates, each strictly increasing. An axis with a single node means "independent of this
// coordinate" (the value is used whatever the coordinate; it never counts as outside).
struct Axes {
  std::vector<double> y_m;
  std::vector<double> z_m;
  std::vector<double> tilt_rad;  // >= 0
};

// The most nodes a map may have (docs/datamap.md): 48 bytes each, 48 MB of values. The shipped maps
// have 3,750; a map's size is checked before anything is allocated, so that axes whose product
// overflows std::size_t cannot wrap around to a small allocation.
inline constexpr std::size_t kMaxNodes = 1'000'000;

// ny * nz * nt, checked: throws std::invalid_argument naming the sizes when the product exceeds
// kMaxNodes (overflow included).
std::size_t node_count(std::size_t ny, std::size_t nz, std::size_t nt);
std::size_t node_count(const Axes& axes);

struct DataMap {
  Axes axes;
  // One increment per node, index(iy, iz, it) = (iy * nz + iz) * nt + it (tilt fastest).
  std::vector<Increment> values;

  // The vehicle and the air the map was computed for (docs/datamap.md#scaling-to-another-vehicle).
  double mass_kg = 0;                    // vehicle mass the map was made for
  double energy_J = 0;                   // pulse energy the map was made for
  double reference_radius_m = 0;         // r0 of that vehicle: offsets scale with r/r0
  std::array<double, 3> inertia_kgm2{};  // its principal moments Ixx, Iyy, Izz (ΔΩ = angular impulse / I)
  double ambient_density_kgm3 = 0;       // the air of its pulses: ρ0 of the decay (Eqs. 10–11)
  double ambient_pressure_Pa = 0;
  std::string vehicle;  // vehicle name ("type200")
  std::string builder;  // table | ray-impulse | cfd
  Outside outside = Outside::beam_lost;
  Interpolation interpolation = Interpolation::trilinear;
  // What the builder's resolution was (e.g. {"rays": 3000} or {"cells": 2.1e6}); free-form.
  std::map<std::string, double> resolution;
  // Who made it and how: tool version, git commit, created_at, builder parameters … as text.
  std::map<std::string, std::string> provenance;
  // For builders that compute the nodes one by one (cfd): per node, in the order of values, the
  // computation that gave its value. Empty for the others.
  struct NodeProvenance {
    std::string run_key;  // the run (study runner) that computed it
    std::string how;      // "computed" at this node, or the symmetry image ("mirror z", …)
    double wall_s = 0;    // wall time of that run
  };
  std::vector<NodeProvenance> node_provenance;

  std::size_t ny() const { return axes.y_m.size(); }
  std::size_t nz() const { return axes.z_m.size(); }
  std::size_t nt() const { return axes.tilt_rad.size(); }
  std::size_t index(std::size_t iy, std::size_t iz, std::size_t it) const {
    return (iy * nz() + iz) * nt() + it;
  }
  Increment& at(std::size_t iy, std::size_t iz, std::size_t it) { return values[index(iy, iz, it)]; }
  const Increment& at(std::size_t iy, std::size_t iz, std::size_t it) const {
    return values[index(iy, iz, it)];
  }

  // Sizes values to the axes (zero increments); for builders. Throws std::invalid_argument beyond
  // kMaxNodes.
  void allocate();
  // Checks axes (non-empty, finite, strictly increasing, tilt >= 0), the value count, finite values,
  // mass, energy, radius, the three moments and the ambient density and pressure > 0. Throws
  // std::invalid_argument naming the first problem.
  void validate() const;
};

// Interpolation at (y, z, tilt) in the map's tilt-aligned frame, by the map's `interpolation`
// (trilinear, or monotone cubic: core/impulse/monotone_cubic.hpp). Returns nothing when the
// point is outside the axes and the map's policy is beam_lost; Outside::zero gives a zero increment,
// Outside::clamp the value at the nearest point of the box.
std::optional<Increment> interpolate(const DataMap& map, double y_m, double z_m, double tilt_rad);

// True when (y, z, tilt) is inside the axes' box (single-node axes never exclude).
bool inside(const DataMap& map, double y_m, double z_m, double tilt_rad);

// The vehicle a map is flown on: what the scaling to it needs.
struct MapVehicle {
  double mass_kg = 0, energy_J = 0, reference_radius_m = 0;
  std::array<double, 3> inertia_kgm2{};
};

// How a map holds for another vehicle (docs/datamap.md#scaling-to-another-vehicle):
//   same          the map's own vehicle (mass, energy, radius and moments equal to 1e-12)
//   exact         dynamically similar to it: E/E0 = m/m0 = (r/r0)^3 to 1e-9 — the blast is the map's,
//                 stretched by r/r0 (E/(p0 r^3) unchanged) — and, for a map of the coupled pulse
//                 (builder "cfd", whose pulses turn the body and move its walls at ΔΩ × r), also
//                 I_i/I0_i = (m/m0)(r/r0)^2: geometric similarity at one density (ξ = 5/3). The
//                 offsets scale with r/r0, ΔU is the map's and ΔΩ the map's times r0/r.
//   extrapolated  any other (the paper's ξ = 4/3 on a cfd map among them): the offsets scale with r/r0
//                 and the paper's laws carry the increments outside the similarity: impulse ∝ E
//                 (Eq. 30), angular impulse ∝ E r, so ΔU = ΔU0 (m0/m)(E/E0) and
//                 ΔΩ_i = ΔΩ0_i (I0_i/I_i)(E/E0)(r/r0), axis by axis in the map frame (exact for
//                 Iyy = Izz, which the map frame assumes). Both cases use these formulas; under
//                 similarity they are exact.
enum class MapSimilarity { same, exact, extrapolated };
// "exact" for same and exact (the map's own vehicle is similar to itself), else "extrapolated".
const char* to_string(MapSimilarity s);
MapSimilarity map_similarity(const DataMap& map, const MapVehicle& v);

// The map for vehicle v: unchanged when it is the map's own, otherwise offsets scaled by r/r0 and,
// when extrapolated, the increments by the factors above. mass_kg, energy_J, reference_radius_m and
// inertia_kgm2 become v's; the ambient state stays the map's (the flight's decay refers to it).
// Throws std::invalid_argument for a vehicle whose mass, energy, radius or moments are not > 0.
DataMap scale_map(const DataMap& map, const MapVehicle& v);

// Which bound of the map a point outside it crosses: the first of y, z, tilt that is out, its side
// and the bound's value; nothing when the point is inside.
struct MapEdge {
  std::string axis;              // y_m | z_m | tilt_rad
  bool upper = true;             // above the last node (else below the first)
  double bound = 0;              // the node crossed
  double value = 0;              // the point's coordinate
  std::string describe() const;  // "y_m > 0.03" (the bound, %.6g)
};
std::optional<MapEdge> crossed_edge(const DataMap& map, double y_m, double z_m, double tilt_rad);

}  // namespace beamride::impulse
