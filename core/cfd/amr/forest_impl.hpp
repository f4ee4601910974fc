// The forest of patches, written once for both dimensions in p4est's names: forest2.cpp includes it as
// is (quadtrees), forest3.cpp after p4est_to_p8est.h (octrees), the usual p4est idiom. See
// amr_solver.hpp and docs/cfd.md, "Adaptive refinement".
//
// A patch stores the conserved state u and the primitives w on the uniform block's Extent (n^d cells,
// two ghost layers; 2-D: nk = 1), and u0, the step's start, without ghosts. A stage: primitives of the
// interiors and the box sides' face ghosts; same-level copies and fine-to-coarse averages from face
// neighbours; then, coarsest level first, coarse-to-fine prolongation (which reads the coarse patch's
// face ghosts, final by then); at a step's first stage the shock flags of AUSM-DV's fix (detect_shocks);
// then one pass per patch (sweep: fluxes, refluxing, update), the patches no finer one borders first. Each
// step is a parallel loop over patches (OpenMP). The row sweeps read only face ghosts: x-rows the x-ghosts of
// interior rows, y-rows the y-ghosts, so edge and corner ghosts are never filled.
//
// On several ranks (MPI_COMM_WORLD) the forest is p4est's partition: each rank steps its leaves, and the
// face neighbours another rank owns are ghost patches, copies received each stage through p4est's ghost
// layer (its mirrors and ghosts, point to point): the interiors before the ghost fill, each level's
// primitives with their face ghosts before the finer level's prolongation, and after each sweep group
// the kept fine-face fluxes a coarse neighbour refluxes. The ghost fill and the sweep then read a ghost
// patch as a local one, so the arithmetic and the result are those of one process bit for bit. Errors
// are agreed on collectively once a step (the earliest phase's lowest rank's, as one process's). With a
// body the ghost layer holds every patch a window reads (window_layers) and the windows' reads travel
// too (body_ghosts, redistribute; the wall load: step_load).
#include <mpi.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/cfd/amr/amr_forest.hpp"
#include "core/cfd/cut_wall.hpp"
#include "core/cfd/flux/flux.hpp"
#include "core/cfd/flux/shock_fix.hpp"
#include "core/cfd/immersed.hpp"
#include "core/cfd/reconstruct/reconstruct.hpp"
#include "core/cfd/row.hpp"
#include "core/cfd/sweep_scratch.hpp"

namespace beamride::cfd {
namespace {

constexpr int kDim = P4EST_DIM;
constexpr int kFaces = P4EST_FACES;
constexpr int kHalf = P4EST_HALF;
constexpr int kChildren = P4EST_CHILDREN;
constexpr int kSameSize = kFaces * kHalf;  // quad_to_face values below this: one same-size neighbour

double minmod(double a, double b) {
  return a * b <= 0.0 ? 0.0 : (std::fabs(a) < std::fabs(b) ? a : b);
}

// Pairwise sum of 2^m values (exact for equal values: a uniform state stays uniform bit for bit).
double pairwise_sum(double* v, int count) {
  for (int w = count; w > 1; w /= 2)
    for (int i = 0; i < w / 2; ++i) v[i] = v[2 * i] + v[2 * i + 1];
  return v[0];
}

struct Patch;

// Cut-cell walls on the forest (docs/cfd.md, "Adaptive refinement", cut-cell walls): a patch near the
// body holds the uniform block's geometry (ImmersedBoundary with cut cells: fractions, apertures, wall
// vectors, image points of the covered cells, redistribution neighbourhoods). Its fixed part over the
// patch's own cells (kappa, the fluid mask, the apertures of its faces, which cells redistribution may
// change) comes from a window of the whole patch grown by kWindow cells, built once. The stage's part
// (the window's gathered state, the image states, the redistribution, the wall faces) runs on a window
// about the patch's cells that read the state through the geometry: its cut cells, its covered cells
// with an image point and its cells redistribution may change, whose box is grown by kWindow cells
// (not beyond a box side, where the window's side is the box's and its ghost layers take the box's
// conditions, as the block's). The other cells of the patch read no geometry at a stage but their
// fixed fractions and apertures (a solid cell keeps its state, a partial face scales its flux), which
// the sweep applies as the block's. The window's values come from the patches at the body's level that
// hold them, so its geometry, image states and redistribution over the cells that read are those of
// the uniform block over the same cells if nothing those cells read lies within the window's last
// cells, where the window's geometry differs from the block's (neighbourhoods clipped at its side,
// faces beside covered cells left open). What a cell c that reads reads, in cells of the body's level
// per direction (a cut cell's centre within sqrt(d)/2 of the surface, a small cell a cut cell of
// kappa < 1/2):
//  - redistribution: a cell c takes the averages of the neighbourhoods that hold it, those of small
//    cells s within 2 of c; each average reads the cells of its neighbourhood (within 2 of s: 4 of c)
//    weighted by their overlap counts, the number of neighbourhoods holding them (small cells within 2
//    of those: 6 of c), whose extent to 5^d (a neighbourhood short of half a cell of fluid) depends on
//    every cell within 2 of them: 8 of c; the linear slopes read the averages of the small cells in the
//    3^d block of s (3 of c), whose cells' overlap counts depend on cells 9 from c;
//  - image points: a covered cell within 2 of the fluid has its image at twice its depth (at most
//    2 + sqrt(d)/2 cells) across the surface, pushed out by half a cell up to three times when its
//    stencil finds no fluid, and its trilinear donors one cell beyond: under 9 cells;
//  - the wall pressure: the 3^d block of the cut cell (1); the sweep: two face ghosts (2).
// Hence kWindow = 9, measured from the cells that read, so that their box grown by 9 holds all of it
// (build_window checks that the trimmed window finds the whole one's cells that read). The window's
// cells more than kWindow cells per direction from every cell that reads (fed: no) feed nothing the
// patch keeps: those outside the body's tag hold a placeholder state. The cells that read lie within
// kGeometryReach cells of the surface on either side (near cells: a cut or small cell's neighbourhood
// reaches under 5 cells from it, sqrt(d)/2 + 2 sqrt(d); a covered cell with an image point lies under
// 2 + sqrt(d)/2 cells deep), and the body's tag (body_tagged) holds every
// box within kWindow cells per direction of a near cell, refined to max_level and never coarsened, so
// every fed window cell lies in a patch at max_level and no coarse-fine face lies within their reach.
// set_body checks both (the fed cells in pinned patches at max_level, the image donors inside the
// window).
constexpr int kWindow = 9;
constexpr double kGeometryReach = 5.0;

struct CutWindow {
  Grid grid;  // the window: the near cells' bounding box grown by kWindow (clipped to the box)
  Boundaries bc;
  // the window's sides on the box's (the others are placeholders), and whether its ghosts were filled
  // once on every side (body_ghosts)
  GhostSides box_sides{};
  bool ghosts_filled = false;
  std::optional<ImmersedBoundary> body;  // the geometry over the window (none: the fixed part alone)
  int off[3] = {0, 0, 0};  // the window's index of the patch's cell (0, 0, 0) (negative: trimmed below)
  // per window interior cell (window order, i fastest): the patch that holds it and its index there
  // (none: a placeholder state, see kWindow), and whether it lies within kWindow cells per direction of
  // one of the patch's cells that read (fed: it must be gathered)
  std::vector<std::pair<Patch*, std::size_t>> src;
  std::vector<std::uint8_t> fed;
  std::vector<std::int64_t> global;  // per window interior cell: its global cell index at max_level
  Field w, u;                        // the window's primitives (with ghosts) and conserved values
  // the patch's cut cells (indices into the geometry's cells()), per patch row r = k n + j the range
  // [row_cut[r], row_cut[r + 1]); the patch's covered cells with an image point and the patch's cells
  // that redistribution may change, as (window index, patch index)
  std::vector<std::uint32_t> cut, row_cut;
  std::vector<std::pair<std::size_t, std::size_t>> image, touched;
  // what redistribution computes for the patch's touched cells alone (the others are not taken back)
  CutCellGeometry::RedistributionPart redistribution;
  std::vector<double> inv_kappa;        // per patch interior cell (patch rows without ghosts)
  std::vector<std::uint8_t> row_kappa;  // per patch row: some kappa != 1
  // the fixed geometry over the patch's own cells (from the whole window, build_window): per interior cell
  // kappa, the fluid mask and redistribution's touched flag (patch rows without ghosts); per cell of the
  // patch's extent (ghosts included) the aperture of its lower face along each direction, and per row of it
  // (linear index / si) whether some aperture differs from 1
  std::vector<double> kappa, fluid;
  std::vector<std::uint8_t> touched_at;
  std::array<std::vector<double>, 3> aperture;
  std::array<std::vector<std::uint8_t>, 3> row_aperture;
  ForceMoment load;           // the stage's wall load
  long small = 0, solid = 0;  // the patch's small cut cells and solid cells (its stats)
  bool trimmed = false;       // the near cells' box is short of the patch along some direction
  // wall parts (set_wall_parts): the (axial, transverse) parts of the geometry's cut cells' facets
  // (cut_wall_parts, tagged when first needed: windows are rebuilt where the forest moves them), and the
  // stage's wall load per part
  std::vector<std::uint8_t> cut_part;
  std::vector<ForceMoment> part_load;
};

// The face neighbours of a patch, listed once per regrid from the p4est mesh (collect): what fills its
// face ghosts, and the fine patches whose fluxes replace its own at coarse-fine faces.
struct Neighbour {
  int face;  // the face of this patch (same-level, restrict, prolong) or of the fine patch (reflux)
  Patch* patch;
};

struct Patch {
  int level = 0;
  Vec3 lo{0, 0, 0}, hi{0, 0, 0}, h{1, 1, 1};
  Grid grid;
  Boundaries bc;
  Field u, w;
  // the step's start: the interior only (no ghost layers, contiguous rows), kNumVars blocks of n^d
  std::vector<double> u0;
  // the fluxes through the faces where the neighbour is coarser (kNumVars blocks of n^(d-1) faces),
  // kept for the coarse patch's refluxing; empty on the other faces
  std::array<std::vector<double>, P4EST_FACES> fine_face;
  std::vector<Neighbour> same, restrict_from, prolong_from, reflux_from;
  double indicator = 0.0;
  bool ghosts_valid = false;  // u's face ghosts hold the last fill (regrid slopes)
  bool on_box = false;        // a side on the box's: its ghosts come from the boundary conditions
  bool box_side[3][2] = {{false, false}, {false, false}, {false, false}};
  std::vector<double> rc, rf;      // axisymmetric forests: ring and face radii of rows -2 .. n + 1
  bool pinned = false;             // at max_level near the body (its tag): never coarsened
  std::unique_ptr<CutWindow> cut;  // cut-cell walls: the geometry of its window (patches near the body)
  bool window_checked = false;     // build_window has decided on its window (new patches: not yet)
  // AUSM-DV's shock flags of the step (Forest::detect_shocks; bit d: a shock on a face in direction d),
  // on u's layout: the interior and the first layer of face ghosts hold them
  std::vector<std::uint8_t> shock;
};

// One thread's prolongation cache (Forest::prolong_ghosts).
struct ProlongCache {
  std::vector<double> values;
  std::vector<char> done;
};

// One thread's scratch for a patch pass (Forest::sweep): rows and planes of face states and fluxes,
// the refluxed face planes, reused patch after patch so that they stay in cache. Cache-line aligned:
// the row swaps write the struct itself.
struct alignas(64) PatchScratch {
  RowBuffer xlo, xhi, xflux, ylo, yhi, yhi_prev, yflux, yflux_prev, zlo, du;  // rows
  RowBuffer zhi_prev, zhi_cur, zflux_prev, zflux_cur;                         // planes of rows
  std::array<std::vector<double>, P4EST_FACES> reflux;  // per face: the refluxed plane (conserved order)
  std::array<bool, P4EST_FACES> refluxed{};
  ProlongCache prolong;
  std::vector<double> sound;  // the shock detection's sound speeds (cells with ghosts)
};

Patch*& patch_of(p4est_quadrant_t* q) {
  return *static_cast<Patch**>(q->p.user_data);
}

class Forest final : public AmrForest {
 public:
  Forest(const AmrOptions& amr, const SolverOptions& options, const Boundaries& boundaries, bool world)
      : amr_(amr), opt_(options), bnd_(boundaries), n_(amr.patch), axi_(amr.axisymmetric && kDim == 2) {
    if (world) {
      MPI_Comm_dup(MPI_COMM_WORLD, &comm_);
      PMPI_Comm_rank(comm_, &rank_);  // PMPI_: see amr_init_library
      MPI_Comm_size(comm_, &size_);
    }
    ext_.ni = ext_.nj = n_;
    ext_.nk = kDim == 3 ? n_ : 1;
    ext_.ng = 2;
    rk_ = rk_table(opt_.time);
    recon_ = reconstruction_row(opt_.reconstruction);
    flux_ = flux_row(opt_.flux);
    shock_fix_ = opt_.shock_fix && opt_.flux == Flux::ausmdv;  // the block's condition (2-D or 3-D here)
    for (int d = 0; d < 3; ++d)
      tree_len_[d] = (amr_.box[d][1] - amr_.box[d][0]) / (d < kDim ? amr_.trees[d] : 1);
#ifndef P4_TO_P8
    conn_ = p4est_connectivity_new_brick(amr_.trees[0], amr_.trees[1], 0, 0);
#else
    conn_ = p8est_connectivity_new_brick(amr_.trees[0], amr_.trees[1], amr_.trees[2], 0, 0, 0);
#endif
    p4est_ = p4est_new_ext(comm_, conn_, 0, amr_.min_level, 1, sizeof(Patch*), &init_cb, this);
    if (p4est_->mpirank != rank_)
      throw std::logic_error(
          "AMR: p4est's MPI_Comm_rank is not MPI's (a library exporting a stub of it is searched before "
          "libmpi: link libmpi first, as studies/CMakeLists.txt does for build/beamride)");
    for_each_quadrant([&](p4est_topidx_t t, p4est_quadrant_t* q) { patch_of(q) = make_patch(t, q); });
    collect();
  }

  ~Forest() override {
    for (Patch* p : leaves_) delete p;
    for (Patch* p : ghosts_) delete p;
    if (mesh_) p4est_mesh_destroy(mesh_);
    if (ghost_) p4est_ghost_destroy(ghost_);
    p4est_destroy(p4est_);
    p4est_connectivity_destroy(conn_);
    if (comm_ != MPI_COMM_SELF) MPI_Comm_free(&comm_);
  }

  void initialize(const std::function<Primitive(const Vec3&)>& state) override {
    state_ = state;
    for (Patch* p : leaves_) p->cut.reset();  // a body's windows: built again for the new forest
    windowed_.clear();
    windows_built_ = false;
    prims_fresh_ = false;
    for (Patch* p : leaves_) sample(*p, state);
    for (int l = amr_.min_level; l < amr_.max_level; ++l) {
      fill_ghosts();
      agree();
      for (Patch* p : leaves_) p->indicator = indicator(*p);
      const p4est_gloidx_t before = p4est_->global_num_quadrants;
      p4est_refine_ext(p4est_, 0, amr_.max_level, &refine_cb, &init_cb, &replace_cb);
      p4est_balance_ext(p4est_, P4EST_CONNECT_FACE, &init_cb, &replace_cb);
      partition();
      collect();
      for (Patch* p : leaves_) sample(*p, state);
      prims_fresh_ = false;
      if (p4est_->global_num_quadrants == before) break;
    }
    if (shape_) build_windows();
    if (parts_ > 0) tag_wall_parts();
    time_ = 0.0;
    steps_ = 0;
  }

  // The body: the forest adapted to its tag from initialize's state (sampled again), then each patch
  // near it given its window's geometry (build_windows).
  void set_body(const SolidShape& shape, const RigidMotion& motion) override {
    if (!state_) throw std::logic_error("AmrSolver::set_body: call initialize first");
    if (steps_ > 0) throw std::logic_error("AmrSolver::set_body: before the first step");
    if (!shape.distance) throw std::invalid_argument("AmrSolver::set_body: no signed distance");
    shape_ = shape;
    motion_ = motion;
    parts_ = 0;  // as the block's set_body: the parts are tagged again by set_wall_parts
    part_of_ = nullptr;
    step_part_loads_.clear();
    const std::function<Primitive(const Vec3&)> state = state_;
    try {
      initialize(state);
    } catch (...) {  // refused: the forest stays without a body (adapted and sampled again)
      shape_.reset();
      for (Patch* p : leaves_) p->cut.reset();
      windowed_.clear();
      windows_built_ = false;
      stats_.cut_cells = stats_.small_cells = stats_.solid_cells = stats_.cut_patches = 0;
      stats_.window_cells = stats_.trimmed_windows = 0;
      throw;
    }
  }
  void set_wall_motion(const RigidMotion& motion) override {
    if (!shape_) throw std::logic_error("AmrSolver::set_wall_motion: no body");
    motion_ = motion;
    for (const int q : windowed_)
      if (CutWindow& w = *leaves_[std::size_t(q)]->cut; w.body) w.body->set_motion(motion);
  }
  ForceMoment wall_load() const override {
    return step_load_;
  }
  bool has_body() const override {
    return shape_.has_value();
  }
  const RigidMotion& wall_motion() const override {
    return motion_;
  }

  // Wall parts: each window tags its geometry's cut cells as the block does (cut_wall_parts); a patch
  // counts only its own cut cells (CutWindow::cut), so each cut cell's load is counted once.
  void set_wall_parts(int parts, const std::function<WallPart(const Vec3&)>& part_of) override {
    if (!shape_) throw std::logic_error("AmrSolver::set_wall_parts: no body");
    if (parts < 1 || parts > 255) throw std::invalid_argument("AmrSolver::set_wall_parts: 1 to 255 parts");
    part_of_ = part_of;
    parts_ = parts;
    for (const int q : windowed_) leaves_[std::size_t(q)]->cut->cut_part.clear();
    tag_wall_parts();
    step_part_loads_.assign(std::size_t(parts_), ForceMoment{});
  }
  const std::vector<ForceMoment>& wall_load_by_part() const override {
    return step_part_loads_;
  }
  // The wall faces' loads of the current state by part: the ghost fill (body ghosts included), then each
  // cut cell's wall flux as the sweep computes it, into a scratch row (the state is not changed).
  std::vector<ForceMoment> current_wall_load_by_part() override {
    std::vector<ForceMoment> parts(static_cast<std::size_t>(parts_));
    if (parts_ == 0) return parts;
    fill_ghosts();
    agree();
    prims_fresh_ = true;  // the fill converted every interior from u (nothing else changed)
    tag_wall_parts();
    // each window's loads by part (6 doubles a part), in leaf order
    std::vector<double> mine;
    for (const int q : windowed_) {
      Patch& p = *leaves_[std::size_t(q)];
      for (ForceMoment& l : p.cut->part_load) l = ForceMoment{};
      for (int k = 0; k < ext_.nk; ++k)
        for (int j = 0; j < ext_.nj; ++j) cut_walls(p, scratch_[0], j, k);
      for (const ForceMoment& l : p.cut->part_load)
        mine.insert(mine.end(), {l.force[0], l.force[1], l.force[2], l.moment[0], l.moment[1], l.moment[2]});
    }
    // several ranks: summed on rank 0 in rank order (the global leaf order, one process's sum), broadcast
    const std::vector<double> all = size_ > 1 ? gather(mine) : mine;
    const std::size_t per = 6 * std::size_t(parts_);
    std::vector<double> sum(per, 0.0);
    for (std::size_t o = 0; o + per <= all.size(); o += per)
      for (std::size_t v = 0; v < per; ++v) sum[v] += all[o + v];
    broadcast(sum.data(), int(per));
    for (std::size_t m = 0; m < parts.size(); ++m) {
      const double* x = &sum[6 * m];
      parts[m] = {{x[0], x[1], x[2]}, {x[3], x[4], x[5]}};
    }
    return parts;
  }

