// The pencil sweeps: for each row (k, j) of cells along i, the x-, y- and z-face fluxes are computed
// from reconstructed states and the row is updated at once (one pass over memory per stage).
// y- and z-faces are also processed as rows along i (Athena++'s layout), so every inner loop runs
// over contiguous i with unit stride. Face states are rolled: each cell is reconstructed once per
// direction, its upper-face value kept for the next row (y) or plane (z).
// Cartesian blocks use the face-normal frame by permuting the velocity components (no arithmetic);
// curvilinear blocks rotate with the face's orthonormal basis.
//
// One thread's share of a stage is a RowSweep over its k range; its steps, in order:
//   first_z_faces      the z-faces below the thread's first plane (recomputed by every thread)
//   per plane k:       y_faces_below (the faces below row j = 0)
//   per row (j, k):    x_faces, y_faces, z_faces — each reconstruct → face_fluxes → accumulate —
//                      then update_row (U_out = a U_0 + b U_in + c dt L) and check_row.
//   face_fluxes:       positivity_fallback → to_face_frame → the scheme's flux row → shock_fix →
//                      from_face_frame.
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/cfd/cut_wall.hpp"
#include "core/cfd/flux/shock_fix.hpp"
#include "core/cfd/solver.hpp"

namespace beamride::cfd {

namespace {

constexpr std::size_t kNoCell = std::numeric_limits<std::size_t>::max();

// What a stage's sweep reads and writes, gathered once by the solver.
struct StageArgs {
  const Grid& grid;
  const SolverOptions& options;
  const Field& w;  // primitives of uin with ghosts filled
  const std::uint8_t* shock;
  const double* mask;  // fluid mask or nullptr
  const Field& uin;
  const Field& u0;
  Field& uout;
  double a, b, cdt;
  // immersed solids (nullptr without): wall flags per cell, their motion, and where the sweep puts
  // the wall loads (one bucket per k plane) and the upper cells' wall-flux corrections
  const std::uint8_t* walls;
  const RigidMotion* motion;
  ForceMoment* plane_loads;
  // viscous terms (nullptr: Euler), the uniform momentum source, and the residual mode: R = V dU/dt
  // into `residual` instead of the update, with one side's boundary-face fluxes into `record`
  const ViscousTerms* viscous;
  const ImmersedBoundary* body;
  Vec3 source;
  bool has_source;
  Field* residual;
  std::vector<BoundaryFaceFlux>* record;
  int record_dir, record_side;
  // cut-cell walls (nullptr: none or staircase): apertures, cut cells, 1/kappa
  const CutCellGeometry* cut;
  // wall parts (Solver::set_wall_parts; part_loads nullptr: none): the (axial, transverse) parts of
  // each fluid cell's staircase wall faces and of each cut cell's two facets, the loads per plane
  // and part
  const std::uint8_t* cell_part;
  const std::uint8_t* cut_part;
  int parts;
  ForceMoment* part_loads;
};

template <bool kCurv>
class RowSweep {
 public:
  RowSweep(const StageArgs& args, SweepScratch& scratch)
      : A(args),
        S(scratch),
        e(args.grid.extent()),
        gamma(args.options.gamma),
        act{e.ni > 1, e.nj > 1, e.nk > 1},
        recon(reconstruction_row(args.options.reconstruction)),
        flux(flux_row(args.options.flux)),
        shock_fix(args.options.shock_fix && args.options.flux == Flux::ausmdv &&
                  (act[0] + act[1] + act[2] > 1)),
        axisym(args.grid.is_axisymmetric()),
        inv_d{1.0 / args.grid.spacing(0), 1.0 / args.grid.spacing(1), 1.0 / args.grid.spacing(2)} {}

  // Sweeps planes k0..k1-1; returns the first non-physical cell after the update, or kNoCell.
  std::size_t run(int k0, int k1) {
    if (act[2]) first_z_faces(k0);
    for (int k = k0; k < k1; ++k) {
      plane_ = k;
      if (act[1]) y_faces_below(k);
      for (int j = 0; j < e.nj; ++j) {
        bool first = true;
        if (act[0]) x_faces(j, k, first);
        if (act[1]) y_faces(j, k, first);
        if (act[2]) z_faces(j, k, first);
        if (first)  // no active direction
          for (auto& x : S.du.data) x = 0.0;
        const std::size_t o = e.index(0, j, k);
        if (A.has_source) add_source(o);
        if (axisym) add_axisymmetric_source(o, S.du.row());
        if (axisym && A.viscous) add_axisymmetric_viscous_source(o, S.du.row());
        if (A.cut) cut_walls(j, k);
        if (A.residual) {
          store_residual(o);
          continue;
        }
        update_row(o);
        if (const std::size_t bad = check_row(o); bad != kNoCell) return bad;
      }
      if (act[2]) {
        std::swap(S.zhi_prev, S.zhi_cur);
        std::swap(S.zflux_prev, S.zflux_cur);
      }
    }
    return kNoCell;
  }

 private:
  // --- the steps of a row -------------------------------------------------------------------

  // z: faces k0 - 1/2 of this thread's first plane
  // (their wall loads and corrections belong to the thread that owns plane k0 - 1, if any)
  void first_z_faces(int k0) {
    plane_ = k0;
    owner_ = k0 == 0;
    for (int j = 0; j < e.nj; ++j) {
      const Row zh_prev = plane_row(S.zhi_prev, j), zh_cur = plane_row(S.zhi_cur, j);
      reconstruct(2, e.index(0, j, k0 - 1), e.ni, S.zlo.row(), zh_prev);
      reconstruct(2, e.index(0, j, k0), e.ni, S.zlo.row(), zh_cur);
      face_fluxes(2, e.index(0, j, k0), e.ni, zh_prev, S.zlo.row(), plane_row(S.zflux_prev, j));
    }
    std::swap(S.zhi_prev, S.zhi_cur);
    owner_ = true;
  }

