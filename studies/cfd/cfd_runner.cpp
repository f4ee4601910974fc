// A case in named steps: initialise the flow (the tube's two states, or the ambient flow with the body
// and the deposited blast energy), advance it while recording the body's force history and the
// periodic VTK files, then write the summary and the case's probe-line profile.
#include "studies/cfd/cfd_runner.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "core/cfd/amr/amr_vtk.hpp"
#include "core/cfd/blast.hpp"
#include "core/cfd/energy_deposition.hpp"
#include "core/cfd/immersed.hpp"
#include "core/cfd/vtk.hpp"
#include "studies/cfd/wall_cases.hpp"
#include "studies/files/output_file.hpp"

namespace beamride::studies {

using cfd::operator+;  // Vec3 arithmetic (std::array, so not found by ADL)
using cfd::operator-;
using cfd::operator*;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

void write_vtk_file(cfd::Solver& s, const fs::path& p) {
  OutputFile f(p);
  cfd::write_vtk(s, f.stream(), fmt::format("beamride cfd t={:.9g} step={}", s.time(), s.steps()));
  f.commit();
}

// The forest's VTK text (collective on several ranks: the cells gathered to rank 0, empty elsewhere).
std::string amr_vtk_text(const cfd::AmrSolver& s, double gamma) {
  std::ostringstream text;
  cfd::write_vtk(s, gamma, text, fmt::format("beamride cfd t={:.9g} step={}", s.time(), s.steps()));
  return text.str();
}

void write_text_file(const std::string& text, const fs::path& p) {
  OutputFile f(p);
  f.stream() << text;
  f.commit();
}

// Samples along a line: n points from a to b, coordinate along the line measured from s0.
void write_profile(cfd::Solver& s, const cfd::Vec3& a, const cfd::Vec3& b, int n, double s0,
                   const fs::path& p) {
  const cfd::Field& w = s.primitives();
  OutputFile file(p);
  std::ostream& f = file.stream();
  f << "x,rho,u,v,w,p\n";
  const double len = cfd::norm(b - a);
  for (int m = 0; m < n; ++m) {
    const double t = n > 1 ? double(m) / (n - 1) : 0.0;
    const cfd::Vec3 x = a + t * (b - a);
    f << fmt::format("{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}\n", s0 + t * len,
                     cfd::interpolate(s.grid(), w, cfd::IDN, x), cfd::interpolate(s.grid(), w, cfd::IVX, x),
                     cfd::interpolate(s.grid(), w, cfd::IVY, x), cfd::interpolate(s.grid(), w, cfd::IVZ, x),
                     cfd::interpolate(s.grid(), w, cfd::IPR, x));
  }
  file.commit();
}

// The share of the whole-space blast energy the box holds: a symmetry plane (or slip wall) through the
// source halves it, so an octant box with three such planes gets energy/8.
double energy_share(const CfdCase& c) {
  // an axisymmetric forest holds one radian of the blast
  double share = c.refinement && c.refinement->axisymmetric ? 0.5 / std::numbers::pi : 1.0;
  for (int d = 0; d < 3; ++d)
    for (int side = 0; side < 2; ++side) {
      const cfd::BoundaryKind k = c.boundaries.side[d][side].kind;
      if ((k == cfd::BoundaryKind::symmetry || k == cfd::BoundaryKind::slip_wall) &&
          c.center[d] == c.box[d][side])
        share *= 0.5;
    }
  return share;
}

// The shock tube's two states either side of x0 along its axis.
void initialize_tube(cfd::Solver& s, const CfdCase& c) {
  s.initialize([&](const cfd::Vec3& x) {
    const CfdState1D& q = x[c.axis] < c.x0 ? c.left : c.right;
    cfd::Primitive p{q.rho, {0, 0, 0}, q.p};
    p.velocity[c.axis] = q.u;
    return p;
  });
}

// The ambient flow, the body (blast_body) and the blast energy; returns the energy deposited.
double initialize_blast(cfd::Solver& s, const CfdCase& c) {
  s.initialize([&](const cfd::Vec3&) { return cfd::Primitive{c.rho, c.velocity, c.p_ambient}; });
  if (c.body) s.set_body(*c.body);
  const cfd::DepositionSource src{c.center, c.source_direction};
  return cfd::deposit_energy(
      s, cfd::uniform_energy_field(s.grid(), energy_share(c) * c.energy_J, c.source_radius_m, src),
      c.internal_fraction, src);
}

// The pressure force and moment on the body (blast_body): written to forces.csv when recorded, its
// impulse (trapezoidal in time) and peak accumulated. The impulse is that of the force relative to
// the ambient pressure, which alone gives zero on the closed surface.
class ForceHistory {
 public:
  ForceHistory(cfd::Solver& s, const CfdCase& c, const fs::path& file)
      : case_(c), surface_(c.body->triangulate(c.surface_segments)), file_(file), out_(file_.stream()) {
    out_ << "step,t_s,Fx_N,Fy_N,Fz_N,Mx_Nm,My_Nm,Mz_Nm\n";
    last_ = cfd::integrate_pressure(s.grid(), s.primitives(), surface_, c.moment_point);
    out_ << fmt::format("0,0,{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}\n", last_.force[0],
                        last_.force[1], last_.force[2], last_.moment[0], last_.moment[1], last_.moment[2]);
  }

