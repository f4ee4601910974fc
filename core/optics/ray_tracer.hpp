// Ray tracing through the lightcraft's optics (docs/models.md#beam-optics-and-thrust-decay, paper Section
// II.D). Each ray of the beam (core/optics/beam.hpp; the beam outside the aperture disc is missed) is
// followed from below the vehicle:
//   - no surface hit                         -> missed (passes the vehicle);
//   - first hit not on the mirror            -> shadowed (shroud aft face, forebody base, cone, …);
//   - mirror: specular reflection; the reflected ray's path through the focal grid (the cavity
//     around the focal ring, DepositionGrid::around_focal_ring) absorbs μ of its energy, spread
//     over the cells in proportion to the path length in each (a ray's time-integrated energy
//     density: where rays converge the density peaks); the remaining 1 - μ is unabsorbed;
//   - a reflected ray that is blocked before reaching the grid, leaves the vehicle, or is still
//     bouncing after max_reflections mirror hits -> escaped.
// The blast source is the cell of maximum energy density (the paper's "maximum energy density point
// in a circular plane around the vehicle axis"); ring_sources gives the same per azimuth bin, with
// the energy absorbed in that bin (the energy distribution along the ring).
#pragma once

#include <Eigen/Dense>

#include <vector>

#include "core/optics/beam.hpp"
#include "core/optics/deposition.hpp"
#include "core/vehicle/geometry.hpp"

namespace beamride::optics {

struct TraceOptions {
  RayPattern pattern;
  double absorption = 0.6;  // μ (paper: 60 %)
  int max_reflections = 3;
  // Focal grid cells. Odd radial and axial counts put the nominal focus at a cell centre.
  // grid_nphi = 0 gives one azimuth bin per ray azimuth of the pattern, so that each on-axis ray
  // column lands at a bin centre (with other counts a column can fall on a bin edge, where round-off
  // decides the bin).
  int grid_nr = 41, grid_nphi = 0, grid_nx = 81;
  int azimuth_bins() const { return grid_nphi > 0 ? grid_nphi : pattern.azimuths; }
  double samples_per_cell = 4.0;  // path sampling for the deposition, per smallest cell size
  bool record_paths = false;
};

enum class RayFate { absorbed, missed, shadowed, escaped };
const char* to_string(RayFate fate);

struct RayPath {
  std::vector<Eigen::Vector3d> points;  // start, every reflection, end (grid exit or blocking hit)
  RayFate fate = RayFate::missed;
  double energy_J = 0;
  int ring = 0, azimuth = 0;
};

struct SourcePoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // body frame, cell centre
  double energy_J = 0;            // energy attributed to this source (bin or whole deposition)
  double energy_density_Jm3 = 0;  // at the cell
  double azimuth_rad = 0;         // of the position, from +y towards +z
};

struct TraceResult {
  double beam_energy_J = 0;  // the beam's energy
  double deposited_J = 0;    // μ × captured
  double unabsorbed_J = 0;   // (1 - μ) × captured
  double missed_J = 0, shadowed_J = 0, escaped_J = 0;
  double outside_aperture_J = 0;  // part of missed_J: beam energy outside the sampled aperture disc
  int rays = 0, rays_captured = 0;

  DepositionGrid deposition;              // deposited energy per cell (sums to deposited_J)
  std::vector<double> ring_energy_J;      // per azimuth bin of the grid
  std::vector<SourcePoint> ring_sources;  // per azimuth bin with energy (the bin's densest cell)
  SourcePoint source;                     // the densest cell overall, with the whole deposited energy
  std::vector<RayPath> paths;             // when TraceOptions::record_paths

  double captured_J() const { return deposited_J + unabsorbed_J; }
  double captured_fraction() const { return beam_energy_J > 0 ? captured_J() / beam_energy_J : 0.0; }
  double lost_J() const { return missed_J + shadowed_J + escaped_J + unabsorbed_J; }
};

// Throws std::invalid_argument for invalid geometry, beam, placement or options.
TraceResult trace(const vehicle::LightcraftGeometry& geometry, const BeamSpec& beam,
                  const BeamPlacement& placement, const TraceOptions& options = {});

}  // namespace beamride::optics