  // y: faces below row j = 0 of plane k
  void y_faces_below(int k) {
    reconstruct(1, e.index(0, -1, k), e.ni, S.ylo.row(), S.yhi_prev.row());
    reconstruct(1, e.index(0, 0, k), e.ni, S.ylo.row(), S.yhi.row());
    face_fluxes(1, e.index(0, 0, k), e.ni, S.yhi_prev.row(), S.ylo.row(), S.yflux_prev.row());
    std::swap(S.yhi_prev, S.yhi);
  }

  void x_faces(int j, int k, bool& first) {
    reconstruct(0, e.index(-1, j, k), e.ni + 2, S.xlo.row(), S.xhi.row());
    face_fluxes(0, e.index(0, j, k), e.ni + 1, S.xhi.row(), S.xlo.row(1), S.xflux.row());
    accumulate(0, S.xflux.row(), S.xflux.row(1), first);
  }

  void y_faces(int j, int k, bool& first) {
    reconstruct(1, e.index(0, j + 1, k), e.ni, S.ylo.row(), S.yhi.row());
    face_fluxes(1, e.index(0, j + 1, k), e.ni, S.yhi_prev.row(), S.ylo.row(), S.yflux.row());
    if (axisym)
      accumulate_radial(j, S.yflux_prev.row(), S.yflux.row(), first);
    else
      accumulate(1, S.yflux_prev.row(), S.yflux.row(), first);
    std::swap(S.yflux_prev, S.yflux);
    std::swap(S.yhi_prev, S.yhi);
  }

  void z_faces(int j, int k, bool& first) {
    const Row zh_prev = plane_row(S.zhi_prev, j), zh_cur = plane_row(S.zhi_cur, j);
    const Row zf_prev = plane_row(S.zflux_prev, j), zf_cur = plane_row(S.zflux_cur, j);
    reconstruct(2, e.index(0, j, k + 1), e.ni, S.zlo.row(), zh_cur);
    face_fluxes(2, e.index(0, j, k + 1), e.ni, zh_prev, S.zlo.row(), zf_cur);
    accumulate(2, zf_prev, zf_cur, first);
  }

  // U_out = a U_0 + b U_in + c dt L of the row starting at linear index o
  void update_row(std::size_t o) {
    const int ni = e.ni;
    const double a = A.a, b = A.b, cdt = A.cdt;
    const Row du = S.du.row();
    for (int v = 0; v < kNumVars; ++v) {
      // out may alias in or base (in-place stages): same-index access only, which omp simd allows
      double* out = A.uout.var(v) + o;
      const double* in = A.uin.var(v) + o;
      const double* base = A.u0.var(v) + o;
      const double* __restrict dv = du.v[v];
      if constexpr (kCurv) {
        const double* __restrict vol = A.grid.volumes().data() + o;
        const double* __restrict m = A.mask ? A.mask + o : nullptr;
#pragma omp simd
        for (int i = 0; i < ni; ++i)
          out[i] = a * base[i] + b * in[i] + cdt * (m ? m[i] : 1.0) * dv[i] / vol[i];
      } else if (A.mask && !(A.cut && !A.cut->row_has_fractions(o / std::size_t(e.si())))) {
        // cut cells: 1/kappa (dU = -dt/(kappa V) sum), 0 in covered cells (rows without either: below)
        const double* __restrict m = (A.cut ? A.cut->inv_kappa().data() : A.mask) + o;
#pragma omp simd
        for (int i = 0; i < ni; ++i) out[i] = a * base[i] + b * in[i] + cdt * m[i] * dv[i];
      } else if (a == 0.0) {
#pragma omp simd
        for (int i = 0; i < ni; ++i) out[i] = b * in[i] + cdt * dv[i];
      } else {
#pragma omp simd
        for (int i = 0; i < ni; ++i) out[i] = a * base[i] + b * in[i] + cdt * dv[i];
      }
    }
  }

  // The geometric source of the axisymmetric equations (docs/models.md#the-flow-solvers-numerics), per unit
  // volume of row j: radial momentum (p + ρw²)/r_c, swirl momentum −ρvw/r_c (v radial, w swirl velocity).
  void add_axisymmetric_source(std::size_t o, const Row& du) const {
    const int j = int((o / std::size_t(e.si())) % e.sj()) - e.ng;
    const double inv_r = 1.0 / A.grid.ring_radius(j);
    const double *rho = A.w.var(IDN) + o, *vr = A.w.var(IVY) + o, *vs = A.w.var(IVZ) + o,
                 *p = A.w.var(IPR) + o;
    double* __restrict dr = du.v[IM2];
    double* __restrict dt = du.v[IM3];
#pragma omp simd
    for (int i = 0; i < e.ni; ++i) {
      dr[i] += inv_r * (p[i] + rho[i] * vs[i] * vs[i]);
      dt[i] -= inv_r * rho[i] * vr[i] * vs[i];
    }
  }

  // The uniform momentum source f and its work f . u (per volume; curvilinear rows carry volumes).
  void add_source(std::size_t o) {
    const Row du = S.du.row();
    const double *vx = A.w.var(IVX) + o, *vy = A.w.var(IVY) + o, *vz = A.w.var(IVZ) + o;
    const double fx = A.source[0], fy = A.source[1], fz = A.source[2];
    for (int i = 0; i < e.ni; ++i) {
      const double v = kCurv ? A.grid.volumes()[o + i] : 1.0;
      du.v[IM1][i] += v * fx;
      du.v[IM2][i] += v * fy;
      du.v[IM3][i] += v * fz;
      du.v[IEN][i] += v * (fx * vx[i] + fy * vy[i] + fz * vz[i]);
    }
  }