  // fn(cell, u) may change the local cells' conserved values u (stride cell.plane); the primitives and
  // the regrid's ghost slopes are derived again from them.
  void update_cells(const std::function<void(const AmrCell&, double*)>& fn) override {
    const std::size_t plane = ext_.cells_with_ghosts();
    for (Patch* p : leaves_) {
      const double* kappa = p->cut ? p->cut->kappa.data() : nullptr;
      for_interior([&](int i, int j, int k) {
        const std::size_t c = ext_.index(i, j, k);
        double* u = &p->u.raw()[c];
        fn({cell_center(*p, i, j, k), cell_volume(*p, j), u, plane, p->level,
            kappa ? kappa[interior_index(i, j, k)] : 1.0},
           u);
      });
      p->ghosts_valid = false;
    }
    prims_fresh_ = false;
  }

  double deposit_energy(const Vec3& center, double radius, double energy_J) override {
    double vol = 0.0;
    auto inside = [&](const Patch& p, int i, int j, int k) {
      const Vec3 x = cell_center(p, i, j, k);
      double r2 = 0.0;
      for (int d = 0; d < kDim; ++d) r2 += (x[d] - center[d]) * (x[d] - center[d]);
      return r2 <= radius * radius;
    };
    // several ranks: the terms of the sums in leaf order, summed on rank 0 in the global order (one
    // process's sums bit for bit; the volume as its two factors, each term a fused multiply-add written
    // out, the same rounding on one process and on rank 0)
    std::vector<double> terms;
    for (const Patch* p : leaves_)
      for_interior([&](int i, int j, int k) {
        if (!inside(*p, i, j, k)) return;
        const auto [a, b] = volume_factors(*p, j);
        if (size_ > 1)
          terms.insert(terms.end(), {a, b});
        else
          vol = std::fma(a, b, vol);
      });
    if (size_ > 1) vol = ordered_sum(terms, true);
    if (!(vol > 0.0)) throw std::invalid_argument("deposit_energy: no cell centre within the source radius");
    double total = 0.0;
    terms.clear();
    prims_fresh_ = false;
    for (Patch* p : leaves_)
      for_interior([&](int i, int j, int k) {
        if (!inside(*p, i, j, k)) return;
        const double e = energy_J * cell_volume(*p, j) / vol;
        p->u(IEN, i, j, k) += e / cell_volume(*p, j);
        if (size_ > 1)
          terms.push_back(e);
        else
          total += e;
      });
    return size_ > 1 ? ordered_sum(terms) : total;
  }

  // The primitives of every interior (unless the last stage left them current) and the largest rate: the
  // patches' rates in parallel, their maximum in leaf order.
  double stable_dt() override {
    const bool fresh = prims_fresh_;
    guarded([&] {
      parallel_for(int(leaves_.size()),
                   [&](int q, int) { rate_[q] = to_primitive(*leaves_[q], true, !fresh); });
    });
    double rate = 0.0;
    for (const double r : rate_) rate = std::max(rate, r);
    if (size_ == 1) {
      agree();
    } else {  // the maximum (order-free, so the one-process value) and the agreement in one reduction
      const double none = -std::numeric_limits<double>::infinity();
      double v[2] = {rate, pending_ ? -double(failure_key()) : none};
      MPI_Request r;
      MPI_Iallreduce(MPI_IN_PLACE, v, 2, MPI_DOUBLE, MPI_MAX, comm_, &r);
      wait_all(1, &r);
      rate = v[0];
      raise(v[1] == none ? LONG_MAX : long(-v[1]));
    }
    prims_fresh_ = true;
    if (!(std::isfinite(rate) && rate > 0.0)) throw std::runtime_error("AMR: no finite wave speed");
    return opt_.cfl / rate;
  }

  // A stage: the ghost fill, then each patch's fluxes, refluxing and update at once (its fluxes in the
  // thread's scratch), the patches in parallel: first those no finer patch borders, then the others
  // finest level first, so that a coarse patch finds its fine neighbours' face fluxes computed.
  void step(double dt) override {
    std::vector<ForceMoment> loads;  // the windows' stage loads, stage by stage in leaf order
    // per part, the same (set_wall_parts)
    std::vector<std::vector<ForceMoment>> part_loads(static_cast<std::size_t>(parts_));
    tag_wall_parts();
    for (int s = 0; s < rk_.stages; ++s) {
      fill_ghosts();
      // shocks located once per step on its initial state, as the block's (Solver::step)
      if (shock_fix_ && s == 0) detect_shocks();
      prims_fresh_ = false;  // until every pass has converted its rows (one that throws leaves them mixed)
      for (const int q : windowed_) {
        CutWindow& w = *leaves_[std::size_t(q)]->cut;
        w.load = ForceMoment{};
        for (ForceMoment& l : w.part_load) l = ForceMoment{};
      }
      for (std::size_t g = 0; g < sweep_groups_.size(); ++g) {
        const std::vector<int>& group = sweep_groups_[g];
        guarded([&] {
          parallel_for(int(group.size()), [&](int i, int t) {
            Patch& p = *leaves_[group[i]];
            sweep(p, scratch_[t], rk_.a[s], rk_.b[s], rk_.c[s] * dt, s == 0);
          });
        });
        // the group's kept fine-face fluxes to the ranks whose coarse patches reflux them
        exchange(
            face_doubles(),
            [&](std::size_t q, int r) { return group_[q] == int(g) && contains(faces_to_[q], r); },
            [&](int gi) {
              return ghost_group_[std::size_t(gi)] == int(g) && reflux_source_[std::size_t(gi)];
            },
            [&](std::size_t q, double* out) { pack_faces(*leaves_[q], out); },
            [&](int gi, double* in) { unpack_faces(*ghosts_[std::size_t(gi)], in); });
      }
      if (shape_) {
        redistribute();
        for (const int q : windowed_) {
          const CutWindow& w = *leaves_[std::size_t(q)]->cut;
          loads.push_back(w.load);
          for (int m = 0; m < parts_; ++m) part_loads[std::size_t(m)].push_back(w.part_load[std::size_t(m)]);
        }
      }
      prims_fresh_ = true;  // each pass converted its rows as it updated them (cut patches: after it)
    }
    step_load_ = shape_ ? step_load(loads) : ForceMoment{};
    for (int m = 0; m < parts_; ++m) step_part_loads_[std::size_t(m)] = step_load(part_loads[std::size_t(m)]);
    agree();  // the step's stages (a rank that failed skipped its work since, still exchanging)
    time_ += dt;
    ++steps_;
    if (amr_.regrid_every > 0 && steps_ % amr_.regrid_every == 0) regrid();
  }

  void regrid() override {
    fill_ghosts();
    agree();
    for (Patch* p : leaves_) {
      ghosts_to_conserved(*p);
      p->indicator = indicator(*p);
    }
    p4est_refine_ext(p4est_, 0, amr_.max_level, &refine_cb, &init_cb, &replace_cb);
    p4est_coarsen_ext(p4est_, 0, 0, &coarsen_cb, &init_cb, &replace_cb);
    p4est_balance_ext(p4est_, P4EST_CONNECT_FACE, &init_cb, &replace_cb);
    partition();
    collect();
    prims_fresh_ = false;
    for (Patch* p : leaves_) p->ghosts_valid = false;
  }

  // Running sums over the cells in leaf order (several ranks: on rank 0 over the cells gathered to it, the
  // same terms in the same order, then broadcast), each term a fused multiply-add written out: the same
  // rounding whatever the compiler would contract where.
  Totals totals() const override {
    Totals t;
    for_each_cell([&](const AmrCell& c) { add_totals(t, c.kappa * c.volume, c.u, c.plane); });
    if (size_ > 1) {
      double v[5] = {t.mass, t.momentum[0], t.momentum[1], t.momentum[2], t.energy};
      broadcast(v, 5);
      t.mass = v[0], t.momentum = {v[1], v[2], v[3]}, t.energy = v[4];
    }
    return t;
  }

  AmrStats stats() const override {
    return stats_;
  }

  void for_each_cell(const std::function<void(const AmrCell&)>& fn) const override {
    if (size_ > 1) return gathered_cells(fn);
    const std::size_t plane = ext_.cells_with_ghosts();
    for (const Patch* p : leaves_) {
      const double* kappa = p->cut ? p->cut->kappa.data() : nullptr;
      for_interior([&](int i, int j, int k) {
        const std::size_t c = ext_.index(i, j, k);
        fn({cell_center(*p, i, j, k), cell_volume(*p, j), &p->u.raw()[c], plane, p->level,
            kappa ? kappa[interior_index(i, j, k)] : 1.0});
      });
    }
  }

  // u and w with ghosts, u0 without, and at most one plane of kept fluxes per face (the full face fluxes live
  // in the threads' scratch, one patch at a time)
  std::size_t patch_bytes() const override {
    std::size_t planes = 0;
    for (int f = 0; f < kFaces; ++f) planes += plane_count(f / 2);
    return (2 * ext_.cells_with_ghosts() + ext_.interior_cells() + planes) * kNumVars * sizeof(double) +
           sizeof(Patch);
  }
  double time() const override {
    return time_;
  }
  void set_time(double t) override {
    time_ = t;
  }
  long steps() const override {
    return steps_;
  }
  int threads() const override {
    return max_threads_;
  }
  int rank() const override {
    return rank_;
  }
  int ranks() const override {
    return size_;
  }
  void broadcast(double* values, int count) const override {
    if (size_ > 1) MPI_Bcast(values, count, MPI_DOUBLE, 0, comm_);
  }
  void sum(long* values, int count) const override {
    if (size_ > 1) MPI_Allreduce(MPI_IN_PLACE, values, count, MPI_LONG, MPI_SUM, comm_);
  }
  void agree(std::exception_ptr local) override {
    if (local && !pending_) pending_ = local;
    agree();
  }

 private:
  // --- the forest -----------------------------------------------------------------------------

  static void init_cb(p4est_t*, p4est_topidx_t, p4est_quadrant_t* q) {
    patch_of(q) = nullptr;
  }

  static int refine_cb(p4est_t* p4, p4est_topidx_t, p4est_quadrant_t* q) {
    const Forest& f = *static_cast<Forest*>(p4->user_pointer);
    const Patch& p = *patch_of(q);
    if (p.level >= f.amr_.max_level) return 0;
    if (f.in_region(p) || f.body_tagged(p.lo, p.hi)) return 1;
    return p.indicator > f.amr_.threshold && p.level < f.level_cap(p.lo, p.hi);
  }

  static int coarsen_cb(p4est_t* p4, p4est_topidx_t, p4est_quadrant_t* children[]) {
    const Forest& f = *static_cast<Forest*>(p4->user_pointer);
    if (f.shape_) {  // the parent's box: never a coarse patch within the body's reach
      Vec3 lo = patch_of(children[0])->lo, hi = patch_of(children[0])->hi;
      for (int c = 1; c < kChildren; ++c)
        for (int d = 0; d < 3; ++d)
          lo[d] = std::min(lo[d], patch_of(children[c])->lo[d]),
          hi[d] = std::max(hi[d], patch_of(children[c])->hi[d]);
      if (f.body_tagged(lo, hi)) return 0;
    }
    for (int c = 0; c < kChildren; ++c) {
      const Patch& p = *patch_of(children[c]);
      if (p.level <= f.amr_.min_level || f.in_region(p) ||
          !(p.indicator < f.amr_.coarsen_fraction * f.amr_.threshold))
        return 0;
    }
    return 1;
  }

  // A leaf's weight in the partition: 1 per patch of n^d cells, and a cut patch's window besides in the
  // same unit, since its gather, image states and redistribution run over the window's cells: the
  // window's cells over n^d (10 for 26^2 about 8^2, 34 for 26^3 about 8^3) times the cost of a window
  // cell over a swept cell, measured with patches of 8 (docs/cfd.md, "Adaptive refinement"): 3 in 2-D
  // (a cut patch cost 34 plain ones), 0.4 in 3-D (13).
  static int partition_weight(p4est_t* p4, p4est_topidx_t, p4est_quadrant_t* q) {
    const Forest& f = *static_cast<Forest*>(p4->user_pointer);
    const Patch& p = *patch_of(q);
    if (!p.cut) return 1;
    const double cells = double(p.cut->global.size()) / double(f.ext_.interior_cells());
    return 1 + int(std::lround((kDim == 2 ? 3.0 : 0.4) * cells));
  }

  // Refinement (one outgoing, 2^d incoming) or coarsening (2^d outgoing, one incoming): the state moves
  // conservatively (prolong / restrict_patch), the old patches are freed.
  static void replace_cb(p4est_t* p4, p4est_topidx_t t, int nout, p4est_quadrant_t* out[], int nin,
                         p4est_quadrant_t* in[]) {
    Forest& f = *static_cast<Forest*>(p4->user_pointer);
    if (nout == 1) {
      Patch* parent = patch_of(out[0]);
      for (int c = 0; c < nin; ++c) {
        Patch* child = f.make_patch(t, in[c]);
        f.prolong_patch(*parent, *child);
        child->indicator = parent->indicator;
        patch_of(in[c]) = child;
      }
      delete parent;
    } else {
      Patch* parent = f.make_patch(t, in[0]);
      parent->indicator = 0.0;
      for (int c = 0; c < nout; ++c) {
        Patch* child = patch_of(out[c]);
        f.restrict_patch(*child, *parent);
        parent->indicator = std::max(parent->indicator, child->indicator);
        delete child;
      }
      patch_of(in[0]) = parent;
    }
  }

  template <class Fn>
  void for_each_quadrant(Fn&& fn) {
    for (p4est_topidx_t t = p4est_->first_local_tree; t <= p4est_->last_local_tree; ++t) {
      p4est_tree_t* tree = p4est_tree_array_index(p4est_->trees, t);
      for (std::size_t i = 0; i < tree->quadrants.elem_count; ++i)
        fn(t, p4est_quadrant_array_index(&tree->quadrants, i));
    }
  }

  // The leaves in p4est's local order (the mesh's quadrant numbers), the ghost patches (the face
  // neighbours other ranks own, in the ghost layer's order) and the face-neighbour mesh over both.
  void collect() {
    leaves_.clear();
    for_each_quadrant([&](p4est_topidx_t, p4est_quadrant_t* q) { leaves_.push_back(patch_of(q)); });
    if (mesh_) p4est_mesh_destroy(mesh_);
    if (ghost_) p4est_ghost_destroy(ghost_);
    for (Patch* g : ghosts_) delete g;
    ghosts_.clear();
    // a body on several ranks: every patch a window reaches (see window_layers), else the face neighbours
    const bool windows = shape_ && size_ > 1;
    ghost_ = p4est_ghost_new(p4est_, windows ? P4EST_CONNECT_FULL : P4EST_CONNECT_FACE);
    for (int l = 1; windows && l < window_layers(); ++l) p4est_ghost_expand(p4est_, ghost_);
    mesh_ = p4est_mesh_new_ext(p4est_, ghost_, 0, 0, P4EST_CONNECT_FACE);
    for (std::size_t g = 0; g < ghost_->ghosts.elem_count; ++g) {
      const p4est_quadrant_t* q = p4est_quadrant_array_index(&ghost_->ghosts, g);
      Patch* p = make_patch(q->p.piggy3.which_tree, q);
      for (int f = 0; f < kFaces; ++f) p->fine_face[f].assign(plane_count(f / 2) * kNumVars, 0.0);
      ghosts_.push_back(p);
    }
    all_ = leaves_;
    all_.insert(all_.end(), ghosts_.begin(), ghosts_.end());
    pin();
    link_neighbours();
    ghost_images_.assign(ghosts_.size(), 0);
    if (shape_) windows_after_regrid();
    // the whole forest's size, and the ghosts' sweep groups (whose fine faces arrive after which group)
    stats_.leaves = long(p4est_->global_num_quadrants);
    stats_.cells = stats_.leaves * long(ext_.interior_cells());
    stats_.finest_level = 0;
    for (const Patch* p : leaves_) stats_.finest_level = std::max(stats_.finest_level, p->level);
    stats_.cells_per_level.assign(std::size_t(amr_.max_level) + 1, 0);
    for (const Patch* p : leaves_)
      stats_.cells_per_level[std::size_t(p->level)] += long(ext_.interior_cells());
    stats_.leaves_per_rank.assign(std::size_t(size_), 0);
    for (int r = 0; r < size_; ++r)
      stats_.leaves_per_rank[std::size_t(r)] =
          long(p4est_->global_first_quadrant[r + 1] - p4est_->global_first_quadrant[r]);
    ghost_group_.assign(ghosts_.size(), -1);
    if (size_ > 1) {
      MPI_Allreduce(MPI_IN_PLACE, &stats_.finest_level, 1, MPI_INT, MPI_MAX, comm_);
      MPI_Allreduce(MPI_IN_PLACE, stats_.cells_per_level.data(), int(stats_.cells_per_level.size()), MPI_LONG,
                    MPI_SUM, comm_);
      exchange(
          1, [](std::size_t, int) { return true; }, [](int) { return true; },
          [&](std::size_t q, double* out) { out[0] = keeps_faces(*leaves_[q]) ? group_[q] : -1; },
          [&](int g, double* in) { ghost_group_[std::size_t(g)] = int(in[0]); });
    }
    const long cells = long(leaves_.size()) * long(ext_.interior_cells());
    threads_ = opt_.threads > 0 ? opt_.threads : cells >= 32768 ? omp_get_max_threads() : 1;
    threads_ = std::max(1, threads_);
    if (int(scratch_.size()) != threads_) {
      scratch_.assign(std::size_t(threads_), PatchScratch{});
      for (PatchScratch& sc : scratch_) {
        for (RowBuffer* b : {&sc.xlo, &sc.xhi, &sc.xflux, &sc.ylo, &sc.yhi, &sc.yhi_prev, &sc.yflux,
                             &sc.yflux_prev, &sc.zlo, &sc.du})
          b->resize(n_ + 2);
        for (RowBuffer* b : {&sc.zhi_prev, &sc.zhi_cur, &sc.zflux_prev, &sc.zflux_cur}) b->resize(n_ * n_);
        for (int f = 0; f < kFaces; ++f) sc.reflux[f].assign(plane_count(f / 2) * kNumVars, 0.0);
        if (shock_fix_) sc.sound.assign(ext_.cells_with_ghosts(), 0.0);
      }
    }
    rate_.assign(leaves_.size(), 0.0);
  }

