// Cut-cell (embedded-boundary) walls on a block with a uniform lattice (docs/cfd.md, "Cut-cell walls").
//
// Selecting them (the default stays the staircase of immersed.hpp):
//
//   SolverOptions o;  o.walls = WallModel::cut_cell;   Solver s(grid, o, bcs);  s.set_body(shape);
//   // or, whatever the options say:                   s.set_body(shape, WallModel::cut_cell);
//
// 3-D Cartesian blocks, 2-D blocks (one cell in z: the shape is sampled in the plane z = centre) and
// axisymmetric (x, r) blocks. Not with viscous flow (Solver::set_body refuses). A cell whose fluid
// falls in two or more disjoint parts (a wall thinner than the cell, a knife edge) keeps its largest
// part and covers the others (made solid, their sub-faces closed on both sides) when they hold at
// most kMaxCoveredFraction of the cell; above that the solver refuses it, naming the cell.
//
// Geometry, from the signed distance phi: per cell the fluid volume fraction kappa (axisymmetric:
// r-weighted), per face the open aperture alpha (axisymmetric: x-faces r-weighted, r-faces length
// fractions), both by m x m (x m) sub-cells with the linear-phi estimate of each sub-cell's fraction;
// per cut cell the wall's area vector A_w n_w (n_w into the fluid) from the divergence theorem,
//   A_w n_w = sum_d (alpha_{d,hi} A_{d,hi} - alpha_{d,lo} A_{d,lo}) e_d   (- A_m e_r, axisymmetric),
// so that the faces and the wall of every cell close exactly and a gas at rest stays at rest.
// Fluxes: the sweep's face fluxes times alpha; the wall flux of a cut cell is p* n_w A_w (momentum)
// and p* V_wall . n_w A_w (energy), p* the exact reflective Riemann pressure of the cell state.
// Small cells: state redistribution (Berger & Giuliani, J. Comput. Phys. 428, 109820, 2021), with
// limited slopes (SolverOptions::redistribution; or piecewise constant; or weighted, Giuliani et al.
// 2022), after every stage: conservative to round-off, no smaller time step.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/cfd/field.hpp"
#include "core/cfd/grid.hpp"

namespace beamride::cfd {

struct SolidShape;

enum class WallModel { staircase, cut_cell };
// State redistribution of the small cells: the neighbourhood averages as they are, or with their
// limited least-squares slopes (Berger & Giuliani 2021, Sec. 3.2). The slopes are limited
// (Barth-Jespersen) to the range of the stencil's values (`linear`, the default), or to that range
// widened to the neighbourhood's linear state at the small cell's wall point (`linear_wall_bounds`:
// more accurate on the supersonic vortex, since the stencil has no values beyond the wall and its
// range alone clips every wall-normal gradient, but it drives the coupled pulse to a negative
// pressure at 48 cells per radius). `weighted` is the weighted state redistribution of Giuliani,
// Almgren, Bell, Berger, Henry de Frahan & Rangarajan (J. Comput. Phys. 464, 111305, 2022) with the
// stencil-bounded slopes of `linear`: a small cell's neighbours enter its neighbourhood with the weight
// (1/2 - kappa) V / (their fluid volume), so that the neighbourhood holds half a cell, and they keep the
// rest of their own state (the weights shut off continuously as kappa rises to 1/2). docs/cfd.md,
// "Cut-cell walls".
enum class Redistribution { piecewise_constant, linear, linear_wall_bounds, weighted };
// The names of the case files' `redistribution` (the enumerators' names), in declaration order.
inline const std::array<const char*, 4>& redistribution_names() {
  static const std::array<const char*, 4> names{"piecewise_constant", "linear", "linear_wall_bounds",
                                                "weighted"};
  return names;
}
inline const char* to_string(Redistribution r) {
  return redistribution_names()[std::size_t(r)];
}
// Throws std::invalid_argument for another name.
Redistribution parse_redistribution(const std::string& name);

// One cut cell: a fluid cell (kappa > 0) with a wall in it.
struct CutCell {
  std::size_t cell;     // Extent::index
  Vec3 wall;            // A_w n_w / V: the wall's area vector per unit (full) cell volume, into the fluid
  Vec3 centroid;        // the surface point closest to the cell centre (wall velocity, moments)
  Vec3 fluid_centroid;  // centroid of the cell's fluid (axisymmetric: of its volume)
  double meridional;    // axisymmetric: fluid fraction of the meridional area (scales the geometric
                        // source); 1 elsewhere
};

// The wall of a cut cell that holds a sharp edge (two facets whose normals oppose along x, as where a
// mirror meets a forebody in a lip): the wall vector split in its two facets, wall[0] + wall[1] =
// CutCell::wall exactly, each with its own point, so that each facet feels its own side's pressure.
struct EdgeWall {
  std::uint32_t cut;  // index into CutCellGeometry::cells()
  Vec3 wall[2];       // per unit (full) cell volume, into the fluid
  Vec3 point[2];      // the facets' centroids
};

class CutCellGeometry {
 public:
  // The largest fluid volume (fraction of the cell's volume, axisymmetric: r-weighted) that covering
  // the minor parts of a split cell may make solid (docs/cfd.md, "Cut-cell walls", thin walls).
  static constexpr double kMaxCoveredFraction = 0.25;

