// The solver's viscous, turbulence and residual-mode members (solver.hpp): stage preparation, the
// diffusion time-step limit, the Spalart-Allmaras set-up, the residual R = V dU/dt and the boundary-face
// fluxes of the current solution.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/cfd/solver.hpp"
#include "core/cfd/turbulence/wall_distance.hpp"

namespace beamride::cfd {

void Solver::prepare_stage() {
  fill_boundaries(w_);
  if (body_) body_->fill(w_);
  // cut cells: the boundary ghosts again, from the covered cells' image states (a mirror boundary
  // then mirrors exactly what the cells next to it reconstruct from)
  if (body_ && body_->cut_cells()) fill_boundaries(w_);
  if (viscous_) prepare_viscous();
}

void Solver::prepare_viscous() {
  viscous_->prepare_transport(grid_, w_, boundaries_, threads_);
  const double* eddy = nullptr;
  if (sa_) {
    sa_->fill_ghosts(grid_, boundaries_, w_);
    if (body_) {  // nu~ = 0 at immersed walls: solid cells carry zero
      const std::vector<double>& mask = body_->fluid_mask();
      std::vector<double>& nt = sa_->nu_tilde();
      for (std::size_t c = 0; c < nt.size(); ++c)
        if (mask[c] == 0.0) nt[c] = 0.0;
    }
    sa_->eddy_viscosity(w_, viscous_->viscosity(), eddy_.data());
    eddy = eddy_.data();
  }
  viscous_->prepare_gradients(grid_, w_, eddy, threads_);
}

namespace {

// Explicit diffusion rate of cell c: the mean flow's 2 nu_max geometry and, with the turbulence model,
// the SA variable's 2 (nu + nu~)/sigma geometry.
double cell_diffusion_rate(const Grid& g, const ViscousTerms& vt, const SpalartAllmaras* sa, const Field& w,
                           std::size_t c) {
  const double geom = ViscousTerms::diffusion_geometry(g, c);
  double nu = vt.diffusivity(c, w);
  if (sa) {
    const double nt = std::max(sa->nu_tilde()[c], 0.0);
    nu = std::max(nu, (vt.viscosity()[c] / w.var(IDN)[c] + nt) / SaConstants{}.sigma);
  }
  return 2.0 * nu * geom;
}

}  // namespace

double Solver::viscous_rate() {
  const Extent& e = grid_.extent();
  const double* mask = body_ ? body_->fluid_mask().data() : nullptr;
  double rate = 0.0;
#pragma omp parallel for collapse(2) reduction(max                      \
                                               : rate) schedule(static) \
    num_threads(threads_) if (threads_ > 1)
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t c = e.index(i, j, k);
        if (mask && mask[c] == 0.0) continue;
        rate = std::max(rate, cell_diffusion_rate(grid_, *viscous_, sa_ ? &*sa_ : nullptr, w_, c));
      }
  return rate;
}

void Solver::local_rates(std::vector<double>& rate) {
  const Extent& e = grid_.extent();
  const double gamma = options_.gamma;
  const double* mask = body_ ? body_->fluid_mask().data() : nullptr;
  rate.assign(e.cells_with_ghosts(), 0.0);
#pragma omp parallel for collapse(2) schedule(static) num_threads(threads_) if (threads_ > 1)
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t c = e.index(i, j, k);
        if (mask && mask[c] == 0.0) continue;
        const Vec3 v{w_.var(IVX)[c], w_.var(IVY)[c], w_.var(IVZ)[c]};
        const double cs = std::sqrt(gamma * w_.var(IPR)[c] / w_.var(IDN)[c]);
        double r = 0.0;
        for (int d = 0; d < 3; ++d) {
          if (e.n(d) == 1) continue;
          if (grid_.is_uniform()) {
            r += (std::fabs(v[d]) + cs) / grid_.spacing(d);
          } else {
            const std::size_t c2 = c + e.stride(d);
            const Vec3 s{0.5 * (grid_.face_component(d, 0)[c] + grid_.face_component(d, 0)[c2]),
                         0.5 * (grid_.face_component(d, 1)[c] + grid_.face_component(d, 1)[c2]),
                         0.5 * (grid_.face_component(d, 2)[c] + grid_.face_component(d, 2)[c2])};
            r += (std::fabs(dot(v, s)) + cs * norm(s)) / grid_.volumes()[c];
          }
        }
        if (viscous_) r += cell_diffusion_rate(grid_, *viscous_, sa_ ? &*sa_ : nullptr, w_, c);
        rate[c] = r;
      }
}