  // The neighbour lists of every patch from the mesh, the patches whose ghosts are prolonged per level,
  // and the sweep's groups (see step).
  void link_neighbours() {
    for (Patch* p : leaves_) {
      for (auto* l : {&p->same, &p->restrict_from, &p->prolong_from, &p->reflux_from}) l->clear();
      for (auto& plane : p->fine_face) plane.clear();
    }
    // neighbour numbers from nq on are ghost patches (all_)
    const p4est_locidx_t nq = mesh_->local_num_quadrants;
    faces_to_.assign(leaves_.size(), {});
    field_to_.assign(leaves_.size(), {});
    face_ranks_.assign(leaves_.size(), {});
    face_ghost_.assign(ghosts_.size(), 0);
    prolong_source_.assign(ghosts_.size(), 0);
    reflux_source_.assign(ghosts_.size(), 0);
    auto add = [&](std::vector<int>& to, p4est_locidx_t ghost) {
      const int r = mesh_->ghost_to_proc[ghost - nq];
      if (std::find(to.begin(), to.end(), r) == to.end()) to.push_back(r);
    };
    // a face neighbour on another rank: it reads q's interior, and q its (face neighbours are mutual)
    auto face = [&](p4est_locidx_t q, p4est_locidx_t nb) {
      if (nb < nq) return;
      add(face_ranks_[std::size_t(q)], nb);
      face_ghost_[std::size_t(nb - nq)] = 1;
    };
    for (p4est_locidx_t q = 0; q < nq; ++q)
      for (int f = 0; f < kFaces; ++f) {
        const int v = mesh_->quad_to_face[kFaces * q + f];
        const p4est_locidx_t nb = mesh_->quad_to_quad[kFaces * q + f];
        if (nb == q && v == f) continue;  // a side of the box
        Patch& p = *leaves_[q];
        if (v >= 0 && v < kSameSize) {
          p.same.push_back({f, all_[nb]});
          face(q, nb);
        } else if (v >= kSameSize) {
          p.prolong_from.push_back({f, all_[nb]});
          face(q, nb);
          if (nb < nq) {
            leaves_[nb]->reflux_from.push_back({f, &p});
          } else {  // the coarse ghost's rank refluxes p's fluxes, and p prolongs from it
            add(faces_to_[std::size_t(q)], nb);
            prolong_source_[std::size_t(nb - nq)] = 1;
          }
          p.fine_face[f].assign(plane_count(f / 2) * kNumVars, 0.0);
        } else {
          const auto* half = static_cast<const p4est_locidx_t*>(sc_array_index(mesh_->quad_to_half, nb));
          for (int h = 0; h < kHalf; ++h) {
            p.restrict_from.push_back({f, all_[half[h]]});
            face(q, half[h]);
            // a fine ghost's fluxes through its face f ^ 1 (brick trees: no face rotation); a local fine
            // patch lists itself above
            if (half[h] >= nq) {
              p.reflux_from.push_back({f ^ 1, all_[half[h]]});
              add(field_to_[std::size_t(q)], half[h]);  // the fine ghost's rank prolongs from p
              reflux_source_[std::size_t(half[h] - nq)] = 1;
            }
          }
        }
      }
    prolong_levels_.assign(std::size_t(amr_.max_level) + 1, {});
    sweep_groups_.assign(std::size_t(amr_.max_level) + 2, {});
    group_.assign(leaves_.size(), 0);
    for (std::size_t q = 0; q < leaves_.size(); ++q) {
      const Patch& p = *leaves_[q];
      if (!p.prolong_from.empty()) prolong_levels_[p.level].push_back(int(q));
      // group 0: no finer neighbour; then level max_level, max_level - 1, ...
      group_[q] = p.reflux_from.empty() ? 0 : 1 + amr_.max_level - p.level;
      sweep_groups_[std::size_t(group_[q])].push_back(int(q));
    }
  }

  // Runs fn(index, thread) for index 0 .. count - 1 on threads_ threads, each a contiguous range in
  // order. The ranges are cut for the team OpenMP gives, which may be smaller than asked (a forest
  // stepped inside another parallel region gets one thread): every index runs whatever the team. An
  // exception stops its thread's range; the one of the lowest index is rethrown after the loop (the
  // serial loop's).
  template <class Fn>
  void parallel_for(int count, Fn&& fn) {
    const int nt = std::min(threads_, count);
    if (nt <= 1) {
      for (int i = 0; i < count; ++i) fn(i, 0);
      return;
    }
    std::vector<std::exception_ptr> error(static_cast<std::size_t>(nt), nullptr);
    int given = 1;  // the team OpenMP gave (one inside another parallel region with nesting off)
#pragma omp parallel num_threads(nt)
    {
      const int t = omp_get_thread_num(), team = omp_get_num_threads();
      if (t == 0) given = team;
      const int b = int(std::int64_t(t) * count / team), e = int(std::int64_t(t + 1) * count / team);
      for (int i = b; i < e; ++i) {
        try {
          fn(i, t);
        } catch (...) {
          error[std::size_t(t)] = std::current_exception();
          break;
        }
      }
    }
    max_threads_ = std::max(max_threads_, given);
    for (const std::exception_ptr& x : error)
      if (x) std::rethrow_exception(x);
  }

  Patch* make_patch(p4est_topidx_t t, const p4est_quadrant_t* q) const {
    auto* p = new Patch;
    p->level = q->level;
    double v[3];
#ifndef P4_TO_P8
    p4est_qcoord_to_vertex(conn_, t, q->x, q->y, v);
#else
    p8est_qcoord_to_vertex(conn_, t, q->x, q->y, q->z, v);
#endif
    const double frac = double(P4EST_QUADRANT_LEN(q->level)) / double(P4EST_ROOT_LEN);
    std::array<std::array<double, 2>, 3> box{};
    for (int d = 0; d < 3; ++d) {
      if (d < kDim) {
        p->lo[d] = amr_.box[d][0] + v[d] * tree_len_[d];
        p->hi[d] = p->lo[d] + frac * tree_len_[d];
        p->h[d] = (p->hi[d] - p->lo[d]) / n_;
      } else {
        p->lo[d] = amr_.box[d][0];
        p->hi[d] = amr_.box[d][1];
        p->h[d] = p->hi[d] - p->lo[d];
      }
      box[d] = {p->lo[d], p->hi[d]};
    }
    p->grid = Grid::uniform({ext_.ni, ext_.nj, ext_.nk}, box, ext_.ng);
    // the box's conditions on the sides the patch shares with it; outflow (a placeholder the
    // neighbours' values overwrite) inside
    p->bc = Boundaries::all(BoundaryKind::outflow);
    for (int d = 0; d < 3; ++d) {
      const double tol = 1e-9 * (amr_.box[d][1] - amr_.box[d][0]);
      const bool lo = std::fabs(p->lo[d] - amr_.box[d][0]) < tol,
                 hi = std::fabs(p->hi[d] - amr_.box[d][1]) < tol;
      if (d >= kDim || lo) p->bc.side[d][0] = bnd_.side[d][0];
      if (d >= kDim || hi) p->bc.side[d][1] = bnd_.side[d][1];
      if (d < kDim && (lo || hi)) p->on_box = true;
      if (d < kDim) p->box_side[d][0] = lo, p->box_side[d][1] = hi;
    }
    if (axi_) {
      const double r0 = amr_.box[1][0];
      const double gj = double(std::llround((p->lo[1] - r0) / p->h[1]));
      for (int j = -2; j < n_ + 2; ++j) {
        p->rc.push_back(std::fabs(r0 + (gj + j + 0.5) * p->h[1]));
        p->rf.push_back(std::fabs(r0 + (gj + j) * p->h[1]));
      }
    }
    p->u = Field(ext_, kNumVars);
    p->u0.assign(ext_.interior_cells() * kNumVars, 0.0);
    p->w = Field(ext_, kNumVars);
    if (shock_fix_) p->shock.assign(ext_.cells_with_ghosts(), 0);
    return p;
  }

  // The far-field cap (AmrOptions::far_distance; docs/cfd.md, "Adaptive refinement", the far-field cap):
  // the finest level the gradient tag may give a patch over [lo, hi]. The body's tag and the regions
  // are never capped: their patches' gap is 0 (far_gap), so their cap is max_level anyway. No leaf
  // exceeds its cap: refinement stops there, and 2:1 balance refines a leaf Q only for a face neighbour
  // P two levels finer, whose gap exceeds Q's by at most P's diagonal <= far_distance (check), so that
  // Q's cap is at least P's level - 1 (Q's new level). So the cap never needs a coarsening of its own,
  // and nothing can ping-pong between the cap and the balance.
  int level_cap(const Vec3& lo, const Vec3& hi) const {
    if (!(amr_.far_distance > 0.0)) return amr_.max_level;
    const double k = std::floor(far_gap(lo, hi) / amr_.far_distance);
    const int steps = k < double(amr_.far_levels) ? int(k) : amr_.far_levels;
    return std::max(amr_.min_level, amr_.max_level - steps);
  }
  // A lower bound of the distance from the box [lo, hi] to what is kept at max_level: the body's band
  // (the shape's distance at the box's centre less its half diagonal, the distance being 1-Lipschitz,
  // less the band's reach kGeometryReach + sqrt(d) kWindow finest cells, beyond every box the body's tag
  // holds: its near cells lie within kGeometryReach, and the tag's grown box within sqrt(d) (kWindow -
  // 1/2) of them) and the regions (exactly). Across a face it exceeds the neighbour's by at most the
  // neighbour's diagonal (the centres lie within the two half diagonals), which level_cap's argument
  // needs. 2-D: in the plane z = centre, as the body's tag.
  double far_gap(const Vec3& lo, const Vec3& hi) const {
    double gap = std::numeric_limits<double>::infinity();
    if (shape_) {
      Vec3 c{0, 0, 0};
      double r2 = 0.0;
      for (int d = 0; d < 3; ++d) {
        if (d >= kDim) {
          c[d] = 0.5 * (amr_.box[d][0] + amr_.box[d][1]);
          continue;
        }
        c[d] = 0.5 * (lo[d] + hi[d]);
        r2 += 0.25 * (hi[d] - lo[d]) * (hi[d] - lo[d]);
      }
      const double reach = (kGeometryReach + std::sqrt(double(kDim)) * kWindow) * body_spacing();
      gap = std::max(0.0, shape_->distance(c) - std::sqrt(r2) - reach);
    }
    for (const RefineRegion& r : amr_.regions) gap = std::min(gap, r.distance(lo, hi, kDim));
    return gap;
  }

  bool in_region(const Patch& p) const {
    for (const RefineRegion& r : amr_.regions)
      if (r.intersects(p.lo, p.hi, kDim)) return true;
    return false;
  }

  // --- cells ----------------------------------------------------------------------------------

  template <class Fn>
  void for_interior(Fn&& fn) const {
    for (int k = 0; k < ext_.nk; ++k)
      for (int j = 0; j < ext_.nj; ++j)
        for (int i = 0; i < ext_.ni; ++i) fn(i, j, k);
  }
  Vec3 cell_center(const Patch& p, int i, int j, int k) const {
    return {p.lo[0] + (i + 0.5) * p.h[0], p.lo[1] + (j + 0.5) * p.h[1], p.lo[2] + (k + 0.5) * p.h[2]};
  }
  // per radian on an axisymmetric forest (r_c dr dx, Grid::volume's product)
  double cell_volume(const Patch& p, int j) const {
    return axi_ ? ring_radius(p, j) * p.h[1] * p.h[0] : p.h[0] * p.h[1] * p.h[2];
  }
  // its two factors: the product of the first two, the last
  std::pair<double, double> volume_factors(const Patch& p, int j) const {
    return axi_ ? std::pair{ring_radius(p, j) * p.h[1], p.h[0]} : std::pair{p.h[0] * p.h[1], p.h[2]};
  }
  // Axisymmetric forests: the radius of row j's centres and of its lower faces (j in [-2, n + 2)), as
  // Grid::ring_radius and face_radius of the uniform block over the box at the patch's spacing (the
  // patch's global row index at its level times its spacing: the same values as that block's).
  double ring_radius(const Patch& p, int j) const {
    return p.rc[std::size_t(j + 2)];
  }
  double face_radius(const Patch& p, int j) const {
    return p.rf[std::size_t(j + 2)];
  }

  void sample(Patch& p, const std::function<Primitive(const Vec3&)>& state) const {
    const double gm1 = opt_.gamma - 1.0;
    for_interior([&](int i, int j, int k) {
      const Primitive q = state(cell_center(p, i, j, k));
      p.u(IDN, i, j, k) = q.rho;
      for (int m = 0; m < 3; ++m) p.u(IM1 + m, i, j, k) = q.rho * q.velocity[m];
      p.u(IEN, i, j, k) = q.p / gm1 + 0.5 * q.rho * dot(q.velocity, q.velocity);
    });
  }

  // Primitives of the interior; the largest sum_d (|u_d| + c)/h_d when asked. Row by row along i.
  // convert false: the primitives are current (the last stage's pass converted its rows); the rate only.
  double to_primitive(Patch& p, bool want_rate, bool convert = true) const {
    const double gamma = opt_.gamma;
    double rate = 0.0;
    const int ni = ext_.ni;
    double inv_h[3] = {0, 0, 0};
    for (int d = 0; d < kDim; ++d) inv_h[d] = 1.0 / p.h[d];
    for (int k = 0; k < ext_.nk; ++k)
      for (int j = 0; j < ext_.nj; ++j) {
        const std::size_t o = ext_.index(0, j, k);
        if (convert) primitives_of(p, j, k);
        const double* w0 = p.w.var(IDN) + o;
        const double* w1 = p.w.var(IVX) + o;
        const double* w2 = p.w.var(IVY) + o;
        const double* w3 = p.w.var(IVZ) + o;
        const double* w4 = p.w.var(IPR) + o;
        if (!want_rate) continue;
        // cut patches: the fluid cells only, as the block
        const double* fluid = p.cut ? p.cut->fluid.data() + interior_index(0, j, k) : nullptr;
        for (int i = 0; i < ni; ++i) {
          const double c = std::sqrt(gamma * w4[i] / w0[i]);
          const double v[3] = {w1[i], w2[i], w3[i]};
          double r = 0.0;
          for (int d = 0; d < kDim; ++d) r += (std::fabs(v[d]) + c) * inv_h[d];
          if (fluid) r *= fluid[i];
          rate = std::max(rate, r);
        }
      }
    return rate;
  }

  // The primitives of row (j, k) from its conserved values (throws at a non-physical cell).
  void primitives_of(Patch& p, int j, int k) const {
    if (const int i = primitives_of_row(p.u, p.w, ext_.index(0, j, k), ext_.ni, opt_.gamma - 1.0); i >= 0) {
      const Vec3 x = cell_center(p, i, j, k);
      throw std::runtime_error("AMR: non-physical state (density or pressure not positive) at (" +
                               std::to_string(x[0]) + ", " + std::to_string(x[1]) + ", " +
                               std::to_string(x[2]) + ") m, level " + std::to_string(p.level));
    }
  }

  void store_primitive(Patch& p, int i, int j, int k, const double* uc) const {
    const double inv = 1.0 / uc[IDN];
    double ke = 0.0;
    for (int m = 0; m < 3; ++m) {
      p.w(IVX + m, i, j, k) = uc[IM1 + m] * inv;
      ke += uc[IM1 + m] * uc[IM1 + m] * inv;
    }
    p.w(IDN, i, j, k) = uc[IDN];
    p.w(IPR, i, j, k) = (opt_.gamma - 1.0) * (uc[IEN] - 0.5 * ke);
  }

  // --- ghost layers ---------------------------------------------------------------------------

  // The ghost cells of face f (direction f/2, side f%2): two layers over the interior of the face.
  template <class Fn>
  void for_face_ghosts(int f, Fn&& fn) const {
    const int all_lo[3] = {0, 0, 0}, all_hi[3] = {ext_.ni, ext_.nj, ext_.nk};
    for_face_ghosts(f, all_lo, all_hi, fn);
  }
  // ... those over tangential cells [tlo, thi) only
  template <class Fn>
  void for_face_ghosts(int f, const int* tlo, const int* thi, Fn&& fn) const {
    const int d = f / 2, s = f % 2;
    int lo[3] = {tlo[0], tlo[1], tlo[2]}, hi[3] = {thi[0], thi[1], thi[2]};
    lo[d] = s ? n_ : -2;
    hi[d] = s ? n_ + 2 : 0;
    for (int k = lo[2]; k < hi[2]; ++k)
      for (int j = lo[1]; j < hi[1]; ++j)
        for (int i = lo[0]; i < hi[0]; ++i) fn(i, j, k);
  }

  // Interior primitives (unless stable_dt left them) and the box sides' ghosts per patch; then the
  // same-level copies and fine-to-coarse averages (they read only interiors); then, coarsest level
  // first, the prolongations (they read the coarse patch's face ghosts, final by then). Each step in
  // parallel over patches: every ghost cell is written by one patch's fill.
  // Several ranks: the ghost patches' u after the first step (their w converted from it), and each
  // level's w with its face ghosts (final by then) before the next finer level's prolongation.
  void fill_ghosts() {
    const bool fresh = prims_fresh_;
    guarded([&] {
      parallel_for(int(leaves_.size()), [&](int q, int) {
        Patch& p = *leaves_[q];
        if (!fresh) to_primitive(p, false);
        if (p.on_box && !shape_) box_ghosts(p);
      });
    });
    // the interiors' conserved values (what the averages read), and their primitives (what the copies
    // and the windows read) converted here as the owner converts them, the same values bit for bit
    // (the face neighbours and the pinned patches: with a body the ghost layer holds more, see collect)
    auto read = [&](int g) { return face_ghost_[std::size_t(g)] || ghosts_[std::size_t(g)]->pinned; };
    exchange(
        ext_.interior_cells() * kNumVars,
        [&](std::size_t q, int r) { return leaves_[q]->pinned || contains(face_ranks_[q], r); }, read,
        [&](std::size_t q, double* out) { pack_interior(leaves_[q]->u, out); },
        [&](int g, double* in) { unpack_interior(ghosts_[std::size_t(g)]->u, in); });
    guarded([&] {
      parallel_for(int(ghosts_.size()), [&](int g, int) {
        if (read(g)) to_primitive(*ghosts_[std::size_t(g)], false);
      });
    });
    if (shape_) body_ghosts();
    const std::size_t field = ext_.cells_with_ghosts() * kNumVars;
    guarded([&] {
      parallel_for(int(leaves_.size()), [&](int q, int) {
        Patch& p = *leaves_[q];
        for (const Neighbour& nb : p.same) copy_same(p, *nb.patch, nb.face);
        for (const Neighbour& nb : p.restrict_from) restrict_ghosts(p, nb.face, *nb.patch);
      });
    });
    for (std::size_t l = 0; l < prolong_levels_.size(); ++l) {
      if (l > 0) {
        const int coarse = int(l) - 1;
        exchange(
            field,
            [&](std::size_t q, int r) { return leaves_[q]->level == coarse && contains(field_to_[q], r); },
            [&](int g) {
              return ghosts_[std::size_t(g)]->level == coarse && prolong_source_[std::size_t(g)];
            },
            [&](std::size_t q, double* out) {
              std::memcpy(out, leaves_[q]->w.raw().data(), field * sizeof(double));
            },
            [&](int g, double* in) {
              std::memcpy(ghosts_[std::size_t(g)]->w.raw().data(), in, field * sizeof(double));
            });
      }
      const std::vector<int>& level = prolong_levels_[l];
      guarded([&] {
        parallel_for(int(level.size()), [&](int i, int t) {
          Patch& p = *leaves_[level[i]];
          for (const Neighbour& nb : p.prolong_from)
            prolong_ghosts(p, nb.face, *nb.patch, scratch_[t].prolong);
        });
      });
    }
  }

  // --- several ranks --------------------------------------------------------------------------

  // A field's interior to a buffer and back, row by row.
  void pack_interior(const Field& f, double* out) const {
    for (int v = 0; v < kNumVars; ++v)
      for (int k = 0; k < ext_.nk; ++k)
        for (int j = 0; j < ext_.nj; ++j, out += ext_.ni)
          std::copy_n(f.var(v) + ext_.index(0, j, k), ext_.ni, out);
  }
  void unpack_interior(Field& f, const double* in) const {
    for (int v = 0; v < kNumVars; ++v)
      for (int k = 0; k < ext_.nk; ++k)
        for (int j = 0; j < ext_.nj; ++j, in += ext_.ni)
          std::copy_n(in, ext_.ni, f.var(v) + ext_.index(0, j, k));
  }

