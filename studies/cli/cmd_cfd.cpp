// beamride cfd CASE.json [--out DIR]: a flow-solver case (shock_tube, sedov, blast_body), docs/cfd.md.
#include <fmt/core.h>

#include <memory>

#include "studies/cfd/cfd_case.hpp"
#include "studies/cfd/cfd_runner.hpp"
#include "studies/cli/commands.hpp"

namespace beamride::cli {

void add_cfd_command(CLI::App& app, Action& action) {
  struct Options {
    std::string file, out = "cfd_out";
  };
  auto o = std::make_shared<Options>();
  auto* cmd =
      app.add_subcommand("cfd", "Run a flow-solver case: shock_tube, sedov or blast_body (docs/cfd.md)");
  cmd->add_option("case", o->file, "case file (JSON)")->required();
  cmd->add_option("--out", o->out, "output directory (summary.json, profile.csv, flow.vtk, forces.csv)")
      ->capture_default_str();
  cmd->callback([o, &action] {
    action = [o] {
      const studies::CfdCase c = studies::load_cfd_case(o->file);
      const nlohmann::json s = studies::run_cfd_case(c, o->out);
      fmt::print(
          "{}: {} cells, {} steps to t = {:.6g} s in {:.3g} s ({:.3g} cell updates/s); results in {}\n",
          c.name, s["cells"].get<std::size_t>(), s["steps"].get<long>(), s["time_s"].get<double>(),
          s["wall_s"].get<double>(), s["cell_updates_per_s"].get<double>(), o->out);
      if (s.contains("shock_radius_m"))
        fmt::print("shock radius {:.6g} m (Sedov-Taylor {:.6g} m, {:+.2f} %)\n",
                   s["shock_radius_m"].get<double>(), s["shock_radius_sedov_m"].get<double>(),
                   100 * s["shock_radius_relative_error"].get<double>());
      return 0;
    };
  });
}

}  // namespace beamride::cli
