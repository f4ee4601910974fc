#include "core/cfd/turbulence/spalart_allmaras.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/cfd/viscous/gradient.hpp"

namespace beamride::cfd {

std::string to_string(SaVariant v) {
  return v == SaVariant::sa_neg ? "sa-neg" : "sa-neg-noft2";
}

SaSource sa_source(const SaConstants& k, bool ft2, double nt, double nu, double om, double d) {
  SaSource s;
  const double kd2 = k.kappa * k.kappa * d * d;
  const double cw1 = k.cw1();
  if (nt >= 0.0) {
    const double chi = nt / nu, chi3 = chi * chi * chi;
    const double fv1 = chi3 / (chi3 + k.cv1 * k.cv1 * k.cv1);
    const double fv2 = 1.0 - chi / (1.0 + chi * fv1);
    const double sbar = nt * fv2 / kd2;
    const double st = sbar >= -k.c2 * om
                          ? om + sbar
                          : om + om * (k.c2 * k.c2 * om + k.c3 * sbar) / ((k.c3 - 2.0 * k.c2) * om - sbar);
    const double r = st > 0.0 ? std::min(nt / (st * kd2), 10.0) : 10.0;
    const double r6 = r * r * r * r * r * r;
    const double g = r + k.cw2 * (r6 - r);
    const double g6 = g * g * g * g * g * g, cw36 = std::pow(k.cw3, 6.0);
    const double fw = g * std::pow((1.0 + cw36) / (g6 + cw36), 1.0 / 6.0);
    const double ft2v = ft2 ? k.ct3 * std::exp(-k.ct4 * chi * chi) : 0.0;
    s.production = k.cb1 * (1.0 - ft2v) * st * nt;
    s.destruction = (cw1 * fw - k.cb1 * ft2v / (k.kappa * k.kappa)) * (nt / d) * (nt / d);
    s.source = s.production - s.destruction;
    s.jacobian_diag = nt > 0.0 ? std::max(0.0, (2.0 * s.destruction - s.production) / nt) : 0.0;
  } else {
    s.production = k.cb1 * (1.0 - k.ct3) * om * nt;
    s.destruction = -cw1 * (nt / d) * (nt / d);
    s.source = s.production - s.destruction;
    s.jacobian_diag = std::max(0.0, -(k.cb1 * (1.0 - k.ct3) * om + 2.0 * cw1 * nt / (d * d)));
  }
  return s;
}

SpalartAllmaras::SpalartAllmaras(const Grid& grid, SaVariant variant, std::vector<double> wall_distance)
    : variant_(variant), d_(std::move(wall_distance)) {
  const std::size_t n = grid.extent().cells_with_ghosts();
  if (d_.size() != n) throw std::invalid_argument("SpalartAllmaras: wall distance needs one value per cell");
  nt_.assign(n, 0.0);
  res_.assign(n, 0.0);
  diag_.assign(n, 0.0);
  src_diag_.assign(n, 0.0);
  delta_.assign(n, 0.0);
  for (auto& dd : coef_)
    for (auto& c : dd) c.assign(n, 0.0);
  grad_ = Field(grid.extent(), 3);
}

void SpalartAllmaras::fill_ghosts(const Grid& grid, const Boundaries& b, const Field& w) {
  fill_scalar_ghosts(grid, b, w, nt_inf_, nt_.data());
}

void SpalartAllmaras::eddy_viscosity(const Field& w, const std::vector<double>& mu, double* mu_t) const {
  const double cv13 = k_.cv1 * k_.cv1 * k_.cv1;
  const double* rho = w.var(IDN);
  for (std::size_t c = 0; c < nt_.size(); ++c) {
    const double nt = nt_[c];
    if (!(nt > 0.0)) {
      mu_t[c] = 0.0;
      continue;
    }
    const double chi = nt * rho[c] / mu[c], chi3 = chi * chi * chi;
    mu_t[c] = rho[c] * nt * chi3 / (chi3 + cv13);
  }
}

void SpalartAllmaras::residual(const Grid& grid, const Field& w, const ViscousTerms& vt, const double* mask,
                               int threads) {
  const Extent& e = grid.extent();
  double* const g[3] = {grad_.var(0), grad_.var(1), grad_.var(2)};
  cell_gradients(grid, nt_.data(), g, threads);
  const bool ft2 = variant_ == SaVariant::sa_neg;
  const Field& vg = vt.gradients();
  const std::vector<double>& mu = vt.viscosity();
  const double* rho = w.var(IDN);
  const double* vel[3] = {w.var(IVX), w.var(IVY), w.var(IVZ)};
  const double inv_sigma = 1.0 / k_.sigma;
  // SA-neg diffusion coefficient (nu + nu~ f_n) / sigma at a face
  auto diffusivity = [&](std::size_t l, std::size_t r) {
    const double nu = 0.5 * (mu[l] / rho[l] + mu[r] / rho[r]);
    const double nt = 0.5 * (nt_[l] + nt_[r]);
    double fn = 1.0;
    if (nt < 0.0) {
      const double chi3 = std::pow(nt / nu, 3.0);
      fn = (k_.cn1 + chi3) / (k_.cn1 - chi3);
    }
    return (nu + nt * fn) * inv_sigma;
  };
#pragma omp parallel for collapse(2) schedule(static) num_threads(threads) if (threads > 1)
  for (int kk = 0; kk < e.nk; ++kk)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t c = e.index(i, j, kk);
        for (int d = 0; d < 3; ++d) coef_[d][0][c] = coef_[d][1][c] = 0.0;
        if (mask && mask[c] == 0.0) {
          res_[c] = 0.0, diag_[c] = 1.0, src_diag_[c] = 0.0;
          continue;
        }
        const double vol = grid.volume(i, j, kk);
        // vorticity from the velocity gradients
        auto gv = [&](int q, int m) { return vg.var(grad_index(q, m))[c]; };
        // (axisymmetric blocks: the axial vorticity also has the swirl's w / r)
        const double hoop = grid.is_axisymmetric() ? w.var(IVZ)[c] / grid.ring_radius(j) : 0.0;
        const double ox = gv(GW, 1) - gv(GV, 2) + hoop, oy = gv(GU, 2) - gv(GW, 0),
                     oz = gv(GV, 0) - gv(GU, 1);
        const double om = std::sqrt(ox * ox + oy * oy + oz * oz);
        const SaSource s = sa_source(k_, ft2, nt_[c], mu[c] / rho[c], om, d_[c]);
        const double g2 = g[0][c] * g[0][c] + g[1][c] * g[1][c] + g[2][c] * g[2][c];
        double r = vol * (s.source + k_.cb2 * inv_sigma * g2);
        double diag = vol * s.jacobian_diag;
        src_diag_[c] = s.jacobian_diag;
        for (int d = 0; d < 3; ++d) {
          if (e.n(d) == 1) continue;
          const std::ptrdiff_t st = e.stride(d);
          for (int side = 0; side < 2; ++side) {
            const std::size_t nb = side == 0 ? c - st : c + st;
            const std::size_t face = side == 0 ? c : c + st;  // area vector along +index
            const std::size_t l = side == 0 ? nb : c, rr = side == 0 ? c : nb;
            // uniform blocks: constant; axisymmetric: the row's (the upper face of row j is row j + 1's)
            Vec3 S = grid.face_area(d, 0, grid.is_axisymmetric() ? (d == 1 && side == 1 ? j + 1 : j) : 0, 0);
            if (!grid.is_uniform())
              S = {grid.face_component(d, 0)[face], grid.face_component(d, 1)[face],
                   grid.face_component(d, 2)[face]};
            if (S[0] == 0.0 && S[1] == 0.0 && S[2] == 0.0) continue;  // a face on a polar axis
            // compact coefficient of (nu~_R - nu~_L) in grad nu~ . S, plus the averaged-gradient part
            double coef_compact, flux_rest = 0.0;
            if (grid.is_uniform()) {
              coef_compact = norm(S) / grid.spacing(d);
            } else {
              Vec3 ev{grid.center_component(0)[rr] - grid.center_component(0)[l],
                      grid.center_component(1)[rr] - grid.center_component(1)[l],
                      grid.center_component(2)[rr] - grid.center_component(2)[l]};
              const double len = norm(ev);
              ev = (1.0 / len) * ev;
              const Vec3 avg{0.5 * (g[0][l] + g[0][rr]), 0.5 * (g[1][l] + g[1][rr]),
                             0.5 * (g[2][l] + g[2][rr])};
              const double es = dot(ev, S);
              coef_compact = es / len;
              flux_rest = dot(avg, S) - dot(avg, ev) * es;
            }
            const double nud = diffusivity(l, rr);
            const double q = nud * (coef_compact * (nt_[rr] - nt_[l]) + flux_rest);  // along +index
            r += side == 0 ? -q : q;  // V div(nu_d grad nu~) = q_upper - q_lower
            double a = nud * coef_compact;
            // upwind advection: inflow through this face brings the neighbour's value
            const Vec3 uf{0.5 * (vel[0][l] + vel[0][rr]), 0.5 * (vel[1][l] + vel[1][rr]),
                          0.5 * (vel[2][l] + vel[2][rr])};
            const double fout = side == 0 ? -dot(uf, S) : dot(uf, S);
            if (fout < 0.0) {
              r += -fout * (nt_[nb] - nt_[c]);
              a += -fout;
            }
            coef_[d][side][c] = a;
            diag += a;
          }
        }
        res_[c] = r;
        diag_[c] = diag;
      }
}