  // Runs fn; on several ranks an exception is kept (the first, with its phase: the count of guarded
  // calls since the last agreement) and the rank skips its work until the agreement, still taking part
  // in every exchange, so that no rank waits for one that has failed.
  template <class Fn>
  void guarded(Fn&& fn) {
    ++phase_;
    if (size_ == 1) return fn();
    if (pending_) return;
    try {
      fn();
    } catch (...) {
      pending_ = std::current_exception();
      pending_phase_ = phase_;
    }
  }

  // Collective: if a rank has failed, every rank throws the error of the earliest phase's lowest rank
  // (the one whose patch comes first in leaf order: one process's error). That rank rethrows its own.
  void agree() {
    if (size_ == 1) {
      phase_ = 0;
      if (pending_) std::rethrow_exception(std::exchange(pending_, nullptr));
      return;
    }
    long key = failure_key();
    MPI_Request r;
    MPI_Iallreduce(MPI_IN_PLACE, &key, 1, MPI_LONG, MPI_MIN, comm_, &r);
    wait_all(1, &r);
    raise(key);
  }
  // MPI_Waitall that lets the core go while it waits: 2000 polls (under a millisecond), then a poll
  // every 20 us. An oversubscribed machine (more ranks and other work than cores) otherwise spends the
  // time slices of the rank that is waited for on the waiting one's busy polling.
  static void wait_all(int count, MPI_Request* requests) {
    for (int polls = 0;; ++polls) {
      int done = 0;
      MPI_Testall(count, requests, &done, MPI_STATUSES_IGNORE);
      if (done) return;
      if (polls > 2000) std::this_thread::sleep_for(std::chrono::microseconds(20));
    }
  }

  // This rank's error as (phase, rank), LONG_MAX if none; the earliest is the smallest.
  long failure_key() const {
    return pending_ ? long(pending_phase_) * size_ + rank_ : LONG_MAX;
  }
  // The agreed key's error, thrown on every rank (nothing if none), of its type where it is one of
  // set_body's (std::invalid_argument, std::logic_error), else std::runtime_error.
  void raise(long key) {
    phase_ = 0;
    if (key == LONG_MAX) return;
    const int from = int(key % size_);
    std::string what;
    long head[2] = {0, 0};  // the message's length, its type (0 runtime, 1 invalid argument, 2 logic)
    if (rank_ == from) try {
        std::rethrow_exception(pending_);
      } catch (const std::invalid_argument& e) {
        what = e.what(), head[1] = 1;
      } catch (const std::logic_error& e) {
        what = e.what(), head[1] = 2;
      } catch (const std::exception& e) {
        what = e.what();
      } catch (...) {
        what = "unknown exception";
      }
    head[0] = long(what.size());
    MPI_Bcast(head, 2, MPI_LONG, from, comm_);
    what.resize(std::size_t(head[0]));
    MPI_Bcast(what.data(), int(head[0]), MPI_CHAR, from, comm_);
    const std::exception_ptr mine = std::exchange(pending_, nullptr);
    if (rank_ == from) std::rethrow_exception(mine);
    if (head[1] == 1) throw std::invalid_argument(what);
    if (head[1] == 2) throw std::logic_error(what);
    throw std::runtime_error(what);
  }

  // Point to point with the ranks that share faces (p4est's mirrors and ghosts, in the same order on
  // both sides): `len` doubles per patch, from the mirrors send(leaf, rank) selects for a rank (pack),
  // into the ghosts receive(ghost index) selects (unpack). Both selections must agree on which patches
  // travel: all of them; or a level's coarse patches to the ranks of their finer ghost neighbours, which
  // prolong from them; or a sweep group's fine patches to the ranks of their coarser ghost neighbours,
  // which reflux them (each side's neighbour lists are the other's, seen from across the face; the
  // ghosts' groups are sent once a regrid). Nothing on one process.
  template <class Send, class Receive, class Pack, class Unpack>
  void exchange(std::size_t len, Send&& send, Receive&& receive, Pack&& pack, Unpack&& unpack) {
    if (size_ == 1) return;
    const auto ranks = static_cast<std::size_t>(size_);
    // the buffers keep their capacity from exchange to exchange: fresh ones cost a page fault per page
    // touched, every stage (2 ranks on the 3-D example: 2.5 times one rank's wall time, measured)
    std::vector<std::vector<double>>& out = xout_;
    std::vector<std::vector<double>>& in = xin_;
    std::vector<std::vector<int>>& into = xinto_;
    out.resize(ranks), in.resize(ranks), into.resize(ranks);
    for (std::size_t r = 0; r < ranks; ++r) out[r].clear(), in[r].clear(), into[r].clear();
    std::vector<MPI_Request>& requests = xrequests_;
    requests.clear();
    requests.reserve(2 * std::size_t(size_));
    for (int r = 0; r < size_; ++r) {
      if (r == rank_) continue;
      for (p4est_locidx_t g = ghost_->proc_offsets[r]; g < ghost_->proc_offsets[r + 1]; ++g)
        if (receive(int(g))) into[std::size_t(r)].push_back(int(g));
      if (into[std::size_t(r)].empty()) continue;
      in[std::size_t(r)].resize(into[std::size_t(r)].size() * len);
      requests.emplace_back();
      MPI_Irecv(in[std::size_t(r)].data(), int(in[std::size_t(r)].size()), MPI_DOUBLE, r, 7, comm_,
                &requests.back());
    }
    for (int r = 0; r < size_; ++r) {
      if (r == rank_) continue;
      std::vector<double>& buf = out[std::size_t(r)];
      for (p4est_locidx_t m = ghost_->mirror_proc_offsets[r]; m < ghost_->mirror_proc_offsets[r + 1]; ++m) {
        const p4est_quadrant_t* q =
            p4est_quadrant_array_index(&ghost_->mirrors, std::size_t(ghost_->mirror_proc_mirrors[m]));
        const auto local = std::size_t(q->p.piggy3.local_num);
        if (!send(local, r)) continue;
        buf.resize(buf.size() + len);
        pack(local, buf.data() + buf.size() - len);
      }
      if (buf.empty()) continue;
      requests.emplace_back();
      MPI_Isend(buf.data(), int(buf.size()), MPI_DOUBLE, r, 7, comm_, &requests.back());
    }
    wait_all(int(requests.size()), requests.data());
    for (int r = 0; r < size_; ++r)
      for (std::size_t i = 0; i < into[std::size_t(r)].size(); ++i)
        unpack(into[std::size_t(r)][i], in[std::size_t(r)].data() + i * len);
  }

  // The kept fine-face planes of a patch (all its faces, zeros where none is kept), for refluxing on
  // another rank.
  std::size_t face_doubles() const {
    std::size_t len = 0;
    for (int f = 0; f < kFaces; ++f) len += plane_count(f / 2) * kNumVars;
    return len;
  }
  static bool contains(const std::vector<int>& v, int x) {
    return std::find(v.begin(), v.end(), x) != v.end();
  }
  static bool keeps_faces(const Patch& p) {
    for (const auto& plane : p.fine_face)
      if (!plane.empty()) return true;
    return false;
  }
  void pack_faces(const Patch& p, double* out) const {
    for (int f = 0; f < kFaces; ++f) {
      const std::size_t len = plane_count(f / 2) * kNumVars;
      if (p.fine_face[f].empty())
        std::fill_n(out, len, 0.0);
      else
        std::copy_n(p.fine_face[f].data(), len, out);
      out += len;
    }
  }
  void unpack_faces(Patch& p, const double* in) const {
    for (int f = 0; f < kFaces; ++f) {
      const std::size_t len = plane_count(f / 2) * kNumVars;
      std::copy_n(in, len, p.fine_face[f].data());
      in += len;
    }
  }

  // Rank 0 sums the terms of every rank in rank order (the global leaf order) as one running sum: one
  // process's sum bit for bit; the sum on every rank. products: the terms are pairs of factors.
  double ordered_sum(const std::vector<double>& terms, bool products = false) const {
    std::vector<double> all = gather(terms);
    double sum = 0.0;
    if (products)
      for (std::size_t i = 0; i + 1 < all.size(); i += 2) sum = std::fma(all[i], all[i + 1], sum);
    else
      for (const double t : all) sum += t;
    broadcast(&sum, 1);
    return sum;
  }
  // The step's wall load from the windows' stage loads (stage by stage, the windows in leaf order): each
  // stage's sum over the windows in leaf order, weighted as Solver::step weights it. Several ranks: every
  // rank's loads (its window count first) to rank 0, which sums them in the global leaf order with the
  // same code, one process's load bit for bit, and broadcasts it.
  ForceMoment step_load(const std::vector<ForceMoment>& mine) const {
    std::vector<ForceMoment> all;
    std::size_t per = windowed_.size();  // windows per stage
    if (size_ > 1) {
      std::vector<double> out{double(windowed_.size())};
      for (const ForceMoment& l : mine)
        out.insert(out.end(), {l.force[0], l.force[1], l.force[2], l.moment[0], l.moment[1], l.moment[2]});
      const std::vector<double> in = gather(out);
      std::vector<std::pair<std::size_t, std::size_t>> ranks;  // per rank: its first load and its windows
      per = 0;
      for (std::size_t o = 0; o < in.size(); o += 1 + 6 * std::size_t(in[o]) * std::size_t(rk_.stages)) {
        ranks.push_back({o + 1, std::size_t(in[o])});
        per += std::size_t(in[o]);
      }
      for (int s = 0; s < rk_.stages; ++s)
        for (const auto& [first, count] : ranks)
          for (std::size_t w = 0; w < count; ++w) {
            const double* x = in.data() + first + 6 * (std::size_t(s) * count + w);
            all.push_back({{x[0], x[1], x[2]}, {x[3], x[4], x[5]}});
          }
    }
    const std::vector<ForceMoment>& loads = size_ > 1 ? all : mine;
    ForceMoment load;
    for (int s = 0; s < rk_.stages; ++s) {
      ForceMoment stage;
      for (std::size_t w = 0; w < per; ++w) {
        const ForceMoment& l = loads[std::size_t(s) * per + w];
        stage.force = stage.force + l.force;
        stage.moment = stage.moment + l.moment;
      }
      load.force = rk_.b[s] * load.force + rk_.c[s] * stage.force;
      load.moment = rk_.b[s] * load.moment + rk_.c[s] * stage.moment;
    }
    if (size_ > 1) {
      double v[6] = {load.force[0],  load.force[1],  load.force[2],
                     load.moment[0], load.moment[1], load.moment[2]};
      broadcast(v, 6);
      load = {{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
    }
    return load;
  }
  // Every rank's values on rank 0, in rank order (empty on the others).
  std::vector<double> gather(const std::vector<double>& mine) const {
    const int count = int(mine.size());
    const auto ranks = static_cast<std::size_t>(size_);
    std::vector<int> counts(ranks), offsets(ranks + 1, 0);
    MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm_);
    for (int r = 0; r < size_; ++r)
      offsets[std::size_t(r) + 1] = offsets[std::size_t(r)] + counts[std::size_t(r)];
    std::vector<double> all(rank_ == 0 ? std::size_t(offsets.back()) : 0);
    MPI_Gatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, 0,
                comm_);
    return all;
  }
  // for_each_cell on several ranks: every cell (centre, volume, level, kappa, conserved values) to rank 0
  // in the global leaf order, visited there.
  void gathered_cells(const std::function<void(const AmrCell&)>& fn) const {
    constexpr std::size_t rec = 6 + kNumVars;
    std::vector<double> mine;
    mine.reserve(leaves_.size() * ext_.interior_cells() * rec);
    for (const Patch* p : leaves_) {
      const double* kappa = p->cut ? p->cut->kappa.data() : nullptr;
      for_interior([&](int i, int j, int k) {
        const Vec3 x = cell_center(*p, i, j, k);
        const double fluid = kappa ? kappa[interior_index(i, j, k)] : 1.0;
        mine.insert(mine.end(), {x[0], x[1], x[2], cell_volume(*p, j), double(p->level), fluid});
        for (int v = 0; v < kNumVars; ++v) mine.push_back(p->u(v, i, j, k));
      });
    }
    const std::vector<double> all = gather(mine);
    for (std::size_t c = 0; c + rec <= all.size(); c += rec)
      fn({{all[c], all[c + 1], all[c + 2]}, all[c + 3], &all[c + 6], 1, int(all[c + 4]), all[c + 5]});
  }
  static void add_totals(Totals& t, double vol, const double* u, std::size_t plane) {
    t.mass = std::fma(vol, u[IDN * plane], t.mass);
    for (int m = 0; m < 3; ++m) t.momentum[m] = std::fma(vol, u[(IM1 + m) * plane], t.momentum[m]);
    t.energy = std::fma(vol, u[IEN * plane], t.energy);
  }

  // p4est's partition (partition_for_coarsening: a family stays on one rank, so that a regrid coarsens
  // it as one process would; weights: every leaf holds n^d cells, a cut patch its window besides, see
  // partition_weight), the interiors of the leaves that change rank moved to their new owners
  // (p4est_transfer_fixed) into new patches (a cut patch's window is built again there:
  // windows_after_regrid); the others keep theirs. Nothing on one process.
  void partition() {
    if (size_ == 1) return;
    std::vector<Patch*> old;
    for_each_quadrant([&](p4est_topidx_t, p4est_quadrant_t* q) { old.push_back(patch_of(q)); });
    const std::vector<p4est_gloidx_t> before(p4est_->global_first_quadrant,
                                             p4est_->global_first_quadrant + size_ + 1);
    if (p4est_partition_ext(p4est_, 1, windows_built_ ? &partition_weight : nullptr) == 0)
      return;  // nothing shipped: the patches stay
    // the leaves in both the old and the new range keep their patches; the others' interiors move
    const p4est_gloidx_t lo = std::max(before[std::size_t(rank_)], p4est_->global_first_quadrant[rank_]),
                         hi = std::min(before[std::size_t(rank_) + 1],
                                       p4est_->global_first_quadrant[rank_ + 1]);
    auto stays = [&](p4est_gloidx_t g) { return g >= lo && g < hi; };
    const std::size_t len = ext_.interior_cells() * kNumVars;
    std::vector<double> out(old.size() * len), in(std::size_t(p4est_->local_num_quadrants) * len);
    for (std::size_t q = 0; q < old.size(); ++q) {
      if (stays(before[std::size_t(rank_)] + p4est_gloidx_t(q))) continue;
      pack_interior(old[q]->u, out.data() + q * len);
      delete old[q];
    }
    p4est_transfer_fixed(p4est_->global_first_quadrant, before.data(), comm_, 8, in.data(), out.data(),
                         len * sizeof(double));
    std::size_t q = 0;
    for_each_quadrant([&](p4est_topidx_t t, p4est_quadrant_t* quad) {
      const p4est_gloidx_t g = p4est_->global_first_quadrant[rank_] + p4est_gloidx_t(q);
      Patch* p;
      if (stays(g)) {
        p = old[std::size_t(g - before[std::size_t(rank_)])];
      } else {
        p = make_patch(t, quad);
        unpack_interior(p->u, in.data() + q * len);
      }
      ++q;
      patch_of(quad) = p;
    });
  }

  // The face ghosts of the box sides: outflow, symmetry and slip walls, and inflow directly (what
  // fill_ghost_cells writes there on a uniform grid); any other condition through fill_ghost_cells.
  void box_ghosts(Patch& p) const {
    for (int d = 0; d < kDim; ++d)
      for (int s = 0; s < 2; ++s) {
        if (!p.box_side[d][s]) continue;
        const BoundaryKind k = p.bc.side[d][s].kind;
        if (k != BoundaryKind::outflow && k != BoundaryKind::symmetry && k != BoundaryKind::slip_wall &&
            k != BoundaryKind::inflow && k != BoundaryKind::axis) {
          fill_ghost_cells(p.grid, p.bc, opt_.gamma, p.w, 1);
          return;
        }
      }
    for (int d = 0; d < kDim; ++d)
      for (int s = 0; s < 2; ++s) {
        if (!p.box_side[d][s]) continue;
        const BoundaryCondition& bc = p.bc.side[d][s];
        const std::ptrdiff_t sd = ext_.stride(d);
        for_face_ghosts(2 * d + s, [&](int i, int j, int k) {
          const std::size_t dst = ext_.index(i, j, k);
          int c[3] = {i, j, k};
          const int g = s ? c[d] - n_ + 1 : -c[d];  // the layer, 1 or 2
          if (bc.kind == BoundaryKind::inflow) {
            Primitive q = bc.inflow;
            if (bc.inflow_profile) {  // the state at the face's centre: the cell's, on the box side
              Vec3 x = cell_center(p, i, j, k);
              x[d] = amr_.box[d][s];
              q = bc.inflow_profile(x);
            }
            p.w.var(IDN)[dst] = q.rho;
            for (int m = 0; m < 3; ++m) p.w.var(IVX + m)[dst] = q.velocity[m];
            p.w.var(IPR)[dst] = q.p;
            return;
          }
          const bool outflow = bc.kind == BoundaryKind::outflow;
          const int src = outflow ? (s ? n_ - 1 : 0) : std::clamp(s ? n_ - g : g - 1, 0, n_ - 1);
          const std::size_t from = std::size_t(std::ptrdiff_t(dst) + (src - c[d]) * sd);
          for (int v = 0; v < kNumVars; ++v) p.w.var(v)[dst] = p.w.var(v)[from];
          if (!outflow) p.w.var(IVX + d)[dst] = -p.w.var(IVX + d)[dst];
          // the axis (d = 1): the mirror with radial (above) and swirl velocity odd in r
          if (bc.kind == BoundaryKind::axis) p.w.var(IVZ)[dst] = -p.w.var(IVZ)[dst];
        });
      }
  }

  // Same-level ghosts: the neighbour's cells n away along the face's direction, row by row along i
  // (rows of 2 values on x faces, of n on the others).
  void copy_same(Patch& p, const Patch& nb, int f) const {
    const int d = f / 2, s = f % 2;
    int lo[3] = {0, 0, 0}, hi[3] = {ext_.ni, ext_.nj, ext_.nk};
    lo[d] = s ? n_ : -2;
    hi[d] = s ? n_ + 2 : 0;
    const std::ptrdiff_t shift = (s ? -n_ : n_) * ext_.stride(d);
    const std::size_t len = std::size_t(hi[0] - lo[0]);
    for (int v = 0; v < kNumVars; ++v) {
      double* dst = p.w.var(v);
      const double* src = nb.w.var(v);
      for (int k = lo[2]; k < hi[2]; ++k)
        for (int j = lo[1]; j < hi[1]; ++j) {
          const std::size_t o = ext_.index(lo[0], j, k);
          const double* from = src + std::ptrdiff_t(o) + shift;
          double* __restrict to = dst + o;
#pragma omp simd
          for (std::size_t i = 0; i < len; ++i) to[i] = from[i];  // short rows: no library call
        }
    }
  }

  // Whether `fine` covers the coarse cell (i, j, k) (a ghost of `coarse`; its centre inside the fine
  // patch), and if so the fine index `a` of the lowest of the 2^d fine cells under it.
  bool fine_cells_under(const Patch& coarse, int i, int j, int k, const Patch& fine, int* a) const {
    const Vec3 x = cell_center(coarse, i, j, k);
    for (int d = 0; d < kDim; ++d)
      if (!(x[d] > fine.lo[d] && x[d] < fine.hi[d])) return false;
    a[0] = a[1] = a[2] = 0;
    for (int d = 0; d < kDim; ++d)
      a[d] = int(std::lround((x[d] - 0.5 * coarse.h[d] - fine.lo[d]) / fine.h[d]));
    return true;
  }

