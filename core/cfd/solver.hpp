// The finite-volume solver of the compressible Euler or Navier-Stokes equations on one structured block
// (docs/cfd.md; paper Section II.A): reconstruction + flux per pencil, viscous fluxes as an extra row
// per face direction (viscous/viscous.hpp), SSP Runge-Kutta stages as weight tables, CFL step,
// boundary ghost layers, an optional immersed body, the Spalart-Allmaras model as an extra transported
// scalar, LU-SGS steady marching (steady.hpp), OpenMP over k with results independent of the thread
// count (each thread owns a fixed k range and recomputes the fluxes of its first face plane).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "core/cfd/boundary.hpp"
#include "core/cfd/field.hpp"
#include "core/cfd/flux/flux.hpp"
#include "core/cfd/grid.hpp"
#include "core/cfd/immersed.hpp"
#include "core/cfd/reconstruct/reconstruct.hpp"
#include "core/cfd/solver_error.hpp"
#include "core/cfd/steady.hpp"
#include "core/cfd/sweep_scratch.hpp"
#include "core/cfd/time_integrator.hpp"
#include "core/cfd/turbulence/spalart_allmaras.hpp"
#include "core/cfd/viscous/transport.hpp"
#include "core/cfd/viscous/viscous.hpp"

namespace beamride::cfd {

struct SolverOptions {
  double gamma = 1.4;
  Flux flux = Flux::ausmdv;
  Reconstruction reconstruction = Reconstruction::muscl_characteristic;
  TimeScheme time = TimeScheme::ssp_rk2;
  double cfl = 0.5;
  bool shock_fix = true;  // AUSM-DV: Haenel's FVS on faces transverse to a detected shock
  int threads = 0;        // 0: OpenMP's default (1 for blocks under 32768 cells)
  // A step shorter than this fraction of the first step is a collapsing time step (an error).
  double dt_collapse_fraction = 1e-6;
  // Navier-Stokes: viscous stresses and heat conduction with `gas` (Sutherland's law, Pr = 0.72).
  // Off: the Euler equations, exactly the inviscid arithmetic.
  bool viscous = false;
  GasTransport gas{};
  // A uniform momentum source density f (N/m^3) and its work f . u in the energy equation (e.g. a mean
  // pressure gradient driving a periodic channel).
  Vec3 momentum_source{0, 0, 0};
  // Immersed solids' walls (docs/cfd.md, "Cut-cell walls"): the staircase of cell faces, or cut cells
  // (cut_cell.hpp). Used by set_body(shape).
  WallModel walls = WallModel::staircase;
  Redistribution redistribution = Redistribution::linear;  // cut cells' small-cell redistribution
};

// The parts of one wall (Solver::set_wall_parts): `axial` takes its load's component along the
// block's x axis, `transverse` the rest; the same part for an ordinary wall, two where one wall
// element spans a corner between faces whose normals lie along and across x (a ring's end face and
// its cylinder in one cut cell or one fluid cell).
struct WallPart {
  int axial = 0, transverse = 0;
};

// The (axial, transverse) parts of every cut cell's wall facets (4 q + 2 f for facet f of cut cell q,
// + 1 transverse): part_of of the facet's point 10^-3 of the smallest active spacing into the fluid along
// its normal (Solver::set_wall_parts; the forest's windows tag their cut cells with it too). Throws
// std::invalid_argument for a part outside [0, parts).
std::vector<std::uint8_t> cut_wall_parts(const Grid& grid, const CutCellGeometry& cut, int parts,
                                         const std::function<WallPart(const Vec3& fluid_point)>& part_of);

struct Totals {
  double mass = 0.0;
  Vec3 momentum{0, 0, 0};
  double energy = 0.0;
};

class Solver {
 public:
  Solver(Grid grid, const SolverOptions& options, const Boundaries& boundaries);
  ~Solver();
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;
  Solver(Solver&&) = default;

