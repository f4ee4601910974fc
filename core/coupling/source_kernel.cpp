#include "core/coupling/source_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace beamride::coupling {

double kernel_sigma(double width_m) {
  return width_m / (2.0 * std::sqrt(2.0 * std::numbers::ln2));
}

double bessel_i0_scaled(double z) {
  if (z < 50.0) {  // sum of (z²/4)^k / (k!)², positive terms
    const double q = 0.25 * z * z;
    double term = 1.0, sum = 1.0;
    for (int k = 1; k < 500 && term > 1e-17 * sum; ++k) {
      term *= q / (double(k) * k);
      sum += term;
    }
    return sum * std::exp(-z);
  }
  // e^(-z) I0(z) ~ (2πz)^(-1/2) Σ a_k z^-k, a_k = a_(k-1) (2k-1)² / (8k)
  double term = 1.0, sum = 1.0;
  for (int k = 1; k < 40; ++k) {
    const double next = term * (2.0 * k - 1.0) * (2.0 * k - 1.0) / (8.0 * k * z);
    if (next < 1e-17 * sum || next > term) break;
    term = next;
    sum += term;
  }
  return sum / std::sqrt(2.0 * std::numbers::pi * z);
}

double kernel_profile(double t, double sigma) {
  const double c = 4.0 * sigma;
  if (!(std::fabs(t) < c)) return 0.0;
  // exp(-v) minus its second-order Taylor polynomial about the cutoff's v0 = c² / 2σ² = 8
  const double v = 0.5 * t * t / (sigma * sigma), dv = v - 8.0;
  return std::exp(-v) - std::exp(-8.0) * (1.0 - dv + 0.5 * dv * dv);
}

namespace {

// A lattice of quadrature nodes over a box of cells: per axis the first cell c0, the cell count and
// the node count n per cell (1 for the axisymmetric block's azimuth).
struct Lattice {
  int c0[3] = {0, 0, 0}, cells[3] = {1, 1, 1}, per[3] = {1, 1, 1};
  int nodes(int d) const { return cells[d] * per[d]; }
  std::size_t size() const { return std::size_t(nodes(0)) * nodes(1) * nodes(2); }
  std::size_t at(int a, int b, int c) const { return (std::size_t(c) * nodes(1) + b) * nodes(0) + a; }
};

// out[b] = Σ_a weight(a, b) in[a] along one axis of every line of the lattice, |a - b| <= taps, with
// weight(a, b) = w[a * (2 taps + 1) + (b - a + taps)].
void apply_axis(std::vector<double>& f, const Lattice& L, int axis, int taps, const std::vector<double>& w) {
  const int n = L.nodes(axis);
  const int o1 = axis == 0 ? 1 : 0, o2 = axis == 2 ? 1 : 2;
  const int span = 2 * taps + 1;
  std::vector<double> in(std::size_t(n), 0.0), out(std::size_t(n), 0.0);
  for (int v = 0; v < L.nodes(o2); ++v)
    for (int u = 0; u < L.nodes(o1); ++u) {
      auto idx = [&](int m) {
        int c[3];
        c[axis] = m, c[o1] = u, c[o2] = v;
        return L.at(c[0], c[1], c[2]);
      };
      bool any = false;
      for (int m = 0; m < n; ++m) any |= (in[std::size_t(m)] = f[idx(m)]) != 0.0;
      if (!any) continue;
      std::fill(out.begin(), out.end(), 0.0);
      for (int a = 0; a < n; ++a) {
        const double x = in[std::size_t(a)];
        if (x == 0.0) continue;
        const double* wa = &w[std::size_t(a) * span];
        const int lo = std::max(0, a - taps), hi = std::min(n - 1, a + taps);
        for (int b = lo; b <= hi; ++b) out[std::size_t(b)] += wa[b - a + taps] * x;
      }
      for (int m = 0; m < n; ++m) f[idx(m)] = out[std::size_t(m)];
    }
}

}  // namespace