  void record(cfd::Solver& s) {
    const cfd::ForceMoment fm =
        cfd::integrate_pressure(s.grid(), s.primitives(), surface_, case_.moment_point);
    const double dt = s.time() - last_t_;
    for (int m = 0; m < 3; ++m) impulse_[m] += 0.5 * (fm.force[m] + last_.force[m]) * dt;
    if (cfd::norm(fm.force) > cfd::norm(peak_force_)) peak_force_ = fm.force;
    last_t_ = s.time();
    last_ = fm;
    out_ << fmt::format("{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}\n", s.steps(), s.time(),
                        fm.force[0], fm.force[1], fm.force[2], fm.moment[0], fm.moment[1], fm.moment[2]);
  }

  // forces.csv is written whole when the run has ended.
  void commit() { file_.commit(); }

  void summarize(json& summary) const {
    summary["impulse_Ns"] = impulse_;
    summary["peak_force_N"] = peak_force_;
    summary["final_force_N"] = last_.force;
    summary["final_moment_Nm"] = last_.moment;
    summary["moment_point_m"] = case_.moment_point;
    summary["surface_triangles"] = surface_.area.size();
  }

 private:
  const CfdCase& case_;
  cfd::Surface surface_;
  OutputFile file_;
  std::ostream& out_;
  cfd::Vec3 impulse_{0, 0, 0}, peak_force_{0, 0, 0};
  double last_t_ = 0.0;
  cfd::ForceMoment last_;
};

// Advances to t_end (within max_steps) or by `steps`, calling after_step after each step; returns
// the steps taken. Running out of max_steps before t_end is an error.
long advance(cfd::Solver& s, const CfdCase& c, const std::function<void()>& after_step) {
  const long steps = c.t_end ? s.advance(*c.t_end, c.max_steps, after_step)
                             : s.advance(std::numeric_limits<double>::infinity(), *c.steps, after_step);
  if (c.t_end && s.time() < *c.t_end)
    throw std::runtime_error(fmt::format("max_steps = {} reached at t = {:.6g} s before t_end = {:.6g} s",
                                         c.max_steps, s.time(), *c.t_end));
  return steps;
}

// What every case reports: the run's size and speed, the scheme, and mass and energy before and after.
void summarize_run(json& summary, const cfd::Solver& s, const CfdCase& c, long steps, double wall_s,
                   const cfd::Totals& t0, const cfd::Totals& t1) {
  summarize_size_and_scheme(summary, s, c, steps, wall_s);
  summary["steps"] = steps;
  summary["time_s"] = s.time();
  summary["cfl"] = c.options.cfl;
  summarize_totals(summary, t0, t1);
}

// The tube's axis at the cell centres, x from the tube's start.
void tube_results(cfd::Solver& s, const CfdCase& c, json& summary, const fs::path& dir) {
  cfd::Vec3 a{0.5, 0.5, 0.5}, b{0.5, 0.5, 0.5};
  const double h = (c.box[c.axis][1] - c.box[c.axis][0]) / c.cells[c.axis];
  a[c.axis] = c.box[c.axis][0] + 0.5 * h;
  b[c.axis] = c.box[c.axis][1] - 0.5 * h;
  write_profile(s, a, b, c.cells[c.axis], a[c.axis], dir / "profile.csv");
  summary["axis"] = std::string(1, char('x' + c.axis));
}

// The measured shock radius against Sedov–Taylor's, and a line along x through the blast centre
// (x from the centre).
void sedov_results(cfd::Solver& s, const CfdCase& c, json& summary, const fs::path& dir) {
  const double r = cfd::measured_shock_radius(s, c.center, c.rho);
  const double exact = cfd::sedov_radius(c.energy_J, c.rho, s.time());
  summary["shock_radius_m"] = r;
  summary["shock_radius_sedov_m"] = exact;
  summary["shock_radius_relative_error"] = r / exact - 1.0;
  const cfd::Vec3 a{c.box[0][0], c.center[1], c.center[2]}, b{c.box[0][1], c.center[1], c.center[2]};
  write_profile(s, a, b, 2 * c.cells[0] + 1, c.box[0][0] - c.center[0], dir / "profile.csv");
}

// The line from the blast centre through the body centre, across the box (x from the blast centre).
void body_profile(cfd::Solver& s, const CfdCase& c, const fs::path& dir) {
  cfd::Vec3 dir_v = c.body_center - c.center;
  if (cfd::norm(dir_v) == 0.0) dir_v = {1, 0, 0};
  dir_v = (1.0 / cfd::norm(dir_v)) * dir_v;
  double tmin = -1e300, tmax = 1e300;
  for (int d = 0; d < 3; ++d) {
    if (dir_v[d] == 0.0) continue;
    const double t_a = (c.box[d][0] - c.center[d]) / dir_v[d], t_b = (c.box[d][1] - c.center[d]) / dir_v[d];
    tmin = std::max(tmin, std::min(t_a, t_b));
    tmax = std::min(tmax, std::max(t_a, t_b));
  }
  const int n = 2 * std::max({c.cells[0], c.cells[1], c.cells[2]}) + 1;
  write_profile(s, c.center + tmin * dir_v, c.center + tmax * dir_v, n, tmin, dir / "profile.csv");
}

// The sedov case on a forest (docs/cfd.md, "Adaptive refinement"): the deposit's sphere always at
// max_level; the summary of the uniform run (shock radius, mass and energy) with the forest's size over
// the steps against the uniform block at the finest spacing, and profile.csv from the cells the line
// along x through the centre crosses; flow.vtk (and flow_NNNNNN.vtk every vtk_every steps) of the leaves.
// Under mpirun with several ranks the forest is partitioned over MPI_COMM_WORLD: every rank steps its
// leaves, rank 0 alone writes (the cells gathered to it; the files those of one process), and the
// summary gives the ranks and their leaves.
json run_amr_sedov(const CfdCase& c, const fs::path& dir) {
  cfd::AmrOptions a = *c.refinement;
  cfd::RefineRegion source;
  source.center = c.center;
  source.radius = c.source_radius_m;
  a.regions.push_back(source);
  cfd::AmrSolver s(a, c.options, c.boundaries,
                   cfd::amr_world_size() > 1 ? cfd::AmrComm::world : cfd::AmrComm::self);
  const bool root = s.rank() == 0;
  // rank 0's file: an error writing it ends every rank
  auto write_on_root = [&](const std::string& text, const fs::path& p) {
    std::exception_ptr error;
    if (root) try {
        write_text_file(text, p);
      } catch (...) {
        error = std::current_exception();
      }
    s.agree(error);
  };
  s.initialize([&](const cfd::Vec3&) { return cfd::Primitive{c.rho, {0, 0, 0}, c.p_ambient}; });
  json summary;
  summary["case"] = c.name;
  summary["energy_deposited_J"] = s.deposit_energy(c.center, c.source_radius_m, energy_share(c) * c.energy_J);
  const cfd::Totals t0 = s.totals();
  const std::vector<long> leaves_per_rank_initial = s.stats().leaves_per_rank;
  long max_cells = s.stats().cells, max_leaves = s.stats().leaves;
  double sum_cells = 0.0;
  const auto start = std::chrono::steady_clock::now();
  auto after_step = [&] {
    const cfd::AmrStats st = s.stats();
    max_cells = std::max(max_cells, st.cells);
    max_leaves = std::max(max_leaves, st.leaves);
    sum_cells += double(st.cells);
    if (c.vtk_every > 0 && s.steps() % c.vtk_every == 0)
      write_on_root(amr_vtk_text(s, c.options.gamma), dir / fmt::format("flow_{:06d}.vtk", s.steps()));
  };
  const long steps = c.t_end ? s.advance(*c.t_end, c.max_steps, after_step)
                             : s.advance(std::numeric_limits<double>::infinity(), *c.steps, after_step);
  if (c.t_end && s.time() < *c.t_end)
    throw std::runtime_error(fmt::format("max_steps = {} reached at t = {:.6g} s before t_end = {:.6g} s",
                                         c.max_steps, s.time(), *c.t_end));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const cfd::Totals t1 = s.totals();
  const cfd::AmrStats st = s.stats();
  const double uniform = double(c.cells[0]) * c.cells[1] * c.cells[2];
  const double mean_cells = steps > 0 ? sum_cells / double(steps) : double(st.cells);
  summary["cells"] = st.cells;
  summary["grid"] = c.cells;
  summary["steps"] = steps;
  summary["time_s"] = s.time();
  summary["wall_s"] = wall;
  summary["cell_updates_per_s"] = wall > 0 ? sum_cells / wall : 0.0;
  summary["threads"] = s.threads();
  summary["memory_bytes"] = std::size_t(max_leaves) * s.patch_bytes();
  summarize_scheme(summary, c);
  summary["cfl"] = c.options.cfl;
  summarize_totals(summary, t0, t1);
  const double r = cfd::measured_shock_radius(s, c.center, c.rho);
  const double exact = cfd::sedov_radius(c.energy_J, c.rho, s.time());
  summary["shock_radius_m"] = r;
  summary["shock_radius_sedov_m"] = exact;
  summary["shock_radius_relative_error"] = r / exact - 1.0;
  json& f = summary["refinement"];
  summarize_forest(f, a, s);
  f["leaves_final"] = st.leaves;
  f["leaves_max"] = max_leaves;
  f["cells_final"] = st.cells;
  f["cells_max"] = max_cells;
  f["cells_mean"] = mean_cells;
  f["uniform_cells"] = uniform;
  f["cells_ratio_max"] = double(max_cells) / uniform;
  f["cells_ratio_mean"] = mean_cells / uniform;
  f["ranks"] = s.ranks();  // MPI ranks the forest was partitioned over, and their leaves
  f["leaves_per_rank_initial"] = leaves_per_rank_initial;
  f["leaves_per_rank_final"] = st.leaves_per_rank;
  // profile.csv: the cells the line y = centre, z = centre crosses, by x
  std::vector<std::array<double, 6>> rows;
  s.for_each_cell([&](const cfd::AmrCell& cell) {
    for (int d = 1; d < a.dim; ++d) {
      const double h = s.spacing(d, cell.level);
      if (a.axisymmetric && d == 1) {  // the centre is on the axis: the cells along it
        if (!(cell.center[1] < h)) return;
        continue;
      }
      if (!(std::fabs(cell.center[d] - c.center[d]) <= 0.5 * h) || cell.center[d] - c.center[d] == 0.5 * h)
        return;
    }
    const double rho = cell[cfd::IDN], gm1 = c.options.gamma - 1.0;
    const double u = cell[cfd::IM1] / rho, v = cell[cfd::IM2] / rho, w = cell[cfd::IM3] / rho;
    rows.push_back({cell.center[0] - c.center[0], rho, u, v, w,
                    gm1 * (cell[cfd::IEN] - 0.5 * rho * (u * u + v * v + w * w))});
  });
  std::sort(rows.begin(), rows.end());
  const std::string vtk = c.vtk ? amr_vtk_text(s, c.options.gamma) : std::string();
  // the last collective call is behind: rank 0 writes, the others have nothing to write
  if (!root) return summary;
  OutputFile file(dir / "profile.csv");
  file.stream() << "x,rho,u,v,w,p\n";
  for (const auto& q : rows)
    file.stream() << fmt::format("{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}\n", q[0], q[1], q[2], q[3],
                                 q[4], q[5]);
  file.commit();
  if (c.vtk) write_text_file(vtk, dir / "flow.vtk");
  write_output_file(dir / "summary.json", summary.dump(2) + "\n");
  return summary;
}

}  // namespace

