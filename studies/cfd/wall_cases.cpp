// The wall verification cases in named steps: the block from the case's resolution, the boundaries and
// the initial flow (the exact vortex, or the free stream), the solids by their signed distance, the
// steady march, then each case's measurement against its reference and the outputs.
#include "studies/cfd/wall_cases.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "core/cfd/amr/amr_vtk.hpp"
#include "core/cfd/block_grids.hpp"
#include "core/cfd/immersed.hpp"
#include "core/cfd/vtk.hpp"
#include "studies/cfd/cfd_runner.hpp"
#include "studies/files/output_file.hpp"

namespace beamride::studies {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

cfd::IsentropicVortex vortex_of(const CfdCase& c) {
  return {c.options.gamma, c.r_inner, c.mach_inner, c.rho, c.p_ambient};
}

// The vortex's initial state: the exact solution everywhere (the solids keep it; inside the inner arc
// that of the arc).
cfd::Primitive vortex_initial_state(const CfdCase& c, const cfd::IsentropicVortex& v, const cfd::Vec3& x) {
  const double r = std::hypot(x[0], x[1]), scale = std::max(r, c.r_inner) / r;
  return v.state({scale * x[0], scale * x[1], 0.0});
}

double sound_speed(const CfdCase& c) {
  return std::sqrt(c.options.gamma * c.p_ambient / c.rho);
}

cfd::Primitive free_stream(const CfdCase& c) {
  return {c.rho, {c.mach * sound_speed(c), 0.0, 0.0}, c.p_ambient};
}

double billig_standoff(const CfdCase& c) {
  return c.radius_m * (c.bow_body == CfdCase::BowBody::cylinder ? cfd::billig_standoff_cylinder(c.mach)
                                                                : cfd::billig_standoff_sphere(c.mach));
}

double exact_wedge_angle(const CfdCase& c) {
  return cfd::oblique_shock_angle(c.mach, c.wedge_angle_deg * kDeg, c.options.gamma);
}

// Cell size of the case's block.
double cell_size(const CfdCase& c) {
  switch (c.kind) {
    case CfdCase::Kind::supersonic_vortex:
      return (c.r_outer - c.r_inner) / c.resolution;
    case CfdCase::Kind::bow_shock:
      return c.radius_m / c.resolution;
    default:
      return 1.0 / c.resolution;
  }
}

// The ramp's lower side y_b(x) of the wedge: flat ahead of the corner at x = 0, then at the ramp angle.
double ramp_height(const CfdCase& c, double x) {
  return x > 0.0 ? x * std::tan(c.wedge_angle_deg * kDeg) : 0.0;
}

// The body-fitted wedge: columns of nodes at uniform x, each spread evenly from the ramp to the top.
cfd::Grid wedge_grid(const CfdCase& c) {
  const double h = cell_size(c);
  const int ni = c.cells[0], nj = c.cells[1];
  const double top = c.box[1][1];
  std::vector<cfd::Vec3> nodes;
  nodes.reserve(std::size_t(ni + 1) * (nj + 1) * 2);
  for (int k = 0; k <= 1; ++k)
    for (int j = 0; j <= nj; ++j)
      for (int i = 0; i <= ni; ++i) {
        const double x = c.box[0][0] + i * h, yb = ramp_height(c, x);
        nodes.push_back({x, yb + (top - yb) * double(j) / nj, k * h});
      }
  return cfd::Grid::curvilinear({ni, nj, 1}, nodes);
}

// The body-fitted vortex: a quarter annulus, i along the radius (the arcs are its x sides), j along
// the angle from the inflow at theta = 0 (y-lower) to the outflow at theta = pi/2 (y-upper).
cfd::Grid vortex_grid(const CfdCase& c) {
  const int ni = c.cells[0], nj = c.cells[1];
  const double h = cell_size(c);
  std::vector<cfd::Vec3> nodes;
  nodes.reserve(std::size_t(ni + 1) * (nj + 1) * 2);
  for (int k = 0; k <= 1; ++k)
    for (int j = 0; j <= nj; ++j)
      for (int i = 0; i <= ni; ++i) {
        const double r = c.r_inner + i * h, t = 0.5 * std::numbers::pi * double(j) / nj;
        nodes.push_back({r * std::cos(t), r * std::sin(t), k * h});
      }
  return cfd::Grid::curvilinear({ni, nj, 1}, nodes);
}

// The body-fitted cylinder: i along rays from the body to an outer ellipse through the block's upstream
// and top corners (the free stream flows in there), j along the angle from the top (theta = pi/2, the
// outflow, y-lower) to the stagnation line (theta = pi, y-upper, symmetry).
cfd::Grid bow_grid(const CfdCase& c) {
  const int ni = c.cells[0], nj = c.cells[1];
  const double R = c.radius_m, a = -c.box[0][0], b = c.box[1][1], h = cell_size(c);
  std::vector<cfd::Vec3> nodes;
  nodes.reserve(std::size_t(ni + 1) * (nj + 1) * 2);
  for (int k = 0; k <= 1; ++k)
    for (int j = 0; j <= nj; ++j)
      for (int i = 0; i <= ni; ++i) {
        const double t = 0.5 * std::numbers::pi * (1.0 + double(j) / nj);
        const double ct = std::cos(t), st = std::sin(t);
        const double outer = 1.0 / std::sqrt(ct * ct / (a * a) + st * st / (b * b));
        const double r = R + (outer - R) * double(i) / ni;
        nodes.push_back({r * ct, r * st, k * h});
      }
  return cfd::Grid::curvilinear({ni, nj, 1}, nodes);
}

cfd::Grid case_grid(const CfdCase& c) {
  if (c.kind == CfdCase::Kind::bow_shock && c.body_fitted) return bow_grid(c);
  if (c.kind == CfdCase::Kind::wedge && c.body_fitted) return wedge_grid(c);
  if (c.kind == CfdCase::Kind::supersonic_vortex && c.body_fitted) return vortex_grid(c);
  if (c.kind == CfdCase::Kind::bow_shock && c.bow_body == CfdCase::BowBody::sphere)
    return cfd::Grid::axisymmetric(c.cells[0], c.cells[1], c.box[0], c.box[1]);
  return cfd::Grid::uniform(c.cells, c.box);
}

// The solid of each case by its signed distance (negative inside) and outward normal.
cfd::SolidShape case_solid(const CfdCase& c) {
  if (c.kind == CfdCase::Kind::supersonic_vortex) {
    // everything outside the annulus r_inner < r < r_outer (about the z axis)
    const double ri = c.r_inner, ro = c.r_outer;
    return {[ri, ro](const cfd::Vec3& p) {
              const double r = std::hypot(p[0], p[1]);
              return std::min(r - ri, ro - r);
            },
            [ri, ro](const cfd::Vec3& p) {
              const double r = std::hypot(p[0], p[1]);
              const double s = r - ri < ro - r ? 1.0 : -1.0;
              return cfd::Vec3{s * p[0] / r, s * p[1] / r, 0.0};
            }};
  }
  if (c.kind == CfdCase::Kind::bow_shock) {
    // a cylinder along z, or (on the axisymmetric block, y the radius) a sphere, centred at the origin
    const double R = c.radius_m;
    return {[R](const cfd::Vec3& p) { return std::hypot(p[0], p[1]) - R; },
            [](const cfd::Vec3& p) {
              const double r = std::hypot(p[0], p[1]);
              return cfd::Vec3{p[0] / r, p[1] / r, 0.0};
            }};
  }
  // the wedge: the half plane below the ramp's line through the corner (the block's lower side, a slip
  // wall, is the flat plate ahead of it)
  const double sn = std::sin(c.wedge_angle_deg * kDeg), cs = std::cos(c.wedge_angle_deg * kDeg);
  return {[sn, cs](const cfd::Vec3& p) { return p[1] * cs - p[0] * sn; },
          [sn, cs](const cfd::Vec3&) {
            return cfd::Vec3{-sn, cs, 0.0};
          }};
}

cfd::Boundaries case_boundaries(const CfdCase& c) {
  using cfd::BoundaryKind;
  cfd::Boundaries b = cfd::Boundaries::all(BoundaryKind::outflow);
  if (c.kind == CfdCase::Kind::supersonic_vortex) {
    // The inflow at y = 0 is the exact state at each face centre (x, 0): one fixed-state patch per
    // column of cells (BoundarySide::patches), so the supersonic inflow is exact to round-off.
    const cfd::IsentropicVortex v = vortex_of(c);
    const double h = cell_size(c);
    if (c.body_fitted) b.side[0][0].kind = b.side[0][1].kind = BoundaryKind::slip_wall;  // the arcs
    for (int i = 0; i < c.cells[0]; ++i) {
      const double x = (c.body_fitted ? c.r_inner : c.box[0][0]) + (i + 0.5) * h;
      if (!(v.temperature_ratio(x) > 0.0)) continue;  // inside the inner arc: solid
      cfd::BoundaryPatch patch;
      patch.a = {0, 1};      // z, the side's first tangential direction
      patch.b = {i, i + 1};  // x
      patch.condition.kind = BoundaryKind::inflow;
      patch.condition.inflow = v.state({x, 0.0, 0.0});
      b.side[1][0].patches.push_back(patch);
    }
    return b;
  }
  if (c.kind == CfdCase::Kind::bow_shock && c.body_fitted) {
    b.side[0][0].kind = BoundaryKind::slip_wall;                             // the cylinder
    b.side[0][1] = cfd::BoundarySide(BoundaryKind::inflow, free_stream(c));  // the outer ellipse
    b.side[1][1].kind = BoundaryKind::symmetry;                              // the stagnation line
    return b;
  }
  b.side[0][0] = cfd::BoundarySide(BoundaryKind::inflow, free_stream(c));
  if (c.kind == CfdCase::Kind::bow_shock)
    b.side[1][0].kind = c.bow_body == CfdCase::BowBody::sphere ? BoundaryKind::axis : BoundaryKind::symmetry;
  else
    b.side[1][0].kind = BoundaryKind::slip_wall;
  return b;
}

// The summary of the steady march and the run's size and scheme.
void summarize_march(json& summary, const cfd::Solver& s, const CfdCase& c, const cfd::SteadyResult& r) {
  summarize_size_and_scheme(summary, s, c, r.iterations, r.wall_s);
  summary["cell_size_m"] = cell_size(c);
  summary["walls"] = c.walls;
  if (c.walls == "cut_cell") summary["redistribution"] = cfd::to_string(c.options.redistribution);
  summary["steady_method"] = cfd::to_string(c.steady.method);
  summary["steady_cfl"] = c.steady.cfl;
  summary["iterations"] = r.iterations;
  summary["converged"] = r.converged;
  summary["residual_drop"] = r.drop;
  summary["initial_density_residual"] = r.initial_density_residual;
  summary["final_density_residual"] = r.final_density_residual;
  summary["solid_cells"] = s.body() ? s.body()->solid_cells() : 0;
}

void write_rows(const fs::path& p, const std::string& header, const std::vector<std::vector<double>>& rows) {
  OutputFile f(p);
  f.stream() << header << "\n";
  for (const auto& row : rows) {
    for (std::size_t m = 0; m < row.size(); ++m)
      f.stream() << (m ? "," : "") << fmt::format("{:.10g}", row[m]);
    f.stream() << "\n";
  }
  f.commit();
}

std::vector<double> cell_row(const cfd::Field& w, std::size_t cell, double x) {
  return {x,
          w.var(cfd::IDN)[cell],
          w.var(cfd::IVX)[cell],
          w.var(cfd::IVY)[cell],
          w.var(cfd::IVZ)[cell],
          w.var(cfd::IPR)[cell]};
}

void vortex_results(cfd::Solver& s, const CfdCase& c, json& summary, const fs::path& dir) {
  const cfd::IsentropicVortex v = vortex_of(c);
  const DensityErrors e = vortex_density_errors(s, v);
  summary["l1_density_error"] = e.l1;
  summary["linf_density_error"] = e.linf;
  summary["fluid_cells"] = e.cells;
  summary["cells_across"] = c.resolution;
  // the 45-degree ray across the gap, x the radius
  const cfd::Field& w = s.primitives();
  std::vector<std::vector<double>> rows;
  const int n = 4 * c.resolution + 1;
  if (c.body_fitted) {  // the cells of the middle row of angles, x their centre's radius
    const int j = c.cells[1] / 2;
    for (int i = 0; i < c.cells[0]; ++i) {
      const cfd::Vec3 x = s.grid().center(i, j, 0);
      rows.push_back(cell_row(w, s.grid().extent().index(i, j, 0), std::hypot(x[0], x[1])));
    }
  }
  for (int m = 0; m < n && !c.body_fitted; ++m) {
    const double r = c.r_inner + (c.r_outer - c.r_inner) * m / (n - 1);
    const cfd::Vec3 x{r * std::numbers::sqrt2 / 2, r * std::numbers::sqrt2 / 2, 0.5 * cell_size(c)};
    std::vector<double> row{r};
    for (int var = 0; var < cfd::kNumVars; ++var) row.push_back(cfd::interpolate(s.grid(), w, var, x));
    rows.push_back(row);
  }
  write_rows(dir / "profile.csv", "x,rho,u,v,w,p", rows);
}

// Rayleigh's pitot formula: the stagnation pressure behind a normal shock over the free-stream pressure.
double pitot_pressure_ratio(double m, double g) {
  const double m2 = m * m;
  return std::pow((g + 1) * (g + 1) * m2 / (4 * g * m2 - 2 * (g - 1)), g / (g - 1)) * (1 - g + 2 * g * m2) /
         (g + 1);
}

void bow_results(cfd::Solver& s, const CfdCase& c, json& summary, const fs::path& dir) {
  const double p2 = c.p_ambient * cfd::shock_pressure_ratio(c.mach, c.options.gamma);
  const double threshold = c.p_ambient + c.shock_threshold * (p2 - c.p_ambient);
  const double xs = stagnation_line_shock_x(s, threshold);
  const double standoff = -c.radius_m - xs, billig = billig_standoff(c);
  summary["body"] = c.bow_body == CfdCase::BowBody::cylinder ? "cylinder" : "sphere";
  summary["mach"] = c.mach;
  summary["cells_per_radius"] = c.resolution;
  summary["shock_x_m"] = xs;
  summary["shock_standoff_m"] = standoff;
  summary["billig_standoff_m"] = billig;
  summary["standoff_error"] = standoff / billig - 1.0;
  // the stagnation line's cells up to the body; the last fluid one's pressure beside Rayleigh's
  const cfd::Field& w = s.primitives();
  const cfd::Extent& e = s.grid().extent();
  std::vector<std::vector<double>> rows;
  double p_stag = 0.0, staircase_front = -c.radius_m;
  for (int i = e.ni - 1; i >= 0 && c.body_fitted; --i) {
    const std::size_t cell = e.index(i, e.nj - 1, 0);
    rows.push_back(cell_row(w, cell, s.grid().center(i, e.nj - 1, 0)[0]));
    p_stag = w.var(cfd::IPR)[cell];
  }
  for (int i = 0; i < e.ni && !c.body_fitted; ++i) {
    const std::size_t cell = e.index(i, 0, 0);
    if (s.body() && !s.body()->is_fluid(cell)) {
      staircase_front = s.grid().center(i, 0, 0)[0] - 0.5 * s.grid().spacing(0);
      break;
    }
    rows.push_back(cell_row(w, cell, s.grid().center(i, 0, 0)[0]));
    p_stag = w.var(cfd::IPR)[cell];
  }
  summary["staircase_front_m"] = staircase_front;
  summary["stagnation_pressure_ratio"] = p_stag / c.p_ambient;
  summary["pitot_pressure_ratio"] = pitot_pressure_ratio(c.mach, c.options.gamma);
  write_rows(dir / "profile.csv", "x,rho,u,v,w,p", rows);
}

// The shock's stations: the columns from 40 % to 90 % of the ramp length (past the corner, where the
// captured shock has formed, and below the block's top).
constexpr double kStationFrom = 0.4, kStationTo = 0.9;

void wedge_results(cfd::Solver& s, const CfdCase& c, json& summary, const fs::path& dir) {
  const double g = c.options.gamma, beta = exact_wedge_angle(c);
  const double mn = c.mach * std::sin(beta);
  const double p2 = c.p_ambient * cfd::shock_pressure_ratio(mn, g);
  const ShockLine line = measure_shock_line(s, kStationFrom, kStationTo, 0.5 * (c.p_ambient + p2));
  const double h = cell_size(c);
  const double x_last = line.points.empty() ? kStationTo : line.points.back()[0];
  summary["grid_kind"] = c.body_fitted ? "body-fitted" : "cartesian";
  summary["mach"] = c.mach;
  summary["angle_deg"] = c.wedge_angle_deg;
  summary["cells_per_length"] = c.resolution;
  summary["shock_angle_deg"] = line.angle_deg;
  summary["exact_shock_angle_deg"] = beta / kDeg;
  summary["shock_angle_error_deg"] = line.angle_deg - beta / kDeg;
  summary["shock_line_angle_deg"] = line.line_angle_deg;
  summary["shock_offset_m"] = line.offset_m;
  summary["station_x_m"] = x_last;
  // one cell of shock position at the farthest station, as an angle: h cos^2(beta) / x
  summary["one_cell_angle_deg"] = h * std::cos(beta) * std::cos(beta) / x_last / kDeg;
  summary["stations"] = line.points.size();
  summary["exact_pressure_ratio"] = p2 / c.p_ambient;
  std::vector<std::vector<double>> rows;
  for (const auto& p : line.points) rows.push_back({p[0], p[1], p[0] * std::tan(beta)});
  write_rows(dir / "shock.csv", "x_m,y_m,y_exact_m", rows);
  // profile: the column nearest the ramp's middle, x the height above the ramp
  const cfd::Extent& e = s.grid().extent();
  const cfd::Field& w = s.primitives();
  int im = 0;
  for (int i = 0; i < e.ni; ++i)
    if (std::fabs(s.grid().center(i, 0, 0)[0] - 0.5) < std::fabs(s.grid().center(im, 0, 0)[0] - 0.5)) im = i;
  rows.clear();
  for (int j = 0; j < e.nj; ++j) {
    const std::size_t cell = e.index(im, j, 0);
    if (s.body() && !s.body()->is_fluid(cell)) continue;
    const cfd::Vec3 x = s.grid().center(im, j, 0);
    rows.push_back(cell_row(w, cell, x[1] - ramp_height(c, x[0])));
  }
  write_rows(dir / "profile.csv", "x,rho,u,v,w,p", rows);
}

// --- the supersonic vortex on a forest (docs/cfd.md, "Adaptive refinement", the supersonic vortex
// on the forest) ---

// The forest's fluid cells (kappa > 0) in leaf order (the forest is fixed: the order too): density,
// and where each one is.
struct FluidDensity {
  double rho, kappa;
  cfd::Vec3 center;
  int level;
};
std::vector<FluidDensity> fluid_densities(const cfd::AmrSolver& s) {
  std::vector<FluidDensity> cells;
  s.for_each_cell([&](const cfd::AmrCell& cell) {
    if (cell.kappa > 0.0) cells.push_back({cell[cfd::IDN], cell.kappa, cell.center, cell.level});
  });
  return cells;
}

// The block's errors over the forest's fluid cells: |rho - rho_exact(r_centre)|, the L1 weighted by
// the cells' volumes.
DensityErrors forest_vortex_errors(const cfd::AmrSolver& s, const cfd::IsentropicVortex& v) {
  DensityErrors out;
  double volume = 0.0;
  s.for_each_cell([&](const cfd::AmrCell& cell) {
    if (cell.kappa == 0.0) return;
    const double err = std::fabs(cell[cfd::IDN] - v.density(std::hypot(cell.center[0], cell.center[1])));
    out.l1 += err * cell.volume;
    volume += cell.volume;
    out.linf = std::max(out.linf, err);
    ++out.cells;
  });
  if (volume > 0.0) out.l1 /= volume;
  return out;
}

// The vortex on the forest: the block's inflow (the exact state at each face centre of y = 0, a profile
// on the forest's patches and windows), initial state and solid; marched in time with the global step
// to t_end, or until the density residual (the RMS of d rho / dt over the fluid cells, every
// history_every steps) has fallen by `tolerance` from its peak, or max_iterations steps.
json run_amr_vortex(const CfdCase& c, const fs::path& dir) {
  const cfd::AmrOptions& a = *c.refinement;
  const cfd::IsentropicVortex v = vortex_of(c);
  cfd::Boundaries b = cfd::Boundaries::all(cfd::BoundaryKind::outflow);
  b.side[1][0].kind = cfd::BoundaryKind::inflow;
  b.side[1][0].inflow = v.state({c.r_inner, 0.0, 0.0});
  b.side[1][0].inflow_profile = [v, ri = c.r_inner](const cfd::Vec3& x) {
    // below the inner arc's solid, where the vortex has no state, the arc's (it feeds solid cells only)
    return v.state({v.temperature_ratio(x[0]) > 0.0 ? x[0] : ri, 0.0, 0.0});
  };
  cfd::AmrSolver s(a, c.options, b);
  s.initialize([&](const cfd::Vec3& x) { return vortex_initial_state(c, v, x); });
  s.set_body(case_solid(c));
  const double t_end = *c.t_end;
  const long every = std::max(1L, long(c.steady.history_every));
  std::vector<std::array<double, 3>> history;  // step, t, residual
  double peak = 0.0, worst_rate = 0.0;
  FluidDensity worst{0.0, 0.0, {0, 0, 0}, 0};  // the last probe's fastest-changing cell
  bool converged = false;
  long steps = 0;
  double sum_cells = 0.0;
  const auto start = std::chrono::steady_clock::now();
  while (s.time() < t_end && steps < c.steady.max_iterations) {
    const double dt = std::min(s.stable_dt(), t_end - s.time());
    const bool probe = (steps + 1) % every == 0;
    std::vector<FluidDensity> before;
    if (probe) before = fluid_densities(s);
    s.step(dt);
    ++steps;
    sum_cells += double(s.stats().cells);
    if (!probe) continue;
    const std::vector<FluidDensity> after = fluid_densities(s);
    double sum = 0.0, largest = -1.0;
    for (std::size_t i = 0; i < after.size(); ++i) {
      const double change = std::fabs(after[i].rho - before[i].rho);
      sum += change * change;
      if (change > largest) largest = change, worst = after[i], worst_rate = change / dt;
    }
    const double residual = std::sqrt(sum / double(std::max<std::size_t>(1, after.size()))) / dt;
    if (!std::isfinite(residual))
      throw std::runtime_error(
          fmt::format("supersonic_vortex: the density residual is {} at step {}", residual, steps));
    history.push_back({double(steps), s.time(), residual});
    peak = std::max(peak, residual);
    if (residual <= c.steady.tolerance * peak) {
      converged = true;
      break;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const cfd::AmrStats st = s.stats();
  json summary;
  summary["case"] = c.name;
  summary["cells"] = st.cells;
  summary["grid"] = c.cells;
  summary["wall_s"] = wall;
  summary["cell_updates_per_s"] = wall > 0.0 ? sum_cells / wall : 0.0;
  summary["threads"] = s.threads();
  summary["memory_bytes"] = std::size_t(st.leaves) * s.patch_bytes();
  summarize_scheme(summary, c);
  summary["cell_size_m"] = cell_size(c);
  summary["walls"] = c.walls;
  summary["redistribution"] = cfd::to_string(c.options.redistribution);
  summary["steady_method"] = "explicit (global step)";
  summary["steady_cfl"] = c.options.cfl;
  summary["iterations"] = steps;
  summary["time_s"] = s.time();
  summary["t_end"] = t_end;
  summary["converged"] = converged;
  summary["initial_density_residual"] = history.empty() ? 0.0 : history.front()[2];
  summary["final_density_residual"] = history.empty() ? 0.0 : history.back()[2];
  summary["residual_drop"] = history.empty() || peak == 0.0 ? 1.0 : history.back()[2] / peak;
  // where the march is least steady: the last probe's cell of the largest |d rho / dt|
  summary["largest_density_rate"] = {
      {"rate", worst_rate},     {"x_m", worst.center[0]},
      {"y_m", worst.center[1]}, {"r_m", std::hypot(worst.center[0], worst.center[1])},
      {"kappa", worst.kappa},   {"level", worst.level}};
  summary["solid_cells"] = st.solid_cells;
  summary["cut_cells"] = st.cut_cells;
  // the forest: cells per level, the fluid's among them
  std::vector<long> per_level(std::size_t(a.max_level) + 1, 0), fluid_per_level = per_level;
  s.for_each_cell([&](const cfd::AmrCell& cell) {
    ++per_level[std::size_t(cell.level)];
    if (cell.kappa > 0.0) ++fluid_per_level[std::size_t(cell.level)];
  });
  json& f = summary["refinement"];
  summarize_forest(f, a, s);
  f["leaves"] = st.leaves;
  f["uniform_cells"] = double(c.cells[0]) * c.cells[1];
  f["cells_ratio"] = double(st.cells) / (double(c.cells[0]) * c.cells[1]);
  f["cells_per_level"] = per_level;
  f["fluid_cells_per_level"] = fluid_per_level;
  const DensityErrors e = forest_vortex_errors(s, v);
  summary["l1_density_error"] = e.l1;
  summary["linf_density_error"] = e.linf;
  summary["fluid_cells"] = e.cells;
  summary["cells_across"] = c.resolution;
  // profile.csv: the fluid cells on the 45-degree ray (centres with x = y), x their radius
  std::vector<std::vector<double>> rows;
  s.for_each_cell([&](const cfd::AmrCell& cell) {
    if (cell.kappa == 0.0 || std::fabs(cell.center[0] - cell.center[1]) > 1e-9 * cell.center[0]) return;
    const double rho = cell[cfd::IDN], gm1 = c.options.gamma - 1.0;
    const double u = cell[cfd::IM1] / rho, w = cell[cfd::IM2] / rho, z = cell[cfd::IM3] / rho;
    rows.push_back({std::hypot(cell.center[0], cell.center[1]), rho, u, w, z,
                    gm1 * (cell[cfd::IEN] - 0.5 * rho * (u * u + w * w + z * z))});
  });
  std::sort(rows.begin(), rows.end());
  write_rows(dir / "profile.csv", "x,rho,u,v,w,p", rows);
  std::vector<std::vector<double>> res;
  for (const auto& h : history) res.push_back({h[0], h[1], h[2]});
  write_rows(dir / "residual.csv", "step,t,density_residual", res);
  if (c.vtk) {
    OutputFile out(dir / "flow.vtk");
    cfd::write_vtk(s, c.options.gamma, out.stream(), fmt::format("beamride cfd {} steps={}", c.name, steps));
    out.commit();
  }
  write_output_file(dir / "summary.json", summary.dump(2) + "\n");
  return summary;
}

}  // namespace

void lay_out_wall_case(CfdCase& c) {
  const double h = cell_size(c);
  if (c.kind == CfdCase::Kind::supersonic_vortex && c.body_fitted) {
    // cells about square at the mean radius
    const int nt = int(std::ceil(0.25 * std::numbers::pi * (c.r_inner + c.r_outer) / h - 1e-9));
    c.cells = {c.resolution, nt, 1};
    c.box = {{{0.0, c.r_outer}, {0.0, c.r_outer}, {0.0, h}}};
  } else if (c.kind == CfdCase::Kind::supersonic_vortex) {
    // the quadrant up to the outer arc and three cells beyond (the solid's ghost cells); on a forest
    // rounded up to whole root trees of patch x 2^max_level finest cells
    int n = int(std::ceil(c.r_outer / h - 1e-9)) + 3;
    if (c.refinement) {
      const int per_tree = c.refinement->patch << c.refinement->max_level;
      const int trees = (n + per_tree - 1) / per_tree;
      n = trees * per_tree;
      c.refinement->trees = {trees, trees, 1};
    }
    c.cells = {n, n, 1};
    c.box = {{{0.0, n * h}, {0.0, n * h}, {0.0, h}}};
    if (c.refinement) c.refinement->box = c.box;
  } else if (c.kind == CfdCase::Kind::bow_shock) {
    // upstream: the body, 1.5 times Billig's stand-off and half a radius; downstream to the body's
    // centre plane, where the flow past the shoulder is supersonic; across: Billig's shock height
    // there and 0.75 radii
    const double R = c.radius_m, standoff = billig_standoff(c);
    const int nx = int(std::ceil((R + 1.5 * standoff + 0.5 * R) / h - 1e-9));
    const double rc =
        R * (c.bow_body == CfdCase::BowBody::cylinder ? cfd::billig_vertex_radius_cylinder(c.mach)
                                                      : cfd::billig_vertex_radius_sphere(c.mach));
    const double top = cfd::billig_shock_height(c.mach, rc, R + standoff) + 0.75 * R;
    const int ny = int(std::ceil(top / h - 1e-9));
    const bool axi = c.bow_body == CfdCase::BowBody::sphere;
    c.cells = {nx, ny, 1};
    c.box = {{{-nx * h, 0.0}, {0.0, ny * h}, {0.0, axi ? 1.0 : h}}};
    if (c.body_fitted)  // rays of nx - resolution cells (h on the stagnation line), cells about square at the
                        // body
      c.cells = {nx - c.resolution, int(std::ceil(0.5 * std::numbers::pi * c.resolution - 1e-9)), 1};
  } else {
    // a quarter of the ramp length ahead of the corner; up to the exact shock's height at the ramp's
    // end and 0.3 m more
    const double beta = exact_wedge_angle(c);
    const int nup = std::max(4, c.resolution / 4);
    const int ny = int(std::ceil((std::min(std::tan(beta), 3.0) + 0.3) / h - 1e-9));
    c.cells = {nup + c.resolution, ny, 1};
    c.box = {{{-nup * h, 1.0}, {0.0, ny * h}, {0.0, h}}};
  }
}

cfd::Solver make_wall_case_solver(const CfdCase& c) {
  cfd::Solver s(case_grid(c), c.options, case_boundaries(c));
  if (c.kind == CfdCase::Kind::supersonic_vortex) {
    // the exact solution everywhere (the solids keep it; inside the inner arc that of the arc)
    const cfd::IsentropicVortex v = vortex_of(c);
    s.initialize([&](const cfd::Vec3& x) { return vortex_initial_state(c, v, x); });
  } else {
    s.initialize([&](const cfd::Vec3&) { return free_stream(c); });
  }
  if (!c.body_fitted) {
    const WallModel* m = find_wall_model(c.walls);
    if (!m) throw std::invalid_argument("unknown wall model '" + c.walls + "'");
    m->apply(s, case_solid(c));
  }
  return s;
}

json run_wall_case(const CfdCase& c, const std::string& out_dir) {
  const fs::path dir(out_dir);
  fs::create_directories(dir);
  if (c.refinement) return run_amr_vortex(c, dir);
  cfd::Solver s = make_wall_case_solver(c);
  const cfd::SteadyResult r = s.solve_steady(c.steady);
  json summary;
  summary["case"] = c.name;
  summarize_march(summary, s, c, r);
  if (c.kind == CfdCase::Kind::supersonic_vortex)
    vortex_results(s, c, summary, dir);
  else if (c.kind == CfdCase::Kind::bow_shock)
    bow_results(s, c, summary, dir);
  else
    wedge_results(s, c, summary, dir);
  if (c.vtk) {
    OutputFile f(dir / "flow.vtk");
    cfd::write_vtk(s, f.stream(), fmt::format("beamride cfd {} iterations={}", c.name, r.iterations));
    f.commit();
  }
  write_output_file(dir / "summary.json", summary.dump(2) + "\n");
  return summary;
}

DensityErrors vortex_density_errors(cfd::Solver& s, const cfd::IsentropicVortex& v) {
  const cfd::Grid& g = s.grid();
  const cfd::Extent& e = g.extent();
  const double* rho = s.primitives().var(cfd::IDN);
  DensityErrors out;
  double volume = 0.0;
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t cell = e.index(i, j, k);
        if (s.body() && !s.body()->is_fluid(cell)) continue;
        const cfd::Vec3 x = g.center(i, j, k);
        const double err = std::fabs(rho[cell] - v.density(std::hypot(x[0], x[1])));
        const double vol = g.volume(i, j, k);
        out.l1 += err * vol;
        volume += vol;
        out.linf = std::max(out.linf, err);
        ++out.cells;
      }
  if (volume > 0.0) out.l1 /= volume;
  return out;
}

double stagnation_line_shock_x(cfd::Solver& s, double p_threshold) {
  const cfd::Extent& e = s.grid().extent();
  const double* p = s.primitives().var(cfd::IPR);
  if (!s.grid().has_lattice()) {  // the body-fitted cylinder: the last row of angles, from the outer side in
    const int j = e.nj - 1;
    for (int i = e.ni - 2; i >= 0; --i) {
      const std::size_t a = e.index(i + 1, j, 0), b = e.index(i, j, 0);
      if (p[b] > p_threshold) {
        const double xa = s.grid().center(i + 1, j, 0)[0], xb = s.grid().center(i, j, 0)[0];
        return xa + (p_threshold - p[a]) / (p[b] - p[a]) * (xb - xa);
      }
    }
    throw std::runtime_error(
        "bow_shock: the pressure on the stagnation line never rises above the threshold");
  }
  for (int i = 1; i < e.ni; ++i) {
    const std::size_t a = e.index(i - 1, 0, 0), b = e.index(i, 0, 0);
    if (s.body() && !s.body()->is_fluid(b)) break;
    if (p[b] > p_threshold) {
      const double xa = s.grid().center(i - 1, 0, 0)[0], xb = s.grid().center(i, 0, 0)[0];
      return xa + (p_threshold - p[a]) / (p[b] - p[a]) * (xb - xa);
    }
  }
  throw std::runtime_error("bow_shock: the pressure on the stagnation line never rises above the threshold");
}

ShockLine measure_shock_line(cfd::Solver& s, double x_from, double x_to, double p_mid) {
  const cfd::Grid& g = s.grid();
  const cfd::Extent& e = g.extent();
  const double* p = s.primitives().var(cfd::IPR);
  ShockLine line;
  for (int i = 0; i < e.ni; ++i) {
    const double xc = g.center(i, 0, 0)[0];
    if (xc < x_from || xc > x_to) continue;
    for (int j = e.nj - 2; j >= 0; --j) {
      const std::size_t lo = e.index(i, j, 0), up = e.index(i, j + 1, 0);
      if (s.body() && !s.body()->is_fluid(lo)) break;
      if (p[lo] > p_mid) {
        const double t = (p_mid - p[up]) / (p[lo] - p[up]);
        const cfd::Vec3 a = g.center(i, j + 1, 0), b = g.center(i, j, 0);
        line.points.push_back({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])});
        break;
      }
    }
  }
  if (line.points.size() < 2)
    throw std::runtime_error("wedge: fewer than two shock stations found between x = " +
                             std::to_string(x_from) + " and " + std::to_string(x_to) + " m");
  double mx = 0.0, my = 0.0;
  for (const auto& q : line.points) mx += q[0], my += q[1];
  mx /= double(line.points.size());
  my /= double(line.points.size());
  double sxy = 0.0, sxx = 0.0;
  for (const auto& q : line.points) sxy += (q[0] - mx) * (q[1] - my), sxx += (q[0] - mx) * (q[0] - mx);
  const double slope = sxy / sxx;
  line.line_angle_deg = std::atan(slope) / kDeg;
  line.offset_m = my - slope * mx;
  line.angle_deg = std::atan2(line.points.back()[1], line.points.back()[0]) / kDeg;
  return line;
}

}  // namespace beamride::studies
