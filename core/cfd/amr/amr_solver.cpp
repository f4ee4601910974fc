#include "core/cfd/amr/amr_solver.hpp"

#include <mpi.h>
#include <p4est_base.h>
#include <sc.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <stdexcept>

#include "core/cfd/amr/amr_forest.hpp"
#include "core/cfd/blast.hpp"

// Under LeakSanitizer, what OpenMPI's initialisation keeps until the exit is not a leak of ours: its
// plugins (dlopen'ed, some closed again) have no module name a suppressions file could match.
#if defined(__SANITIZE_ADDRESS__)
#define BEAMRIDE_LSAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BEAMRIDE_LSAN 1
#endif
#endif
#ifdef BEAMRIDE_LSAN
#include <sanitizer/lsan_interface.h>
#endif

namespace beamride::cfd {

void amr_init_library() {
  static std::once_flag once;
  std::call_once(once, [] {
    // PMPI_Init: Ipopt's sequential MUMPS exports a do-nothing MPI_Init that can shadow the library's
    // (studies/run/mpi_runner.cpp); likewise MPI_Comm_rank (rank 0 everywhere), so this code calls
    // PMPI_Comm_rank, and build/beamride links libmpi ahead of MUMPS for p4est's and libsc's calls. Not
    // finalised here: the process's exit ends it (finalising unloads OpenMPI's plugins, whose blocks
    // LeakSanitizer would then report as leaks).
    int up = 0;
    MPI_Initialized(&up);
    if (!up) {
#ifdef BEAMRIDE_LSAN
      __lsan_disable();
#endif
      // funneled: the OpenMP threads inside a rank never call MPI
      int provided = 0;
      PMPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
#ifdef BEAMRIDE_LSAN
      __lsan_enable();
#endif
      // Started by mpirun (one rank or several): finalised at the exit, which a launched process must
      // do before it ends
      int size = 1;
      MPI_Comm_size(MPI_COMM_WORLD, &size);
      if (size > 1 || std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE"))
        std::atexit([] {
          int done = 0;
          MPI_Finalized(&done);
          if (!done) PMPI_Finalize();
        });
    }
    // errors only: p4est logs every refine and balance otherwise
    sc_init(MPI_COMM_SELF, 0, 0, nullptr, SC_LP_ERROR);
    p4est_init(nullptr, SC_LP_ERROR);
  });
}

int amr_world_size() {
  amr_init_library();
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size;
}

int amr_world_rank() {
  amr_init_library();
  int rank = 0;
  PMPI_Comm_rank(MPI_COMM_WORLD, &rank);  // PMPI_: see amr_init_library
  return rank;
}

bool RefineRegion::intersects(const Vec3& lo_p, const Vec3& hi_p, int dim) const {
  if (shape == Shape::box) {
    for (int d = 0; d < dim; ++d)
      if (hi_p[d] <= lo[d] || lo_p[d] >= hi[d]) return false;
    return true;
  }
  double r2 = 0.0;
  for (int d = 0; d < dim; ++d) {
    const double x = std::clamp(center[d], lo_p[d], hi_p[d]) - center[d];
    r2 += x * x;
  }
  return r2 <= radius * radius;
}

double RefineRegion::distance(const Vec3& lo_p, const Vec3& hi_p, int dim) const {
  double r2 = 0.0;
  for (int d = 0; d < dim; ++d) {
    // the gap between the intervals (box) or from the centre to the box (sphere), per direction
    const double a = shape == Shape::box ? lo[d] : center[d], b = shape == Shape::box ? hi[d] : center[d];
    const double x = std::max({0.0, a - hi_p[d], lo_p[d] - b});
    r2 += x * x;
  }
  return shape == Shape::box ? std::sqrt(r2) : std::max(0.0, std::sqrt(r2) - radius);
}

double far_cap_min_distance(const AmrOptions& o) {
  // one capped level, or fewer than three levels: no two face neighbours' caps differ by two
  if (std::min(o.far_levels, o.max_level - o.min_level) < 2) return 0.0;
  double r2 = 0.0;
  for (int d = 0; d < o.dim; ++d) {
    const double side = (o.box[d][1] - o.box[d][0]) / (double(o.trees[d]) * double(1 << (o.min_level + 2)));
    r2 += side * side;
  }
  return std::sqrt(r2);
}

std::string check(const AmrOptions& o) {
  if (o.dim != 2 && o.dim != 3) return "dim: 2 or 3";
  if (o.patch < 4 || o.patch % 2 != 0 || o.patch > 64) return "patch: an even size in [4, 64]";
  for (int d = 0; d < o.dim; ++d)
    if (o.trees[d] < 1) return "trees: at least one tree per direction";
  if (o.dim == 2 && o.trees[2] != 1) return "trees: one tree along z in 2-D";
  static_assert(kMaxAmrLevel == 12, "the messages below name the limit");
  if (o.min_level < 0 || o.min_level > kMaxAmrLevel) return "min_level: in [0, 12]";
  if (o.max_level < o.min_level || o.max_level > kMaxAmrLevel) return "max_level: in [min_level, 12]";
  if (!(o.threshold > 0.0) || !std::isfinite(o.threshold)) return "threshold: a positive number";
  if (!(o.coarsen_fraction > 0.0 && o.coarsen_fraction < 1.0)) return "coarsen_fraction: in (0, 1)";
  if (o.regrid_every < 0) return "regrid_every: not negative";
  for (int d = 0; d < 3; ++d)
    if (!(o.box[d][1] > o.box[d][0])) return "box: hi > lo in every direction";
  if (o.axisymmetric && o.dim != 2) return "axisymmetric: 2-D forests only (x, r)";
  if (o.axisymmetric && !(o.box[1][0] >= 0.0)) return "box: r = y >= 0 on an axisymmetric forest";
  for (const RefineRegion& r : o.regions)
    if (r.shape == RefineRegion::Shape::sphere && !(r.radius > 0.0)) return "regions: a positive radius";
  if (!(o.far_distance >= 0.0) || !std::isfinite(o.far_distance)) return "far_distance: not negative";
  if (o.far_levels < 1) return "far_levels: at least 1";
  if (o.far_distance > 0.0 && o.far_distance < far_cap_min_distance(o))
    return "far_distance: at least the diagonal of a patch at min_level + 2, " +
           std::to_string(far_cap_min_distance(o)) + " m (the cap's grading against 2:1 balance)";
  return {};
}

AmrSolver::AmrSolver(const AmrOptions& amr, const SolverOptions& options, const Boundaries& boundaries,
                     AmrComm comm) {
  if (const std::string bad = check(amr); !bad.empty()) throw std::invalid_argument("AmrSolver: " + bad);
  if (options.viscous) throw std::invalid_argument("AmrSolver: viscous terms are not built on patches");
  if (!(options.gamma > 1.0)) throw std::invalid_argument("AmrSolver: gamma must exceed 1");
  if (!(options.cfl > 0.0 && options.cfl <= 1.0))
    throw std::invalid_argument("AmrSolver: cfl must be in (0, 1]");
  for (int d = 0; d < 3; ++d)
    for (int s = 0; s < 2; ++s) {
      const BoundarySide& b = boundaries.side[d][s];
      if (!b.patches.empty()) throw std::invalid_argument("AmrSolver: boundary patches are not built");
      if (b.kind == BoundaryKind::axis && !(amr.axisymmetric && d == 1 && s == 0 && amr.box[1][0] == 0.0))
        throw std::invalid_argument(
            "AmrSolver: the axis boundary belongs at y-lower = 0 of an axisymmetric forest");
      if (b.kind == BoundaryKind::periodic || b.kind == BoundaryKind::polar_axis ||
          b.kind == BoundaryKind::no_slip_wall)
        throw std::invalid_argument("AmrSolver: boundary '" + to_string(b.kind) +
                                    "' is not built on a forest");
    }
  const bool world = comm == AmrComm::world;
  impl_ = amr.dim == 2 ? make_forest_2d(amr, options, boundaries, world)
                       : make_forest_3d(amr, options, boundaries, world);
  amr_ = amr;
}

AmrSolver::~AmrSolver() = default;

void AmrSolver::initialize(const std::function<Primitive(const Vec3&)>& state) {
  impl_->initialize(state);
}
double AmrSolver::deposit_energy(const Vec3& center, double radius, double energy_J) {
  return impl_->deposit_energy(center, radius, energy_J);
}
void AmrSolver::set_body(const SolidShape& shape, const RigidMotion& motion) {
  impl_->set_body(shape, motion);
}
void AmrSolver::set_wall_motion(const RigidMotion& motion) {
  impl_->set_wall_motion(motion);
}
ForceMoment AmrSolver::wall_load() const {
  return impl_->wall_load();
}
bool AmrSolver::has_body() const {
  return impl_->has_body();
}
const RigidMotion& AmrSolver::wall_motion() const {
  return impl_->wall_motion();
}
void AmrSolver::set_wall_parts(int parts, const std::function<WallPart(const Vec3&)>& part_of) {
  impl_->set_wall_parts(parts, part_of);
}
const std::vector<ForceMoment>& AmrSolver::wall_load_by_part() const {
  return impl_->wall_load_by_part();
}
std::vector<ForceMoment> AmrSolver::current_wall_load_by_part() {
  return impl_->current_wall_load_by_part();
}
void AmrSolver::update_cells(const std::function<void(const AmrCell&, double*)>& fn) {
  impl_->update_cells(fn);
}
double AmrSolver::stable_dt() {
  return impl_->stable_dt();
}
void AmrSolver::step(double dt) {
  impl_->step(dt);
}
void AmrSolver::regrid() {
  impl_->regrid();
}
Totals AmrSolver::totals() const {
  return impl_->totals();
}
AmrStats AmrSolver::stats() const {
  return impl_->stats();
}
void AmrSolver::for_each_cell(const std::function<void(const AmrCell&)>& fn) const {
  impl_->for_each_cell(fn);
}
int AmrSolver::threads() const {
  return impl_->threads();
}

std::size_t AmrSolver::patch_bytes() const {
  return impl_->patch_bytes();
}
double AmrSolver::time() const {
  return impl_->time();
}
long AmrSolver::steps() const {
  return impl_->steps();
}
const AmrOptions& AmrSolver::amr_options() const {
  return amr_;
}
int AmrSolver::rank() const {
  return impl_->rank();
}
int AmrSolver::ranks() const {
  return impl_->ranks();
}
double AmrSolver::broadcast(double value) const {
  impl_->broadcast(&value, 1);
  return value;
}
long AmrSolver::sum(long value) const {
  impl_->sum(&value, 1);
  return value;
}
void AmrSolver::agree(std::exception_ptr local) const {
  impl_->agree(local);
}

double AmrSolver::finest_spacing(int dir) const {
  const int trees = dir < amr_.dim ? amr_.trees[dir] : 1;
  const double len = amr_.box[dir][1] - amr_.box[dir][0];
  if (dir >= amr_.dim) return len;
  return len / trees / double(1 << amr_.max_level) / amr_.patch;
}

double AmrSolver::spacing(int dir, int level) const {
  return finest_spacing(dir) * double(1 << (amr_.max_level - level));
}

long AmrSolver::advance(double t_end, long max_steps, const std::function<void()>& after_step) {
  long n = 0;
  while (n < max_steps && time() < t_end) {
    double dt = stable_dt();
    bool last = false;
    if (time() + dt >= t_end) dt = t_end - time(), last = true;
    if (first_dt_ == 0.0) first_dt_ = dt;
    if (!last && dt < 1e-6 * first_dt_)
      throw std::runtime_error("AMR: time step collapsed to " + std::to_string(dt) + " s (first step " +
                               std::to_string(first_dt_) + " s) at t = " + std::to_string(time()) + " s");
    step(dt);
    if (last) impl_->set_time(t_end);  // exact landing despite round-off in the sum of steps
    ++n;
    if (after_step) after_step();
  }
  return n;
}

std::size_t amr_estimated_bytes(const AmrOptions& o, double fill) {
  // the patch arrays: u and w with ghosts, u0 without, and at most one kept plane of face fluxes per
  // face (the threads' sweep scratch is a few patches' worth, in the margin)
  const std::size_t n = std::size_t(o.patch), g = n + 4;
  const std::size_t cells = o.dim == 3 ? g * g * g : g * g * 5;
  const std::size_t interior = o.dim == 3 ? n * n * n : n * n;
  const std::size_t planes = o.dim == 3 ? 6 * n * n : 4 * n;
  const std::size_t per_patch = (2 * cells + interior + planes) * kNumVars * sizeof(double);
  double leaves = 1.0;
  for (int d = 0; d < o.dim; ++d) leaves *= o.trees[d] * std::pow(2.0, o.max_level);
  const double covered = std::clamp(fill, 0.0, 1.0) * leaves;
  double coarse = 1.0;
  for (int d = 0; d < o.dim; ++d) coarse *= o.trees[d] * std::pow(2.0, o.min_level);
  return std::size_t(std::max(covered, coarse) * double(per_patch));
}

double measured_shock_radius(const AmrSolver& solver, const Vec3& center, double ambient_rho) {
  const int dim = solver.amr_options().dim;
  const bool axi = solver.amr_options().axisymmetric;
  std::vector<ShellSample> samples;
  solver.for_each_cell([&](const AmrCell& c) {
    double r2 = 0.0;
    for (int d = 0; d < dim; ++d) r2 += (c.center[d] - center[d]) * (c.center[d] - center[d]);
    // axisymmetric: by meridional area (volume / r_c), as the uniform block weighs its equal cells
    samples.push_back({std::sqrt(r2), c[IDN], axi ? c.volume / c.center[1] : c.volume});
  });
  double h = 0.0;
  for (int d = 0; d < dim; ++d) h = std::max(h, solver.finest_spacing(d));
  if (solver.ranks() == 1) return shell_peak_radius(samples, 0.5 * h, ambient_rho);
  // rank 0 holds every cell; an error there (no shell) is every rank's
  double r = 0.0;
  std::exception_ptr error;
  if (solver.rank() == 0) try {
      r = shell_peak_radius(samples, 0.5 * h, ambient_rho);
    } catch (...) {
      error = std::current_exception();
    }
  solver.agree(error);
  return solver.broadcast(r);
}

}  // namespace beamride::cfd