void summarize_size_and_scheme(json& summary, const cfd::Solver& s, const CfdCase& c, long updates,
                               double wall_s) {
  const std::size_t cells = std::size_t(c.cells[0]) * c.cells[1] * c.cells[2];
  summary["cells"] = cells;
  summary["grid"] = c.cells;
  summary["wall_s"] = wall_s;
  summary["cell_updates_per_s"] = wall_s > 0 ? double(cells) * double(updates) / wall_s : 0.0;
  summary["threads"] = s.threads();
  summary["memory_bytes"] = s.memory_bytes();
  summarize_scheme(summary, c);
}

void summarize_scheme(json& summary, const CfdCase& c) {
  summary["flux"] = cfd::to_string(c.options.flux);
  summary["reconstruction"] = cfd::to_string(c.options.reconstruction);
  summary["time_scheme"] = cfd::to_string(c.options.time);
}

void summarize_forest(json& f, const cfd::AmrOptions& a, const cfd::AmrSolver& s) {
  f["dim"] = a.dim;
  f["axisymmetric"] = a.axisymmetric;  // totals and the deposit then per radian
  f["patch"] = a.patch;
  f["min_level"] = a.min_level;
  f["max_level"] = a.max_level;
  f["trees"] = a.trees;
  f["finest_spacing_m"] = s.finest_spacing(0);
}

