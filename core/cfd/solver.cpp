#include "core/cfd/solver.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/cfd/flux/shock_fix.hpp"
#include "core/cfd/row.hpp"

namespace beamride::cfd {

namespace {
constexpr std::size_t kNoCell = std::numeric_limits<std::size_t>::max();
}

Solver::~Solver() = default;

Solver::Solver(Grid grid, const SolverOptions& options, const Boundaries& boundaries)
    : grid_(std::move(grid)), options_(options), boundaries_(boundaries) {
  const Extent& e = grid_.extent();
  if (!(options_.gamma > 1.0)) throw std::invalid_argument("Solver: gamma must exceed 1");
  if (!(options_.cfl > 0.0 && options_.cfl <= 1.0))
    throw std::invalid_argument("Solver: cfl must be in (0, 1]");
  // the boundaries' own rules (periodic pairs, states, patches) are validate()'s; what depends on
  // the grid is checked here
  validate(boundaries_, e);
  for (int d = 0; d < 3; ++d) {
    const bool periodic = boundaries_.side[d][0].kind == BoundaryKind::periodic;
    if (periodic && e.n(d) > 1 &&
        e.n(d) < e.ng)  // one cell: an inactive direction, the copy is the cell itself
      throw std::invalid_argument("Solver: a periodic direction needs at least 2 cells (or 1: inactive)");
    for (int s = 0; s < 2; ++s)
      if (boundaries_.side[d][s].kind == BoundaryKind::axis && !(grid_.is_axisymmetric() && d == 1 && s == 0))
        throw std::invalid_argument("Solver: the axis boundary belongs at y-lower of an axisymmetric block");
  }
  if (options_.viscous) {
    viscous_.emplace(grid_, options_.gas, options_.gamma);
  } else if (boundaries_.has(BoundaryKind::no_slip_wall)) {
    throw std::invalid_argument("Solver: a no-slip wall needs viscous flow (options.viscous)");
  }
  if (!std::isfinite(norm(options_.momentum_source)))
    throw std::invalid_argument("Solver: momentum_source must be finite");
  u_ = Field(e, kNumVars);
  stage_ = Field(e, kNumVars);
  w_ = Field(e, kNumVars);
  shock_.assign(e.cells_with_ghosts(), 0);
  if (options_.shock_fix && options_.flux == Flux::ausmdv) sound_.assign(e.cells_with_ghosts(), 0.0);
  // explicit thread count, or OpenMP's default for blocks large enough to amortise the fork/join of
  // the ~10 parallel regions of a stage (a 1-D tube on 2 threads would spend most of its time there)
  threads_ = options_.threads > 0          ? options_.threads
             : e.interior_cells() >= 32768 ? omp_get_max_threads()
                                           : 1;
  bad_cell_.assign(threads_, kNoCell);
}

void Solver::initialize(const std::function<Primitive(const Vec3&)>& state) {
  const Extent& e = grid_.extent();
  const double gm1 = options_.gamma - 1.0;
  for (int k = -e.ng; k < e.nk + e.ng; ++k)
    for (int j = -e.ng; j < e.nj + e.ng; ++j)
      for (int i = -e.ng; i < e.ni + e.ng; ++i) {
        const Primitive q = state(grid_.center(i, j, k));
        u_(IDN, i, j, k) = q.rho;
        for (int m = 0; m < 3; ++m) u_(IM1 + m, i, j, k) = q.rho * q.velocity[m];
        u_(IEN, i, j, k) = q.p / gm1 + 0.5 * q.rho * dot(q.velocity, q.velocity);
      }
  stage_ = u_;
  w_ = u_;
  time_ = 0.0;
  steps_ = 0;
  first_dt_ = 0.0;
  prim_current_ = false;
  prepared_ = false;
}

void Solver::set_body(const SolidShape& shape) {
  set_body(shape, options_.walls);
}

void Solver::set_body(const SolidShape& shape, WallModel walls) {
  if (viscous_ && !grid_.is_uniform())
    throw std::invalid_argument("Solver: viscous immersed walls need a uniform Cartesian block");
  if (walls == WallModel::cut_cell && viscous_)
    throw std::invalid_argument(
        "Solver: cut-cell walls are not supported with viscous flow yet (use walls: staircase)");
  body_.reset();
  parts_ = 0;
  cell_part_.clear(), cut_part_.clear(), stage_part_loads_.clear(), step_part_loads_.clear();
  body_.emplace(grid_, shape, walls, options_.redistribution);
  if (const CutCellGeometry* cut = body_->cut_cells(); cut && cut->refused_cells() > 0) {
    const Extent& e = grid_.extent();
    const std::size_t c = cut->refused().front();
    const int si = e.si(), sj = e.sj();
    const int i = int(c % si) - e.ng, j = int((c / si) % sj) - e.ng,
              k = int(c / (std::size_t(si) * sj)) - e.ng;
    const Vec3 x = grid_.center(i, j, k);
    std::ostringstream os;
    os << "Solver: cut-cell walls: " << cut->refused_cells()
       << " cells hold fluid on both sides of a wall thinner than the cell (too much of it to cover: over "
       << CutCellGeometry::kMaxCoveredFraction << " of the cell), the first at cell (" << i << ", " << j
       << ", " << k << "), x = (" << x[0] << ", " << x[1] << ", " << x[2]
       << ") m; refine the lattice below the wall's thickness or use staircase walls";
    const std::size_t refused = cut->refused_cells();
    body_.reset();
    throw CutCellsRefused(os.str(), refused);
  }
  body_->set_no_slip(options_.viscous);
  prim_current_ = false;
  prepared_ = false;
}

namespace {
// A wall's (axial, transverse) parts by part_of, checked against [0, parts).
void tag_wall(const std::function<WallPart(const Vec3&)>& part_of, int parts, const Vec3& x,
              std::uint8_t* out) {
  const WallPart p = part_of(x);
  for (const int q : {p.axial, p.transverse})
    if (q < 0 || q >= parts) throw std::invalid_argument("set_wall_parts: a part outside [0, parts)");
  out[0] = std::uint8_t(p.axial), out[1] = std::uint8_t(p.transverse);
}
}  // namespace

std::vector<std::uint8_t> cut_wall_parts(const Grid& grid, const CutCellGeometry& cut, int parts,
                                         const std::function<WallPart(const Vec3&)>& part_of) {
  const Extent& e = grid.extent();
  double h = grid.spacing(0);
  for (int d = 1; d < 3; ++d)
    if (e.n(d) > 1) h = std::min(h, grid.spacing(d));
  auto off_wall = [&](const Vec3& point, const Vec3& wall) {
    const double len = norm(wall);
    return len > 0.0 ? point + (1e-3 * h / len) * wall : point;
  };
  const std::vector<CutCell>& cells = cut.cells();
  std::vector<std::uint8_t> cut_part(4 * cells.size(), 0);
  for (std::size_t q = 0; q < cells.size(); ++q) {
    if (const std::int32_t ex = cut.edge_index()[q]; ex >= 0) {
      const EdgeWall& ew = cut.edge_walls()[std::size_t(ex)];
      for (int f = 0; f < 2; ++f)
        tag_wall(part_of, parts, off_wall(ew.point[f], ew.wall[f]), &cut_part[4 * q + 2 * f]);
    } else {
      tag_wall(part_of, parts, off_wall(cells[q].centroid, cells[q].wall), &cut_part[4 * q]);
    }
  }
  return cut_part;
}

void Solver::set_wall_parts(int parts, const std::function<WallPart(const Vec3&)>& part_of) {
  if (!body_) throw std::logic_error("Solver::set_wall_parts: no immersed body");
  if (parts < 1 || parts > 255) throw std::invalid_argument("Solver::set_wall_parts: 1 to 255 parts");
  const Extent& e = grid_.extent();
  std::vector<std::uint8_t> cell_part, cut_part;
  if (const CutCellGeometry* cut = body_->cut_cells()) {
    cut_part = cut_wall_parts(grid_, *cut, parts, part_of);
  } else {
    const std::vector<std::uint8_t>& flags = body_->wall_flags();
    const int si = e.si(), sj = e.sj();
    auto center = [&](std::size_t c) {
      return grid_.center(int(c % si) - e.ng, int((c / si) % sj) - e.ng,
                          int(c / (std::size_t(si) * sj)) - e.ng);
    };
    cell_part.assign(2 * flags.size(), 0);  // cell c: 2 c (axial), 2 c + 1 (transverse)
    for (std::size_t c = 0; c < flags.size(); ++c)
      for (int d = 0; d < 3; ++d) {
        if (!(flags[c] & (1u << d))) continue;
        for (const std::size_t x : {c - std::size_t(e.stride(d)), c})
          if (x < flags.size() && body_->is_fluid(x)) tag_wall(part_of, parts, center(x), &cell_part[2 * x]);
      }
  }
  parts_ = parts;
  cell_part_ = std::move(cell_part);
  cut_part_ = std::move(cut_part);
  stage_part_loads_.clear();
  step_part_loads_.assign(std::size_t(parts), ForceMoment{});
}

ForceMoment Solver::plane_sum(const std::vector<ForceMoment>& planes, std::size_t stride,
                              std::size_t offset) {
  ForceMoment sum;
  for (std::size_t i = offset; i < planes.size(); i += stride)
    sum.force = sum.force + planes[i].force, sum.moment = sum.moment + planes[i].moment;
  return sum;
}

void Solver::set_body(const BodyOfRevolution& body) {
  set_body(SolidShape::of(body));
}

void Solver::set_wall_motion(const RigidMotion& motion) {
  if (!body_) throw std::logic_error("Solver::set_wall_motion: no immersed body");
  body_->set_motion(motion);
}

Primitive Solver::primitive(int i, int j, int k) const {
  Primitive q;
  q.rho = u_(IDN, i, j, k);
  for (int m = 0; m < 3; ++m) q.velocity[m] = u_(IM1 + m, i, j, k) / q.rho;
  q.p = (options_.gamma - 1.0) * (u_(IEN, i, j, k) - 0.5 * q.rho * dot(q.velocity, q.velocity));
  return q;
}

// Conserved to primitive over the interior; returns the largest wave rate sum_d (|u_d| + c)/dx_d of
// the fluid cells when asked (for the CFL step).
double Solver::cons_to_prim(const Field& u, bool want_rate) {
  const Extent& e = grid_.extent();
  const double gamma = options_.gamma, gm1 = gamma - 1.0;
  const bool act[3] = {e.ni > 1, e.nj > 1, e.nk > 1};
  const double* mask = body_ ? body_->fluid_mask().data() : nullptr;
  std::vector<double> rate_t(threads_, 0.0);
  std::vector<std::size_t> arg_t(threads_, kNoCell);
  std::fill(bad_cell_.begin(), bad_cell_.end(), kNoCell);
#pragma omp parallel num_threads(threads_) if (threads_ > 1)
  {
    const int tid = omp_get_thread_num();
    double rmax = 0.0;
    std::size_t amax = kNoCell;
#pragma omp for schedule(static)
    for (int k = 0; k < e.nk; ++k)
      for (int j = 0; j < e.nj; ++j) {
        const std::size_t o = e.index(0, j, k);
        if (const int i = primitives_of_row(u, w_, o, e.ni, gm1); i >= 0 && bad_cell_[tid] == kNoCell)
          bad_cell_[tid] = o + std::size_t(i);
        const double* w0 = w_.var(IDN) + o;
        const double* w1 = w_.var(IVX) + o;
        const double* w2 = w_.var(IVY) + o;
        const double* w3 = w_.var(IVZ) + o;
        const double* w4 = w_.var(IPR) + o;
        if (!want_rate) continue;
        for (int i = 0; i < e.ni; ++i) {
          const std::size_t c = o + i;
          const double c_s = std::sqrt(gamma * w4[i] / w0[i]);
          double r = 0.0;
          if (grid_.is_uniform()) {
            const double v[3] = {w1[i], w2[i], w3[i]};
            for (int d = 0; d < 3; ++d)
              if (act[d]) r += (std::fabs(v[d]) + c_s) / grid_.spacing(d);
          } else {
            const Vec3 v{w1[i], w2[i], w3[i]};
            for (int d = 0; d < 3; ++d) {
              if (!act[d]) continue;
              const std::size_t c2 = c + e.stride(d);
              const Vec3 s{0.5 * (grid_.face_component(d, 0)[c] + grid_.face_component(d, 0)[c2]),
                           0.5 * (grid_.face_component(d, 1)[c] + grid_.face_component(d, 1)[c2]),
                           0.5 * (grid_.face_component(d, 2)[c] + grid_.face_component(d, 2)[c2])};
              r += std::fabs(dot(v, s)) + c_s * norm(s);
            }
            r /= grid_.volumes()[c];
          }
          if (mask) r *= mask[c];
          if (r > rmax) rmax = r, amax = c;
        }
      }
    rate_t[tid] = rmax;
    arg_t[tid] = amax;
  }
  std::size_t bad = kNoCell;
  for (std::size_t b : bad_cell_) bad = std::min(bad, b);
  if (bad != kNoCell) {
    // a solid (non-ghost) cell never carries flow; only report fluid or ghost cells
    throw_bad_cell("non-physical state (density or pressure not positive, or not finite)", u, bad);
  }
  double rate = 0.0;
  std::size_t arg = kNoCell;
  for (int t = 0; t < threads_; ++t)
    if (rate_t[t] > rate) rate = rate_t[t], arg = arg_t[t];
  if (want_rate && !(std::isfinite(rate) && rate > 0.0)) {
    if (arg != kNoCell) throw_bad_cell("wave speed not finite", u, arg);
    throw SolverError("no wave speed: the flow is at rest with zero sound speed", {-1, -1, -1}, {0, 0, 0},
                      time_, steps_, {0, 0, 0, 0, 0});
  }
  return rate;
}

void Solver::fill_boundaries(Field& w) const {
  fill_ghost_cells(grid_, boundaries_, options_.gamma, w, threads_);
}

void Solver::detect_shocks() {
  // A shock between cells a and b (b upper) in direction d: a compressive sonic point,
  // (u-c)_a > 0 > (u-c)_b or (u+c)_a > 0 > (u+c)_b (docs/models.md#the-flow-solvers-numerics). Each cell
  // records, per direction, whether one of its two faces in that direction carries a shock.
  const Extent& e = grid_.extent();
  const double gamma = options_.gamma;
  const bool act[3] = {e.ni > 1, e.nj > 1, e.nk > 1};
  const double* w0 = w_.var(IDN);
  const double* wp = w_.var(IPR);
  double* cs = sound_.data();
  const std::size_t ncell = e.cells_with_ghosts();
#pragma omp parallel num_threads(threads_) if (threads_ > 1)
  {
#pragma omp for simd schedule(static)
    for (std::size_t c = 0; c < ncell; ++c) cs[c] = std::sqrt(gamma * wp[c] / w0[c]);
#pragma omp for schedule(static)
    for (int k = -1; k <= e.nk; ++k)
      for (int j = -1; j <= e.nj; ++j) {
        const std::size_t o = e.index(-1, j, k);
        std::uint8_t* __restrict fl = shock_.data() + o;
        const double* __restrict cc = cs + o;
        const int n = e.ni + 2;
        if (grid_.is_uniform()) {
          shock_flags_row(w_.var(IVX) + o, w_.var(IVY) + o, w_.var(IVZ) + o, cc, e.stride(1), e.stride(2),
                          act, n, fl);
          continue;
        }
        for (int i = 0; i < n; ++i) fl[i] = 0;
        for (int d = 0; d < 3; ++d) {
          if (!act[d]) continue;
          const std::ptrdiff_t s = e.stride(d);
          for (int i = 0; i < n; ++i) {
            const std::size_t c = o + i;
            // normal velocities of both cells of a pair along the unit normal of the face between them
            auto un = [&](std::size_t cell, std::size_t face) {
              const Vec3 sn{grid_.face_component(d, 0)[face], grid_.face_component(d, 1)[face],
                            grid_.face_component(d, 2)[face]};
              return (w_.var(IVX)[cell] * sn[0] + w_.var(IVY)[cell] * sn[1] + w_.var(IVZ)[cell] * sn[2]) /
                     norm(sn);
            };
            const double cm = cs[c - s], c0 = cs[c], cp = cs[c + s];
            const double um = un(c - s, c), uc_lo = un(c, c), uc_hi = un(c, c + s), up = un(c + s, c + s);
            const bool lo = (um - cm > 0.0 && uc_lo - c0 < 0.0) || (um + cm > 0.0 && uc_lo + c0 < 0.0);
            const bool hi = (uc_hi - c0 > 0.0 && up - cp < 0.0) || (uc_hi + c0 > 0.0 && up + cp < 0.0);
            fl[i] |= std::uint8_t((lo || hi) ? (1u << d) : 0u);
          }
        }
      }
  }
}

double Solver::stable_dt() {
  double rate = cons_to_prim(u_, true);
  prim_current_ = true;
  prepared_ = false;
  if (viscous_) {
    // the diffusion rate needs the transport properties of this state (ghosts filled)
    prepare_stage();
    prepared_ = true;
    rate += viscous_rate();  // a bound of max(convective + diffusive) per cell
  }
  return options_.cfl / rate;
}

void Solver::step(double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw SolverError("time step not positive and finite", {-1, -1, -1}, {0, 0, 0}, time_, steps_,
                      {dt, 0, 0, 0, 0});
  const RkTable tab = rk_table(options_.time);
  const bool shock_fix = options_.shock_fix && options_.flux == Flux::ausmdv;
  // The step's wall load is sum_s beta_s L_s, beta_s the weight with which stage s's L enters the
  // final U = U_0 + dt sum_s beta_s L_s (U_s = a U_0 + b U_{s-1} + c dt L_{s-1}, with a + b = 1).
  ForceMoment load;
  std::vector<ForceMoment>& part_load = step_part_loads_;  // sized parts_ by set_wall_parts
  for (ForceMoment& l : part_load) l = ForceMoment{};
  for (int s = 0; s < tab.stages; ++s) {
    const Field& uin = s == 0 ? u_ : stage_;
    Field& uout = s == tab.stages - 1 ? u_ : stage_;
    const bool current = s == 0 && prim_current_;
    if (!current) cons_to_prim(uin, false);
    if (!(current && prepared_)) prepare_stage();
    // the turbulence variable is advanced once per step, segregated, from the step's initial state
    if (sa_ && s == 0)
      sa_->residual(grid_, w_, *viscous_, body_ ? body_->fluid_mask().data() : nullptr, threads_);
    // shocks are located once per step, on the step's initial state: within a step (CFL <= 1) a shock
    // moves by less than a cell, and the flags only select which transverse faces get Haenel's flux
    if (shock_fix && s == 0) detect_shocks();
    sweep_and_update(uin, u_, uout, tab.a[s], tab.b[s], tab.c[s] * dt);
    if (body_) {
      const ForceMoment stage = plane_sum(stage_loads_, 1, 0);
      // rescale the stages recorded so far by b_s and add this one with c_s
      load.force = tab.b[s] * load.force + tab.c[s] * stage.force;
      load.moment = tab.b[s] * load.moment + tab.c[s] * stage.moment;
      for (int q = 0; q < parts_; ++q) {  // the same for each part
        const ForceMoment part = plane_sum(stage_part_loads_, std::size_t(parts_), std::size_t(q));
        part_load[q].force = tab.b[s] * part_load[q].force + tab.c[s] * part.force;
        part_load[q].moment = tab.b[s] * part_load[q].moment + tab.c[s] * part.moment;
      }
    }
  }
  if (sa_) sa_->explicit_update(grid_, dt, body_ ? body_->fluid_mask().data() : nullptr);
  step_load_ = load;
  last_dt_ = dt;
  prim_current_ = false;
  prepared_ = false;
  time_ += dt;
  ++steps_;
}

long Solver::advance(double t_end, long max_steps, const std::function<void()>& after_step) {
  long n = 0;
  while (n < max_steps && time_ < t_end) {
    double dt = stable_dt();
    bool last = false;
    if (time_ + dt >= t_end) dt = t_end - time_, last = true;
    if (first_dt_ == 0.0) first_dt_ = dt;
    if (!last && dt < options_.dt_collapse_fraction * first_dt_) {
      std::ostringstream os;
      os << "time step collapsed to " << dt << " s (first step " << first_dt_ << " s) at t = " << time_
         << " s, step " << steps_;
      throw SolverError(os.str(), {-1, -1, -1}, {0, 0, 0}, time_, steps_, {dt, first_dt_, 0, 0, 0});
    }
    step(dt);
    if (last) time_ = t_end;  // exact landing despite round-off in the sum of steps
    ++n;
    if (after_step) after_step();
  }
  return n;
}

const Field& Solver::primitives() {
  cons_to_prim(u_, false);
  prim_current_ = true;
  prepare_stage();
  prepared_ = true;
  return w_;
}

Totals Solver::totals() const {
  const Extent& e = grid_.extent();
  Totals t;
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t c = e.index(i, j, k);
        if (body_ && !body_->is_fluid(c)) continue;
        const CutCellGeometry* cut = body_ ? body_->cut_cells() : nullptr;
        const double v = cut ? cut->fluid_volume(c) : grid_.volume(i, j, k);
        t.mass += v * u_.var(IDN)[c];
        for (int m = 0; m < 3; ++m) t.momentum[m] += v * u_.var(IM1 + m)[c];
        t.energy += v * u_.var(IEN)[c];
      }
  return t;
}