  // The viscous part of the axisymmetric source per unit volume: radial momentum -tau_thth / r_c,
  // swirl momentum +tau_rth / r_c, with tau_thth = mu (2 v/r - 2/3 div u), tau_rth = mu (dw/dr - w/r),
  // div u = du/dx + dv/dr + v/r (cell gradients and mu_eff of the cell).
  void add_axisymmetric_viscous_source(std::size_t o, const Row& du) const {
    const int j = int((o / std::size_t(e.si())) % e.sj()) - e.ng;
    const double inv_r = 1.0 / A.grid.ring_radius(j);
    const double *vr = A.w.var(IVY) + o, *vs = A.w.var(IVZ) + o, *mu = A.viscous->eff_viscosity().data() + o;
    const Field& g = A.viscous->gradients();
    const double *ux = g.var(grad_index(GU, 0)) + o, *vy = g.var(grad_index(GV, 1)) + o,
                 *wy = g.var(grad_index(GW, 1)) + o;
    for (int i = 0; i < e.ni; ++i) {
      const double div = ux[i] + vy[i] + vr[i] * inv_r;
      const double tth = mu[i] * (2.0 * vr[i] * inv_r - 2.0 / 3.0 * div);
      const double trt = mu[i] * (wy[i] - vs[i] * inv_r);
      du.v[IM2][i] -= tth * inv_r;
      du.v[IM3][i] += trt * inv_r;
    }
  }

  // Residual mode: R = V dU/dt of the row (masked), no update.
  void store_residual(std::size_t o) {
    const Row du = S.du.row();
    double vol = kCurv ? 1.0 : A.grid.spacing(0) * A.grid.spacing(1) * A.grid.spacing(2);
    if (axisym) vol = A.grid.volume(0, int((o / std::size_t(e.si())) % e.sj()) - e.ng, 0);
    for (int v = 0; v < kNumVars; ++v) {
      double* __restrict r = A.residual->var(v) + o;
      const double* __restrict dv = du.v[v];
      for (int i = 0; i < e.ni; ++i) r[i] = (A.mask ? A.mask[o + i] : 1.0) * vol * dv[i];
    }
  }

  // First cell of the row whose new state has a non-positive density or internal energy, or kNoCell.
  std::size_t check_row(std::size_t o) const {
    const int ni = e.ni;
    const double* __restrict r = A.uout.var(IDN) + o;
    const double* __restrict m1 = A.uout.var(IM1) + o;
    const double* __restrict m2 = A.uout.var(IM2) + o;
    const double* __restrict m3 = A.uout.var(IM3) + o;
    const double* __restrict en = A.uout.var(IEN) + o;
    auto ok = [&](int i) {
      const double eint = en[i] - 0.5 * (m1[i] * m1[i] + m2[i] * m2[i] + m3[i] * m3[i]) / r[i];
      return r[i] > 0.0 && eint > 0.0 && eint < std::numeric_limits<double>::infinity();
    };
    int bad = 0;
#pragma omp simd reduction(| : bad)
    for (int i = 0; i < ni; ++i) bad |= !ok(i);
    // cut cells: the cells that state redistribution changes are checked after it
    const std::uint8_t* skip = A.cut ? A.cut->touched().data() + o : nullptr;
    if (bad)
      for (int i = 0; i < ni; ++i)
        if (!ok(i) && !(skip && skip[i])) return o + i;
    return kNoCell;
  }

  // --- reconstruction -------------------------------------------------------------------------

  // Primitive cells of a row in the direction frame of d (Cartesian: permuted components) or in the
  // global frame (curvilinear).
  ConstRow cells(int d, std::size_t o) const {
    if constexpr (kCurv) d = 0;
    const Field& w = A.w;
    return {{w.var(IDN) + o, w.var(IVX + d) + o, w.var(IVX + (d + 1) % 3) + o, w.var(IVX + (d + 2) % 3) + o,
             w.var(IPR) + o}};
  }

  // Reconstruct n cells starting at linear index o along direction d into lo/hi.
  void reconstruct(int d, std::size_t o, int n, const Row& lo, const Row& hi) {
    const std::ptrdiff_t s = e.stride(d);
    if constexpr (!kCurv) {
      recon(cells(d, o - s), cells(d, o), cells(d, o + s), n, gamma, lo, hi);
    } else {
      reconstruct_rotated(d, o, n, lo, hi);
    }
  }

  // Curvilinear: the three-cell stencil rotated into the basis of the centre cell's mean normal in
  // direction d, reconstructed, and the face values rotated back to the global frame.
  void reconstruct_rotated(int d, std::size_t o, int n, const Row& lo, const Row& hi) {
    const std::ptrdiff_t s = e.stride(d);
    Row bn = S.basis_n.row(), b1 = S.basis_t1.row(), b2 = S.basis_t2.row();
    Row rm = S.rot_m.row(), r0 = S.rot_0.row(), rp = S.rot_p.row();
    const double *f0 = A.grid.face_component(d, 0), *f1 = A.grid.face_component(d, 1),
                 *f2 = A.grid.face_component(d, 2);
    const double *vx = A.w.var(IVX), *vy = A.w.var(IVY), *vz = A.w.var(IVZ);
    for (int i = 0; i < n; ++i) {
      const std::size_t c = o + i;
      const FaceBasis fb =
          make_basis(unit_or_axis({f0[c] + f0[c + s], f1[c] + f1[c + s], f2[c] + f2[c + s]}, d));
      for (int m = 0; m < 3; ++m) bn.v[m][i] = fb.n[m], b1.v[m][i] = fb.t1[m], b2.v[m][i] = fb.t2[m];
      const std::size_t stencil[3] = {c - s, c, c + s};
      Row* rows[3] = {&rm, &r0, &rp};
      for (int q = 0; q < 3; ++q) {
        const Vec3 v{vx[stencil[q]], vy[stencil[q]], vz[stencil[q]]};
        rows[q]->v[1][i] = dot(v, fb.n);
        rows[q]->v[2][i] = dot(v, fb.t1);
        rows[q]->v[3][i] = dot(v, fb.t2);
      }
    }
    const ConstRow g = cells(0, o);
    auto assemble = [&](const Row& r, std::ptrdiff_t off) -> ConstRow {
      return {{g.v[0] + off, r.v[1], r.v[2], r.v[3], g.v[4] + off}};
    };
    recon(assemble(rm, -s), assemble(r0, 0), assemble(rp, s), n, gamma, lo, hi);
    for (const Row* out : {&lo, &hi})
      for (int i = 0; i < n; ++i) {
        const double un = out->v[1][i], u1 = out->v[2][i], u2 = out->v[3][i];
        for (int m = 0; m < 3; ++m) out->v[1 + m][i] = un * bn.v[m][i] + u1 * b1.v[m][i] + u2 * b2.v[m][i];
      }
  }