  // m sub-cells per active direction (m >= 2).
  CutCellGeometry(const Grid& grid, const SolidShape& shape, int m = 8,
                  Redistribution redistribution = Redistribution::linear);

  // Per cell (ghosts included): fluid fraction, 1/kappa (0 in covered cells), centre distance.
  const std::vector<double>& kappa() const { return kappa_; }
  const std::vector<double>& inv_kappa() const { return inv_kappa_; }
  const std::vector<double>& center_distance() const { return phi_; }
  // Aperture of the lower face of each cell in direction d (the faces the sweep computes; 1 elsewhere).
  const double* aperture(int d) const { return alpha_[d].data(); }
  // Per row of the block (ghost rows included, r = (k + ng) sj + j + ng = linear index / si): whether
  // some face of the row in direction d has an aperture other than 1, whether some cell has kappa != 1.
  bool row_has_apertures(int d, std::size_t r) const { return row_alpha_[d][r] != 0; }
  bool row_has_fractions(std::size_t r) const { return row_kappa_[r] != 0; }
  // The interior cut cells in index order, and per interior row (j, k) the range of its cut cells:
  // [row_start[r], row_start[r + 1]) with r = k nj + j.
  const std::vector<CutCell>& cells() const { return cut_; }
  const std::vector<std::uint32_t>& row_start() const { return row_start_; }
  // The cut cells with a sharp edge (EdgeWall), and per cut cell its index there (-1: none).
  const std::vector<EdgeWall>& edge_walls() const { return edge_; }
  const std::vector<std::int32_t>& edge_index() const { return edge_index_; }
  // Per cut cell, which of its 3^d neighbours hold gas on its side of the wall: bit
  // (dk + 1) 9 + (dj + 1) 3 + (di + 1) set where the neighbour at (di, dj, dk) is a fluid cell reached
  // from the cut cell through open faces, one axis at a time in some order, every cell on the way a
  // fluid cell inside the block (the ghost layers' faces carry no apertures, so only the last step may
  // cross the block's side). A neighbour behind a wall thinner than the 3^d block (a closed face
  // between two fluid cells: a thin plate, a covered cell's closed faces beside a knife edge) is not:
  // its gas is on the wall's other side. The wall pressure's stencil (docs/cfd.md, "Cut-cell walls").
  const std::vector<std::uint32_t>& same_side() const { return same_side_; }
  static constexpr int neighbour_bit(int di, int dj, int dk) { return (dk + 1) * 9 + (dj + 1) * 3 + di + 1; }
  // Centroid of the fluid of cell c (its centre unless it is a cut cell), any cell of the block.
  Vec3 fluid_centroid(std::size_t c, const Vec3& center) const {
    const std::int32_t q = cut_index_[c];
    return q < 0 ? center : cut_[std::size_t(q)].fluid_centroid;
  }
  // Interior cells whose fluid sub-cells form two or more disjoint parts (a wall thinner than the
  // cell): the covered ones and the refused ones, in index order.
  std::size_t thin_cells() const { return thin_.size(); }
  const std::vector<std::size_t>& thin() const { return thin_; }
  // Thin cells whose minor parts were covered (kappa, fluid centroid, meridional fraction and the
  // apertures of their faces from the largest part only), the fluid volume covered in all of them
  // (m^3; axisymmetric: per radian) and the largest covered fraction of one cell's volume.
  std::size_t covered_cells() const { return covered_.size(); }
  const std::vector<std::size_t>& covered() const { return covered_; }
  const std::vector<double>& covered_fractions() const { return covered_fraction_; }  // per covered()
  double covered_volume() const { return covered_volume_; }
  double max_covered_fraction() const { return max_covered_fraction_; }
  // Thin cells whose minor parts hold more than kMaxCoveredFraction of the cell: left as sampled
  // (two parts in one control volume); Solver::set_body refuses a body with any.
  std::size_t refused_cells() const { return refused_.size(); }
  const std::vector<std::size_t>& refused() const { return refused_; }
  std::size_t small_cells() const { return small_.size(); }  // kappa < 1/2
  double min_kappa() const { return min_kappa_; }

