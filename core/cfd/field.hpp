// Cell arrays of a structured block with ghost layers: u(n, k, j, i), i fastest (Athena++ layout).
#pragma once

#include <cstddef>
#include <vector>

namespace beamride::cfd {

// Index space of a block: interior cells 0..n-1 in each direction, ghosts -ng..-1 and n..n+ng-1.
struct Extent {
  int ni = 1, nj = 1, nk = 1;  // interior cells
  int ng = 2;                  // ghost layers on every side
  int si() const { return ni + 2 * ng; }
  int sj() const { return nj + 2 * ng; }
  int sk() const { return nk + 2 * ng; }
  std::size_t cells_with_ghosts() const { return std::size_t(si()) * sj() * sk(); }
  std::size_t interior_cells() const { return std::size_t(ni) * nj * nk; }
  // Linear index of cell (i, j, k); ghosts included (i may be negative).
  std::size_t index(int i, int j, int k) const {
    return (std::size_t(k + ng) * sj() + std::size_t(j + ng)) * si() + std::size_t(i + ng);
  }
  std::ptrdiff_t stride(int dir) const {
    return dir == 0 ? 1 : dir == 1 ? std::ptrdiff_t(si()) : std::ptrdiff_t(si()) * sj();
  }
  int n(int dir) const { return dir == 0 ? ni : dir == 1 ? nj : nk; }
};

// nvar arrays of one value per cell (ghosts included), owned here, one contiguous std::vector.
class Field {
 public:
  Field() = default;
  Field(const Extent& e, int nvar, double fill = 0.0)
      : extent_(e), nvar_(nvar), plane_(e.cells_with_ghosts()), data_(plane_ * nvar, fill) {}
  double* var(int n) { return data_.data() + plane_ * n; }
  const double* var(int n) const { return data_.data() + plane_ * n; }
  double& operator()(int n, int i, int j, int k) { return data_[plane_ * n + extent_.index(i, j, k)]; }
  double operator()(int n, int i, int j, int k) const { return data_[plane_ * n + extent_.index(i, j, k)]; }
  const Extent& extent() const { return extent_; }
  int nvar() const { return nvar_; }
  std::size_t bytes() const { return data_.size() * sizeof(double); }
  std::vector<double>& raw() { return data_; }
  const std::vector<double>& raw() const { return data_; }

 private:
  Extent extent_;
  int nvar_ = 0;
  std::size_t plane_ = 0;
  std::vector<double> data_;
};

}  // namespace beamride::cfd