  // --- face fluxes ----------------------------------------------------------------------------

  // Fluxes of n faces in direction d; face f lies between the cell at linear index of + f and its lower
  // neighbour. wl/wr are modified (positivity fallback, rotation).
  void face_fluxes(int d, std::size_t of, int n, const Row& wl, const Row& wr, const Row& f) {
    positivity_fallback(d, of, n, wl, wr);
    if constexpr (kCurv) to_face_frame(d, of, n, wl, wr);
    flux(wl, wr, n, gamma, f);
    if (shock_fix) apply_shock_fix(d, of, n, wl, wr, f);
    if constexpr (!kCurv)
      if (A.viscous) viscous_fluxes(d, of, n, f);
    if (A.walls) wall_faces(d, of, n, wl, wr, f);
    if constexpr (kCurv) from_face_frame(d, of, n, f);
    if constexpr (kCurv)
      if (A.viscous) viscous_fluxes(d, of, n, f);
    if (A.cut) apply_apertures(d, of, n, f);
    if (A.record && d == A.record_dir) record_boundary_faces(d, of, n, f);
  }

  // Cut-cell walls: each face's flux times its open aperture (0 beside a covered cell).
  void apply_apertures(int d, std::size_t of, int n, const Row& f) const {
    if (!A.cut->row_has_apertures(d, of / std::size_t(e.si()))) return;
    const double* __restrict al = A.cut->aperture(d) + of;
    for (int v = 0; v < kNumVars; ++v) {
      double* __restrict fv = f.v[v];
#pragma omp simd
      for (int i = 0; i < n; ++i) fv[i] *= al[i];
    }
  }

  // Cut-cell walls of row (j, k) (docs/cfd.md, "Cut-cell walls"): each cut cell's wall faces
  // (cut_wall.hpp), their load on the solids into the plane's bucket (and its parts, when given).
  void cut_walls(int j, int k) {
    const std::size_t r = std::size_t(k) * e.nj + j;
    const std::uint32_t c0 = A.cut->row_start()[r], c1 = A.cut->row_start()[r + 1];
    if (c0 == c1) return;
    const Row du = S.du.row();
    const std::size_t o = e.index(0, j, k);
    const double vol = A.grid.volume(0, j, k);
    const double inv_r = axisym ? 1.0 / A.grid.ring_radius(j) : 0.0;
    ForceMoment& load = A.plane_loads[plane_];
    for (std::uint32_t q = c0; q < c1; ++q)
      cut_cell_wall_flux(*A.cut, A.grid, A.w, q, gamma, *A.motion, inv_r, du, int(A.cut->cells()[q].cell - o),
                         vol, [&](int f, const Vec3& force, const Vec3& point) {
                           add_load(load, force, point);
                           if (const std::uint8_t* parts = facet_parts(q, f))
                             add_to_parts(parts, force, point);
                         });
  }

  // The (axial, transverse) parts of facet f of cut cell q (nullptr without wall parts).
  const std::uint8_t* facet_parts(std::uint32_t q, int f) const {
    return A.part_loads && A.cut_part ? A.cut_part + 4 * std::size_t(q) + 2 * f : nullptr;
  }

  // The viscous flux row (viscous/viscous.hpp), subtracted from the inviscid one: in the direction
  // frame per unit area (Cartesian) or in the global frame through the area vector (curvilinear).
  void viscous_fluxes(int d, std::size_t of, int n, const Row& f) {
    const Row vr = S.vflux.row();
    A.viscous->face_flux(A.grid, d, of, n, A.w, vr.v);
    for (int v = 1; v < kNumVars; ++v) {
      double* __restrict fv = f.v[v];
      const double* __restrict g = vr.v[conserved_index(d, v)];
#pragma omp simd
      for (int i = 0; i < n; ++i) fv[i] -= g[i];
    }
  }

  // Residual mode: the faces of the row that lie on side (record_dir, record_side) of the block.
  void record_boundary_faces(int d, std::size_t of, int n, const Row& f) {
    const int si = e.si(), sj = e.sj();
    const std::size_t c0 = of;
    const int ijk[3] = {int(c0 % si) - e.ng, int((c0 / si) % sj) - e.ng,
                        int(c0 / (std::size_t(si) * sj)) - e.ng};
    const int target = A.record_side == 0 ? 0 : e.n(d);
    for (int i = 0; i < n; ++i) {
      const int idx = ijk[d] + (d == 0 ? i : 0);
      if (idx != target) continue;
      const std::size_t face = of + i;
      BoundaryFaceFlux r;
      int lo[3] = {ijk[0] + i, ijk[1], ijk[2]}, hi[3] = {lo[0], lo[1], lo[2]};
      --lo[d];
      r.center = 0.5 * (A.grid.center(lo[0], lo[1], lo[2]) + A.grid.center(hi[0], hi[1], hi[2]));
      r.area = A.grid.face_area(d, hi[0], hi[1], hi[2]);
      const double scale = kCurv ? 1.0 : norm(r.area);
      const Row vr = S.vflux.row();
      for (int v = 0; v < kNumVars; ++v) {
        r.total[conserved_index(d, v)] = scale * f.v[v][i];
        r.viscous[v] = A.viscous ? scale * vr.v[v][i] : 0.0;
      }
      (void)face;
      S.record.push_back(r);
    }
  }