  // Initial state from a function of the cell centre.
  void initialize(const std::function<Primitive(const Vec3&)>& state);
  // Adds immersed solids; call after initialize (solid cells keep their initial state).
  // Walls as options().walls says, or as given (cut cells: not with viscous flow, and a cell whose
  // fluid falls in two parts — a wall thinner than the cell — is refused: std::invalid_argument).
  void set_body(const SolidShape& shape);
  void set_body(const BodyOfRevolution& body);
  void set_body(const SolidShape& shape, WallModel walls);
  // Rigid motion of the solids in the solver's frame (wall velocity; moments about its center).
  void set_wall_motion(const RigidMotion& motion);
  // The load on the solids over the last step, averaged over it (its impulse is wall_load() × dt):
  // the momentum the wall faces took out of the fluid, with the time scheme's stage weights.
  // Axisymmetric blocks: per radian.
  const ForceMoment& wall_load() const { return step_load_; }
  // Wall loads by part (docs/cfd.md, "Wall loads by part"): tags the walls of the body set_body put
  // in with `parts` parts (1 to 255), part_of(x) of a point x just on the fluid side of each wall: a
  // staircase wall face's fluid cell centre (each side of a thin wall its own), a cut cell's wall
  // point 10^-3 cells into the fluid along the wall's normal (an EdgeWall's two facets each their
  // own). WallPart::axial takes the wall's load component along the block's x axis, transverse the
  // rest. Then every step's wall_load_by_part()[p] is part p's share of wall_load(), with the same
  // stage weights: the parts sum to wall_load() to round-off. Without it, or after set_body,
  // wall_load_by_part() is empty. Throws std::logic_error without a body, std::invalid_argument for
  // a part outside [0, parts).
  void set_wall_parts(int parts, const std::function<WallPart(const Vec3& fluid_point)>& part_of);
  int wall_parts() const { return parts_; }
  const std::vector<ForceMoment>& wall_load_by_part() const { return step_part_loads_; }
  double last_dt() const { return last_dt_; }

  // Spalart-Allmaras turbulence (viscous flows only): wall distance to the block's no-slip walls and
  // the immersed solids; nu~ = nu_tilde_initial everywhere, nu_tilde_freestream where farfield and
  // inflow boundaries flow in (m^2/s; the TMR uses 3 nu_inf for both).
  void set_turbulence(SaVariant variant, double nu_tilde_freestream, double nu_tilde_initial);
  SpalartAllmaras* turbulence() { return sa_ ? &*sa_ : nullptr; }
  const SpalartAllmaras* turbulence() const { return sa_ ? &*sa_ : nullptr; }
  // Transport properties and gradients of the last prepared state (viscous flows).
  const ViscousTerms* viscous_terms() const { return viscous_ ? &*viscous_ : nullptr; }

  // Residual R = V dU/dt of the current solution at the interior fluid cells (0 in solids; Cartesian
  // and curvilinear alike: volume-integrated), with boundary, immersed and viscous terms.
  void residual(Field& r);
  // The load on the solids of the current solution (the residual's wall-face momentum fluxes; zero
  // without solids). Axisymmetric blocks: per radian.
  ForceMoment current_wall_load();
  // The same by wall part (set_wall_parts; empty without).
  std::vector<ForceMoment> current_wall_load_by_part();
  // The face fluxes of the current solution through the faces of side (dir, side).
  std::vector<BoundaryFaceFlux> boundary_faces(int dir, int side);
  // Steady state by local time stepping, explicit or LU-SGS (steady.hpp); `monitor` sees every
  // recorded residual.
  SteadyResult solve_steady(const SteadyOptions& options,
                            const std::function<void(const ResidualRecord&)>& monitor = {});

  // Largest stable step for the current solution (CFL condition).
  double stable_dt();
  // One full step of the time scheme with step dt.
  void step(double dt);
  // Steps with the CFL time step until t_end (the last step is shortened to land on it) or until
  // max_steps steps; returns the number of steps taken. `after_step` is called after each step.
  long advance(double t_end, long max_steps, const std::function<void()>& after_step = {});