void Solver::throw_bad_cell(const std::string& what, const Field& u, std::size_t cell) const {
  const Extent& e = grid_.extent();
  const int si = e.si(), sj = e.sj();
  const int i = int(cell % si) - e.ng, j = int((cell / si) % sj) - e.ng,
            k = int(cell / (std::size_t(si) * sj)) - e.ng;
  std::array<double, kNumVars> q;
  for (int v = 0; v < kNumVars; ++v) q[v] = u.var(v)[cell];
  const Vec3 x = grid_.center(i, j, k);
  const double rho = q[0];
  const double p = (options_.gamma - 1.0) * (q[4] - 0.5 * (q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) / rho);
  std::ostringstream os;
  os.precision(6);
  os << what << " at cell (" << i << ", " << j << ", " << k << "), x = (" << x[0] << ", " << x[1] << ", "
     << x[2] << ") m, t = " << time_ << " s, step " << steps_ << ": rho = " << rho << ", momentum = (" << q[1]
     << ", " << q[2] << ", " << q[3] << "), E = " << q[4] << ", p = " << p;
  throw SolverError(os.str(), {i, j, k}, x, time_, steps_, q);
}

std::size_t Solver::memory_bytes() const {
  std::size_t b = u_.bytes() + stage_.bytes() + w_.bytes() + shock_.size() + sound_.size() * sizeof(double) +
                  grid_.metric_bytes();
  if (body_ && body_->cut_cells()) b += body_->cut_cells()->memory_bytes();
  b += cell_part_.size() + cut_part_.size() + stage_part_loads_.size() * sizeof(ForceMoment);
  if (body_)
    b += body_->fluid_mask().size() * (sizeof(double) + 1) +
         body_->ghosts().size() * (sizeof(GhostCell) + sizeof(Vec3));
  if (viscous_) b += viscous_->memory_bytes();
  if (sa_) b += sa_->memory_bytes() + eddy_.size() * sizeof(double);
  return b + scratch_bytes_;
}

}  // namespace beamride::cfd