void Solver::set_turbulence(SaVariant variant, double nu_tilde_freestream, double nu_tilde_initial) {
  if (!viscous_)
    throw std::invalid_argument("Solver::set_turbulence: the turbulence model needs viscous flow");
  if (!(nu_tilde_freestream >= 0.0) || !std::isfinite(nu_tilde_initial))
    throw std::invalid_argument(
        "Solver::set_turbulence: nu~ values must be finite and the free stream's >= 0");
  SignedDistanceFn body;
  if (body_) body = body_->shape().distance;
  std::vector<double> d = wall_distance(grid_, boundaries_, body, threads_);
  sa_.emplace(grid_, variant, std::move(d));
  std::fill(sa_->nu_tilde().begin(), sa_->nu_tilde().end(), nu_tilde_initial);
  sa_->set_freestream(nu_tilde_freestream);
  eddy_.assign(grid_.extent().cells_with_ghosts(), 0.0);
  prepared_ = false;
}

void Solver::evaluate_residual(const Field& u, Field& r, std::vector<BoundaryFaceFlux>* faces, int dir,
                               int side) {
  cons_to_prim(u, false);
  prim_current_ = &u == &u_;
  prepare_stage();
  prepared_ = prim_current_;
  if (options_.shock_fix && options_.flux == Flux::ausmdv) detect_shocks();
  struct Reset {
    Solver& s;
    ~Reset() {
      s.residual_out_ = nullptr;
      s.face_record_ = nullptr;
      s.record_dir_ = -1;
    }
  } reset{*this};
  residual_out_ = &r;
  face_record_ = faces;
  record_dir_ = dir;
  record_side_ = side;
  sweep_and_update(u, u, stage_, 0.0, 0.0, 0.0);
}

void Solver::residual(Field& r) {
  if (r.nvar() != kNumVars || r.extent().cells_with_ghosts() != grid_.extent().cells_with_ghosts())
    r = Field(grid_.extent(), kNumVars);
  evaluate_residual(u_, r, nullptr, -1, 0);
}

ForceMoment Solver::current_wall_load() {
  if (!body_) return {};
  Field r(grid_.extent(), kNumVars);
  evaluate_residual(u_, r, nullptr, -1, 0);
  return plane_sum(stage_loads_, 1, 0);
}

std::vector<ForceMoment> Solver::current_wall_load_by_part() {
  std::vector<ForceMoment> parts(static_cast<std::size_t>(parts_));
  if (!body_ || parts_ == 0) return parts;
  Field r(grid_.extent(), kNumVars);
  evaluate_residual(u_, r, nullptr, -1, 0);
  for (int q = 0; q < parts_; ++q)
    parts[q] = plane_sum(stage_part_loads_, std::size_t(parts_), std::size_t(q));
  return parts;
}

std::vector<BoundaryFaceFlux> Solver::boundary_faces(int dir, int side) {
  if (dir < 0 || dir > 2 || side < 0 || side > 1)
    throw std::invalid_argument("Solver::boundary_faces: bad side");
  std::vector<BoundaryFaceFlux> faces;
  Field r(grid_.extent(), kNumVars);
  evaluate_residual(u_, r, &faces, dir, side);
  return faces;
}

}  // namespace beamride::cfd