  // First order at a face whose reconstructed density or pressure is not positive.
  void positivity_fallback(int d, std::size_t of, int n, const Row& wl, const Row& wr) const {
    const std::ptrdiff_t s = e.stride(d);
    const ConstRow cl = cells(d, of - s), cr = cells(d, of);
    double *l0 = wl.v[0], *l1 = wl.v[1], *l2 = wl.v[2], *l3 = wl.v[3], *l4 = wl.v[4];
    double *r0 = wr.v[0], *r1 = wr.v[1], *r2 = wr.v[2], *r3 = wr.v[3], *r4 = wr.v[4];
    int any = 0;  // usually none: test first, blend only then (saves writing ten rows per face row)
#pragma omp simd reduction(| : any)
    for (int i = 0; i < n; ++i) any |= !(l0[i] > 0.0 && l4[i] > 0.0 && r0[i] > 0.0 && r4[i] > 0.0);
    if (!any) return;
#pragma omp simd
    for (int i = 0; i < n; ++i) {
      const bool bad = !(l0[i] > 0.0 && l4[i] > 0.0 && r0[i] > 0.0 && r4[i] > 0.0);
      l0[i] = bad ? cl.v[0][i] : l0[i];
      l1[i] = bad ? cl.v[1][i] : l1[i];
      l2[i] = bad ? cl.v[2][i] : l2[i];
      l3[i] = bad ? cl.v[3][i] : l3[i];
      l4[i] = bad ? cl.v[4][i] : l4[i];
      r0[i] = bad ? cr.v[0][i] : r0[i];
      r1[i] = bad ? cr.v[1][i] : r1[i];
      r2[i] = bad ? cr.v[2][i] : r2[i];
      r3[i] = bad ? cr.v[3][i] : r3[i];
      r4[i] = bad ? cr.v[4][i] : r4[i];
    }
  }

  // Curvilinear: face states from the global frame into each face's (n, t1, t2) basis.
  void to_face_frame(int d, std::size_t of, int n, const Row& wl, const Row& wr) const {
    const double *f0 = A.grid.face_component(d, 0) + of, *f1 = A.grid.face_component(d, 1) + of,
                 *f2 = A.grid.face_component(d, 2) + of;
    for (int i = 0; i < n; ++i) {
      const FaceBasis fb = make_basis(unit_or_axis({f0[i], f1[i], f2[i]}, d));
      for (const Row* w : {&wl, &wr}) {
        const Vec3 v{w->v[1][i], w->v[2][i], w->v[3][i]};
        w->v[1][i] = dot(v, fb.n), w->v[2][i] = dot(v, fb.t1), w->v[3][i] = dot(v, fb.t2);
      }
    }
  }

  // Curvilinear: fluxes back into the global frame, scaled by the face area.
  void from_face_frame(int d, std::size_t of, int n, const Row& f) const {
    const double *f0 = A.grid.face_component(d, 0) + of, *f1 = A.grid.face_component(d, 1) + of,
                 *f2 = A.grid.face_component(d, 2) + of;
    for (int i = 0; i < n; ++i) {
      const Vec3 sv{f0[i], f1[i], f2[i]};
      const double area = norm(sv);
      const FaceBasis fb = make_basis(unit_or_axis(sv, d));
      const double fn = f.v[1][i], t1 = f.v[2][i], t2 = f.v[3][i];
      f.v[0][i] *= area;
      f.v[4][i] *= area;
      for (int m = 0; m < 3; ++m) f.v[1 + m][i] = area * (fn * fb.n[m] + t1 * fb.t1[m] + t2 * fb.t2[m]);
    }
  }

  // AUSM-DV's shock fix: Haenel's FVS on faces transverse to a shock flagged in either cell (the kernel
  // the refinement patches share).
  void apply_shock_fix(int d, std::size_t of, int n, const Row& wl, const Row& wr, const Row& f) const {
    shock_fix_row(A.shock + of, e.stride(d), d, n, wl, wr, gamma, f);
  }