  // Coarse ghosts on face f of `coarse` covered by `fine`: the volume average of the fine cells.
  // Only the tangential cells near the fine patch's span are visited (one cell of margin each side;
  // the test on the centre decides).
  void restrict_ghosts(Patch& coarse, int f, const Patch& fine) const {
    int tlo[3] = {0, 0, 0}, thi[3] = {ext_.ni, ext_.nj, ext_.nk};
    for (int t = 0; t < kDim; ++t) {
      if (t == f / 2) continue;
      const int off = int(std::lround((fine.lo[t] - coarse.lo[t]) / coarse.h[t]));
      tlo[t] = std::max(0, off - 1);
      thi[t] = std::min(n_, off + n_ / 2 + 1);
    }
    for_face_ghosts(f, tlo, thi, [&](int i, int j, int k) {
      int a[3];
      if (!fine_cells_under(coarse, i, j, k, fine, a)) return;
      double uc[kNumVars];
      for (int v = 0; v < kNumVars; ++v) {
        double vals[kChildren];
        for (int c = 0; c < kChildren; ++c)
          vals[c] = fine.u(v, a[0] + (c & 1), a[1] + ((c >> 1) & 1), a[2] + (kDim == 3 ? (c >> 2) & 1 : 0));
        uc[v] = axi_ ? ring_average(fine, a[1], vals) : pairwise_sum(vals, kChildren) / kChildren;
      }
      store_primitive(coarse, i, j, k, uc);
    });
  }

  // Fine ghosts on face f of `fine` from the coarse neighbour: linear in the conserved variables with
  // MC-limited slopes (monotonized central: minmod of 2a, 2b and (a + b)/2), stored as primitives.
  // The 2^d fine ghosts of a coarse cell share its state and slopes: computed once, in `cache`
  // (per coarse cell of the face's layer: the state, then the kDim slopes).
  void prolong_ghosts(Patch& fine, int f, const Patch& coarse, ProlongCache& cache) const {
    const int dn = f / 2, half = n_ / 2;
    const int stride = (1 + kDim) * kNumVars;
    int off[3] = {0, 0, 0}, cnt[3] = {1, 1, 1};
    for (int t = 0; t < kDim; ++t)
      if (t != dn) off[t] = int(std::lround((fine.lo[t] - coarse.lo[t]) / coarse.h[t])), cnt[t] = half;
    cache.values.resize(std::size_t(cnt[0]) * cnt[1] * cnt[2] * stride);
    cache.done.assign(std::size_t(cnt[0]) * cnt[1] * cnt[2], 0);
    int layer = -1;  // the coarse cells' normal index (one layer: two fine ghost layers)
    const double gm1 = opt_.gamma - 1.0;
    auto cons = [&](const int* a, double* uc) {
      const double rho = coarse.w(IDN, a[0], a[1], a[2]);
      double ke = 0.0;
      for (int m = 0; m < 3; ++m) {
        const double vm = coarse.w(IVX + m, a[0], a[1], a[2]);
        uc[IM1 + m] = rho * vm;
        ke += rho * vm * vm;
      }
      uc[IDN] = rho;
      uc[IEN] = coarse.w(IPR, a[0], a[1], a[2]) / gm1 + 0.5 * ke;
    };
    // the coarse cell's state and slopes
    auto state = [&](const int* c, double* out) {
      double* u0 = out;
      cons(c, u0);
      for (int d = 0; d < kDim; ++d) {
        int m[3] = {c[0], c[1], c[2]}, q[3] = {c[0], c[1], c[2]};
        --m[d];
        ++q[d];
        double um[kNumVars], up[kNumVars];
        cons(m, um);
        cons(q, up);
        for (int v = 0; v < kNumVars; ++v) {
          const double a = up[v] - u0[v], b = u0[v] - um[v];
          out[(1 + d) * kNumVars + v] = minmod(minmod(2 * a, 2 * b), 0.5 * (a + b));
        }
      }
    };
    for_face_ghosts(f, [&](int i, int j, int k) {
      const Vec3 x = cell_center(fine, i, j, k);
      int c[3] = {0, 0, 0};
      double xi[3] = {0, 0, 0};
      for (int d = 0; d < kDim; ++d) {
        c[d] = int(std::floor((x[d] - coarse.lo[d]) / coarse.h[d]));
        if (c[d] < 0 || c[d] >= n_) throw std::logic_error("AMR: a prolonged ghost outside its coarse patch");
        xi[d] = (x[d] - (coarse.lo[d] + (c[d] + 0.5) * coarse.h[d])) / coarse.h[d];
      }
      if (layer < 0) layer = c[dn];
      double local[(1 + kDim) * kNumVars];
      const double* sv = local;
      std::size_t key = 0;
      bool cached = c[dn] == layer;
      for (int t = kDim - 1; t >= 0 && cached; --t) {
        if (t == dn) continue;
        const int r = c[t] - off[t];
        cached = r >= 0 && r < cnt[t];
        key = key * std::size_t(cnt[t]) + std::size_t(r);
      }
      if (cached) {
        double* slot = cache.values.data() + key * stride;
        if (!cache.done[key]) state(c, slot), cache.done[key] = 1;
        sv = slot;
      } else {
        state(c, local);
      }
      double val[kNumVars];
      std::copy(sv, sv + kNumVars, val);
      for (int d = 0; d < kDim; ++d)
        for (int v = 0; v < kNumVars; ++v) val[v] += xi[d] * sv[(1 + d) * kNumVars + v];
      store_primitive(fine, i, j, k, val);
    });
  }

  // Conserved face ghosts from the primitive ones (the regrid's slopes read them).
  void ghosts_to_conserved(Patch& p) const {
    const double gm1 = opt_.gamma - 1.0;
    for (int f = 0; f < kFaces; ++f)
      for_face_ghosts(f, [&](int i, int j, int k) {
        const double rho = p.w(IDN, i, j, k);
        double ke = 0.0;
        for (int m = 0; m < 3; ++m) {
          p.u(IM1 + m, i, j, k) = rho * p.w(IVX + m, i, j, k);
          ke += rho * p.w(IVX + m, i, j, k) * p.w(IVX + m, i, j, k);
        }
        p.u(IDN, i, j, k) = rho;
        p.u(IEN, i, j, k) = p.w(IPR, i, j, k) / gm1 + 0.5 * ke;
      });
    p.ghosts_valid = true;
  }

  // --- regrid transfers -----------------------------------------------------------------------

  // Child's cells from the parent's: U_parent + sum_d s_d xi_d, xi_d = ±1/4, minmod slopes of the
  // conserved variables (one-sided cells at a patch edge without valid ghosts: no slope); the 2^d
  // children of a parent cell sum to its content exactly. A parent cell whose children would not all
  // have positive density and pressure gets no slopes.
  void prolong_patch(const Patch& parent, Patch& child) const {
    int off[3] = {0, 0, 0};
    for (int d = 0; d < kDim; ++d) off[d] = int(std::lround((child.lo[d] - parent.lo[d]) / parent.h[d]));
    const int half = n_ / 2, gm = kDim == 3 ? half : 1;
    const double gm1 = opt_.gamma - 1.0;
    for (int K = 0; K < gm; ++K)
      for (int J = 0; J < half; ++J)
        for (int I = 0; I < half; ++I) {
          const int P[3] = {off[0] + I, off[1] + J, off[2] + K};
          double base[kNumVars], slope[3][kNumVars] = {};
          for (int v = 0; v < kNumVars; ++v) base[v] = parent.u(v, P[0], P[1], P[2]);
          for (int d = 0; d < kDim; ++d) {
            int m[3] = {P[0], P[1], P[2]}, q[3] = {P[0], P[1], P[2]};
            --m[d];
            ++q[d];
            if (!parent.ghosts_valid && (m[d] < 0 || q[d] >= n_)) continue;
            for (int v = 0; v < kNumVars; ++v)
              slope[d][v] =
                  minmod(parent.u(v, q[0], q[1], q[2]) - base[v], base[v] - parent.u(v, m[0], m[1], m[2]));
          }
          double vals[kChildren][kNumVars];
          bool ok = true;
          // axisymmetric: radial offsets from the parent cell's volume centroid (sum r xi / sum r over
          // the children), so that the children's r-weighted sum is the parent's content
          double shift[3] = {0, 0, 0};
          if (axi_) {
            const double ra = ring_radius(child, 2 * J), rb = ring_radius(child, 2 * J + 1);
            shift[1] = 0.25 * (rb - ra) / (ra + rb);
          }
          for (int c = 0; c < kChildren; ++c) {
            for (int v = 0; v < kNumVars; ++v) {
              double x = base[v];
              for (int d = 0; d < kDim; ++d) x += (((c >> d) & 1 ? 0.25 : -0.25) - shift[d]) * slope[d][v];
              vals[c][v] = x;
            }
            const double ke =
                0.5 *
                (vals[c][IM1] * vals[c][IM1] + vals[c][IM2] * vals[c][IM2] + vals[c][IM3] * vals[c][IM3]) /
                vals[c][IDN];
            ok = ok && vals[c][IDN] > 0.0 && gm1 * (vals[c][IEN] - ke) > 0.0;
          }
          for (int c = 0; c < kChildren; ++c) {
            const int i = 2 * I + (c & 1), j = 2 * J + ((c >> 1) & 1),
                      k = kDim == 3 ? 2 * K + ((c >> 2) & 1) : 0;
            for (int v = 0; v < kNumVars; ++v) child.u(v, i, j, k) = ok ? vals[c][v] : base[v];
          }
        }
  }

  // Axisymmetric forests: the volume (r-weighted) average of the four fine cells vals (x fastest) of
  // rows j and j + 1 of `fine`: sum r U / sum r.
  double ring_average(const Patch& fine, int j, const double* vals) const {
    const double r0 = ring_radius(fine, j), r1 = ring_radius(fine, j + 1);
    return (r0 * (vals[0] + vals[1]) + r1 * (vals[2] + vals[3])) / (2.0 * (r0 + r1));
  }

  // Parent's cells covered by the child: the volume average of their 2^d fine cells.
  void restrict_patch(const Patch& child, Patch& parent) const {
    int off[3] = {0, 0, 0};
    for (int d = 0; d < kDim; ++d) off[d] = int(std::lround((child.lo[d] - parent.lo[d]) / parent.h[d]));
    const int half = n_ / 2, gm = kDim == 3 ? half : 1;
    for (int K = 0; K < gm; ++K)
      for (int J = 0; J < half; ++J)
        for (int I = 0; I < half; ++I)
          for (int v = 0; v < kNumVars; ++v) {
            double vals[kChildren];
            for (int c = 0; c < kChildren; ++c)
              vals[c] =
                  child.u(v, 2 * I + (c & 1), 2 * J + ((c >> 1) & 1), kDim == 3 ? 2 * K + ((c >> 2) & 1) : 0);
            parent.u(v, off[0] + I, off[1] + J, off[2] + K) =
                axi_ ? ring_average(child, 2 * J, vals) : pairwise_sum(vals, kChildren) / kChildren;
          }
  }

  // The gradient tag: max over cells and directions of |q(+1) - q(-1)| / (2 q), q density and pressure.
  double indicator(const Patch& p) const {
    double e = 0.0;
    for_interior([&](int i, int j, int k) {
      for (int d = 0; d < kDim; ++d) {
        int m[3] = {i, j, k}, q[3] = {i, j, k};
        --m[d];
        ++q[d];
        for (int v : {int(IDN), int(IPR)}) {
          const double diff = std::fabs(p.w(v, q[0], q[1], q[2]) - p.w(v, m[0], m[1], m[2]));
          e = std::max(e, diff / (2.0 * std::fabs(p.w(v, i, j, k))));
        }
      }
    });
    return e;
  }

  // --- fluxes and the update ------------------------------------------------------------------

  // The faces of one plane normal to direction d, and a face's index in it (its tangential indices).
  std::size_t plane_count(int d) const {
    return ext_.interior_cells() / std::size_t(ext_.n(d));
  }
  std::size_t plane_index(int d, int i, int j, int k) const {
    return d == 0   ? std::size_t(k) * ext_.nj + j
           : d == 1 ? std::size_t(k) * ext_.ni + i
                    : std::size_t(j) * ext_.ni + i;
  }

  // The primitive cells of a row in the frame of direction d (the sweep's permuted components).
  ConstRow cells(const Patch& p, int d, std::size_t o) const {
    const Field& w = p.w;
    return {{w.var(IDN) + o, w.var(IVX + d) + o, w.var(IVX + (d + 1) % 3) + o, w.var(IVX + (d + 2) % 3) + o,
             w.var(IPR) + o}};
  }

  // The sweep's positivity fallback: a face whose reconstructed states are not all positive takes the
  // first-order states (the cell averages) on both sides.
  void positivity_fallback(const Patch& p, int d, std::size_t of, int n, const Row& wl, const Row& wr) const {
    const ConstRow cl = cells(p, d, of - ext_.stride(d)), cr = cells(p, d, of);
    const double *l0 = wl.v[0], *l4 = wl.v[4], *r0 = wr.v[0], *r4 = wr.v[4];
    int any = 0;  // usually none: a vectorised test first, the face-by-face blend only then
#pragma omp simd reduction(| : any)
    for (int i = 0; i < n; ++i) any |= !(l0[i] > 0.0 && l4[i] > 0.0 && r0[i] > 0.0 && r4[i] > 0.0);
    if (!any) return;
    for (int i = 0; i < n; ++i) {
      if (wl.v[0][i] > 0.0 && wl.v[4][i] > 0.0 && wr.v[0][i] > 0.0 && wr.v[4][i] > 0.0) continue;
      for (int v = 0; v < kNumVars; ++v) wl.v[v][i] = cl.v[v][i], wr.v[v][i] = cr.v[v][i];
    }
  }

  // One patch's stage, row by row along i as the uniform block's sweep (docs/cfd.md, "Flow solver"):
  // per row (j, k) its x-faces, the y-faces above it and the z-faces above it (face states rolled
  // from row to row and plane to plane), each reconstruct -> positivity fallback -> flux -> added to
  // the row's dU, then the row's update. The kernels see the same rows as a sweep per direction would
  // (x: n + 2 cells from i = -1; y, z: n cells), so the arithmetic is that of one. On a face a finer
  // neighbour covers, the flux row takes the refluxed values; on a face a coarser neighbour has, the
  // fluxes are kept for it (fine_face).
  // save: the first stage, which also keeps u as the step's start u0 (row by row, as it updates).
  void sweep(Patch& p, PatchScratch& S, double a, double b, double cdt, bool save) const {
    S.refluxed.fill(false);
    for (const Neighbour& nb : p.reflux_from) reflux(*nb.patch, nb.face, p, S);
    const double gamma = opt_.gamma;
    const int n = n_, nk = ext_.nk;
    const bool z = kDim == 3;
    const std::ptrdiff_t sy = ext_.stride(1), sz = z ? ext_.stride(2) : 0;
    auto recon = [&](int d, std::size_t o, int len, const Row& lo, const Row& hi) {
      const std::ptrdiff_t s = ext_.stride(d);
      recon_(cells(p, d, o - s), cells(p, d, o), cells(p, d, o + s), len, gamma, lo, hi);
    };
    // faces between the cells o - stride(d) and o (len of them): states wl, wr -> flux
    auto faces = [&](int d, std::size_t o, int len, const Row& wl, const Row& wr, const Row& fl) {
      positivity_fallback(p, d, o, len, wl, wr);
      flux_(wl, wr, len, gamma, fl);
      if (shock_fix_) shock_fix_row(p.shock.data() + o, ext_.stride(d), d, len, wl, wr, gamma, fl);
      if (p.cut) apertures(*p.cut, d, o, len, fl);
    };
    if (z)
      for (int j = 0; j < n; ++j) {  // the z-faces below plane 0
        recon(2, ext_.index(0, j, -1), n, S.zlo.row(), plane_row(S.zhi_prev, j));
        recon(2, ext_.index(0, j, 0), n, S.zlo.row(), plane_row(S.zhi_cur, j));
        faces(2, ext_.index(0, j, 0), n, plane_row(S.zhi_prev, j), S.zlo.row(), plane_row(S.zflux_prev, j));
        face_plane(p, S, 2, 0, 0, j, plane_row(S.zflux_prev, j));
      }
    if (z) std::swap(S.zhi_prev, S.zhi_cur);
    for (int k = 0; k < nk; ++k) {
      // the y-faces below row 0
      recon(1, ext_.index(0, -1, k), n, S.ylo.row(), S.yhi_prev.row());
      recon(1, ext_.index(0, 0, k), n, S.ylo.row(), S.yhi.row());
      faces(1, ext_.index(0, 0, k), n, S.yhi_prev.row(), S.ylo.row(), S.yflux_prev.row());
      face_plane(p, S, 1, 0, k, 0, S.yflux_prev.row());
      std::swap(S.yhi_prev, S.yhi);
      for (int j = 0; j < n; ++j) {
        const std::size_t o = ext_.index(0, j, k);
        recon(0, o - 1, n + 2, S.xlo.row(), S.xhi.row());
        faces(0, o, n + 1, S.xhi.row(), S.xlo.row(1), S.xflux.row());
        x_face_ends(p, S, j, k);
        accumulate(S, 0, S.xflux.row(), S.xflux.row(1), inv_h(p, 0), true);
        recon(1, o + sy, n, S.ylo.row(), S.yhi.row());
        faces(1, o + sy, n, S.yhi_prev.row(), S.ylo.row(), S.yflux.row());
        face_plane(p, S, 1, j + 1, k, 0, S.yflux.row());
        if (axi_)
          accumulate_radial(p, S, j, S.yflux_prev.row(), S.yflux.row());
        else
          accumulate(S, 1, S.yflux_prev.row(), S.yflux.row(), inv_h(p, 1), false);
        std::swap(S.yflux_prev, S.yflux);
        std::swap(S.yhi_prev, S.yhi);
        if (z) {
          recon(2, o + sz, n, S.zlo.row(), plane_row(S.zhi_cur, j));
          faces(2, o + sz, n, plane_row(S.zhi_prev, j), S.zlo.row(), plane_row(S.zflux_cur, j));
          face_plane(p, S, 2, k + 1, 0, j, plane_row(S.zflux_cur, j));
          accumulate(S, 2, plane_row(S.zflux_prev, j), plane_row(S.zflux_cur, j), inv_h(p, 2), false);
        }
        if (axi_) axisymmetric_source(p, S, o, j);
        if (p.cut) cut_walls(p, S, j, k);
        update_row(p, S, j, k, a, b, cdt, save);
        // nothing of this stage reads row (j, k)'s primitives any more (the stencils of the rows and
        // planes after it start at j + 1 and k + 1): the next stage's are converted while it is in cache
        // (cut patches: after the redistribution, which may still change them)
        if (!p.cut) primitives_of(p, j, k);
      }
      if (z) {
        std::swap(S.zhi_prev, S.zhi_cur);
        std::swap(S.zflux_prev, S.zflux_cur);
      }
    }
  }

  static double inv_h(const Patch& p, int d) {
    return 1.0 / p.h[d];
  }
  // Row j of a plane buffer (nj rows of ni)
  Row plane_row(RowBuffer& b, int j) const {
    return b.row().shifted(std::ptrdiff_t(j) * ext_.ni);
  }