double SpalartAllmaras::implicit_update(const Grid& grid, const std::vector<double>& dt, const double* mask) {
  const Extent& e = grid.extent();
  std::vector<double>& delta = delta_;
  std::fill(delta.begin(), delta.end(), 0.0);
  auto fluid = [&](std::size_t c) { return !mask || mask[c] != 0.0; };
  auto inside = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < e.ni && j < e.nj && k < e.nk;
  };
  double norm2 = 0.0;
  std::size_t count = 0;
  // forward sweep
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t c = e.index(i, j, k);
        if (!fluid(c)) continue;
        const double vol = grid.volume(i, j, k);
        norm2 += (res_[c] / vol) * (res_[c] / vol);
        ++count;
        double rhs = res_[c];
        const int idx[3] = {i, j, k};
        for (int d = 0; d < 3; ++d) {
          if (e.n(d) == 1) continue;
          int nbi[3] = {idx[0], idx[1], idx[2]};
          --nbi[d];
          const std::size_t nb = c - e.stride(d);
          if (inside(nbi[0], nbi[1], nbi[2]) && fluid(nb)) rhs += coef_[d][0][c] * delta[nb];
        }
        delta[c] = rhs / (vol / dt[c] + diag_[c]);
      }
  // backward sweep
  for (int k = e.nk - 1; k >= 0; --k)
    for (int j = e.nj - 1; j >= 0; --j)
      for (int i = e.ni - 1; i >= 0; --i) {
        const std::size_t c = e.index(i, j, k);
        if (!fluid(c)) continue;
        const double vol = grid.volume(i, j, k);
        double up = 0.0;
        const int idx[3] = {i, j, k};
        for (int d = 0; d < 3; ++d) {
          if (e.n(d) == 1) continue;
          int nbi[3] = {idx[0], idx[1], idx[2]};
          ++nbi[d];
          const std::size_t nb = c + e.stride(d);
          if (inside(nbi[0], nbi[1], nbi[2]) && fluid(nb)) up += coef_[d][1][c] * delta[nb];
        }
        delta[c] += up / (vol / dt[c] + diag_[c]);
      }
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t c = e.index(i, j, k);
        if (fluid(c)) nt_[c] += delta[c];
      }
  return count ? std::sqrt(norm2 / double(count)) : 0.0;
}

void SpalartAllmaras::explicit_update(const Grid& grid, double dt, const double* mask) {
  const Extent& e = grid.extent();
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t c = e.index(i, j, k);
        if (mask && mask[c] == 0.0) continue;
        nt_[c] += dt * (res_[c] / grid.volume(i, j, k)) / (1.0 + dt * src_diag_[c]);
      }
}

std::size_t SpalartAllmaras::memory_bytes() const {
  std::size_t b = (d_.size() + nt_.size() + res_.size() + diag_.size() + src_diag_.size() + delta_.size()) *
                  sizeof(double);
  for (const auto& dd : coef_)
    for (const auto& c : dd) b += c.size() * sizeof(double);
  return b + grad_.bytes();
}

}  // namespace beamride::cfd
