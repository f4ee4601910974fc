// Aerodynamic coefficients of the non-spinning lightcraft from its flow in a free stream (paper Section
// II.C: after the blast the flight uses the coefficients of the non-spinning vehicle, C_D = 0.731;
// docs/aero.md).
//
// The vehicle's solids are immersed, as in a coupled pulse (pulse.hpp), in a block whose far-field
// sides hold the free stream of the vehicle flying at `mach` with the angle of attack `alpha` (the
// vehicle moves along (cos α, sin α, 0) in body axes, so the air comes at it along −(cos α, sin α, 0)),
// from the free stream everywhere. `mode` automatic is axisymmetric (the (x, r) half-plane) at α = 0 and
// the 3-D half block z ≥ 0 behind the symmetry plane z = 0 otherwise. The loads on the solids are
// averaged in time over the last `average_lengths` passage times of a time-accurate run (default), or
// over the last `average_iterations` iterations of an LU-SGS march (cfd/steady.hpp) that has not
// converged (a bluff body's wake need not settle: the band of the window says how far it is from
// steady), and reduced to coefficients on the vehicle's S (π r² unless its file says) and L = 2r (r the
// reference radius), moments about the centre of mass:
//   wind axes:  C_D = −F·v̂/(q S),  C_L = F·e_L/(q S) with e_L = (sin α, −cos α, 0) (against the lateral
//   motion); body axes:  C_A = −F_x/(q S),  C_N = −F_y/(q S);  C_m = −M_z/(q S L) (negative: the nose turns
//   into
//               the wind, the sign of core/dynamics/aerodynamics.hpp).
// Inviscid (Euler, slip walls) by default; `viscous` adds Navier-Stokes with no-slip walls at rest
// (the non-spinning vehicle) and optionally Spalart-Allmaras.
#pragma once

#include <Eigen/Dense>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/cfd/solver.hpp"
#include "core/coupling/pulse.hpp"
#include "core/vehicle/geometry.hpp"
#include "core/vehicle/vehicle.hpp"

namespace beamride::coupling {

// The box around the vehicle, in reference radii beyond the solids.
struct AeroMargins {
  // 6/6/12 changes the type 200's C_D by 2.5 % against 10/6/20 (8 cells per radius, docs/aero.md)
  double lateral = 6.0;      // beyond the shroud's outer radius
  double upstream = 6.0;     // ahead of the nose
  double downstream = 12.0;  // behind the spike tip (the wake)
};

// A body other than the lightcraft (the verification cases): its signed distance (negative inside) in
// body axes and in the meridian half-plane (x, r), and the axial range and radius it spans (the box's
// margins are taken from there).
struct AeroBody {
  cfd::SolidShape shape_3d, shape_meridian;
  double x_min_m = 0, x_max_m = 0, radius_m = 0;
};

// steady: LU-SGS with local time steps (cfd/steady.hpp); time_accurate: the explicit scheme at the
// CFL step from the impulsive start, the loads averaged in time (a wake that sheds has no steady state).
enum class AeroMethod { steady, time_accurate };
const char* to_string(AeroMethod m);
AeroMethod aero_method_from_string(const std::string& s);  // "steady", "time-accurate"

struct AeroSetup {
  vehicle::Vehicle vehicle;              // reference area S and radius r (L = 2r)
  vehicle::LightcraftGeometry geometry;  // at the vehicle's scale
  std::optional<AeroBody> body;          // instead of the geometry's solids
  double mach = 0.3;
  double alpha_rad = 0.0;                 // total angle of attack, 0 ... 90°
  PulseMode mode = PulseMode::automatic;  // automatic: axisymmetric at α = 0, 3-D otherwise
  bool symmetry_plane = true;             // 3-D: the half block z >= 0
  int cells_per_radius = 8;
  AeroMargins margins;
  double ambient_density_kgm3 = 1.225;
  double ambient_pressure_Pa = 101325.0;
  // scheme, threads, walls (staircase or cut cells: inviscid only); viscous is set from `viscous`
  cfd::SolverOptions solver;
  bool viscous = false;     // Navier-Stokes, no-slip walls at rest
  bool turbulence = false;  // Spalart-Allmaras (SA-neg), fully turbulent (viscous only)
  AeroMethod method = AeroMethod::time_accurate;
  cfd::SteadyOptions steady = cfd::lusgs_ramp(100.0, 1e-6, 4000, 1, 1.5);
  long average_iterations = 500;  // steady: the loads are the mean over the march's last iterations
  // time_accurate: the run lasts duration_lengths travel times L/V of the free stream and the loads are
  // averaged over the last average_lengths of them (from the impulsive start)
  double duration_lengths = 80.0, average_lengths = 50.0;
  long max_steps = 10000000;  // time accurate: a flow that has not reached its duration by then is an error
  double max_memory_bytes = 8e9;
  // Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

struct AeroCoefficients {
  double drag = 0, lift = 0, axial = 0, normal = 0, pitching_moment = 0;
};

struct AeroSample {
  long iteration = 0;  // or time step
  double t_s = 0;      // time accurate: the flow time (steady: the iteration)
  double density_residual = 0;
  AeroCoefficients c;
};

struct AeroResult {
  PulseEstimate grid;
  double speed_mps = 0, dynamic_pressure_Pa = 0, reynolds = 0;  // Re on L = 2r and the free stream's μ(T)
  double reference_area_m2 = 0, reference_length_m = 0;
  AeroCoefficients mean;         // over the averaging window
  AeroCoefficients spread;       // max − min over the window
  AeroCoefficients last;         // of the last iterate
  long averaged_iterations = 0;  // iterates or steps in the averaging window
  double averaged_time_s = 0;    // time accurate: the window's length (the sum of its steps)
  long steps = 0;                // time accurate: steps taken, flow time reached
  double time_s = 0;
  bool reached_end = true;                              // time accurate: false when max_steps stopped it
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();    // mean whole-vehicle load, body axes
  Eigen::Vector3d moment_Nm = Eigen::Vector3d::Zero();  // about the centre of mass
  cfd::SteadyResult march;                              // steady: the march; time accurate: only wall_s
  std::vector<AeroSample> history;                      // every iteration of the march, or every time step
  std::size_t solid_cells = 0, wall_faces = 0;
  std::size_t cut_cells = 0;  // cut-cell walls (solver.walls): the cells the walls cut
  int threads = 1;
  double wall_s = 0, cell_updates_per_s = 0;
};

// The block of a case (no allocation): box, cells, mode, memory.
PulseEstimate estimate_aero(const AeroSetup& setup);
// A lower bound of the flow's steps (time accurate) or its iteration limit (steady), before it
// runs: duration_lengths passage times L/V over the longest step the CFL condition allows in the
// free stream, cfl dx / (V + c0). run_aero stops at max_steps with an error.
double minimum_aero_steps(const AeroSetup& setup, const PulseEstimate& e);

// The free stream of a case: velocity in body axes (the air relative to the vehicle), ρ, p.
cfd::Primitive aero_freestream(const AeroSetup& setup);

// Coefficients of a whole-vehicle load (body axes, moment about the centre of mass) at α on S, L, q.
AeroCoefficients aero_coefficients(const Eigen::Vector3d& force_N, const Eigen::Vector3d& moment_Nm,
                                   double alpha_rad, double q_S, double q_S_L);

// Marches the steady flow and returns its coefficients; throws PulseStopped when should_stop() turns
// true (checked every iteration), std::invalid_argument for a bad setup or a block over the memory limit.
AeroResult run_aero(const AeroSetup& setup, const std::function<bool()>& should_stop = {});

}  // namespace beamride::coupling