  // A row of y- or z-face fluxes (face-normal frame) at normal index m of direction d, tangential row
  // (t1 = k for y, j for z): on the patch's first or last face plane it is refluxed or kept.
  void face_plane(Patch& p, PatchScratch& S, int d, int m, int k, int j, const Row& fl) const {
    if (m != 0 && m != n_) return;
    const int f = 2 * d + (m == n_);
    const std::size_t np = plane_count(d), t0 = d == 1 ? plane_index(1, 0, 0, k) : plane_index(2, 0, j, 0);
    if (S.refluxed[f])
      for (int v = 0; v < kNumVars; ++v)
        std::copy_n(S.reflux[f].data() + face_frame_conserved_index(d, v) * np + t0, n_, fl.v[v]);
    else if (!p.fine_face[f].empty())
      for (int v = 0; v < kNumVars; ++v)
        std::copy_n(fl.v[v], n_, p.fine_face[f].data() + face_frame_conserved_index(d, v) * np + t0);
  }
  // The x-row's first and last faces (i = 0, n), likewise.
  void x_face_ends(Patch& p, PatchScratch& S, int j, int k) const {
    const Row fl = S.xflux.row();
    const std::size_t np = plane_count(0), t = plane_index(0, 0, j, k);
    for (int s = 0; s < 2; ++s) {
      const int i = s ? n_ : 0;
      if (S.refluxed[s])
        for (int v = 0; v < kNumVars; ++v) fl.v[v][i] = S.reflux[s][v * np + t];
      else if (!p.fine_face[s].empty())
        for (int v = 0; v < kNumVars; ++v) p.fine_face[s][v * np + t] = fl.v[v][i];
    }
  }

  // dU[cons] (first: =, else +=) (lower-face flux - upper-face flux) / h_d
  void accumulate(PatchScratch& S, int d, const Row& flo, const Row& fhi, double scale, bool first) const {
    accumulate_flux_difference(S.du.row(), d, flo, fhi, ext_.ni, scale, first);
  }

  // Axisymmetric forests, the radial faces of row j: dU += (F_lo r_lo - F_hi r_hi) / (r_c dr), the
  // uniform axisymmetric block's weights in its order of operations.
  void accumulate_radial(const Patch& p, PatchScratch& S, int j, const Row& flo, const Row& fhi) const {
    const double den = ring_radius(p, j) * p.h[1];
    accumulate_radial_flux_difference(S.du.row(), flo, fhi, ext_.ni, face_radius(p, j) / den,
                                      face_radius(p, j + 1) / den, false);
  }

  // The geometric source of the axisymmetric equations per unit volume of row j, as the uniform block's:
  // radial momentum (p + rho w^2) / r_c, swirl momentum -rho v w / r_c (v radial, w swirl velocity).
  void axisymmetric_source(const Patch& p, PatchScratch& S, std::size_t o, int j) const {
    const double inv_r = 1.0 / ring_radius(p, j);
    const double *rho = p.w.var(IDN) + o, *vr = p.w.var(IVY) + o, *vs = p.w.var(IVZ) + o,
                 *pr = p.w.var(IPR) + o;
    double* __restrict dr = S.du.row().v[IM2];
    double* __restrict dt = S.du.row().v[IM3];
#pragma omp simd
    for (int i = 0; i < ext_.ni; ++i) {
      dr[i] += inv_r * (pr[i] + rho[i] * vs[i] * vs[i]);
      dt[i] -= inv_r * rho[i] * vr[i] * vs[i];
    }
  }

  // Refluxing (Berger & Colella 1989): at every coarse-fine face the coarse patch's flux becomes the
  // mean of the 2^(d-1) fine fluxes through it, so both sides move the same content. The faces of
  // `coarse` that `fine` covers through its face f, into the scratch's plane for that face of coarse.
  void reflux(const Patch& fine, int f, const Patch& coarse, PatchScratch& S) const {
    const int d = f / 2;
    const int cf = 2 * d + (f % 2 ? 0 : 1);  // the coarse patch's face
    int off[3] = {0, 0, 0}, cnt[3] = {1, 1, 1};
    for (int t = 0; t < kDim; ++t)
      if (t != d) off[t] = int(std::lround((fine.lo[t] - coarse.lo[t]) / coarse.h[t])), cnt[t] = n_ / 2;
    const std::size_t np = plane_count(d);
    const double* ff_flux = fine.fine_face[f].data();
    double* out = S.reflux[cf].data();
    S.refluxed[cf] = true;
    const int nsub = kHalf;
    for (int K = 0; K < cnt[2]; ++K)
      for (int J = 0; J < cnt[1]; ++J)
        for (int I = 0; I < cnt[0]; ++I) {
          const int C[3] = {off[0] + I, off[1] + J, off[2] + K};
          const std::size_t fc = plane_index(d, C[0], C[1], C[2]);
          std::size_t ff[kHalf];
          int sub = 0;
          for (int b = 0; b < 4 && sub < nsub; ++b) {
            int F[3] = {2 * I, 2 * J, 2 * K}, bit = 0;
            for (int t = 0; t < kDim; ++t)
              if (t != d) F[t] += (b >> bit++) & 1;
            if (kDim == 2) F[2] = 0;
            if ((kDim == 2 && b >= 2)) break;
            ff[sub++] = plane_index(d, F[0], F[1], F[2]);
          }
          if (axi_ && d == 0) {  // x-faces of rings: the fine fluxes weighted by their rings' radii
            const double r0 = ring_radius(fine, 2 * J), r1 = ring_radius(fine, 2 * J + 1);
            for (int var = 0; var < kNumVars; ++var)
              out[var * np + fc] =
                  (r0 * ff_flux[var * np + ff[0]] + r1 * ff_flux[var * np + ff[1]]) / (r0 + r1);
            continue;
          }
          for (int var = 0; var < kNumVars; ++var) {
            double vals[kHalf];
            for (int s = 0; s < nsub; ++s) vals[s] = ff_flux[var * np + ff[s]];
            out[var * np + fc] = pairwise_sum(vals, nsub) / nsub;
          }
        }
  }

  // U = a U0 + b U + c dt dU of row (j, k) (save: U0 = U first), and its check.
  void update_row(Patch& p, PatchScratch& S, int j, int k, double a, double b, double cdt, bool save) const {
    const int ni = ext_.ni;
    const double gm1 = opt_.gamma - 1.0;
    const std::size_t o = ext_.index(0, j, k);
    const Row dr = S.du.row();
    const std::size_t row = std::size_t(k) * ext_.nj + j;
    // cut patches: dU times 1/kappa, 0 in solid cells (dU = -dt/(kappa V) sum), as the block's rows
    const double* mask = p.cut && p.cut->row_kappa[row] ? p.cut->inv_kappa.data() + row * ni : nullptr;
    for (int v = 0; v < kNumVars; ++v) {
      const double* __restrict du = dr.v[v];
      double* __restrict out = p.u.var(v) + o;
      double* __restrict base = p.u0.data() + v * ext_.interior_cells() + row * ni;
      if (mask) {
        const double* __restrict m = mask;
        if (save) {
#pragma omp simd
          for (int i = 0; i < ni; ++i) {
            const double x = out[i];
            base[i] = x;
            out[i] = a * x + b * x + cdt * m[i] * du[i];
          }
        } else {
#pragma omp simd
          for (int i = 0; i < ni; ++i) out[i] = a * base[i] + b * out[i] + cdt * m[i] * du[i];
        }
      } else if (save) {
#pragma omp simd
        for (int i = 0; i < ni; ++i) {
          const double x = out[i];
          base[i] = x;
          out[i] = a * x + b * x + cdt * du[i];
        }
      } else {
#pragma omp simd
        for (int i = 0; i < ni; ++i) out[i] = a * base[i] + b * out[i] + cdt * du[i];
      }
    }
    const double* r = p.u.var(IDN) + o;
    const double *m1 = p.u.var(IM1) + o, *m2 = p.u.var(IM2) + o, *m3 = p.u.var(IM3) + o;
    const double* en = p.u.var(IEN) + o;
    int bad = 0;
#pragma omp simd reduction(| : bad)
    for (int i = 0; i < ni; ++i) {
      const double eint = en[i] - 0.5 * (m1[i] * m1[i] + m2[i] * m2[i] + m3[i] * m3[i]) / r[i];
      bad |= !(r[i] > 0.0 && gm1 * eint > 0.0 && eint < std::numeric_limits<double>::infinity());
    }
    if (!bad) return;
    // cut patches: the cells redistribution may change are checked after it
    const std::uint8_t* touched = p.cut ? p.cut->touched_at.data() + row * ni : nullptr;
    for (int i = 0; i < ni; ++i) {
      const double eint = en[i] - 0.5 * (m1[i] * m1[i] + m2[i] * m2[i] + m3[i] * m3[i]) / r[i];
      if (r[i] > 0.0 && gm1 * eint > 0.0 && eint < std::numeric_limits<double>::infinity()) continue;
      if (touched && touched[i]) continue;
      const Vec3 x = cell_center(p, i, j, k);
      throw std::runtime_error("AMR: non-physical state after the update at (" + std::to_string(x[0]) + ", " +
                               std::to_string(x[1]) + ", " + std::to_string(x[2]) + ") m, level " +
                               std::to_string(p.level));
    }
  }

  // --- AUSM-DV's shock fix (docs/cfd.md, "Adaptive refinement", the shock fix on patches) ----------

  // The step's shock flags, once per step on its initial state after the ghost fill (Solver::step):
  // each patch's interior by the block's pair test (shock_flags_row reads the cells one away: the
  // interior and the first layer of face ghosts, which hold the neighbours' values, prolonged or
  // restricted ones across a coarse-fine face, or the box's conditions); then the flags of that first
  // ghost layer, which the sweep reads on the faces at the patch's sides. Those are not tested on the
  // patch: a face ghost's pair test transverse to its face reads its neighbours along the face, at the
  // patch's ends the edge and corner ghosts the forest never fills. A face ghost takes the flags of the
  // cell that holds it instead: the same-level neighbour's, bit for bit the block's flag of that cell;
  // a fine ghost those of the coarse cell it lies in (a shock through that coarse cell at its spacing);
  // a coarse ghost the union of the 2^d fine cells under it (not read: the coarse patch's flux on a
  // coarse-fine face is the refluxed fine one); at the box, box_shocks. Several ranks: the face
  // neighbours' interior flags travel as their interiors do, before the ghosts take them.
  void detect_shocks() {
    guarded([&] {
      parallel_for(int(leaves_.size()),
                   [&](int q, int t) { interior_shocks(*leaves_[q], scratch_[t].sound); });
    });
    exchange(
        ext_.interior_cells(), [&](std::size_t q, int r) { return contains(face_ranks_[q], r); },
        [&](int g) { return face_ghost_[std::size_t(g)] != 0; },
        [&](std::size_t q, double* out) { pack_shocks(*leaves_[q], out); },
        [&](int g, double* in) { unpack_shocks(*ghosts_[std::size_t(g)], in); });
    guarded([&] {
      parallel_for(int(leaves_.size()), [&](int q, int) {
        Patch& p = *leaves_[q];
        for (const Neighbour& nb : p.same) same_shocks(p, *nb.patch, nb.face);
        for (const Neighbour& nb : p.restrict_from) restricted_shocks(p, nb.face, *nb.patch);
        for (const Neighbour& nb : p.prolong_from) prolonged_shocks(p, nb.face, *nb.patch);
        for (int d = 0; d < kDim; ++d)
          for (int s = 0; s < 2; ++s)
            if (p.box_side[d][s]) box_shocks(p, d, s);
      });
    });
  }

  // The interior's flags: the sound speeds of the interior and the first ghost layer (Solver's
  // expression), then the block's row kernel.
  void interior_shocks(Patch& p, std::vector<double>& sound) const {
    const double gamma = opt_.gamma;
    const double *w0 = p.w.var(IDN), *wp = p.w.var(IPR);
    double* __restrict cs = sound.data();
    const int k0 = kDim == 3 ? -1 : 0, k1 = kDim == 3 ? ext_.nk : 0;
    for (int k = k0; k <= k1; ++k)
      for (int j = -1; j <= n_; ++j) {
        const std::size_t o = ext_.index(-1, j, k);
#pragma omp simd
        for (int i = 0; i < n_ + 2; ++i) cs[o + i] = std::sqrt(gamma * wp[o + i] / w0[o + i]);
      }
    const bool act[3] = {true, true, kDim == 3};
    for (int k = 0; k < ext_.nk; ++k)
      for (int j = 0; j < n_; ++j) {
        const std::size_t o = ext_.index(0, j, k);
        shock_flags_row(p.w.var(IVX) + o, p.w.var(IVY) + o, p.w.var(IVZ) + o, cs + o, ext_.stride(1),
                        ext_.stride(2), act, n_, p.shock.data() + o);
      }
  }

  // The interior's flags to a buffer and back (several ranks), in interior order.
  void pack_shocks(const Patch& p, double* out) const {
    std::size_t t = 0;
    for_interior([&](int i, int j, int k) { out[t++] = double(p.shock[ext_.index(i, j, k)]); });
  }
  void unpack_shocks(Patch& p, const double* in) const {
    std::size_t t = 0;
    for_interior([&](int i, int j, int k) { p.shock[ext_.index(i, j, k)] = std::uint8_t(in[t++]); });
  }

  // The first layer of the face ghosts of face f (what the sweep's shock fix reads there).
  template <class Fn>
  void for_first_ghosts(int f, Fn&& fn) const {
    const int d = f / 2, m = f % 2 ? n_ : -1;
    for_face_ghosts(f, [&](int i, int j, int k) {
      const int c[3] = {i, j, k};
      if (c[d] == m) fn(i, j, k);
    });
  }
  // Same level: the neighbour's cell n away along the face's direction.
  void same_shocks(Patch& p, const Patch& nb, int f) const {
    const std::ptrdiff_t shift = (f % 2 ? -n_ : n_) * ext_.stride(f / 2);
    for_first_ghosts(f, [&](int i, int j, int k) {
      const std::size_t c = ext_.index(i, j, k);
      p.shock[c] = nb.shock[std::size_t(std::ptrdiff_t(c) + shift)];
    });
  }
  // A fine patch's ghosts on face f: the coarse cell each lies in.
  void prolonged_shocks(Patch& fine, int f, const Patch& coarse) const {
    for_first_ghosts(f, [&](int i, int j, int k) {
      const Vec3 x = cell_center(fine, i, j, k);
      int c[3] = {0, 0, 0};
      for (int d = 0; d < kDim; ++d) c[d] = int(std::floor((x[d] - coarse.lo[d]) / coarse.h[d]));
      fine.shock[ext_.index(i, j, k)] = coarse.shock[ext_.index(c[0], c[1], c[2])];
    });
  }
  // A coarse patch's ghosts on face f that `fine` covers: the union of the fine cells under each.
  void restricted_shocks(Patch& coarse, int f, const Patch& fine) const {
    for_first_ghosts(f, [&](int i, int j, int k) {
      int a[3];
      if (!fine_cells_under(coarse, i, j, k, fine, a)) return;
      std::uint8_t flags = 0;
      for (int c = 0; c < kChildren; ++c)
        flags |= fine.shock[ext_.index(a[0] + (c & 1), a[1] + ((c >> 1) & 1),
                                       a[2] + (kDim == 3 ? (c >> 2) & 1 : 0))];
      coarse.shock[ext_.index(i, j, k)] = flags;
    });
  }
  // The box's side s of direction d. A copied or mirrored ghost (outflow, symmetry, slip wall, axis: the
  // velocity along the face and the sound speed of the cell beside it) has that cell's flags transverse
  // to the face, which is what the block's pair test over its ghost layer gives (its edge ghosts are the
  // same copies); the flag normal to the face is not read. A state the condition sets (inflow, far
  // field, pressure outlet) is tested along the ghost layer itself, within the patch's span: a uniform
  // inflow is never flagged, the block's too unless its velocity along the face is supersonic.
  void box_shocks(Patch& p, int d, int s) const {
    const BoundaryKind kind = p.bc.side[d][s].kind;
    const bool copied = kind == BoundaryKind::outflow || kind == BoundaryKind::symmetry ||
                        kind == BoundaryKind::slip_wall || kind == BoundaryKind::axis;
    const std::uint8_t normal = std::uint8_t(1u << d);
    const std::ptrdiff_t to_cell = (s ? -1 : 1) * ext_.stride(d);
    const double gamma = opt_.gamma;
    for_first_ghosts(2 * d + s, [&](int i, int j, int k) {
      const std::size_t g = ext_.index(i, j, k);
      if (copied) {
        p.shock[g] = std::uint8_t(p.shock[std::size_t(std::ptrdiff_t(g) + to_cell)] & ~normal);
        return;
      }
      const int at[3] = {i, j, k};
      auto speed = [&](std::size_t c, int t, double sign) {
        return p.w.var(IVX + t)[c] + sign * std::sqrt(gamma * p.w.var(IPR)[c] / p.w.var(IDN)[c]);
      };
      auto pair = [&](std::size_t a, std::size_t b, int t) {
        return (speed(a, t, -1) > 0.0 && speed(b, t, -1) < 0.0) ||
               (speed(a, t, 1) > 0.0 && speed(b, t, 1) < 0.0);
      };
      std::uint8_t flags = 0;
      for (int t = 0; t < kDim; ++t) {
        if (t == d) continue;
        const std::size_t st = std::size_t(ext_.stride(t));
        const bool lo = at[t] > 0 && pair(g - st, g, t), hi = at[t] < n_ - 1 && pair(g, g + st, t);
        if (lo || hi) flags |= std::uint8_t(1u << t);
      }
      p.shock[g] = flags;
    });
  }

  // --- cut-cell walls (see CutWindow) -----------------------------------------------------------

  // The spacing the body's cells have (max_level's, the largest of the active directions).
  double body_spacing() const {
    double h = 0.0;
    for (int d = 0; d < kDim; ++d) h = std::max(h, tree_len_[d] / (double(n_) * double(1 << amr_.max_level)));
    return h;
  }
  // The body's spacing along d (max_level's).
  double body_spacing(int d) const {
    return tree_len_[d] / (double(n_) * double(1 << amr_.max_level));
  }
  // The body's tag: whether the box [lo, hi] may hold a window cell that feeds its patch, i.e. lies
  // within kWindow cells per direction of a near cell (a cell at max_level whose centre is within
  // kGeometryReach cells of the surface, on either side; see CutWindow): the lattice cells of the box
  // grown by kWindow per direction searched for a near cell (any_near_cell). The solid deeper than that
  // is not tagged: it may lie on any level (build_window gives it the solid's fixed geometry alone).
  bool body_tagged(const Vec3& lo, const Vec3& hi) const {
    if (!shape_) return false;
    std::int64_t a[3] = {0, 0, 0}, b[3] = {1, 1, 1};
    for (int d = 0; d < kDim; ++d) {
      const std::int64_t cells_d = std::int64_t(amr_.trees[d]) * n_ << amr_.max_level;
      a[d] = std::max<std::int64_t>(0, std::llround((lo[d] - amr_.box[d][0]) / body_spacing(d)) - kWindow);
      b[d] =
          std::min<std::int64_t>(cells_d, std::llround((hi[d] - amr_.box[d][0]) / body_spacing(d)) + kWindow);
    }
    return any_near_cell(a, b);
  }
  // Whether a cell at max_level with indices in [a, b) is near the body (|distance| below the reach),
  // by bisection of the index box (the shape's distance being 1-Lipschitz): a part is out when the
  // distance at the centre of its cells' centres, plus or less their half diagonal, stays beyond the
  // reach on one side of the surface, in when both stay within it, a single cell by its centre's
  // distance. The reach a relative 1e-9 wider than build_window's test, whose centres (the patch's)
  // differ from these by round-off. 2-D: in the plane z = centre, as the block samples it.
  bool any_near_cell(const std::int64_t* a, const std::int64_t* b) const {
    const double reach = kGeometryReach * body_spacing() * (1.0 + 1e-9);
    Vec3 c{0, 0, 0};
    double r2 = 0.0;
    int split = -1;
    for (int d = 0; d < 3; ++d) {
      if (d >= kDim) {
        c[d] = 0.5 * (amr_.box[d][0] + amr_.box[d][1]);
        continue;
      }
      const double x0 = amr_.box[d][0] + (double(a[d]) + 0.5) * body_spacing(d),
                   x1 = amr_.box[d][0] + (double(b[d]) - 0.5) * body_spacing(d);
      c[d] = 0.5 * (x0 + x1);
      r2 += 0.25 * (x1 - x0) * (x1 - x0);
      if (b[d] - a[d] > 1 && (split < 0 || b[d] - a[d] > b[split] - a[split])) split = d;
    }
    const double dist = shape_->distance(c), r = std::sqrt(r2);
    if (split < 0) return std::fabs(dist) < reach;
    if (dist - r >= reach || dist + r <= -reach) return false;
    if (dist + r < reach && dist - r > -reach) return true;
    const std::int64_t mid = a[split] + (b[split] - a[split]) / 2;
    std::int64_t b1[3] = {b[0], b[1], b[2]}, a2[3] = {a[0], a[1], a[2]};
    b1[split] = mid;
    a2[split] = mid;
    return any_near_cell(a, b1) || any_near_cell(a2, b);
  }

