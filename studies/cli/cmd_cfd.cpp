// beamride cfd CASE.json [--out DIR] [--max-memory SIZE]: a flow-solver case (shock_tube, sedov,
// blast_body), docs/cfd.md. The grid's memory estimate is checked against the machine's memory (or
// --max-memory) before anything is allocated or the output directory is made.
#include <fmt/core.h>

#include <filesystem>
#include <memory>

#include "core/cfd/amr/amr_solver.hpp"
#include "studies/cfd/cfd_case.hpp"
#include "studies/cfd/cfd_runner.hpp"
#include "studies/cli/commands.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/memory.hpp"
#include "studies/files/output_file.hpp"

namespace beamride::cli {

namespace {

// The steady march and the case's measurement beside its reference (docs/cfd.md, "Wall verification
// cases").
void print_wall_case(const studies::CfdCase& c, const nlohmann::json& s, const std::string& out) {
  const std::string march = c.refinement ? fmt::format("{} steps of the forest's time march to t = {:.4g}",
                                                       s["iterations"].get<long>(), s["time_s"].get<double>())
                                         : fmt::format("{} iterations", s["iterations"].get<long>());
  fmt::print(
      "{}: {} cells, walls {}, {} (residuals down to {:.3g} of their peak{}) in {:.3g} s; results in {}\n",
      c.name, s["cells"].get<std::size_t>(), s["walls"].get<std::string>(), march,
      s["residual_drop"].get<double>(), s["converged"].get<bool>() ? "" : ", not converged",
      s["wall_s"].get<double>(), out);
  if (c.kind == studies::CfdCase::Kind::supersonic_vortex)
    fmt::print("density error: L1 {:.4g}, Linf {:.4g} over {} fluid cells\n",
               s["l1_density_error"].get<double>(), s["linf_density_error"].get<double>(),
               s["fluid_cells"].get<std::size_t>());
  else if (c.kind == studies::CfdCase::Kind::bow_shock)
    fmt::print("shock stand-off {:.5g} m (Billig {:.5g} m, {:+.2f} %)\n", s["shock_standoff_m"].get<double>(),
               s["billig_standoff_m"].get<double>(), 100 * s["standoff_error"].get<double>());
  else
    fmt::print("shock angle {:.4f} deg (exact {:.4f} deg; one cell at the last station {:.3f} deg)\n",
               s["shock_angle_deg"].get<double>(), s["exact_shock_angle_deg"].get<double>(),
               s["one_cell_angle_deg"].get<double>());
}

}  // namespace

void add_cfd_command(CLI::App& app, Action& action) {
  struct Options {
    std::string file, out = "cfd_out", max_memory;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("cfd",
                                 "Run a flow-solver case: shock_tube, sedov, blast_body, supersonic_vortex, "
                                 "bow_shock or wedge (docs/cfd.md)");
  cmd->add_option("case", o->file, "case file (JSON)")->required();
  cmd->add_option("--out", o->out, "output directory (summary.json, profile.csv, flow.vtk, forces.csv)")
      ->capture_default_str();
  cmd->add_option(
      "--max-memory", o->max_memory,
      "refuse a grid whose memory estimate exceeds SIZE (e.g. 4G, 512M; default: the machine's memory)");
  cmd->callback([o, &action] {
    action = [o] {
      std::uint64_t limit = studies::memory_limit_bytes();
      if (!o->max_memory.empty()) {
        const auto m = studies::parse_byte_size(o->max_memory);
        if (!m)
          throw studies::InputError("command line",
                                    studies::InputIssue{"--max-memory", "a size such as 4G, 512M or 1e9",
                                                        "'" + o->max_memory + "'"});
        limit = static_cast<std::uint64_t>(studies::case_memory_limit_bytes(
            static_cast<double>(*m), 0, "command line", "--max-memory", "'" + o->max_memory + "'"));
      }
      const studies::CfdCase c = studies::load_cfd_case(o->file);
      const std::uint64_t estimate = studies::estimate_cfd_memory_bytes(c);
      if (estimate > limit)
        throw studies::InputError(
            o->file,
            studies::InputIssue{
                c.cells_field(),
                "a grid whose memory fits in " + studies::byte_size_text(limit) +
                    (o->max_memory.empty() ? " (this machine's memory; --max-memory)" : " (--max-memory)"),
                c.refinement
                    ? fmt::format("a forest of {}-cell patches to level {}, {:.3g} of the box at it (fill), "
                                  "needing about {}",
                                  c.refinement->patch, c.refinement->max_level, c.refinement_fill,
                                  studies::byte_size_text(estimate))
                    : fmt::format("{} x {} x {} cells needing about {}", c.cells[0], c.cells[1], c.cells[2],
                                  studies::byte_size_text(estimate))});
      std::error_code ec;
      const auto status = std::filesystem::status(o->out, ec);
      if (std::filesystem::exists(status) && !std::filesystem::is_directory(status))
        throw studies::InputError("command line",
                                  studies::InputIssue{"--out", "a directory (made if missing)",
                                                      "'" + o->out + "', which is a file"});
      std::filesystem::create_directories(o->out, ec);
      if (ec)
        throw studies::InputError("command line",
                                  studies::InputIssue{"--out", "a directory that can be made",
                                                      "'" + o->out + "' (" + ec.message() + ")"});
      studies::require_writable_directory(o->out, "--out");  // before the flow is computed
      for (const char* name : {"summary.json", "profile.csv", "forces.csv", "flow.vtk", "shock.csv"})
        studies::refuse_output_over_input({"--out", (std::filesystem::path(o->out) / name).string()},
                                          {{"CASE", o->file}});
      // a forest under mpirun: partitioned over the ranks, rank 0 the one that writes and prints (the
      // others end with the same status, silently)
      const bool quiet = c.refinement && cfd::amr_world_rank() != 0;
      nlohmann::json s;
      try {
        s = studies::run_cfd_case(c, o->out);
      } catch (const studies::InputError&) {
        if (quiet) return 2;
        throw;
      } catch (const std::exception&) {
        if (quiet) return 1;
        throw;
      }
      if (quiet) return 0;
      if (c.is_steady()) {
        print_wall_case(c, s, o->out);
        return 0;
      }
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