void summarize_totals(json& summary, const cfd::Totals& t0, const cfd::Totals& t1) {
  summary["mass_initial"] = t0.mass;
  summary["mass_final"] = t1.mass;
  summary["energy_initial_J"] = t0.energy;
  summary["energy_final_J"] = t1.energy;
  summary["energy_relative_change"] = t1.energy / t0.energy - 1.0;
}

std::uint64_t estimate_cfd_memory_bytes(const CfdCase& c) {
  if (c.refinement) {
    const double bytes =
        double(cfd::amr_estimated_bytes(*c.refinement, c.refinement_fill)) + 64.0 * (1 << 20);
    return bytes >= 1.8e19 ? UINT64_MAX : static_cast<std::uint64_t>(bytes);
  }
  std::array<int, 3> probe_cells{};
  for (int d = 0; d < 3; ++d) probe_cells[d] = std::min(c.cells[d], 8);
  cfd::SolverOptions o = c.options;
  o.threads = 1;
  double per_cell = 512.0;  // if the probe cannot be built (a body the coarse block cannot hold)
  int ghosts = 2;
  try {
    cfd::Solver probe(cfd::Grid::uniform(probe_cells, c.box), o, c.boundaries);
    probe.initialize([&](const cfd::Vec3&) { return cfd::Primitive{c.rho, c.velocity, c.p_ambient}; });
    if (c.body) probe.set_body(*c.body);
    const cfd::Extent& e = probe.grid().extent();
    per_cell = static_cast<double>(probe.memory_bytes()) / static_cast<double>(e.cells_with_ghosts());
    ghosts = e.ng;
  } catch (const std::exception&) {
  }
  // the wall cases' probe has no solid (8 B per cell of fluid mask, ghost-cell records) and no
  // curvilinear metrics (13 doubles per cell)
  if (c.is_steady()) per_cell += 16.0 + (c.body_fitted ? 104.0 : 0.0);
  double cells = 1.0;
  for (int d = 0; d < 3; ++d) cells *= static_cast<double>(c.cells[d]) + 2.0 * ghosts;
  const double bytes = per_cell * cells + 64.0 * (1 << 20);
  return bytes >= 1.8e19 ? UINT64_MAX : static_cast<std::uint64_t>(bytes);
}

