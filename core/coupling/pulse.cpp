#include "core/coupling/pulse.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "core/cfd/energy_deposition.hpp"
#include "core/coupling/coupled_body.hpp"
#include "core/coupling/pulse_grid.hpp"
#include "core/coupling/pulse_loop.hpp"
#include "core/coupling/steady_cache.hpp"
#include "core/coupling/wall_profile.hpp"
#include "core/dynamics/gravity.hpp"
#include "core/optics/ray_tracer.hpp"
#include "core/vehicle/scaling.hpp"

namespace beamride::coupling {

const char* to_string(SourceModel s) {
  return s == SourceModel::rays ? "rays" : "max_point";
}

const char* to_string(PulseMode m) {
  switch (m) {
    case PulseMode::three_d:
      return "3d";
    case PulseMode::axisymmetric:
      return "axisymmetric";
    case PulseMode::automatic:
      return "auto";
  }
  return "?";
}

SourceModel source_model_from_string(const std::string& s) {
  if (s == "rays") return SourceModel::rays;
  if (s == "max_point") return SourceModel::max_point;
  throw std::invalid_argument("unknown source model '" + s + "' (expected rays or max_point)");
}

PulseMode pulse_mode_from_string(const std::string& s) {
  if (s == "3d") return PulseMode::three_d;
  if (s == "axisymmetric") return PulseMode::axisymmetric;
  if (s == "auto") return PulseMode::automatic;
  throw std::invalid_argument("unknown mode '" + s + "' (expected 3d, axisymmetric or auto)");
}

int cells_per_radius(const std::string& preset) {
  for (const auto& r : kResolutions)
    if (preset == r.name) return r.cells_per_radius;
  std::string names;
  for (const auto& r : kResolutions) names += std::string(names.empty() ? "" : ", ") + r.name;
  throw std::invalid_argument("unknown resolution '" + preset + "' (expected " + names +
                              " or a number of cells)");
}

void PulseSetup::validate() const {
  auto bad = [](const std::string& field, const std::string& what) {
    throw std::invalid_argument(field + ": " + what);
  };
  geometry.validate();
  if (!(vehicle.mass_kg > 0.0)) bad("mass_kg", "must be positive");
  for (double i : vehicle.inertia_kgm2)
    if (!(i > 0.0)) bad("inertia_kgm2", "must be positive");
  if (!(vehicle.pulse.energy_J > 0.0) || !std::isfinite(vehicle.pulse.energy_J))
    bad("energy_J", "must be positive");
  if (!(vehicle.pulse.absorption > 0.0 && vehicle.pulse.absorption <= 1.0))
    bad("absorption", "must lie in (0, 1]");
  if (!(vehicle.pulse.internal_fraction >= 0.0 && vehicle.pulse.internal_fraction <= 1.0))
    bad("internal_fraction", "must lie in [0, 1]");
  if (!(vehicle.reference_radius_m > 0.0)) bad("reference_radius_m", "must be positive");
  if (cells_per_radius < 4 || cells_per_radius > 1024) bad("resolution", "4 to 1024 cells per radius");
  if (!(margins.lateral > 0.0 && margins.aft > 0.0 && margins.fore > 0.0))
    bad("domain", "margins must be positive");
  if (!(ambient_density_kgm3 > 0.0 && ambient_pressure_Pa > 0.0))
    bad("ambient", "density and pressure must be positive");
  if (!(end_force_fraction > 0.0 && end_force_fraction < 1.0))
    bad("end_force_fraction", "must lie in (0, 1)");
  if (!(end_quiet_tstar > 0.0)) bad("end_quiet_tstar", "must be positive");
  if (!(max_tstar > end_quiet_tstar)) bad("max_tstar", "must exceed end_quiet_tstar");
  if (!std::isfinite(placement.offset_y_m) || !std::isfinite(placement.offset_z_m) ||
      !(placement.tilt_rad >= 0.0 && placement.tilt_rad <= 80.0 * M_PI / 180.0))
    bad("placement", "offsets finite, tilt in [0, 80] deg");
  if (!(source_width_m >= 0.0) || !std::isfinite(source_width_m))
    bad("source_width_m", "must be positive (0: the default)");
  const double h = vehicle.reference_radius_m / cells_per_radius;
  if (source_width_m > 0.0 && source_width_m < h)
    bad("source_width_m", "at least the cell size " + std::to_string(h) + " m (the reference radius over " +
                              std::to_string(cells_per_radius) + " cells)");
  if (rays_rings < 1 || rays_azimuths < 2 || rays_azimuths % 2)
    bad("rays", "rings >= 1 and an even azimuth count");
  if (wall_bins < 0 || wall_bins > kMaxWallBins)
    bad("wall_bins", "0 (none) to " + std::to_string(kMaxWallBins) + " bins per part");
  if (turbulence && !viscous) bad("turbulence", "needs viscous flow");
  if (viscous && solver.walls == cfd::WallModel::cut_cell)
    bad("walls", "staircase with viscous flow (cut-cell walls are inviscid only, docs/cfd.md)");
  if (steady_initial && !viscous)
    bad("steady_initial", "needs viscous flow (an inviscid vehicle at rest in still air is steady)");
  if (steady_initial && !(steady.tolerance > 0.0 && steady.tolerance < 1.0 && steady.max_iterations >= 1))
    bad("steady", "tolerance in (0, 1) and max_iterations >= 1");
}

PulseEstimate estimate(const PulseSetup& setup) {
  setup.validate();
  return detail::plan(setup);
}

double minimum_steps(const PulseSetup& setup, const PulseEstimate& e) {
  const vehicle::Vehicle& v = setup.vehicle;
  const double tstar = vehicle::blast_time_s(v.reference_radius_m, setup.ambient_density_kgm3,
                                             v.pulse.absorption * v.pulse.energy_J);
  const double c0 = std::sqrt(setup.solver.gamma * setup.ambient_pressure_Pa / setup.ambient_density_kgm3);
  return setup.max_tstar * tstar * c0 / (setup.solver.cfl * e.spacing_m);
}

std::size_t refused_cut_cells(const PulseSetup& setup, const PulseEstimate& e) {
  const bool axisym = e.mode == PulseMode::axisymmetric;
  // Only cells within a cell's diagonal of the surface can be cut: the block's cells over the
  // profile's bounding box, grown by kMargin cells (more than the sub-cell quadrature and the
  // redistribution neighbourhoods reach) and on the block's own lattice, hold every cell the whole
  // block would refuse. The whole plane of a 384-cell pulse in a wide box is millions of cells; the
  // box about the vehicle is a few per cent of them.
  constexpr int kMargin = 4;
  const vehicle::LightcraftGeometry& g = setup.geometry;
  const double s_lo = std::min(g.spike_tip_station_m(), g.shroud_aft_station_m),
               s_hi = std::max(g.nose_station_m, g.shroud_fore_station_m);
  const double r_hi = std::max(g.shroud_outer_radius_m, g.forebody_base_radius_m);
  const std::array<std::array<double, 2>, 3> body{
      {{g.body_x(s_lo), g.body_x(s_hi)}, {axisym ? 0.0 : -r_hi, r_hi}, {axisym ? 0.0 : -r_hi, r_hi}}};
  std::array<int, 3> cells = e.cells;
  std::array<std::array<double, 2>, 3> box = e.box;
  const int dims = axisym ? 2 : 3;
  for (int d = 0; d < dims; ++d) {
    const double h = (e.box[d][1] - e.box[d][0]) / e.cells[d];
    const int lo = std::max(0, int(std::floor((body[d][0] - e.box[d][0]) / h)) - kMargin);
    const int hi = std::min(e.cells[d], int(std::ceil((body[d][1] - e.box[d][0]) / h)) + kMargin);
    if (hi - lo < 2 * kMargin) continue;  // the vehicle outside the block: the whole block, as it is
    cells[d] = hi - lo;
    box[d] = {e.box[d][0] + lo * h, e.box[d][0] + hi * h};
  }
  PulseEstimate cropped = e;
  cropped.cells = cells;
  cropped.box = box;
  const cfd::ImmersedBoundary ib(detail::make_grid(cropped), detail::vehicle_shape(g, axisym),
                                 cfd::WallModel::cut_cell);
  return ib.refused_cells();
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The interaction time: the time after which the running axial impulse stays within `tolerance` of
// its final value (the blast's positive phase and the suction after it both count).
double settling_time(const std::vector<PulseSample>& h, double tolerance) {
  std::vector<double> run(h.size(), 0.0);
  for (std::size_t n = 1; n < h.size(); ++n)
    run[n] = run[n - 1] + h[n].force_N.x() * (h[n].t_s - h[n - 1].t_s);
  const double total = run.back();
  for (std::size_t n = h.size(); n-- > 0;)
    if (std::fabs(run[n] - total) > tolerance * std::fabs(total))
      return n + 1 < h.size() ? h[n + 1].t_s : h[n].t_s;
  return 0.0;
}

// Everything the steady spinning flow depends on (steady_cache.hpp).
std::uint64_t steady_key(const cfd::Solver& solver, const PulseSetup& s, const PulseEstimate& plan,
                         double spin) {
  FnvHash h;
  for (int d = 0; d < 3; ++d) {
    h.add(long(plan.cells[d]));
    h.add(plan.box[d][0]), h.add(plan.box[d][1]);
  }
  h.add(long(plan.mode)), h.add(long(plan.symmetric));
  h.add(s.ambient_density_kgm3), h.add(s.ambient_pressure_Pa), h.add(spin);
  const cfd::SolverOptions& o = solver.options();
  h.add(o.gamma), h.add(long(o.flux)), h.add(long(o.reconstruction)), h.add(long(o.shock_fix));
  const cfd::GasTransport& g = o.gas;
  h.add(g.gas_constant), h.add(long(g.law)), h.add(g.sutherland_beta), h.add(g.sutherland_s_K);
  h.add(g.viscosity_Pa_s), h.add(g.prandtl), h.add(g.prandtl_turbulent);
  h.add(long(s.turbulence));
  const cfd::SteadyOptions& m = s.steady;
  h.add(long(m.method)), h.add(m.cfl), h.add(m.cfl_start), h.add(m.cfl_growth), h.add(m.beta);
  h.add(long(m.viscous_offdiagonal)), h.add(m.max_iterations), h.add(m.tolerance),
      h.add(m.absolute_tolerance);
  const cfd::Extent& e = solver.grid().extent();
  const auto& dist = solver.body()->shape().distance;
  for (int k = -e.ng; k < e.nk + e.ng; ++k)
    for (int j = -e.ng; j < e.nj + e.ng; ++j)
      for (int i = -e.ng; i < e.ni + e.ng; ++i) h.add(dist(solver.grid().center(i, j, k)));
  return h.value();
}

// The steady flow around the spinning vehicle into the solver: from the cache, or marched and cached.
void steady_initial_flow(cfd::Solver& solver, const PulseSetup& s, const PulseEstimate& plan, double spin,
                         PulseResult& res) {
  const auto t0 = Clock::now();
  const std::uint64_t key = steady_key(solver, s, plan, spin);
  std::shared_ptr<const SteadyFlow> flow = find_steady_flow(key);
  res.steady_cached = flow != nullptr;
  if (!flow) {
    auto f = std::make_shared<SteadyFlow>();
    f->march = solver.solve_steady(s.steady);
    f->conserved = solver.conserved();
    if (solver.turbulence()) f->nu_tilde = solver.turbulence()->nu_tilde();
    flow = f;
    // kept converged or not: the key holds the march's options, so marching again would only
    // reproduce this state bit for bit
    store_steady_flow(key, flow);
  } else {
    solver.conserved() = flow->conserved;
    if (solver.turbulence()) solver.turbulence()->nu_tilde() = flow->nu_tilde;
  }
  res.steady_initial = true;
  res.steady_converged = flow->march.converged;
  res.steady_iterations = flow->march.iterations;
  res.steady_drop = flow->march.drop;
  res.steady_torque_Nm = detail::whole_vehicle_load(solver.current_wall_load(), plan).moment[0];
  res.steady_wall_s = seconds_since(t0);
}

// ΔU and ΔΩ at each horizon the history reaches, linear between its samples (sorted by time).
std::vector<PulseHorizon> horizons(const std::vector<PulseSample>& history, double tstar_s) {
  std::vector<PulseHorizon> out;
  if (history.empty() || !(tstar_s > 0.0)) return out;
  std::size_t i = 0;
  for (const double h : kPulseHorizonsTstar) {
    const double t = h * tstar_s;
    if (t > history.back().t_s * (1.0 + 1e-9)) break;
    while (i + 1 < history.size() && history[i + 1].t_s < t) ++i;
    const PulseSample& a = history[i];
    const PulseSample& b = history[std::min(i + 1, history.size() - 1)];
    const double w = b.t_s > a.t_s ? std::clamp((t - a.t_s) / (b.t_s - a.t_s), 0.0, 1.0) : 1.0;
    out.push_back(
        {h, (1.0 - w) * a.velocity_mps + w * b.velocity_mps, (1.0 - w) * a.rates_radps + w * b.rates_radps});
  }
  return out;
}

}  // namespace

namespace detail {

optics::TraceResult trace_beam(const PulseSetup& setup, PulseResult& res) {
  const vehicle::Vehicle& v = setup.vehicle;
  optics::BeamSpec beam = optics::BeamSpec::from_vehicle(v);
  optics::TraceOptions topt;
  topt.absorption = v.pulse.absorption;
  topt.pattern.rings = setup.rays_rings;
  topt.pattern.azimuths = setup.rays_azimuths;
  const optics::TraceResult trace = optics::trace(setup.geometry, beam, setup.placement, topt);
  res.beam_energy_J = trace.beam_energy_J;
  res.absorbed_J = trace.deposited_J;
  if (!(trace.deposited_J > 0.0))
    throw std::invalid_argument("placement: the beam deposits no energy (it misses the mirror)");
  res.tstar_s = vehicle::blast_time_s(v.reference_radius_m, setup.ambient_density_kgm3,
                                      v.pulse.absorption * v.pulse.energy_J);
  return trace;
}

RigidBody rigid_body(const PulseSetup& setup) {
  const vehicle::Vehicle& v = setup.vehicle;
  RigidBody rigid;
  rigid.mass = v.mass_kg;
  rigid.inertia = {v.inertia_kgm2[0], v.inertia_kgm2[1], v.inertia_kgm2[2]};
  if (setup.gravity) rigid.gravity = {-dynamics::Earth{}.g0_mps2, 0, 0};
  if (setup.spin_coupling) rigid.spin = v.spin_rpm * M_PI / 30.0;
  return rigid;
}

bool end_of_pulse(const PulseSetup& setup, const CoupledStep& s, const RigidBody& body, double* quiet_since,
                  PulseResult& res) {
  res.history.push_back({s.t_s, s.force_N, s.moment_Nm, body.velocity, body.rates, {}});
  for (int q = 0; q < vehicle::kSurfaceParts; ++q)
    res.history.back().part_impulse_x_Ns[std::size_t(q)] = res.part_impulse_Ns[std::size_t(q)].x();
  const double f = s.force_N.norm();
  if (f > res.peak_force_N) res.peak_force_N = f, res.peak_time_s = s.t_s, *quiet_since = -1.0;
  if (res.impulse_Ns.x() > res.positive_impulse_Ns)
    res.positive_impulse_Ns = res.impulse_Ns.x(), res.positive_phase_s = s.t_s;
  if (f < setup.end_force_fraction * res.peak_force_N) {
    if (*quiet_since < 0.0) *quiet_since = s.t_s;
    if (s.t_s - *quiet_since >= setup.end_quiet_tstar * res.tstar_s) {
      res.end_reason = "force";
      return true;
    }
  } else {
    *quiet_since = -1.0;
  }
  return false;
}

void finish_pulse(const PulseSetup& setup, const RigidBody& body, double t, double cell_updates,
                  PulseResult& res) {
  res.end_time_s = t;
  res.dU_mps = body.velocity;
  res.dOmega_radps = body.rates;
  // body axes at the end: the frame turned by ∫(0, q, r) dt
  const double angle = body.turned.norm();
  const Eigen::Matrix3d turn = angle > 0.0 ? Eigen::AngleAxisd(angle, body.turned / angle).toRotationMatrix()
                                           : Eigen::Matrix3d::Identity();
  res.dU_body_mps = turn.transpose() * res.dU_mps;
  res.dOmega_body_radps = turn.transpose() * res.dOmega_radps;
  res.horizons = horizons(res.history, res.tstar_s);
  res.interaction_time_s = settling_time(res.history, 0.01);
  res.interaction_time_90_s = settling_time(res.history, 0.10);
  res.kb_NsJ = res.impulse_Ns.x() / setup.vehicle.pulse.energy_J;
  res.cell_updates_per_s = res.flow_wall_s > 0.0 ? cell_updates / res.flow_wall_s : 0.0;
}

}  // namespace detail

PulseResult run_pulse(const PulseSetup& setup, const std::function<bool()>& should_stop,
                      const FlowSnapshots& snapshots) {
  const auto t0 = Clock::now();
  setup.validate();
  PulseResult res;
  res.grid = detail::plan(setup);
  const PulseEstimate& plan = res.grid;
  detail::check_memory(plan, setup.max_memory_bytes);
  const bool axisym = plan.mode == PulseMode::axisymmetric;
  const vehicle::Vehicle& v = setup.vehicle;

  const optics::TraceResult trace = detail::trace_beam(setup, res);

  // the flow block with the solids and the energy
  const cfd::Primitive ambient{setup.ambient_density_kgm3, {0, 0, 0}, setup.ambient_pressure_Pa};
  cfd::SolverOptions sopt = setup.solver;
  sopt.viscous = setup.viscous;
  cfd::Solver solver(detail::make_grid(plan), sopt, detail::make_boundaries(plan, ambient));
  const cfd::SolidShape shape = detail::vehicle_shape(setup.geometry, axisym);
  const std::vector<Eigen::Vector3d> ambient_part_N =
      detail::vehicle_in_still_air(solver, setup, plan, shape);
  const double spin = v.spin_rpm * M_PI / 30.0;
  if (setup.viscous) {  // no-slip walls spinning about the axis through the centre of mass
    solver.set_wall_motion({{0, 0, 0}, {spin, 0, 0}, {0, 0, 0}});
    if (setup.turbulence) {
      const double t_amb = ambient.p / (ambient.rho * sopt.gas.gas_constant);
      const double nu = sopt.gas.viscosity(t_amb) / ambient.rho;
      solver.set_turbulence(cfd::SaVariant::sa_neg, 3.0 * nu, 3.0 * nu);  // fully turbulent (TMR)
    }
    if (setup.steady_initial) steady_initial_flow(solver, setup, plan, spin, res);
  }
  const auto t_source = Clock::now();
  res.source_width_m = detail::source_width(setup, plan.spacing_m);
  const KernelDeposit source = detail::energy_on_cells(solver, plan, trace, setup.source, res.source_width_m);
  const double block_energy = cfd::deposit_energy(solver, source.energy_J, v.pulse.internal_fraction,
                                                  detail::focal_ring_source(setup.geometry));
  res.source_wall_s = seconds_since(t_source);
  const double share = detail::block_share(plan);
  res.deposited_J = share * block_energy;
  res.source_in_solid_J = share * source.in_solid_J;
  res.solid_cells = solver.body()->solid_cells();
  res.wall_faces = solver.body()->wall_faces();
  res.thin_wall_faces = solver.body()->thin_wall_faces();
  if (const cfd::CutCellGeometry* cut = solver.body()->cut_cells()) {
    res.cut_cells = cut->cells().size();
    res.small_cells = cut->small_cells();
    res.covered_cells = cut->covered_cells();
    res.min_kappa = cut->min_kappa();
  }
  res.threads = solver.threads();
  res.setup_wall_s = seconds_since(t0);

  // flow and body together
  const auto take_pictures = detail::picture_clock(snapshots.times_tstar, res, solver, snapshots.take);
  detail::run_coupled(solver, setup, ambient_part_N, res, should_stop, take_pictures,
                      [&] { return double(plan.cell_count); });
  res.wall_s = seconds_since(t0);
  return res;
}

}  // namespace beamride::coupling