  // Wall faces of the row (docs/cfd.md, "Immersed solids"): each fluid side gets the flux between its
  // own face state and that state's mirror image (normal velocity reflected relative to the wall).
  // The row keeps the lower side's flux F-; the upper cell's F+ - F- goes to the correction list,
  // applied after the sweep. The wall load is the momentum the faces take out of the fluid.
  void wall_faces(int d, std::size_t of, int n, const Row& wl, const Row& wr, const Row& f) {
    const std::uint8_t bit = std::uint8_t(1u << d);
    const std::uint8_t* fl = A.walls + of;
    unsigned any = 0;
#pragma omp simd reduction(| : any)
    for (int i = 0; i < n; ++i) any |= unsigned(fl[i] & bit);
    if (!any) return;
    const std::ptrdiff_t s = e.stride(d);
    for (int i = 0; i < n; ++i) {
      if (!(fl[i] & bit)) continue;
      const std::size_t hi = of + i, lo = hi - s;
      const bool fluid_lo = A.mask[lo] != 0.0, fluid_hi = A.mask[hi] != 0.0;
      const Vec3 xf = 0.5 * (center(lo) + center(hi));
      const Vec3 nf = face_normal(d, hi);
      const double vwn = dot(A.motion->at(xf), nf);
      double ql[kNumVars], qr[kNumVars], fm[kNumVars], fp[kNumVars];
      for (int v = 0; v < kNumVars; ++v) ql[v] = wl.v[v][i], qr[v] = wr.v[v][i];
      if (fluid_lo) wall_flux(ql, vwn, true, fm);
      if (fluid_hi) wall_flux(qr, vwn, false, fp);
      if (A.viscous) {
        if (fluid_lo) subtract_wall_stress(d, lo, fm);
        if (fluid_hi) subtract_wall_stress(d, hi, fp);
      }
      if (!fluid_lo) std::copy(fp, fp + kNumVars, fm);
      if (!fluid_hi) std::copy(fm, fm + kNumVars, fp);
      for (int v = 0; v < kNumVars; ++v) f.v[v][i] = fm[v];
      if (!owner_) continue;
      // to the global frame, per unit area (Cartesian) or times the area (curvilinear)
      const double area = face_area(d, hi);
      Vec3 mom_lo, mom_hi;
      WallCorrection corr{hi, d, {}};
      to_global(d, hi, fm, corr.flux);  // scratch use: F- in the global frame
      for (int m = 0; m < 3; ++m) mom_lo[m] = corr.flux[IM1 + m];
      double g_plus[kNumVars];
      to_global(d, hi, fp, g_plus);
      for (int m = 0; m < 3; ++m) mom_hi[m] = g_plus[IM1 + m];
      for (int v = 0; v < kNumVars; ++v) corr.flux[v] = g_plus[v] - corr.flux[v];
      if (fluid_hi && fluid_lo) S.corrections.push_back(corr);
      const double a = kCurv ? 1.0 : area;  // curvilinear fluxes carry their area already
      ForceMoment& load = A.plane_loads[plane_];
      Vec3 force{0, 0, 0};
      if (fluid_lo) force = force + a * mom_lo;
      if (fluid_hi) force = force - a * mom_hi;
      add_load(load, force, xf);
      if (A.part_loads && A.cell_part) {  // each side's momentum to the parts of its fluid cell
        if (fluid_lo) add_to_parts(A.cell_part + 2 * lo, a * mom_lo, xf);
        if (fluid_hi) add_to_parts(A.cell_part + 2 * hi, (-a) * mom_hi, xf);
      }
    }
  }

  void add_load(ForceMoment& load, const Vec3& force, const Vec3& point) const {
    load.force = load.force + force;
    load.moment = load.moment + cross(point - A.motion->center, force);
  }

  // A wall's force (at point) to its parts in this plane: tags[0] takes the x component, tags[1] the
  // rest (Solver::set_wall_parts).
  void add_to_parts(const std::uint8_t* tags, const Vec3& force, const Vec3& point) const {
    ForceMoment* pl = A.part_loads + std::size_t(plane_) * A.parts;
    if (tags[0] == tags[1]) return add_load(pl[tags[0]], force, point);
    add_load(pl[tags[0]], {force[0], 0.0, 0.0}, point);
    add_load(pl[tags[1]], {0.0, force[1], force[2]}, point);
  }

  // No-slip wall stress through a wall face from fluid cell c (Cartesian lattice, face frame): the
  // velocity relative to the wall varies linearly over the distance h from the surface to the centre,
  // grad u = (u_c - V_w) n^T / h, tau = mu (grad u + grad u^T) - 2/3 mu (div u) I, flux tau e_d and
  // its work V_w . tau e_d (adiabatic wall). h is kept above a tenth of the face spacing.
  void subtract_wall_stress(int d, std::size_t c, double f[kNumVars]) const {
    const ImmersedBoundary::WallCell* wc = A.body->wall_cell(c);
    if (!wc) return;
    const Vec3 x = center(c);
    const Vec3 xw = x - wc->distance * wc->normal;
    const Vec3 vw = A.motion->at(xw);
    Vec3 du{A.w.var(IVX)[c] - vw[0], A.w.var(IVY)[c] - vw[1], A.w.var(IVZ)[c] - vw[2]};
    // axisymmetric blocks: the swirl's strain is r d(w/r)/dn, so w/r varies linearly (a co-rotating
    // fluid feels no stress)
    if (axisym && x[1] > 0.0) du[2] = A.w.var(IVZ)[c] * xw[1] / x[1] - vw[2];
    const double h = std::max(wc->distance, 0.1 * A.grid.spacing(d));
    const double mu = A.viscous->eff_viscosity()[c];
    const Vec3& n = wc->normal;
    const double div = dot(du, n) / h;
    double tau[3];  // tau e_d
    for (int m = 0; m < 3; ++m) tau[m] = mu * (du[m] * n[d] + du[d] * n[m]) / h;
    tau[d] -= 2.0 / 3.0 * mu * div;
    for (int v = 1; v < 4; ++v) f[v] -= tau[conserved_index(d, v) - IM1];
    f[4] -= vw[0] * tau[0] + vw[1] * tau[1] + vw[2] * tau[2];
  }

  // Flux through a wall face seen from one side: q (face frame) against its mirror image.
  void wall_flux(const double q[kNumVars], double vwn, bool q_is_left, double out[kNumVars]) const {
    double m[kNumVars];
    std::copy(q, q + kNumVars, m);
    m[1] = 2.0 * vwn - q[1];
    const double* l = q_is_left ? q : m;
    const double* r = q_is_left ? m : q;
    const ConstRow cl{{&l[0], &l[1], &l[2], &l[3], &l[4]}}, cr{{&r[0], &r[1], &r[2], &r[3], &r[4]}};
    const Row fo{{&out[0], &out[1], &out[2], &out[3], &out[4]}};
    flux(cl, cr, 1, gamma, fo);
  }

