// The pencil sweeps: for each row (k, j) of cells along i, the x-, y- and z-face fluxes are computed
// from reconstructed states and the row is updated at once (one pass over memory per stage).
// y- and z-faces are also processed as rows along i (Athena++'s layout), so every inner loop runs
// over contiguous i with unit stride. Face states are rolled: each cell is reconstructed once per
// direction, its upper-face value kept for the next row (y) or plane (z).
// Cartesian blocks use the face-normal frame by permuting the velocity components (no arithmetic);
// curvilinear blocks rotate with the face's orthonormal basis.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/cfd/solver.hpp"

namespace beamride::cfd {

namespace {
constexpr std::size_t kNoCell = std::numeric_limits<std::size_t>::max();
}  // namespace

void Solver::sweep_and_update(const Field& uin, const Field& u0, Field& uout, double a, double b,
                              double cdt) {
  const Extent& e = grid_.extent();
  if (scratch_.empty()) {
    const int len = e.ni + 2 * e.ng;
    const std::size_t plane = std::size_t(e.ni) * e.nj;
    scratch_.resize(threads_);  // once; nothing is allocated in later stages
    scratch_bytes_ = 0;
    for (auto& s : scratch_) {
      s = std::make_unique<SweepScratch>();
      for (RowBuffer* r : {&s->xlo, &s->xhi, &s->xflux, &s->ylo, &s->yhi, &s->yhi_prev, &s->yflux,
                           &s->yflux_prev, &s->zlo, &s->du})
        r->resize(len);
      if (e.nk > 1)
        for (RowBuffer* r : {&s->zhi_prev, &s->zhi_cur, &s->zflux_prev, &s->zflux_cur}) r->resize(int(plane));
      if (!grid_.is_uniform())
        for (RowBuffer* r : {&s->rot_m, &s->rot_0, &s->rot_p, &s->basis_n, &s->basis_t1, &s->basis_t2})
          r->resize(len);
      scratch_bytes_ += s->bytes();
    }
  }
  std::fill(bad_cell_.begin(), bad_cell_.end(), kNoCell);
  const int nt = std::min(threads_, e.nk);
#pragma omp parallel num_threads(nt) if (nt > 1)
  {
    const int tid = omp_get_thread_num();
    const int k0 = int(std::int64_t(tid) * e.nk / nt), k1 = int(std::int64_t(tid + 1) * e.nk / nt);
    if (grid_.is_uniform())
      sweep_thread<false>(tid, k0, k1, uin, u0, uout, a, b, cdt);
    else
      sweep_thread<true>(tid, k0, k1, uin, u0, uout, a, b, cdt);
  }
  std::size_t bad = kNoCell;
  for (std::size_t c : bad_cell_) bad = std::min(bad, c);
  if (bad != kNoCell)
    throw_bad_cell("non-physical state after the update (density or pressure not positive, or not finite)",
                   uout, bad);
}

template <bool kCurv>
void Solver::sweep_thread(int tid, int k0, int k1, const Field& uin, const Field& u0, Field& uout, double a,
                          double b, double cdt) {
  SweepScratch& S = *scratch_[tid];
  const Extent& e = grid_.extent();
  const int ni = e.ni, nj = e.nj;
  const double gamma = options_.gamma;
  const bool act[3] = {e.ni > 1, e.nj > 1, e.nk > 1};
  const ReconstructRowFn recon = reconstruction_row(options_.reconstruction);
  const FluxRowFn flux = flux_row(options_.flux);
  const bool shock_fix =
      options_.shock_fix && options_.flux == Flux::kAusmdv && (act[0] + act[1] + act[2] > 1);
  const double* mask = body_ ? body_->fluid_mask().data() : nullptr;
  const double inv_d[3] = {1.0 / grid_.spacing(0), 1.0 / grid_.spacing(1), 1.0 / grid_.spacing(2)};

  // Primitive cells of a row in the direction frame of d (Cartesian: permuted components) or in the
  // global frame (curvilinear).
  auto wrow = [&](int d, std::size_t o) -> ConstRow {
    if constexpr (kCurv) d = 0;
    return {{w_.var(IDN) + o, w_.var(IVX + d) + o, w_.var(IVX + (d + 1) % 3) + o,
             w_.var(IVX + (d + 2) % 3) + o, w_.var(IPR) + o}};
  };
  // Conserved index of the direction-frame flux component v.
  auto cons_index = [](int d, int v) {
    if constexpr (kCurv) return v;
    return v == 0 || v == 4 ? v : IM1 + (d + v - 1) % 3;
  };

  // Reconstruct n cells starting at linear index o along direction d into lo/hi.
  auto reconstruct = [&](int d, std::size_t o, int n, const Row& lo, const Row& hi) {
    const std::ptrdiff_t s = e.stride(d);
    if constexpr (!kCurv) {
      recon(wrow(d, o - s), wrow(d, o), wrow(d, o + s), n, gamma, lo, hi);
    } else {
      // rotate the three-cell stencil into the basis of the centre cell's mean normal in direction d
      Row bn = S.basis_n.row(), b1 = S.basis_t1.row(), b2 = S.basis_t2.row();
      Row rm = S.rot_m.row(), r0 = S.rot_0.row(), rp = S.rot_p.row();
      const double *f0 = grid_.face_component(d, 0), *f1 = grid_.face_component(d, 1),
                   *f2 = grid_.face_component(d, 2);
      const double *vx = w_.var(IVX), *vy = w_.var(IVY), *vz = w_.var(IVZ);
      for (int i = 0; i < n; ++i) {
        const std::size_t c = o + i;
        Vec3 nn{f0[c] + f0[c + s], f1[c] + f1[c + s], f2[c] + f2[c + s]};
        nn = (1.0 / norm(nn)) * nn;
        const FaceBasis fb = make_basis(nn);
        for (int m = 0; m < 3; ++m) bn.v[m][i] = fb.n[m], b1.v[m][i] = fb.t1[m], b2.v[m][i] = fb.t2[m];
        const std::size_t cells[3] = {c - s, c, c + s};
        Row* rows[3] = {&rm, &r0, &rp};
        for (int q = 0; q < 3; ++q) {
          const Vec3 v{vx[cells[q]], vy[cells[q]], vz[cells[q]]};
          rows[q]->v[1][i] = dot(v, fb.n);
          rows[q]->v[2][i] = dot(v, fb.t1);
          rows[q]->v[3][i] = dot(v, fb.t2);
        }
      }
      const ConstRow g = wrow(0, o);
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
  };

  // Fluxes of n faces in direction d; face f lies between cells of (upper cell at linear index of + f)
  // and its lower neighbour. wl/wr are modified (positivity fallback, rotation).
  auto face_flux = [&](int d, std::size_t of, int n, const Row& wl, const Row& wr, const Row& f) {
    const std::ptrdiff_t s = e.stride(d);
    // positivity safeguard: first order at a face whose reconstructed density or pressure is not positive
    {
      const ConstRow cl = wrow(d, of - s), cr = wrow(d, of);
      double *l0 = wl.v[0], *l1 = wl.v[1], *l2 = wl.v[2], *l3 = wl.v[3], *l4 = wl.v[4];
      double *r0 = wr.v[0], *r1 = wr.v[1], *r2 = wr.v[2], *r3 = wr.v[3], *r4 = wr.v[4];
      int any = 0;  // usually none: test first, blend only then (saves writing ten rows per face row)
#pragma omp simd reduction(| : any)
      for (int i = 0; i < n; ++i) any |= !(l0[i] > 0.0 && l4[i] > 0.0 && r0[i] > 0.0 && r4[i] > 0.0);
      if (any) {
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
    }
    const double *f0 = nullptr, *f1 = nullptr, *f2 = nullptr;
    if constexpr (kCurv) {
      f0 = grid_.face_component(d, 0) + of, f1 = grid_.face_component(d, 1) + of,
      f2 = grid_.face_component(d, 2) + of;
      for (int i = 0; i < n; ++i) {
        Vec3 nn{f0[i], f1[i], f2[i]};
        nn = (1.0 / norm(nn)) * nn;
        const FaceBasis fb = make_basis(nn);
        for (const Row* w : {&wl, &wr}) {
          const Vec3 v{w->v[1][i], w->v[2][i], w->v[3][i]};
          w->v[1][i] = dot(v, fb.n), w->v[2][i] = dot(v, fb.t1), w->v[3][i] = dot(v, fb.t2);
        }
      }
    }
    flux(wl, wr, n, gamma, f);
    if (shock_fix) {
      const std::uint8_t transverse = std::uint8_t(7u & ~(1u << d));
      const std::uint8_t* fl = shock_.data() + of;
      unsigned flagged = 0;
#pragma omp simd reduction(| : flagged)
      for (int i = 0; i < n; ++i) flagged |= unsigned(fl[i - s] | fl[i]) & transverse;
      for (int i = 0; flagged && i < n; ++i) {
        if (((fl[i - s] | fl[i]) & transverse) == 0) continue;
        double ql[kNumVars], qr[kNumVars], q[kNumVars];
        for (int v = 0; v < kNumVars; ++v) ql[v] = wl.v[v][i], qr[v] = wr.v[v][i];
        flux_hanel_face(ql, qr, gamma, q);
        for (int v = 0; v < kNumVars; ++v) f.v[v][i] = q[v];
      }
    }
    if constexpr (kCurv) {
      for (int i = 0; i < n; ++i) {
        const Vec3 sv{f0[i], f1[i], f2[i]};
        const double area = norm(sv);
        const FaceBasis fb = make_basis((1.0 / area) * sv);
        const double fn = f.v[1][i], t1 = f.v[2][i], t2 = f.v[3][i];
        f.v[0][i] *= area;
        f.v[4][i] *= area;
        for (int m = 0; m < 3; ++m) f.v[1 + m][i] = area * (fn * fb.n[m] + t1 * fb.t1[m] + t2 * fb.t2[m]);
      }
    }
  };

  // du[cons] (+)= (lower-face flux - upper-face flux) * scale
  auto accumulate = [&](int d, const Row& flo, const Row& fhi, double scale, bool first) {
    for (int v = 0; v < kNumVars; ++v) {
      double* __restrict du = S.du.row().v[cons_index(d, v)];
      const double* __restrict lo = flo.v[v];
      const double* __restrict hi = fhi.v[v];
      if (first) {
#pragma omp simd
        for (int i = 0; i < ni; ++i) du[i] = (lo[i] - hi[i]) * scale;
      } else {
#pragma omp simd
        for (int i = 0; i < ni; ++i) du[i] += (lo[i] - hi[i]) * scale;
      }
    }
  };
  auto scale_of = [&](int d) { return kCurv ? 1.0 : inv_d[d]; };

  auto plane_row = [&](RowBuffer& p, int j) { return p.row(std::ptrdiff_t(j) * ni); };

  // z: faces k0 - 1/2 of this thread's first plane
  if (act[2]) {
    for (int j = 0; j < nj; ++j) {
      const Row zh_prev = plane_row(S.zhi_prev, j), zh_cur = plane_row(S.zhi_cur, j);
      reconstruct(2, e.index(0, j, k0 - 1), ni, S.zlo.row(), zh_prev);
      reconstruct(2, e.index(0, j, k0), ni, S.zlo.row(), zh_cur);
      face_flux(2, e.index(0, j, k0), ni, zh_prev, S.zlo.row(), plane_row(S.zflux_prev, j));
    }
    std::swap(S.zhi_prev, S.zhi_cur);
  }

  for (int k = k0; k < k1; ++k) {
    if (act[1]) {
      reconstruct(1, e.index(0, -1, k), ni, S.ylo.row(), S.yhi_prev.row());
      reconstruct(1, e.index(0, 0, k), ni, S.ylo.row(), S.yhi.row());
      face_flux(1, e.index(0, 0, k), ni, S.yhi_prev.row(), S.ylo.row(), S.yflux_prev.row());
      std::swap(S.yhi_prev, S.yhi);
    }
    for (int j = 0; j < nj; ++j) {
      bool first = true;
      if (act[0]) {
        reconstruct(0, e.index(-1, j, k), ni + 2, S.xlo.row(), S.xhi.row());
        face_flux(0, e.index(0, j, k), ni + 1, S.xhi.row(), S.xlo.row(1), S.xflux.row());
        accumulate(0, S.xflux.row(), S.xflux.row(1), scale_of(0), first);
        first = false;
      }
      if (act[1]) {
        reconstruct(1, e.index(0, j + 1, k), ni, S.ylo.row(), S.yhi.row());
        face_flux(1, e.index(0, j + 1, k), ni, S.yhi_prev.row(), S.ylo.row(), S.yflux.row());
        accumulate(1, S.yflux_prev.row(), S.yflux.row(), scale_of(1), first);
        first = false;
        std::swap(S.yflux_prev, S.yflux);
        std::swap(S.yhi_prev, S.yhi);
      }
      if (act[2]) {
        const Row zh_prev = plane_row(S.zhi_prev, j), zh_cur = plane_row(S.zhi_cur, j);
        const Row zf_prev = plane_row(S.zflux_prev, j), zf_cur = plane_row(S.zflux_cur, j);
        reconstruct(2, e.index(0, j, k + 1), ni, S.zlo.row(), zh_cur);
        face_flux(2, e.index(0, j, k + 1), ni, zh_prev, S.zlo.row(), zf_cur);
        accumulate(2, zf_prev, zf_cur, scale_of(2), first);
        first = false;
      }
      if (first)  // no active direction
        for (auto& x : S.du.data) x = 0.0;

      // update: U_out = a U_0 + b U_in + c dt L, then check the new state
      const std::size_t o = e.index(0, j, k);
      const Row du = S.du.row();
      for (int v = 0; v < kNumVars; ++v) {
        // out may alias in or base (in-place stages): same-index access only, which omp simd allows
        double* out = uout.var(v) + o;
        const double* in = uin.var(v) + o;
        const double* base = u0.var(v) + o;
        const double* __restrict dv = du.v[v];
        if constexpr (kCurv) {
          const double* __restrict vol = grid_.volumes().data() + o;
          const double* __restrict m = mask ? mask + o : nullptr;
#pragma omp simd
          for (int i = 0; i < ni; ++i)
            out[i] = a * base[i] + b * in[i] + cdt * (m ? m[i] : 1.0) * dv[i] / vol[i];
        } else if (mask) {
          const double* __restrict m = mask + o;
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
      {
        const double* __restrict r = uout.var(IDN) + o;
        const double* __restrict m1 = uout.var(IM1) + o;
        const double* __restrict m2 = uout.var(IM2) + o;
        const double* __restrict m3 = uout.var(IM3) + o;
        const double* __restrict en = uout.var(IEN) + o;
        int bad = 0;
#pragma omp simd reduction(| : bad)
        for (int i = 0; i < ni; ++i) {
          const double eint = en[i] - 0.5 * (m1[i] * m1[i] + m2[i] * m2[i] + m3[i] * m3[i]) / r[i];
          bad |= !(r[i] > 0.0 && eint > 0.0 && eint < std::numeric_limits<double>::infinity());
        }
        if (bad) {
          for (int i = 0; i < ni; ++i) {
            const double eint = en[i] - 0.5 * (m1[i] * m1[i] + m2[i] * m2[i] + m3[i] * m3[i]) / r[i];
            if (!(r[i] > 0.0 && eint > 0.0 && eint < std::numeric_limits<double>::infinity())) {
              bad_cell_[tid] = o + i;
              return;
            }
          }
        }
      }
    }
    if (act[2]) {
      std::swap(S.zhi_prev, S.zhi_cur);
      std::swap(S.zflux_prev, S.zflux_cur);
    }
  }
}

}  // namespace beamride::cfd
