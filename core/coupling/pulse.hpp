// One laser pulse on the lightcraft, computed by the flow solver and the 6-DOF rigid body together
// (paper Section II.C; docs/coupling.md).
//
//   1. The vehicle's two solids (centre body with mirror and forebody, ring shroud; core/vehicle/geometry)
//      are immersed in a Cartesian block by their signed distance, in the data-map's tilt-aligned body
//      frame (origin at the centre of mass, x along the axis): wall faces on both sides of thin walls.
//   2. The beam (offset, tilt) is ray traced (core/optics, ~3,000 rays, absorption μ); the absorbed
//      energy of every focal cell (`rays`), or of the densest point of each azimuth bin of the focal
//      grid (`max_point`, the paper's "maximum energy density point in the ring plane"; one
//      energy-weighted ring on an axisymmetric block), is spread over the gas by a kernel of fixed
//      physical width `source_width_m` (core/coupling/source_kernel.hpp: none of it on the solids,
//      the total kept to round-off), and deposited at once, internal:kinetic = 5:2, the kinetic share
//      away from the focal ring.
//   3. Flow and body advance together, every flow step: the wall load (the momentum the walls take out
//      of the fluid, exact in the impulse balance) and gravity drive the rigid body; the body's motion
//      goes back to the flow. The flow is solved in the frame that translates with the centre of mass
//      (its velocity change per step shifts the gas velocity by −ΔV, the exact integral of the
//      frame's inertial force −ρ dV/dt), and the body's transverse rotation is the walls' velocity
//      Ω × r. The axial spin is kept constant; inviscid, it is not given to the walls (slip walls of a
//      surface of revolution do not feel it); viscous (`viscous`), the no-slip walls spin with it and
//      the wall loads carry the viscous stress, and `steady_initial` starts the pulse from the steady
//      flow around the spinning vehicle (cached, steady_cache.hpp). `spin_coupling` adds its
//      gyroscopic term to the rigid body.
//   4. The pulse ends when the blast load stays below `end_force_fraction` of its peak for
//      `end_quiet_tstar` t* after the peak, or at `max_tstar` t*.
//
// Modes: `three_d` (with the z → −z symmetry plane when the beam offset and tilt lie in the x–y plane and
// the walls do not spin: half the cells), `axisymmetric` (on-axis beam: the (x, r) half-plane, per-radian
// block, swirl supported), `automatic` (axisymmetric on axis, three_d otherwise).
#pragma once

#include <Eigen/Dense>

#include <array>
#include <cstddef>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/cfd/solver.hpp"
#include "core/optics/beam.hpp"
#include "core/vehicle/geometry.hpp"
#include "core/vehicle/vehicle.hpp"

namespace beamride::cfd {
class AmrSolver;
}  // namespace beamride::cfd

