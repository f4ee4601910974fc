// beamride optics CASE.json [--format table|json]
// Traces one beam placement through the vehicle's optics and prints the energy balance, the blast
// source, the energy along the focal ring and the ray-impulse increments. CASE.json holds the
// parameters of an `optics` study run (studies/kinds/optics/optics.schema.json), e.g.
//   {"vehicle": "type200", "offset_y_m": 0.03, "tilt_deg": 2}
// Nothing is written to a database: use a study of kind `optics` for that.
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <numbers>

#include "studies/cli/commands.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/schemas.hpp"
#include "studies/files/validator.hpp"
#include "studies/kinds/optics/optics_case.hpp"
#include "studies/kinds/optics/optics_summary.hpp"

namespace beamride::cli {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

int run_case(const std::string& path, const std::string& format) {
  if (format != "table" && format != "json")
    throw studies::InputError("command line",
                              studies::InputIssue{"--format", "table or json", "'" + format + "'"});
  nlohmann::json doc = studies::load_json_file(path);
  if (doc.is_object()) doc.erase("description");
  const studies::OpticsCase c = studies::parse_optics_case(doc, path);
  const studies::OpticsOutcome out = studies::run_optics_case(c);
  const optics::TraceResult& tr = out.trace;
  const auto& src = tr.source.position;
  const auto& grid = tr.deposition;

  if (format == "json") {
    fmt::print("{}\n", studies::optics_summary(doc, out).dump(2));
    return 0;
  }
  fmt::print("optics case {}: vehicle {}, {} beam r = {} m, E = {} J\n", path, c.vehicle.name,
             c.vehicle.beam.profile == vehicle::BeamProfile::gaussian ? "gaussian" : "uniform",
             c.vehicle.beam.radius_m, c.vehicle.pulse.energy_J);
  fmt::print("  placement: y = {} m, z = {} m, tilt = {:.6g} deg (tilt-aligned frame)\n",
             c.placement.offset_y_m, c.placement.offset_z_m, c.placement.tilt_rad / kDeg);
  fmt::print("  rays traced {} (captured {}) in {:.3f} s\n", tr.rays, tr.rays_captured, out.trace_wall_s);
  fmt::print("  captured fraction {:.6f}\n", tr.captured_fraction());
  fmt::print(
      "  energy: deposited {:.6g} J, unabsorbed {:.6g}, missed {:.6g}, shadowed {:.6g}, escaped {:.6g}\n",
      tr.deposited_J, tr.unabsorbed_J, tr.missed_J, tr.shadowed_J, tr.escaped_J);
  if (tr.deposited_J > 0)
    fmt::print(
        "  blast source (densest cell): x = {:.6g} m, r = {:.6g} m, azimuth {:.1f} deg, {:.4g} J/m^3\n",
        src.x(), std::hypot(src.y(), src.z()), tr.source.azimuth_rad / kDeg, tr.source.energy_density_Jm3);
  // The ring in eight sectors of 45 degrees.
  const int per = std::max(1, grid.nphi / 8);
  fmt::print("  energy along the ring (J per 45-deg sector from +y towards +z):");
  for (int k = 0; k * per < grid.nphi; ++k) {
    double e = 0;
    for (int j = k * per; j < std::min(grid.nphi, (k + 1) * per); ++j) e += tr.ring_energy_J[j];
    fmt::print(" {:.4g}", e);
  }
  fmt::print("\n");
  if (out.increment)
    fmt::print("  ray-impulse: dU = ({:.6g}, {:.6g}, {:.6g}) m/s, dOmega = ({:.6g}, {:.6g}, {:.6g}) rad/s\n",
               out.increment->dU_mps[0], out.increment->dU_mps[1], out.increment->dU_mps[2],
               out.increment->dOmega_radps[0], out.increment->dOmega_radps[1],
               out.increment->dOmega_radps[2]);
  return 0;
}

}  // namespace

void add_optics_command(CLI::App& app, Action& action) {
  auto file = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>("table");
  auto* cmd =
      app.add_subcommand("optics", "Trace one beam placement through the vehicle's optics (docs/optics.md)");
  cmd->add_option("case", *file, "case file: the parameters of an optics study run (JSON)")->required();
  cmd->add_option("--format", *format, "table or json")->capture_default_str();
  cmd->callback([file, format, &action] { action = [file, format] { return run_case(*file, *format); }; });
}

}  // namespace beamride::cli