  // The index of the patch's interior cell (i, j, k) in interior order (rows without ghosts).
  std::size_t interior_index(int i, int j, int k) const {
    return (std::size_t(k) * ext_.nj + std::size_t(j)) * ext_.ni + std::size_t(i);
  }
  // The cell of the forest's lattice at max_level with global indices g: its key.
  std::int64_t global_key(const std::int64_t* g) const {
    std::int64_t key = 0;
    for (int d = kDim - 1; d >= 0; --d)
      key = key * (std::int64_t(amr_.trees[d]) * n_ << amr_.max_level) + g[d];
    return key;
  }
  // The global indices at the patch's level of its cell (0, 0, 0).
  void patch_origin(const Patch& p, std::int64_t* g) const {
    for (int d = 0; d < 3; ++d) g[d] = d < kDim ? std::llround((p.lo[d] - amr_.box[d][0]) / p.h[d]) : 0;
  }
  std::string where(const Vec3& x) const {
    return "(" + std::to_string(x[0]) + ", " + std::to_string(x[1]) + ", " + std::to_string(x[2]) + ") m";
  }

  // Every patch near the body gets its window's geometry (build_window), then the windows' sources
  // (windows_ready). Several ranks: the forest's ghost layer made deep enough first (collect, with the
  // shape set); the refusals agreed on (the first patch's in the global leaf order, one process's).
  void build_windows() {
    if (size_ > 1) collect();
    pin();
    // in parallel: each patch's geometry is its own (the shape's distance is read only), and the error
    // rethrown is the first patch's in leaf order, as one thread's
    guarded([&] {
      parallel_for(int(leaves_.size()), [&](int i, int) { build_window(*leaves_[std::size_t(i)]); });
    });
    agree();
    windows_built_ = true;
    windows_ready();
    if (size_ > 1) {  // the partition weighted by the windows (partition_weight)
      partition();
      collect();
    }
  }

  // A patch near the body gets the geometry of its cells (the uniform block's, from a window of the
  // whole patch grown by kWindow), kept if its own cells hold something of it (a cut or solid cell, a
  // closed or partial face, an image point, a cell redistribution changes); the others run the
  // bodiless code. The stage's work (gathers, image states, redistribution, wall faces) then runs on a
  // window about the cells that read the state through the geometry only, rebuilt over their box grown
  // by kWindow (see CutWindow); none if there are none (a patch of covered cells far from the fluid).
  // Refuses what would break the design rule or the block's own refusal (a split cell). The geometry
  // depends only on the patch's box and the shape: the same on whichever rank builds it.
  void build_window(Patch& p) {
    p.cut.reset();
    p.window_checked = true;
    if (!body_tagged(p.lo, p.hi)) {
      // no cell of it (nor within kWindow of it) within kGeometryReach of the surface, so all of its
      // cells' centres lie on one side (the distance is 1-Lipschitz; two adjacent centres on opposite
      // sides would straddle 2 kGeometryReach cells), each wholly there: fluid, the bodiless code;
      // solid, the solid's fixed geometry at whatever level the patch is. A cell that breaks that (a
      // "distance" that is not one, which the tag's bisection trusted) is refused as a near cell off
      // max_level.
      const bool solid = shape_->distance(cell_center(p, 0, 0, 0)) < 0.0;
      for_interior([&](int i, int j, int k) {
        const Vec3 x = cell_center(p, i, j, k);
        const double phi = shape_->distance(x);
        if (!(std::fabs(phi) < kGeometryReach * body_spacing() || (phi < 0.0) != solid)) return;
        if (p.level != amr_.max_level)
          throw std::invalid_argument("AmrSolver::set_body: the cell at " + where(x) + " of the patch at " +
                                      where(p.lo) +
                                      " near the body is not at max_level (the body's tag did not reach it)");
        throw std::invalid_argument(
            "AmrSolver::set_body: the cell at " + where(x) +
            " lies within kGeometryReach cells of the surface, or across it from its "
            "patch's other cells, outside the body's tag (the shape's distance must be "
            "the signed distance)");
      });
      if (solid) p.cut = solid_geometry();
      return;
    }
    bool near = false;
    for_interior([&](int i, int j, int k) {
      near = near || std::fabs(shape_->distance(cell_center(p, i, j, k))) < kGeometryReach * body_spacing();
    });
    if (!near) {  // tagged, but every cell beyond the reach (a family's other patches are near)
      if (shape_->distance(cell_center(p, 0, 0, 0)) < 0.0) p.cut = solid_geometry();
      return;
    }
    if (p.level != amr_.max_level)
      throw std::invalid_argument("AmrSolver::set_body: the patch at " + where(p.lo) +
                                  " near the body is not at max_level (the body's tag did not reach it)");
    auto w = std::make_unique<CutWindow>();
    const int whole_lo[3] = {0, 0, 0}, whole_hi[3] = {ext_.ni - 1, ext_.nj - 1, ext_.nk - 1};
    bool at_box[3][2];
    make_window(p, *w, whole_lo, whole_hi, at_box);
    int q[3];
    {
      const CutCellGeometry& g = *w->body->cut_cells();
      for (const std::size_t c : g.refused())
        if (in_patch(*w, c, q))
          throw std::invalid_argument("AmrSolver::set_body: cut-cell walls: the cell at " +
                                      where(cell_center(p, q[0], q[1], q[2])) +
                                      " holds fluid on both sides of a wall thinner than the cell (too much "
                                      "of it to cover); raise max_level below the wall's thickness");
    }
    bool keep = fixed_geometry(*w);
    // the cells that read the state through the geometry: cut cells, covered cells with an image
    // point, cells redistribution may change; their box [lo, hi]
    int lo[3] = {INT_MAX, INT_MAX, INT_MAX}, hi[3] = {-1, -1, -1};
    const std::size_t counts[3] = {stage_lists(p, *w, at_box, lo, hi), w->image.size(), w->touched.size()};
    keep = keep || counts[0] > 0 || counts[1] > 0 || counts[2] > 0;
    if (!keep) return;
    if (hi[0] < 0) {  // nothing reads the state: the fixed geometry alone, no window
      w->body.reset();
      p.cut = std::move(w);
      return;
    }
    for (int d = 0; d < kDim; ++d) w->trimmed = w->trimmed || lo[d] > 0 || hi[d] < n_ - 1;
    if (w->trimmed) {  // the window about them, the same lists from it (the design rule: the same cells)
      make_window(p, *w, lo, hi, at_box);
      int l2[3] = {INT_MAX, INT_MAX, INT_MAX}, h2[3] = {-1, -1, -1};
      const std::size_t again[3] = {stage_lists(p, *w, at_box, l2, h2), w->image.size(), w->touched.size()};
      for (int d = 0; d < 3; ++d)
        if (again[d] != counts[d] || l2[d] != lo[d] || h2[d] != hi[d])
          throw std::logic_error("AmrSolver::set_body: the trimmed window of the patch at " + where(p.lo) +
                                 " holds other cut, image or redistributed cells than the whole one (the "
                                 "design rule: docs/cfd.md, \"Adaptive refinement\")");
    }
    // the window's lattice at max_level (resolve_windows finds the patches that hold it), and its cells
    // within kWindow per direction of a cell that reads (those must be gathered)
    w->fed = fed_cells(*w);
    const Extent& we = w->grid.extent();
    std::int64_t g0[3];
    patch_origin(p, g0);
    for (int k = 0; k < we.nk; ++k)
      for (int j = 0; j < we.nj; ++j)
        for (int i = 0; i < we.ni; ++i) {
          const std::int64_t gl[3] = {g0[0] + i - w->off[0], g0[1] + j - w->off[1], g0[2] + k - w->off[2]};
          w->global.push_back(global_key(gl));
        }
    w->w = Field(we, kNumVars);
    w->u = Field(we, kNumVars);
    p.cut = std::move(w);
  }

  // The fixed geometry of a patch wholly inside the solid and beyond the body's tag: every cell solid
  // (kappa 0, no update), every face closed (aperture 0), no window (nothing of it reads the state through
  // the geometry, and no window feeds from it: its cells are no window's fed cells). What the window of
  // such a patch at max_level would give, without building it.
  std::unique_ptr<CutWindow> solid_geometry() const {
    auto w = std::make_unique<CutWindow>();
    const std::size_t nc = ext_.interior_cells();
    w->kappa.assign(nc, 0.0);
    w->inv_kappa.assign(nc, 0.0);
    w->fluid.assign(nc, 0.0);
    w->touched_at.assign(nc, 0);
    w->row_kappa.assign(std::size_t(ext_.nj) * ext_.nk, 1);
    for (int d = 0; d < 3; ++d) {
      w->aperture[d].assign(d < kDim ? ext_.cells_with_ghosts() : 0, 0.0);
      w->row_aperture[d].assign(d < kDim ? std::size_t(ext_.sj()) * ext_.sk() : 0, 1);
    }
    w->row_cut.assign(std::size_t(ext_.nj) * ext_.nk + 1, 0);
    w->solid = long(nc);
    return w;
  }

  // The window over the patch's cells [lo, hi] grown by kWindow cells each side, not beyond the box's
  // side: there the window's side is the box's, with its condition (a placeholder on the others:
  // outflow); its geometry.
  void make_window(const Patch& p, CutWindow& w, const int* lo, const int* hi, bool (&at_box)[3][2]) const {
    std::array<int, 3> cells{1, 1, 1};
    std::array<std::array<double, 2>, 3> box{};
    std::int64_t g0[3];
    patch_origin(p, g0);
    w.bc = Boundaries::all(BoundaryKind::outflow);
    for (int d = 0; d < 3; ++d) {
      at_box[d][0] = at_box[d][1] = true;
      box[d] = {p.lo[d], p.hi[d]};
      w.off[d] = 0;
      if (d < kDim) {
        const std::int64_t cells_d = std::int64_t(amr_.trees[d]) * n_ << amr_.max_level;
        const std::int64_t first = g0[d] + lo[d], last = g0[d] + hi[d];
        const int below = int(std::min<std::int64_t>(kWindow, first)),
                  above = int(std::min<std::int64_t>(kWindow, cells_d - 1 - last));
        at_box[d][0] = below == first;
        at_box[d][1] = above == cells_d - 1 - last;
        w.off[d] = below - lo[d];
        cells[d] = hi[d] - lo[d] + 1 + below + above;
        box[d] = {p.lo[d] + (lo[d] - below) * p.h[d], p.lo[d] + (hi[d] + 1 + above) * p.h[d]};
        if (at_box[d][0]) box[d][0] = amr_.box[d][0];
        if (at_box[d][1]) box[d][1] = amr_.box[d][1];
      }
      for (int s = 0; s < 2; ++s) {
        if (at_box[d][s]) w.bc.side[d][s] = bnd_.side[d][s];
        w.box_sides[std::size_t(d)][std::size_t(s)] = at_box[d][s];
      }
    }
    w.ghosts_filled = false;
    w.grid = axi_ ? Grid::axisymmetric(cells[0], cells[1], box[0], box[1], ext_.ng)
                  : Grid::uniform(cells, box, ext_.ng);
    w.body.emplace(w.grid, *shape_, WallModel::cut_cell, opt_.redistribution);
    w.body->set_motion(motion_);
  }
  // The window's cell c in the patch: its patch indices q, whether inside it.
  bool in_patch(const CutWindow& w, std::size_t c, int* q) const {
    const Extent& we = w.grid.extent();
    const int si = we.si(), sj = we.sj();
    q[0] = int(c % std::size_t(si)) - we.ng - w.off[0];
    q[1] = int((c / std::size_t(si)) % std::size_t(sj)) - we.ng - w.off[1];
    q[2] = int(c / (std::size_t(si) * std::size_t(sj))) - we.ng - w.off[2];
    return q[0] >= 0 && q[0] < ext_.ni && q[1] >= 0 && q[1] < ext_.nj && q[2] >= 0 && q[2] < ext_.nk;
  }
  // The fixed geometry of the patch's cells from the (whole) window: kappa, 1/kappa, the fluid mask,
  // the touched flags, the apertures of the patch's faces; whether any differs from the bodiless.
  bool fixed_geometry(CutWindow& w) const {
    const CutCellGeometry& g = *w.body->cut_cells();
    const Extent& we = w.grid.extent();
    const std::size_t nc = ext_.interior_cells();
    w.kappa.assign(nc, 1.0);
    w.inv_kappa.assign(nc, 1.0);
    w.fluid.assign(nc, 1.0);
    w.touched_at.assign(nc, 0);
    w.row_kappa.assign(std::size_t(ext_.nj) * ext_.nk, 0);
    for (int d = 0; d < 3; ++d) {
      w.aperture[d].assign(d < kDim ? ext_.cells_with_ghosts() : 0, 1.0);
      w.row_aperture[d].assign(d < kDim ? std::size_t(ext_.sj()) * ext_.sk() : 0, 0);
    }
    bool any = false;
    for_interior([&](int i, int j, int k) {
      const std::size_t c = we.index(i + w.off[0], j + w.off[1], k + w.off[2]);
      const std::size_t row = std::size_t(k) * ext_.nj + j, t = interior_index(i, j, k);
      w.kappa[t] = g.kappa()[c];
      w.inv_kappa[t] = g.inv_kappa()[c];
      w.fluid[t] = w.body->fluid_mask()[c];
      w.touched_at[t] = g.touched()[c];
      if (g.kappa()[c] != 1.0) w.row_kappa[row] = 1, any = true;
      if (g.kappa()[c] == 0.0) ++w.solid;
      // the lower face along d, and at the patch's last cell its upper face
      const int at[3] = {i, j, k};
      for (int d = 0; d < kDim; ++d)
        for (int up = 0; up < 2; ++up) {
          if (up && at[d] != n_ - 1) continue;
          const double alpha = g.aperture(d)[c + (up ? std::size_t(we.stride(d)) : 0)];
          if (alpha == 1.0) continue;
          const std::size_t o = ext_.index(i + (d == 0) * up, j + (d == 1) * up, k + (d == 2) * up);
          w.aperture[d][o] = alpha;
          w.row_aperture[d][o / std::size_t(ext_.si())] = 1;
          any = true;
        }
    });
    return any;
  }
  // The window's lists of the patch's cells that read the state through the geometry: its cut cells
  // row by row (returned: their number), its covered cells with an image point (their donors inside the
  // window or its box ghosts), its cells redistribution may change; the box [lo, hi] grown to hold them.
  std::size_t stage_lists(const Patch& p, CutWindow& w, const bool (&at_box)[3][2], int* lo, int* hi) const {
    const CutCellGeometry& g = *w.body->cut_cells();
    const Extent& we = w.grid.extent();
    // a cell that reads: near the body (the tag's premise, see CutWindow; not so: a "distance" that
    // overstates the distance), into the box
    auto hold = [&](const int* q) {
      const Vec3 x = cell_center(p, q[0], q[1], q[2]);
      if (!(std::fabs(shape_->distance(x)) < kGeometryReach * body_spacing()))
        throw std::invalid_argument("AmrSolver::set_body: the cell at " + where(x) +
                                    " reads the geometry but lies more than kGeometryReach cells from the "
                                    "surface by the shape's distance (it must be the signed distance)");
      for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], q[d]), hi[d] = std::max(hi[d], q[d]);
    };
    int q[3];
    w.cut.clear();
    w.small = 0;
    w.row_cut.assign(std::size_t(ext_.nj) * ext_.nk + 1, 0);
    for (int k = 0; k < ext_.nk; ++k)
      for (int j = 0; j < ext_.nj; ++j) {
        const int r0[2] = {j + w.off[1], k + w.off[2]};
        if (r0[0] >= 0 && r0[0] < we.nj && r0[1] >= 0 && r0[1] < we.nk) {
          const std::size_t r = std::size_t(r0[1]) * we.nj + std::size_t(r0[0]);
          for (std::uint32_t c = g.row_start()[r]; c < g.row_start()[r + 1]; ++c)
            if (in_patch(w, g.cells()[c].cell, q)) {
              hold(q);
              w.cut.push_back(c);
              w.small += g.kappa()[g.cells()[c].cell] < 0.5;
            }
        }
        w.row_cut[std::size_t(k) * ext_.nj + j + 1] = std::uint32_t(w.cut.size());
      }
    const std::vector<double>& fluid = w.body->fluid_mask();
    w.image.clear();
    for (const GhostCell& gc : w.body->ghosts()) {
      if (!in_patch(w, gc.cell, q)) continue;
      // only the covered cells the sweep reads: a fluid cell within two along an active direction (the
      // block's ghost search also looks along the inactive z, whose ghost layers of a body that
      // depends on z are fluid; those images feed nothing)
      bool read = false;
      for (int d = 0; d < kDim; ++d)
        for (int m = -2; m <= 2; ++m) {
          const std::ptrdiff_t c = std::ptrdiff_t(gc.cell) + m * we.stride(d);
          const int at = q[d] + w.off[d] + m;
          if (at >= -we.ng && at < we.n(d) + we.ng) read = read || fluid[std::size_t(c)] != 0.0;
        }
      if (!read) continue;
      hold(q);
      const std::size_t pc = ext_.index(q[0], q[1], q[2]);
      for (int m = 0; m < 8; ++m) {
        if (gc.weight[m] == 0.0) continue;
        int dq[3];
        in_patch(w, gc.donor[m], dq);
        for (int d = 0; d < kDim; ++d) {
          const int wi = dq[d] + w.off[d];
          if ((wi < 0 && !at_box[d][0]) || (wi >= we.n(d) && !at_box[d][1]))
            throw std::invalid_argument("AmrSolver::set_body: the image point of the covered cell at " +
                                        where(cell_center(p, q[0], q[1], q[2])) +
                                        " lies beyond its patch's window (a body thinner than the window "
                                        "resolves)");
        }
      }
      w.image.push_back({gc.cell, pc});
    }
    w.touched.clear();
    std::vector<std::size_t> own;
    for (const std::size_t c : g.touched_cells())
      if (in_patch(w, c, q)) {
        hold(q);
        w.touched.push_back({c, ext_.index(q[0], q[1], q[2])});
        own.push_back(c);
      }
    w.redistribution = g.redistribution_part(own);
    return w.cut.size();
  }