  // A face-frame flux in conserved-variable order, global frame; curvilinear: times the face area.
  void to_global(int d, std::size_t face, const double f[kNumVars], double g[kNumVars]) const {
    g[0] = f[0];
    g[4] = f[4];
    if constexpr (!kCurv) {
      for (int v = 1; v < 4; ++v) g[conserved_index(d, v)] = f[v];
    } else {
      const Vec3 sv = face_area_vector(d, face);
      const double area = norm(sv);
      const FaceBasis fb = make_basis(unit_or_axis(sv, d));
      g[0] *= area;
      g[4] *= area;
      for (int m = 0; m < 3; ++m) g[1 + m] = area * (f[1] * fb.n[m] + f[2] * fb.t1[m] + f[3] * fb.t2[m]);
    }
  }

  Vec3 center(std::size_t c) const {
    const int si = e.si(), sj = e.sj();
    const int i = int(c % si) - e.ng, j = int((c / si) % sj) - e.ng,
              k = int(c / (std::size_t(si) * sj)) - e.ng;
    return A.grid.center(i, j, k);
  }
  Vec3 face_area_vector(int d, std::size_t face) const {
    return {A.grid.face_component(d, 0)[face], A.grid.face_component(d, 1)[face],
            A.grid.face_component(d, 2)[face]};
  }
  Vec3 face_normal(int d, std::size_t face) const {
    if constexpr (kCurv) return unit_or_axis(face_area_vector(d, face), d);
    Vec3 u{0, 0, 0};
    u[d] = 1.0;
    return u;
  }
  double face_area(int d, std::size_t face) const {
    if constexpr (kCurv) return norm(face_area_vector(d, face));
    if (!axisym) return A.grid.spacing((d + 1) % 3) * A.grid.spacing((d + 2) % 3);
    const int si = e.si(), sj = e.sj();
    const int i = int(face % si) - e.ng, j = int((face / si) % sj) - e.ng,
              k = int(face / (std::size_t(si) * sj)) - e.ng;
    return norm(A.grid.face_area(d, i, j, k));
  }

  // --- update ---------------------------------------------------------------------------------

  // Conserved index of the direction-frame flux component v.
  static int conserved_index(int d, int v) {
    if constexpr (kCurv) return v;
    return face_frame_conserved_index(d, v);
  }

  // du[cons] (+)= (lower-face flux - upper-face flux) * scale
  void accumulate(int d, const Row& flo, const Row& fhi, bool& first) {
    accumulate_flux_difference(S.du.row(), kCurv ? -1 : d, flo, fhi, e.ni, kCurv ? 1.0 : inv_d[d], first);
    first = false;
  }

  // Axisymmetric blocks, radial faces of row j: du += (F_lo r_lo − F_hi r_hi) / (r_c Δr).
  void accumulate_radial(int j, const Row& flo, const Row& fhi, bool& first) {
    const double den = A.grid.ring_radius(j) * A.grid.spacing(1);
    accumulate_radial_flux_difference(S.du.row(), flo, fhi, e.ni, A.grid.face_radius(j) / den,
                                      A.grid.face_radius(j + 1) / den, first);
    first = false;
  }

  // --- helpers --------------------------------------------------------------------------------

  Row plane_row(RowBuffer& p, int j) const {
    return p.row(std::ptrdiff_t(j) * e.ni);
  }

  // The unit vector of a face area vector; the grid direction for a degenerate face of zero area,
  // whose flux the zero area removes anyway.
  static Vec3 unit_or_axis(const Vec3& v, int d) {
    const double l = norm(v);
    if (l > 0.0) return (1.0 / l) * v;
    Vec3 u{0, 0, 0};
    u[d] = 1.0;
    return u;
  }