namespace beamride::coupling {

enum class SourceModel { rays, max_point };
enum class PulseMode { three_d, axisymmetric, automatic };
const char* to_string(SourceModel s);
const char* to_string(PulseMode m);
SourceModel source_model_from_string(const std::string& s);  // throws std::invalid_argument
PulseMode pulse_mode_from_string(const std::string& s);      // "3d", "axisymmetric", "auto"

// Resolution presets: cells across the vehicle's reference radius.
struct ResolutionPreset {
  const char* name;
  int cells_per_radius;
};
inline constexpr ResolutionPreset kResolutions[] = {{"coarse", 16}, {"standard", 24}, {"fine", 48}};
int cells_per_radius(const std::string& preset);  // throws std::invalid_argument naming the presets

// The box around the vehicle, in units of its reference radius r beyond the solids.
struct DomainMargins {
  double lateral = 1.0;  // beyond the shroud's outer radius
  double aft = 1.5;      // beyond the spike tip
  double fore = 0.75;    // beyond the nose
};

struct PulseSetup {
  vehicle::Vehicle vehicle;              // mass, inertia, spin, pulse (energy, μ, internal fraction), beam
  vehicle::LightcraftGeometry geometry;  // at the vehicle's scale
  optics::BeamPlacement placement;       // tilt-aligned frame (docs/datamap.md)
  SourceModel source = SourceModel::rays;
  // Full width at half maximum of the source kernel (m); 0: the default, the focal cavity's gap
  // (shroud inner radius - focal ring radius: 5 mm on the type 200 at 32.5 g, scaled with the
  // vehicle), or one cell where the cells are larger. A given width must be at least the cell size.
  double source_width_m = 0.0;
  PulseMode mode = PulseMode::automatic;
  int cells_per_radius = 16;
  DomainMargins margins;
  bool symmetry_plane = true;  // use z -> -z when the placement allows it (and the walls do not spin)
  double ambient_density_kgm3 = 1.225;
  double ambient_pressure_Pa = 101325.0;
  bool gravity = true;  // -g0 along body x (the vehicle axis vertical)
  bool spin_coupling = false;
  bool rotation_feedback = true;  // the body's transverse rotation as the walls' velocity (3-D)
  // Ray tracing of the beam.
  int rays_rings = 48, rays_azimuths = 64;
  // Flow solver. Its `walls` choose the walls of the vehicle's solids: the staircase of wall faces
  // (core/cfd/immersed.hpp) or cut cells (core/cfd/cut_cell.hpp, docs/cfd.md "Cut-cell walls": fluid
  // fractions kappa, face apertures; inviscid only, and no cell with fluid on both sides of a wall).
  cfd::SolverOptions solver;
  // Viscous flow (docs/viscous.md): Navier-Stokes with solver.gas (Sutherland's law), no-slip walls
  // moving with the vehicle's spin about its axis (and, in 3-D with rotation_feedback, its transverse
  // rotation): the wall loads then hold the viscous stress besides the pressure. Off: the Euler
  // equations with slip walls (the fast examples).
  bool viscous = false;
  bool turbulence = false;  // Spalart-Allmaras (SA-neg), fully turbulent: nu~ = 3 nu_inf initially
  // The steady flow around the spinning vehicle as the initial flow (viscous only), by the steady
  // march below; kept in memory for the next pulse of the same vehicle (steady_cache.hpp).
  bool steady_initial = false;
  cfd::SteadyOptions steady = cfd::lusgs_ramp(200.0, 1e-5, 20000, 10);
  // End of the pulse.
  double end_force_fraction = 1e-3;
  double end_quiet_tstar = 2.0;
  double max_tstar = 40.0;
  long max_steps = 2000000;  // the pulse stops there, unended (end_reason "max_steps")
  // The impulse along the wall (core/coupling/wall_profile.hpp): each part's wall in this many bins
  // (1 to kMaxWallBins) into PulseResult::wall_impulse_Ns; 0, none.
  int wall_bins = 0;
  // Memory the flow block may take (bytes); a larger case is refused before anything is allocated.
  double max_memory_bytes = 8e9;

  // Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

// A pulse's cost before it runs.
struct PulseEstimate {
  PulseMode mode = PulseMode::three_d;  // resolved
  bool symmetric = false;               // the z-symmetry plane is used
  std::array<int, 3> cells{0, 0, 0};
  std::size_t cell_count = 0;
  double spacing_m = 0;
  double memory_bytes = 0;
  std::array<std::array<double, 2>, 3> box{};
};
PulseEstimate estimate(const PulseSetup& setup);
// A lower bound of the pulse's flow steps, before it runs: its time limit max_tstar t* (Eq. 25)
// over the longest step the CFL condition allows anywhere in the block, cfl dx / c0 with c0 the
// ambient speed of sound (gas at rest: the blast only shortens the steps). run_pulse stops at
// max_steps, unended.
double minimum_steps(const PulseSetup& setup, const PulseEstimate& e);

// Cut-cell walls: the cells of the block e (estimate(setup)) that hold fluid on both sides of a wall
// thinner than the cell with too much of it to cover, which the solver refuses (core/cfd/cut_cell.hpp,
// kMaxCoveredFraction); builds the cut-cell geometry of the block's cells about the vehicle (its
// profile's bounding box grown by a few cells, on the block's lattice), so it is cheap on an
// axisymmetric block only.
std::size_t refused_cut_cells(const PulseSetup& setup, const PulseEstimate& e);

struct PulseSample {
  double t_s = 0;
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();       // blast load (wall faces), tilt-aligned frame
  Eigen::Vector3d moment_Nm = Eigen::Vector3d::Zero();     // about the centre of mass
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();  // U(t) - U(0)
  Eigen::Vector3d rates_radps = Eigen::Vector3d::Zero();   // Ω(t) - Ω(0), axial spin excluded
  // the running axial blast impulse by part up to t (PulseResult::part_impulse_Ns's x components
  // so far; index vehicle::SurfacePart): where in the pulse each part's share is made
  std::array<double, vehicle::kSurfaceParts> part_impulse_x_Ns{};
};

// The times (t*) at which a pulse's result records its increments so far, ΔU(t) and ΔΩ(t)
// (docs/convergence.md, "Horizons"): one set of runs gives a convergence study of each horizon, which
// says up to when in the pulse the grids agree.
inline constexpr std::array<double, 5> kPulseHorizonsTstar = {1.0, 2.0, 5.0, 10.0, 20.0};
struct PulseHorizon {
  double tstar = 0;
  Eigen::Vector3d dU_mps = Eigen::Vector3d::Zero(), dOmega_radps = Eigen::Vector3d::Zero();
};

struct PulseResult {
  PulseEstimate grid;
  // Increments over the pulse in the tilt-aligned frame; the axial spin is kept (dOmega[0] is the
  // axial angular impulse over Ixx, reported but never applied, Section II.E).
  Eigen::Vector3d dU_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d dOmega_radps = Eigen::Vector3d::Zero();
  // The same in the body axes at the end of the pulse (the attitude turned by ∫Ω dt).
  Eigen::Vector3d dU_body_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d dOmega_body_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d impulse_Ns = Eigen::Vector3d::Zero();           // ∫F_blast dt
  Eigen::Vector3d angular_impulse_Nms = Eigen::Vector3d::Zero();  // ∫M dt
  // ∫F_blast dt by part of the surface (index: vehicle::SurfacePart; docs/coupling.md, "Impulse by
  // part"): each part's wall load less the ambient pressure's on it (the gas at rest; it cancels over
  // each closed solid), with the frame, the whole vehicle (symmetry plane, 2π) and the stage weights of
  // impulse_Ns, to which they sum to round-off. A part the vehicle lacks (vehicle::has_part) holds 0.
  std::vector<Eigen::Vector3d> part_impulse_Ns =
      std::vector<Eigen::Vector3d>(vehicle::kSurfaceParts, Eigen::Vector3d::Zero());
  // With PulseSetup::wall_bins: the same by bin along each part (index q * wall_bins + b, the bins of
  // wall_bins(geometry, wall_bins)); each part's bins sum to its part_impulse_Ns to round-off. Empty
  // without.
  std::vector<Eigen::Vector3d> wall_impulse_Ns;
  // Interaction time Δt_b: after it the running axial impulse stays within 1 % of its final value
  // (10 % for the second); docs/coupling.md compares the definitions.
  double interaction_time_s = 0;
  double interaction_time_90_s = 0;
  double peak_force_N = 0, peak_time_s = 0;
  // The positive phase: the largest running axial blast impulse ∫F_x dt over the pulse, and the time
  // it is reached (where the axial load turns to suction); the suction after it is impulse_Ns.x()
  // less this (docs/coupling.md, "Interaction time").
  double positive_impulse_Ns = 0, positive_phase_s = 0;
  // The increments at each of kPulseHorizonsTstar that the pulse reached (in order; linear between its
  // steps; the last one within 1e-9 of the end counts as reached).
  std::vector<PulseHorizon> horizons;
  double beam_energy_J = 0, absorbed_J = 0, deposited_J = 0;
  // The source kernel: its width (the default resolved), the share of the kernels that the solids
  // covered and their gas received instead (J), and the deposition's wall time.
  double source_width_m = 0, source_in_solid_J = 0, source_wall_s = 0;
  double kb_NsJ = 0;  // axial impulse / beam energy (Eq. 30)
  double tstar_s = 0;
  double end_time_s = 0;
  std::string end_reason;  // "force", "time_limit" (max_tstar) or "max_steps" (not ended)
  long steps = 0;
  double wall_s = 0, flow_wall_s = 0, setup_wall_s = 0;
  double cell_updates_per_s = 0;  // of the flow solver during the coupled run
  std::size_t solid_cells = 0, wall_faces = 0, thin_wall_faces = 0;
  // Cut-cell walls: the cells the walls cut (0 < kappa < 1), those of them below kappa 1/2 (state
  // redistribution), the split cells whose minor parts were covered and the smallest fluid fraction (1 with
  // staircase walls, whose counts are above).
  std::size_t cut_cells = 0, small_cells = 0, covered_cells = 0;
  double min_kappa = 1.0;
  // The steady spinning initial flow (steady_initial): the march that reached it (or the cached one's),
  // whether it came from the cache, and its axial torque on the whole vehicle (viscous friction against
  // the spin, N m; the angular momentum the vehicle would lose per second).
  bool steady_initial = false, steady_cached = false, steady_converged = false;
  long steady_iterations = 0;
  double steady_drop = 0, steady_wall_s = 0, steady_torque_Nm = 0;
  int threads = 1;
  // on the forest (run_pulse_forest, pulse_forest.hpp): the leaf cells after the deposit, their mean
  // over the steps (also grid.cell_count) and their maximum; zero on the uniform block
  long leaf_cells_initial = 0, leaf_cells_max = 0;
  double leaf_cells_mean = 0;
  // the mean over the steps of the leaf cells at each level 0 .. max_level, and what a march
  // subcycled by level would update of today's leaf-cell updates if the finest level's cells set the
  // step (Berger & Colella: level l steps 2^(l - max_level) as often), sum_l N_l 2^(l - L) / sum_l N_l:
  // a lower bound of its cost against the one global step (docs/coupling.md, "The pulse on the forest")
  std::vector<double> leaf_cells_mean_per_level;
  double subcycled_update_fraction = 1.0;
  std::vector<PulseSample> history;  // every flow step
};

// Thrown when should_stop() returned true (checked every few steps).
struct PulseStopped : std::runtime_error {
  PulseStopped() : std::runtime_error("pulse stopped on request") {}
};

// Pictures of the flow during a pulse: take(solver, t_s, index) is called right after the step that
// reaches times_tstar[index] t* (sorted, >= 0; 0: after the deposition, before the first step), so
// taking them never changes the steps. When the pulse ends before the next time, that picture is
// taken of the final flow and the later ones are not. take is the uniform block's (run_pulse),
// take_forest the forest's (run_pulse_forest, pulse_forest.hpp), called on every rank of a forest
// over several (AmrSolver::for_each_cell gathers its cells to rank 0).
struct FlowSnapshots {
  std::vector<double> times_tstar;
  std::function<void(cfd::Solver& solver, double t_s, int index)> take;
  std::function<void(cfd::AmrSolver& solver, double t_s, int index)> take_forest;
};

PulseResult run_pulse(const PulseSetup& setup, const std::function<bool()>& should_stop = {},
                      const FlowSnapshots& snapshots = {});

}  // namespace beamride::coupling