  // Primitive variables of the current solution with boundary and immersed ghost cells filled.
  const Field& primitives();
  Primitive primitive(int i, int j, int k) const;  // from the conserved variables
  Field& conserved() { return u_; }
  const Field& conserved() const { return u_; }
  Totals totals() const;  // sums over interior fluid cells, times the cell's fluid volume

  const Grid& grid() const { return grid_; }
  const SolverOptions& options() const { return options_; }
  const Boundaries& boundaries() const { return boundaries_; }
  const ImmersedBoundary* body() const { return body_ ? &*body_ : nullptr; }
  double time() const { return time_; }
  long steps() const { return steps_; }
  int threads() const { return threads_; }
  std::size_t memory_bytes() const;

 private:
  double cons_to_prim(const Field& u, bool want_rate);
  void fill_boundaries(Field& w) const;
  void detect_shocks();
  void sweep_and_update(const Field& uin, const Field& u0, Field& uout, double a, double b, double cdt);
  std::size_t apply_wall_corrections(Field& uout, double cdt);
  void apply_wall_corrections_to_residual();
  // The sum of planes[offset], planes[offset + stride], ... (a stage's per-plane loads, or one part's).
  static ForceMoment plane_sum(const std::vector<ForceMoment>& planes, std::size_t stride,
                               std::size_t offset);
  double wall_face_area(const WallCorrection& c, double* volume) const;
  // Ghost cells, immersed ghosts and the viscous (and turbulence) preparation of the primitives w_.
  void prepare_stage();
  void prepare_viscous();
  double viscous_rate();                        // largest explicit diffusion rate (after prepare)
  void local_rates(std::vector<double>& rate);  // per-cell sum of convective and diffusive rates
  void evaluate_residual(const Field& u, Field& r, std::vector<BoundaryFaceFlux>* faces, int face_dir,
                         int face_side);
  [[noreturn]] void throw_bad_cell(const std::string& what, const Field& u, std::size_t cell) const;

  Grid grid_;
  SolverOptions options_;
  Boundaries boundaries_;
  Field u_, stage_, w_;
  std::vector<std::uint8_t> shock_;  // per cell: bit d set if a shock crosses a face in direction d
  std::vector<double> sound_;        // sound speed per cell, for the shock detection
  std::optional<ImmersedBoundary> body_;
  std::optional<ViscousTerms> viscous_;
  std::optional<SpalartAllmaras> sa_;
  std::vector<double> eddy_;  // mu_t per cell (turbulent flows)
  // residual mode of the sweep (residual, steady marching): R instead of an update, and optionally the
  // fluxes of one side's boundary faces
  Field* residual_out_ = nullptr;
  std::vector<BoundaryFaceFlux>* face_record_ = nullptr;
  int record_dir_ = -1, record_side_ = 0;
  std::vector<ForceMoment> stage_loads_;  // one bucket per k plane, for the stage being swept
  ForceMoment step_load_;
  // wall parts (set_wall_parts): per cell the (axial, transverse) parts of its staircase wall faces
  // (fluid cells beside one), per cut cell its two facets' (axial, transverse) parts, and the loads
  // per k plane and part (k parts_ + part)
  int parts_ = 0;
  std::vector<std::uint8_t> cell_part_, cut_part_;
  std::vector<ForceMoment> stage_part_loads_, step_part_loads_;
  double last_dt_ = 0.0;
  std::vector<std::unique_ptr<SweepScratch>> scratch_;  // one per thread
  int threads_ = 1;
  double time_ = 0.0;
  long steps_ = 0;
  double first_dt_ = 0.0;
  bool prim_current_ = false;
  bool prepared_ = false;  // w_'s ghosts (and viscous terms) are those of the current primitives
  // first bad cell found by each thread (SIZE_MAX: none)
  std::vector<std::size_t> bad_cell_;
  std::size_t scratch_bytes_ = 0;
};

}  // namespace beamride::cfd