  // The window's interior cells within kWindow cells per direction of one of the patch's cells that
  // read the state (cut, image, touched; window order, i fastest): those dilated by kWindow one
  // direction at a time.
  std::vector<std::uint8_t> fed_cells(const CutWindow& w) const {
    const Extent& we = w.grid.extent();
    const int n[3] = {we.ni, we.nj, we.nk};
    std::vector<std::uint8_t> fed(std::size_t(n[0]) * n[1] * n[2], 0), next;
    const CutCellGeometry& g = *w.body->cut_cells();
    auto mark = [&](std::size_t c) {  // a window cell with ghosts
      const int si = we.si(), sj = we.sj();
      const int i = int(c % std::size_t(si)) - we.ng,
                j = int((c / std::size_t(si)) % std::size_t(sj)) - we.ng,
                k = int(c / (std::size_t(si) * std::size_t(sj))) - we.ng;
      fed[(std::size_t(k) * n[1] + std::size_t(j)) * n[0] + std::size_t(i)] = 1;
    };
    for (const std::uint32_t c : w.cut) mark(g.cells()[c].cell);
    for (const auto& [c, pc] : w.image) mark(c);
    for (const auto& [c, pc] : w.touched) mark(c);
    const std::size_t stride[3] = {1, std::size_t(n[0]), std::size_t(n[0]) * n[1]};
    for (int d = 0; d < kDim; ++d) {
      next.assign(fed.size(), 0);
      for (std::size_t c = 0; c < fed.size(); ++c) {
        if (!fed[c]) continue;
        const int at = int((c / stride[d]) % std::size_t(n[d]));
        for (int m = std::max(0, at - kWindow); m <= std::min(n[d] - 1, at + kWindow); ++m)
          next[c + (std::size_t(m) - std::size_t(at)) * stride[d]] = 1;
      }
      fed.swap(next);
    }
    return fed;
  }

  // The patches at max_level by their global key, and each window's cells found in them (after every
  // regrid: the patches a window reads are pinned at max_level, but the lists are the mesh's). Several
  // ranks: the local patches and the ghost layer's (window_layers: it holds every patch a window reads).
  void resolve_windows() {
    std::unordered_map<std::int64_t, Patch*> fine;
    windowed_.clear();
    for (std::size_t q = 0; q < all_.size(); ++q) {
      Patch* p = all_[q];
      if (q < leaves_.size() && p->cut) windowed_.push_back(int(q));
      if (p->level != amr_.max_level) continue;
      std::int64_t g[3];
      patch_origin(*p, g);
      fine.emplace(global_key(g), p);
    }
    const std::int64_t nx = std::int64_t(amr_.trees[0]) * n_ << amr_.max_level,
                       ny = kDim == 3 ? std::int64_t(amr_.trees[1]) * n_ << amr_.max_level : 1;
    for (const int q : windowed_) {
      CutWindow& w = *leaves_[std::size_t(q)]->cut;
      w.src.resize(w.global.size());
      for (std::size_t t = 0; t < w.global.size(); ++t) {
        const std::int64_t key = w.global[t];
        std::int64_t g[3] = {key % nx, kDim == 3 ? (key / nx) % ny : key / nx,
                             kDim == 3 ? key / (nx * ny) : 0};
        std::int64_t o[3];
        for (int d = 0; d < 3; ++d) o[d] = d < kDim ? g[d] - g[d] % n_ : 0;
        const auto it = fine.find(global_key(o));
        // not at max_level, or outside the tag, so that on several ranks no exchange would send it: a
        // placeholder if it feeds nothing the patch keeps, else (the body's tag holds every cell within
        // kWindow of a near cell, see CutWindow) a broken rule
        if (it == fine.end() || !it->second->pinned) {
          if (!w.fed[t]) {
            w.src[t] = {nullptr, 0};
            continue;
          }
          Vec3 x{0, 0, 0};
          for (int d = 0; d < 3; ++d)
            x[d] = d < kDim ? amr_.box[d][0] + (double(g[d]) + 0.5) *
                                                   (tree_len_[d] / (double(n_) * double(1 << amr_.max_level)))
                            : 0.5 * (amr_.box[d][0] + amr_.box[d][1]);
          throw std::invalid_argument("AmrSolver::set_body: the cell at " + where(x) +
                                      " that a cut patch's window reads is " +
                                      (it == fine.end() ? "not at max_level" : "outside the body's tag") +
                                      " (the design rule: docs/cfd.md, \"Adaptive refinement\")");
        }
        w.src[t] = {it->second, ext_.index(int(g[0] - o[0]), int(g[1] - o[1]), int(g[2] - o[2]))};
      }
    }
  }

  // The layers of p4est's ghost layer (corner neighbours included) that hold every patch a window reads
  // on another rank: the window reaches at most kWindow cells beyond its patch (a trimmed one less), its
  // fed cells in patches at max_level (the design rule), so ceil(kWindow / n) patches along each
  // direction and diagonally, each
  // a corner neighbour of the one before: patches of 4 cells three layers, of 6 and 8 two, of 10 and
  // more one. A patch of a layer borders one of the layer before, so p4est_ghost_expand, which adds the
  // corner neighbours of the ghost layer, reaches them.
  int window_layers() const {
    return (kWindow + n_ - 1) / n_;
  }
  static bool holds_images(const Patch& p) {
    return p.cut && !p.cut->image.empty();
  }

  // After a regrid (collect): the windows of the leaves partition() brought to this rank (new patches,
  // the old ones' geometry rebuilt as it was: it depends only on the box), then windows_ready.
  void windows_after_regrid() {
    if (windows_built_)
      guarded([&] {
        parallel_for(int(leaves_.size()), [&](int i, int) {
          if (Patch& p = *leaves_[std::size_t(i)]; !p.window_checked) build_window(p);
        });
      });
    windows_ready();
  }

  // The patches a window may read: at max_level in the body's tag, decided from the box alone, so that
  // both sides of the ghost layer know which patches travel for the windows (none without a body).
  void pin() {
    for (Patch* p : all_) p->pinned = p->level == amr_.max_level && body_tagged(p->lo, p->hi);
  }

  // The windows' sources (resolve_windows, agreed on), the ghosts whose owners write image states into
  // their primitives (sent once a regrid), and the body's counts of the whole forest (sums of integers).
  void windows_ready() {
    guarded([&] { resolve_windows(); });
    agree();
    exchange(
        1, [](std::size_t, int) { return true; }, [](int) { return true; },
        [&](std::size_t q, double* out) { out[0] = holds_images(*leaves_[q]); },
        [&](int g, double* in) { ghost_images_[std::size_t(g)] = in[0] != 0.0; });
    long counts[6] = {0, 0, 0, 0, 0, 0};
    for (const int q : windowed_) {
      const CutWindow& w = *leaves_[std::size_t(q)]->cut;
      counts[0] += long(w.cut.size()), counts[1] += w.small, counts[2] += w.solid, ++counts[3];
      counts[4] += long(w.global.size()), counts[5] += w.trimmed;
    }
    if (size_ > 1) MPI_Allreduce(MPI_IN_PLACE, counts, 6, MPI_LONG, MPI_SUM, comm_);
    stats_.cut_cells = counts[0], stats_.small_cells = counts[1], stats_.solid_cells = counts[2];
    stats_.cut_patches = counts[3], stats_.window_cells = counts[4], stats_.trimmed_windows = counts[5];
  }

  // A window's interior from the patches that hold it: field(patch) into field(window); the cells no
  // patch feeds (see CutWindow) take `placeholder` (a state at rest: density and pressure, or energy, 1),
  // which nothing the patch keeps reads.
  template <class Get, class Put>
  void gather(const CutWindow& w, const double* placeholder, Get&& get, Put&& put) const {
    const Extent& we = w.grid.extent();
    std::size_t t = 0;
    for (int k = 0; k < we.nk; ++k)
      for (int j = 0; j < we.nj; ++j)
        for (int i = 0; i < we.ni; ++i, ++t) {
          const auto& [src, c] = w.src[t];
          const std::size_t to = we.index(i, j, k);
          Field& into = put();
          if (!src) {
            for (int v = 0; v < kNumVars; ++v) into.var(v)[to] = placeholder[v];
            continue;
          }
          const Field& from = get(*src);
          for (int v = 0; v < kNumVars; ++v) into.var(v)[to] = from.var(v)[c];
        }
  }

  // The body's part of the ghost fill, after every interior's primitives: each window's primitives
  // gathered, its box ghosts, the image states of its covered cells and its box ghosts again (the
  // block's prepare_stage), all windows before any patch takes its own covered cells' image states;
  // then the box sides' face ghosts of the patches (from those states, as the block's second fill).
  // Several ranks: the windows read the ghost patches' primitives (fill_ghosts converted them), and the
  // ghosts whose owners wrote image states receive their primitives again with them (what the face
  // neighbours' copies read). A window writes only its own patch's cells: nothing goes back.
  void body_ghosts() {
    guarded([&] {
      parallel_for(int(windowed_.size()), [&](int i, int) {
        CutWindow& w = *leaves_[std::size_t(windowed_[std::size_t(i)])]->cut;
        if (!w.body) return;  // the fixed geometry alone
        const double rest[kNumVars] = {1.0, 0.0, 0.0, 0.0, 1.0};
        gather(
            w, rest, [](const Patch& p) -> const Field& { return p.w; }, [&]() -> Field& { return w.w; });
        // 2-D: the active directions only (the window's stencils never read its z ghost planes, whose
        // fill was 39 % of an axisymmetric pulse's time). The sides inside the box: once, so that their
        // ghosts hold physical states; no stencil that feeds the patch reads them (its covered cells'
        // image points lie inside the window or across a box side, stage_lists; its cut cells' wall
        // stencils kWindow cells inside), so later stages fill the box sides alone (the window's fill
        // of every side was 11 % of an off-axis 3-D pulse's flow time, bit for bit the same pulse).
        const GhostSides* sides = w.ghosts_filled ? &w.box_sides : nullptr;
        fill_ghost_cells(w.grid, w.bc, opt_.gamma, w.w, 1, kDim, sides);
        w.body->fill(w.w);
        fill_ghost_cells(w.grid, w.bc, opt_.gamma, w.w, 1, kDim, sides);
        w.ghosts_filled = true;
      });
    });
    guarded([&] {
      parallel_for(int(windowed_.size()), [&](int i, int) {
        Patch& p = *leaves_[std::size_t(windowed_[std::size_t(i)])];
        for (const auto& [wc, pc] : p.cut->image)
          for (int v = 0; v < kNumVars; ++v) p.w.var(v)[pc] = p.cut->w.var(v)[wc];
      });
    });
    exchange(
        ext_.interior_cells() * kNumVars, [&](std::size_t q, int) { return holds_images(*leaves_[q]); },
        [&](int g) { return ghost_images_[std::size_t(g)] != 0; },
        [&](std::size_t q, double* out) { pack_interior(leaves_[q]->w, out); },
        [&](int g, double* in) { unpack_interior(ghosts_[std::size_t(g)]->w, in); });
    guarded([&] {
      parallel_for(int(leaves_.size()), [&](int q, int) {
        if (leaves_[std::size_t(q)]->on_box) box_ghosts(*leaves_[std::size_t(q)]);
      });
    });
  }

  // State redistribution after a stage's update (the block's, CutCellGeometry::redistribute): every
  // window's conserved values gathered and redistributed before any patch takes its own cells back;
  // then the changed cells' check and the cut patches' primitives (their sweep left them). Several
  // ranks: first the updated interiors of the patches a window may read (pinned), to the ghost layer.
  void redistribute() {
    exchange(
        ext_.interior_cells() * kNumVars, [&](std::size_t q, int) { return leaves_[q]->pinned; },
        [&](int g) { return ghosts_[std::size_t(g)]->pinned; },
        [&](std::size_t q, double* out) { pack_interior(leaves_[q]->u, out); },
        [&](int g, double* in) { unpack_interior(ghosts_[std::size_t(g)]->u, in); });
    guarded([&] {
      parallel_for(int(windowed_.size()), [&](int i, int) {
        CutWindow& w = *leaves_[std::size_t(windowed_[std::size_t(i)])]->cut;
        if (w.touched.empty()) return;
        const double rest[kNumVars] = {1.0, 0.0, 0.0, 0.0, 1.0 / (opt_.gamma - 1.0)};
        gather(
            w, rest, [](const Patch& p) -> const Field& { return p.u; }, [&]() -> Field& { return w.u; });
        w.body->cut_cells()->redistribute(w.u, w.redistribution);  // the patch's own touched cells
      });
    });
    guarded([&] {
      parallel_for(int(windowed_.size()), [&](int i, int) {
        Patch& p = *leaves_[std::size_t(windowed_[std::size_t(i)])];
        const double gm1 = opt_.gamma - 1.0;
        for (const auto& [wc, pc] : p.cut->touched) {
          double uc[kNumVars];
          for (int v = 0; v < kNumVars; ++v) p.u.var(v)[pc] = uc[v] = p.cut->u.var(v)[wc];
          const double eint =
              uc[IEN] - 0.5 * (uc[IM1] * uc[IM1] + uc[IM2] * uc[IM2] + uc[IM3] * uc[IM3]) / uc[IDN];
          if (!(uc[IDN] > 0.0 && gm1 * eint > 0.0 && std::isfinite(eint)))
            throw std::runtime_error("AMR: non-physical state after the redistribution at " +
                                     where(patch_cell_center(p, pc)) + ", level " + std::to_string(p.level));
        }
        for (int k = 0; k < ext_.nk; ++k)
          for (int j = 0; j < ext_.nj; ++j) primitives_of(p, j, k);
      });
    });
  }
  Vec3 patch_cell_center(const Patch& p, std::size_t c) const {
    const int si = ext_.si(), sj = ext_.sj();
    return cell_center(p, int(c % std::size_t(si)) - ext_.ng,
                       int((c / std::size_t(si)) % std::size_t(sj)) - ext_.ng,
                       int(c / (std::size_t(si) * std::size_t(sj))) - ext_.ng);
  }

  // Cut patches: each face flux of a row times its aperture (0 beside a covered cell), as the block's
  // (the window's apertures, copied to the patch's faces by build_window).
  void apertures(const CutWindow& w, int d, std::size_t o, int len, const Row& fl) const {
    if (!w.row_aperture[d][o / std::size_t(ext_.si())]) return;
    const double* __restrict al = w.aperture[d].data() + o;
    for (int v = 0; v < kNumVars; ++v) {
      double* __restrict fv = fl.v[v];
#pragma omp simd
      for (int i = 0; i < len; ++i) fv[i] *= al[i];
    }
  }

  // Cut patches: the wall faces of the row's cut cells (cut_wall.hpp, on the window's geometry and
  // primitives), their load on the body into the patch's stage load.
  void cut_walls(Patch& p, PatchScratch& S, int j, int k) const {
    CutWindow& w = *p.cut;
    const std::size_t r = std::size_t(k) * ext_.nj + j;
    if (w.row_cut[r] == w.row_cut[r + 1]) return;
    const CutCellGeometry& g = *w.body->cut_cells();
    const std::size_t si = std::size_t(w.grid.extent().si());
    const double vol = cell_volume(p, j), inv_r = axi_ ? 1.0 / ring_radius(p, j) : 0.0;
    for (std::uint32_t c = w.row_cut[r]; c < w.row_cut[r + 1]; ++c) {
      const std::uint32_t q = w.cut[c];
      cut_cell_wall_flux(g, w.grid, w.w, q, opt_.gamma, motion_, inv_r, S.du.row(),
                         int(g.cells()[q].cell % si) - ext_.ng - w.off[0], vol,
                         [&](int f, const Vec3& force, const Vec3& point) {
                           add_load(w.load, force, point);
                           if (w.cut_part.empty()) return;
                           // the wall's force to its parts: the axial one takes x, the transverse the rest
                           const std::uint8_t* tags = &w.cut_part[4 * std::size_t(q) + 2 * std::size_t(f)];
                           if (tags[0] == tags[1]) return add_load(w.part_load[tags[0]], force, point);
                           add_load(w.part_load[tags[0]], {force[0], 0.0, 0.0}, point);
                           add_load(w.part_load[tags[1]], {0.0, force[1], force[2]}, point);
                         });
    }
  }

  void add_load(ForceMoment& load, const Vec3& force, const Vec3& point) const {
    load.force = load.force + force;
    load.moment = load.moment + cross(point - motion_.center, force);
  }
  // The part tags of the windows that have none yet (set_wall_parts; windows built anew by initialize,
  // or rebuilt on the rank a partition moves them to).
  void tag_wall_parts() {
    if (parts_ == 0) return;
    for (const int q : windowed_) {
      CutWindow& w = *leaves_[std::size_t(q)]->cut;
      if (w.part_load.size() != std::size_t(parts_)) w.part_load.assign(std::size_t(parts_), ForceMoment{});
      if (w.cut_part.empty() && w.body)
        w.cut_part = cut_wall_parts(w.grid, *w.body->cut_cells(), parts_, part_of_);
    }
  }

  AmrOptions amr_;
  SolverOptions opt_;
  Boundaries bnd_;
  int n_;
  bool axi_;  // axisymmetric (x, r): 2-D only
  Extent ext_;
  RkTable rk_{};
  ReconstructRowFn recon_ = nullptr;
  FluxRowFn flux_ = nullptr;
  Vec3 tree_len_{1, 1, 1};
  p4est_connectivity_t* conn_ = nullptr;
  p4est_t* p4est_ = nullptr;
  p4est_ghost_t* ghost_ = nullptr;
  p4est_mesh_t* mesh_ = nullptr;
  std::vector<Patch*> leaves_;
  std::vector<Patch*> ghosts_;    // several ranks: the face neighbours other ranks own
  std::vector<Patch*> all_;       // leaves_ then ghosts_ (the mesh's numbers)
  std::vector<int> ghost_group_;  // per ghost: its sweep group if it keeps fine faces, else -1
  std::vector<int> group_;        // per leaf: its sweep group (see step)
  // per leaf: the ranks of its coarser ghost neighbours (which reflux its kept fine faces) and of its
  // finer ones (which prolong from its primitives); per ghost: local patches prolong from it, reflux it
  std::vector<std::vector<int>> faces_to_, field_to_;
  // per leaf: the ranks of its face neighbours; per ghost: a face neighbour of a leaf (the interiors'
  // exchange sends these and the pinned patches, what the copies, averages and windows read)
  std::vector<std::vector<int>> face_ranks_;
  std::vector<char> face_ghost_;
  std::vector<char> prolong_source_, reflux_source_;
  AmrStats stats_;
  MPI_Comm comm_ = MPI_COMM_SELF;
  int rank_ = 0, size_ = 1;
  std::exception_ptr pending_;  // several ranks: this rank's error until the agreement (guarded)
  int phase_ = 0, pending_phase_ = 0;
  std::vector<std::vector<int>> prolong_levels_;  // per level: the patches with a coarser neighbour
  std::vector<std::vector<int>> sweep_groups_;    // see step
  std::vector<PatchScratch> scratch_;             // one per thread
  std::vector<double> rate_;                      // per patch (stable_dt)
  int threads_ = 1, max_threads_ = 1;
  // exchange()'s buffers, per rank
  std::vector<std::vector<double>> xout_, xin_;
  std::vector<std::vector<int>> xinto_;
  std::vector<MPI_Request> xrequests_;
  bool prims_fresh_ = false;  // the interiors' primitives are those of u (after stable_dt or a stage)
  bool shock_fix_ = false;    // AUSM-DV's shock fix (SolverOptions::shock_fix with the AUSM-DV flux)
  // cut-cell walls (set_body): the shape, its motion, initialize's state (sampled again by set_body),
  // the leaves with a window, the last step's wall load
  std::optional<SolidShape> shape_;
  RigidMotion motion_;
  std::function<Primitive(const Vec3&)> state_;
  std::vector<int> windowed_;
  bool windows_built_ = false;      // set_body has built the windows (regrids build those of new leaves)
  std::vector<char> ghost_images_;  // several ranks: per ghost, its owner writes image states (holds_images)
  ForceMoment step_load_;
  // wall parts (set_wall_parts): their count, the tagging function and the last step's loads per part
  int parts_ = 0;
  std::function<WallPart(const Vec3&)> part_of_;
  std::vector<ForceMoment> step_part_loads_;
  double time_ = 0.0;
  long steps_ = 0;
};

}  // namespace
}  // namespace beamride::cfd