  const StageArgs& A;
  SweepScratch& S;
  const Extent& e;
  const double gamma;
  const bool act[3];
  const ReconstructRowFn recon;
  const FluxRowFn flux;
  const bool shock_fix;
  const bool axisym;
  const double inv_d[3];
  int plane_ = 0;      // the k plane being swept: the bucket of its wall loads
  bool owner_ = true;  // whether this thread records the loads and corrections of the faces at hand
};

void allocate_scratch(const Grid& grid, std::vector<std::unique_ptr<SweepScratch>>& scratch, int threads,
                      bool viscous, std::size_t& bytes) {
  const Extent& e = grid.extent();
  const int len = e.ni + 2 * e.ng;
  const std::size_t plane = std::size_t(e.ni) * e.nj;
  scratch.resize(threads);  // once; nothing is allocated in later stages
  bytes = 0;
  for (auto& s : scratch) {
    s = std::make_unique<SweepScratch>();
    for (RowBuffer* r : {&s->xlo, &s->xhi, &s->xflux, &s->ylo, &s->yhi, &s->yhi_prev, &s->yflux,
                         &s->yflux_prev, &s->zlo, &s->du})
      r->resize(len);
    if (grid.extent().interior_cells() && viscous) s->vflux.resize(len);
    if (e.nk > 1)
      for (RowBuffer* r : {&s->zhi_prev, &s->zhi_cur, &s->zflux_prev, &s->zflux_cur}) r->resize(int(plane));
    if (!grid.is_uniform())
      for (RowBuffer* r : {&s->rot_m, &s->rot_0, &s->rot_p, &s->basis_n, &s->basis_t1, &s->basis_t2})
        r->resize(len);
    bytes += s->bytes();
  }
}

}  // namespace

void Solver::sweep_and_update(const Field& uin, const Field& u0, Field& uout, double a, double b,
                              double cdt) {
  const Extent& e = grid_.extent();
  if (scratch_.empty()) allocate_scratch(grid_, scratch_, threads_, viscous_.has_value(), scratch_bytes_);
  if (body_) {
    stage_loads_.assign(e.nk, ForceMoment{});
    if (parts_) stage_part_loads_.assign(std::size_t(e.nk) * parts_, ForceMoment{});
    for (auto& sc : scratch_) sc->corrections.clear();
  }
  for (auto& sc : scratch_) sc->record.clear();
  const StageArgs args{grid_,
                       options_,
                       w_,
                       shock_.data(),
                       body_ ? body_->fluid_mask().data() : nullptr,
                       uin,
                       u0,
                       uout,
                       a,
                       b,
                       cdt,
                       body_ ? body_->wall_flags().data() : nullptr,
                       body_ ? &body_->motion() : nullptr,
                       stage_loads_.data(),
                       viscous_ ? &*viscous_ : nullptr,
                       body_ ? &*body_ : nullptr,
                       options_.momentum_source,
                       norm(options_.momentum_source) > 0.0,
                       residual_out_,
                       face_record_,
                       record_dir_,
                       record_side_,
                       body_ ? body_->cut_cells() : nullptr,
                       cell_part_.empty() ? nullptr : cell_part_.data(),
                       cut_part_.empty() ? nullptr : cut_part_.data(),
                       parts_,
                       body_ && parts_ ? stage_part_loads_.data() : nullptr};
  std::fill(bad_cell_.begin(), bad_cell_.end(), kNoCell);
  const int nt = std::min(threads_, e.nk);
#pragma omp parallel num_threads(nt) if (nt > 1)
  {
    // the planes are cut for the team OpenMP gives, which may be smaller than nt (a block stepped inside
    // another parallel region gets one thread): every plane is swept whatever the team
    const int tid = omp_get_thread_num(), team = omp_get_num_threads();
    const int k0 = int(std::int64_t(tid) * e.nk / team), k1 = int(std::int64_t(tid + 1) * e.nk / team);
    if (grid_.is_uniform())
      bad_cell_[tid] = RowSweep<false>(args, *scratch_[tid]).run(k0, k1);
    else
      bad_cell_[tid] = RowSweep<true>(args, *scratch_[tid]).run(k0, k1);
  }
  std::size_t bad = kNoCell;
  for (std::size_t c : bad_cell_) bad = std::min(bad, c);
  if (residual_out_) {
    if (face_record_)  // in thread order: plane order
      for (const auto& sc : scratch_)
        face_record_->insert(face_record_->end(), sc->record.begin(), sc->record.end());
    if (body_) apply_wall_corrections_to_residual();
    return;
  }
  if (bad == kNoCell && body_) bad = apply_wall_corrections(uout, cdt);
  if (const CutCellGeometry* cut = body_ ? body_->cut_cells() : nullptr; cut && bad == kNoCell) {
    // state redistribution of the provisional update, then the positivity of what it changed
    cut->redistribute(uout);
    for (std::size_t c : cut->touched_cells()) {
      const double r = uout.var(IDN)[c], m1 = uout.var(IM1)[c], m2 = uout.var(IM2)[c], m3 = uout.var(IM3)[c];
      const double eint = uout.var(IEN)[c] - 0.5 * (m1 * m1 + m2 * m2 + m3 * m3) / r;
      if (!(r > 0.0 && eint > 0.0 && std::isfinite(eint))) {
        bad = c;
        break;
      }
    }
  }
  if (bad != kNoCell)
    throw_bad_cell("non-physical state after the update (density or pressure not positive, or not finite)",
                   uout, bad);
}

// The area of a wall correction's face: per radian on axisymmetric blocks, Δ Δ on Cartesian ones;
// 1 on curvilinear ones, whose fluxes are already integrated over the face. `volume`, when given,
// receives the cell's volume (lattice blocks).
double Solver::wall_face_area(const WallCorrection& c, double* volume) const {
  if (!grid_.is_uniform()) return 1.0;
  const Extent& e = grid_.extent();
  const int si = e.si(), sj = e.sj();
  const int i = int(c.cell % si) - e.ng, j = int((c.cell / si) % sj) - e.ng,
            k = int(c.cell / (std::size_t(si) * sj)) - e.ng;
  if (volume) *volume = grid_.volume(i, j, k);
  if (!grid_.is_axisymmetric()) return grid_.spacing((c.dir + 1) % 3) * grid_.spacing((c.dir + 2) % 3);
  return norm(grid_.face_area(c.dir, i, j, k));
}

// Residual mode: the wall-face corrections go into R (volume-integrated: fluxes per unit area times
// the face's area).
void Solver::apply_wall_corrections_to_residual() {
  const double* mask = body_->fluid_mask().data();
  for (const auto& sc : scratch_)
    for (const WallCorrection& c : sc->corrections) {
      const double area = wall_face_area(c, nullptr);
      for (int v = 0; v < kNumVars; ++v) residual_out_->var(v)[c.cell] += mask[c.cell] * area * c.flux[v];
    }
}

// The upper cells of wall faces between two fluid cells get F+ instead of the row's F- (in thread
// order, which is plane order: the result does not depend on the thread count).
std::size_t Solver::apply_wall_corrections(Field& uout, double cdt) {
  const double* mask = body_->fluid_mask().data();
  for (const auto& sc : scratch_)
    for (const WallCorrection& c : sc->corrections) {
      // the face's area over the cell's volume (1/Δ on Cartesian blocks, as it always was)
      double scale;
      if (!grid_.is_uniform()) {
        scale = 1.0 / grid_.volumes()[c.cell];
      } else if (!grid_.is_axisymmetric()) {
        scale = 1.0 / grid_.spacing(c.dir);
      } else {
        double volume = 1.0;
        scale = wall_face_area(c, &volume) / volume;
      }
      for (int v = 0; v < kNumVars; ++v) uout.var(v)[c.cell] += cdt * mask[c.cell] * scale * c.flux[v];
      const double r = uout.var(IDN)[c.cell], m1 = uout.var(IM1)[c.cell], m2 = uout.var(IM2)[c.cell],
                   m3 = uout.var(IM3)[c.cell];
      const double eint = uout.var(IEN)[c.cell] - 0.5 * (m1 * m1 + m2 * m2 + m3 * m3) / r;
      if (!(r > 0.0 && eint > 0.0 && std::isfinite(eint))) return c.cell;
    }
  return kNoCell;
}

}  // namespace beamride::cfd