json run_cfd_case(const CfdCase& c, const std::string& out_dir) {
  if (c.is_steady()) return run_wall_case(c, out_dir);
  const fs::path dir(out_dir);
  fs::create_directories(dir);
  if (c.refinement) return run_amr_sedov(c, dir);
  cfd::Solver s(cfd::Grid::uniform(c.cells, c.box), c.options, c.boundaries);
  json summary;
  summary["case"] = c.name;
  if (c.kind == CfdCase::Kind::shock_tube)
    initialize_tube(s, c);
  else
    summary["energy_deposited_J"] = initialize_blast(s, c);
  const cfd::Totals t0 = s.totals();

  std::optional<ForceHistory> forces;
  if (c.kind == CfdCase::Kind::blast_body) forces.emplace(s, c, dir / "forces.csv");
  const auto start = std::chrono::steady_clock::now();
  const long steps = advance(s, c, [&] {
    if (forces && s.steps() % c.force_every == 0) forces->record(s);
    if (c.vtk_every > 0 && s.steps() % c.vtk_every == 0)
      write_vtk_file(s, dir / fmt::format("flow_{:06d}.vtk", s.steps()));
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summarize_run(summary, s, c, steps, wall, t0, s.totals());

  if (c.kind == CfdCase::Kind::shock_tube) {
    tube_results(s, c, summary, dir);
  } else if (c.kind == CfdCase::Kind::sedov) {
    sedov_results(s, c, summary, dir);
  } else {
    forces->summarize(summary);
    forces->commit();
    summary["solid_cells"] = s.body()->solid_cells();
    body_profile(s, c, dir);
  }
  if (c.vtk) write_vtk_file(s, dir / "flow.vtk");
  write_output_file(dir / "summary.json", summary.dump(2) + "\n");
  return summary;
}

}  // namespace beamride::studies