KernelDeposit deposit_with_kernel(const KernelBlock& block, const std::vector<KernelPoint>& points,
                                  double width_m) {
  if (!(width_m > 0.0) || !std::isfinite(width_m))
    throw std::invalid_argument("source_width_m: must be positive and finite");
  if (!block.grid || !block.grid->has_lattice())
    throw std::invalid_argument("deposit_with_kernel: needs a block with a uniform lattice");
  const cfd::Grid& g = *block.grid;
  const cfd::Extent& e = g.extent();
  const bool axisym = g.is_axisymmetric();
  const bool mirror = block.mirror_z && !axisym;
  const int dims = axisym ? 2 : 3;
  const double h = g.spacing(0);
  for (int d = 1; d < dims; ++d)
    if (std::fabs(g.spacing(d) - h) > 1e-9 * h)
      throw std::invalid_argument("deposit_with_kernel: needs cubic cells");
  const double sigma = kernel_sigma(width_m), cut = 4.0 * sigma;
  const int n = std::clamp(int(std::ceil(3.0 * h / sigma)), 2, 64);
  const double s = h / n;
  const cfd::Vec3 o = g.origin();

  KernelDeposit res;
  res.nodes_per_cell = n;
  res.energy_J.assign(e.cells_with_ghosts(), 0.0);
  double total = 0.0;
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (const KernelPoint& p : points) {
    if (!(p.energy_J >= 0.0) || !std::isfinite(p.energy_J) || !std::isfinite(p.position[0]) ||
        !std::isfinite(p.position[1]) || !std::isfinite(p.position[2]))
      throw std::invalid_argument("deposit_with_kernel: a point with a negative or non-finite value");
    if (p.energy_J == 0.0) continue;
    total += p.energy_J;
    for (int d = 0; d < dims; ++d)
      lo[d] = std::min(lo[d], p.position[d]), hi[d] = std::max(hi[d], p.position[d]);
  }
  if (total == 0.0) return res;

  // The lattice: the cells within the cutoff of the points (with the mirror image below z = 0).
  Lattice L;
  const int count[3] = {e.ni, e.nj, e.nk};
  for (int d = 0; d < dims; ++d) {
    const int first_cell = mirror && d == 2 ? -e.nk : 0;
    const int a = std::clamp(int(std::floor((lo[d] - cut - o[d]) / h)), first_cell, count[d] - 1);
    const int b = std::clamp(int(std::floor((hi[d] + cut - o[d]) / h)), first_cell, count[d] - 1);
    L.c0[d] = a, L.cells[d] = b - a + 1, L.per[d] = n;
  }
  const std::size_t size = L.size();
  auto node_pos = [&](int a, int b, int c) {
    return cfd::Vec3{o[0] + L.c0[0] * h + (a + 0.5) * s, o[1] + L.c0[1] * h + (b + 0.5) * s,
                     dims == 3 ? o[2] + L.c0[2] * h + (c + 0.5) * s : g.center(0, 0, 0)[2]};
  };
  // the cell of the block holding a lattice cell (its mirror image for k < 0)
  auto cell_index = [&](int i, int j, int k) { return e.index(i, j, k < 0 ? -1 - k : k); };

  // W: the gas volume weight of each node (its volume up to a constant: r on an axisymmetric block)
  std::vector<double> W(size, 0.0), vol(size, 0.0);
  const double half_diagonal = 0.5 * h * std::sqrt(double(dims));
  for (int ck = 0; ck < L.cells[2]; ++ck)
    for (int cj = 0; cj < L.cells[1]; ++cj)
      for (int ci = 0; ci < L.cells[0]; ++ci) {
        const int i = L.c0[0] + ci, j = L.c0[1] + cj, k = L.c0[2] + ck;
        const std::size_t c = cell_index(i, j, k);
        const bool fluid = block.fluid.empty() || block.fluid[c] != 0.0;
        bool cut_cell = false;
        if (fluid && block.distance) {
          cfd::Vec3 x = g.center(i, j, k < 0 ? -1 - k : k);
          cut_cell = std::fabs(block.distance(x)) < half_diagonal;
        }
        double all = 0.0, gas = 0.0;  // the cell's node weights, and those of its gas nodes
        for (int nc = 0; nc < L.per[2]; ++nc)
          for (int nb = 0; nb < n; ++nb)
            for (int na = 0; na < n; ++na) {
              const int a = ci * n + na, b = cj * n + nb, cc = ck * L.per[2] + nc;
              const cfd::Vec3 x = node_pos(a, b, cc);
              const double v = axisym ? x[1] : 1.0;
              const std::size_t q = L.at(a, b, cc);
              vol[q] = v;
              all += v;
              if (!fluid) continue;
              if (cut_cell && !(block.distance(cfd::Vec3{x[0], x[1], std::fabs(x[2])}) > 0.0)) continue;
              W[q] = v;
              gas += v;
            }
        if (block.kappa.empty() || !fluid) continue;
        // cut-cell walls: the cell's nodes weigh its fluid volume, kappa times the cell's
        const double kappa = block.kappa[c];
        const double scale = gas > 0.0 ? kappa * all / gas : 0.0;
        for (int nc = 0; nc < L.per[2]; ++nc)
          for (int nb = 0; nb < n; ++nb)
            for (int na = 0; na < n; ++na) {
              const std::size_t q = L.at(ci * n + na, cj * n + nb, ck * L.per[2] + nc);
              W[q] = gas > 0.0 ? scale * W[q] : kappa * vol[q];
            }
      }

  // S: the points on the nodes by linear weights (an index outside the lattice is clamped into it:
  // on an axisymmetric block the node below the first radius is the first node's mirror image)
  std::vector<double> S(size, 0.0);
  for (const KernelPoint& p : points) {
    if (p.energy_J == 0.0) continue;
    int i0[3] = {0, 0, 0};
    double f[3] = {0, 0, 0};
    for (int d = 0; d < dims; ++d) {
      const double u = (p.position[d] - o[d] - L.c0[d] * h) / s - 0.5;
      i0[d] = int(std::floor(u));
      f[d] = u - i0[d];
    }
    for (int dc = 0; dc < (dims == 3 ? 2 : 1); ++dc)
      for (int db = 0; db < 2; ++db)
        for (int da = 0; da < 2; ++da) {
          const double w =
              (da ? f[0] : 1 - f[0]) * (db ? f[1] : 1 - f[1]) * (dims == 3 ? (dc ? f[2] : 1 - f[2]) : 1.0);
          if (w == 0.0) continue;
          const int a = std::clamp(i0[0] + da, 0, L.nodes(0) - 1),
                    b = std::clamp(i0[1] + db, 0, L.nodes(1) - 1),
                    c = dims == 3 ? std::clamp(i0[2] + dc, 0, L.nodes(2) - 1) : 0;
          S[L.at(a, b, c)] += w * p.energy_J;
        }
  }

  // The kernel's weights along each axis, node to node.
  const int taps = int(std::floor(cut / s));
  const int span = 2 * taps + 1;
  std::vector<std::vector<double>> weights(3);
  for (int d = 0; d < dims; ++d) {
    std::vector<double>& w = weights[std::size_t(d)];
    w.assign(std::size_t(L.nodes(d)) * span, 0.0);
    for (int a = 0; a < L.nodes(d); ++a)
      for (int m = -taps; m <= taps; ++m) {
        double k = kernel_profile(m * s, sigma);
        if (axisym && d == 1) {  // the ring's azimuthal mean
          const double ra = o[1] + L.c0[1] * h + (a + 0.5) * s, rb = ra + m * s;
          if (rb <= 0.0) continue;
          k *= bessel_i0_scaled(ra * rb / (sigma * sigma));
        }
        w[std::size_t(a) * span + std::size_t(m + taps)] = k;
      }
  }
  auto convolve = [&](std::vector<double>& f) {
    for (int d = 0; d < dims; ++d) apply_axis(f, L, d, taps, weights[std::size_t(d)]);
  };

  // N = K W: each node's kernel integrated over the gas; T = S / N; E = K T.
  std::vector<double> N = W;
  convolve(N);
  for (std::size_t q = 0; q < size; ++q) {
    if (S[q] == 0.0) continue;
    if (!(N[q] > 0.0))
      throw std::invalid_argument(
          "the deposited energy lies in the solid: no gas within the source kernel's reach (source_width_m "
          "larger, or a finer resolution)");
    S[q] /= N[q];
  }
  convolve(S);

  // The cells' energy: the gas nodes' W E; the solids' share of the kernels: their (vol - W) E.
  for (int ck = 0; ck < L.cells[2]; ++ck) {
    const int k = L.c0[2] + ck;
    if (k < 0) continue;  // the mirror image's half
    for (int cj = 0; cj < L.cells[1]; ++cj)
      for (int ci = 0; ci < L.cells[0]; ++ci) {
        double sum = 0.0, solid = 0.0;
        for (int nc = 0; nc < L.per[2]; ++nc)
          for (int nb = 0; nb < n; ++nb)
            for (int na = 0; na < n; ++na) {
              const std::size_t q = L.at(ci * n + na, cj * n + nb, ck * L.per[2] + nc);
              sum += W[q] * S[q];
              solid += (vol[q] - W[q]) * S[q];
            }
        res.energy_J[e.index(L.c0[0] + ci, L.c0[1] + cj, k)] = sum;
        res.deposited_J += sum;
        res.in_solid_J += solid;
      }
  }
  return res;
}

}  // namespace beamride::coupling