  // State redistribution of the conserved field u over the small cells' neighbourhoods.
  void redistribute(Field& u) const;
  // What redistribution computes for some of its touched cells alone: the neighbourhoods holding them
  // (their slopes), the neighbourhoods those slopes read (their averages), and the cells.
  struct RedistributionPart {
    std::vector<std::uint32_t> means, slopes, cells;  // neighbourhoods, neighbourhoods, touched indices
  };
  // The part that sets `cells` (block cell indices, each in touched_cells()); throws
  // std::invalid_argument for a cell redistribution does not touch.
  RedistributionPart redistribution_part(const std::vector<std::size_t>& cells) const;
  // Redistribution of those cells only: each gets the value the whole redistribute gives it, bit for
  // bit (the same operations on the same values); the other touched cells are left as they are. A
  // forest's cut-cell window redistributes the cells of its own patch (docs/cfd.md, "Adaptive
  // refinement").
  void redistribute(Field& u, const RedistributionPart& part) const;
  // Per cell: 1 if redistribution may change it (its positivity is checked after redistribution).
  const std::vector<std::uint8_t>& touched() const { return touched_mask_; }
  const std::vector<std::size_t>& touched_cells() const { return touched_; }
  // Fluid volume of cell c: kappa V (axisymmetric: per radian).
  double fluid_volume(std::size_t c) const { return kappa_[c] * volume_[c]; }
  std::size_t memory_bytes() const;

 private:
  void build_neighbourhoods(const Grid& grid);
  void build_same_side(const Grid& grid);
  template <bool weighted>
  void redistribute_with(Field& u, const RedistributionPart* part) const;
  Redistribution redistribution_;
  std::vector<double> kappa_, inv_kappa_, phi_, volume_;
  std::array<std::vector<double>, 3> alpha_;
  std::array<std::vector<std::uint8_t>, 3> row_alpha_;
  std::vector<std::uint8_t> row_kappa_;
  std::vector<CutCell> cut_;
  std::vector<EdgeWall> edge_;
  std::vector<std::int32_t> edge_index_;
  std::vector<std::uint32_t> same_side_;
  std::vector<std::uint32_t> row_start_;
  std::vector<std::int32_t> cut_index_;
  std::vector<std::size_t> thin_, covered_, refused_;
  std::vector<double> covered_fraction_;
  double covered_volume_ = 0.0, max_covered_fraction_ = 0.0;
  double min_kappa_ = 1.0;
  // redistribution: small cells' neighbourhoods (CSR), and per touched cell its overlap count and
  // the neighbourhoods holding it (CSR)
  std::vector<std::size_t> small_;
  std::vector<std::uint32_t> nb_start_;
  std::vector<std::size_t> nb_;
  std::vector<std::size_t> touched_;
  std::vector<std::uint8_t> touched_mask_;
  std::vector<std::uint32_t> holder_start_, holder_;
  std::vector<double> overlap_;  // per touched cell: number of neighbourhoods holding it (own incl.)
  // The weights of each cell's share in the neighbourhoods, times its overlap count N: per entry of
  // nb_ (and of holder_, the same pairs in the holders' order) and per touched cell for its own state
  // (cells of kappa >= 1/2). All 1 but with Redistribution::weighted (build_neighbourhoods).
  std::vector<double> nb_weight_, holder_weight_, own_weight_;
  mutable std::vector<double> qhat_, grad_;
  // linear redistribution: centroids of the touched cells and of the neighbourhoods, and per
  // neighbourhood its least-squares stencil (value of a neighbour's neighbourhood or cell, weight
  // vector M^-1 dx)
  struct StencilEntry {
    std::int32_t hood;  // >= 0: that neighbourhood's average; -1: the cell's own value
    std::size_t cell;
    Vec3 weight;
  };
  std::vector<Vec3> touched_centroid_, hood_centroid_;
  std::vector<Vec3> small_wall_point_;  // per small cell: its wall point (CutCell::centroid)
  std::vector<std::uint32_t> stencil_start_;
  std::vector<StencilEntry> stencil_;
};

}  // namespace beamride::cfd
