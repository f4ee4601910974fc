// beamride pulse CASE.json [--out DIR] [--fields N]: one coupled pulse (flow solver + 6-DOF),
// docs/coupling.md. Writes DIR/summary.json and DIR/history.csv (and DIR/wall_impulse.csv with wall_bins);
// with --fields, N pictures of the flow (the uniform block's DIR/flow_KKKK.vti with ParaView's DIR/flow.pvd;
// the forest's legacy VTK DIR/flow_KKKK.vtk with ParaView's file series DIR/flow.vtk.series;
// docs/coupling.md#pictures-of-the-flow).
#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include <exception>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/cfd/amr/amr_vtk.hpp"
#include "core/cfd/vtk.hpp"
#include "core/coupling/pulse.hpp"
#include "studies/cli/commands.hpp"
#include "studies/cli/format.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/output_file.hpp"
#include "studies/kinds/single_pulse/pulse_case.hpp"
#include "studies/run/runner.hpp"

namespace beamride::cli {

namespace {

// ParaView's file series of the forest's legacy VTK pictures (a JSON index of the files and their times,
// as the .pvd is for the uniform block's XML images).
void write_file_series(std::ostream& out, const std::vector<std::pair<double, std::string>>& files) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& [t, name] : files) list.push_back({{"name", name}, {"time", t}});
  out << nlohmann::json{{"file-series-version", "1.0"}, {"files", list}}.dump(2) << '\n';
}

}  // namespace

void add_pulse_command(CLI::App& app, Action& action) {
  struct Options {
    std::string file, out = "pulse_out";
    int fields = 0;
  };
  auto o = std::make_shared<Options>();
  auto* cmd =
      app.add_subcommand("pulse",
                         "Run one laser pulse on the lightcraft: flow solver coupled to the 6-DOF body "
                         "(docs/coupling.md)");
  cmd->add_option("case", o->file, "case file (JSON, studies/kinds/single_pulse/single_pulse.schema.json)")
      ->required();
  cmd->add_option("--out", o->out, "output directory (summary.json, history.csv)")->capture_default_str();
  cmd->add_option("--fields", o->fields,
                  "pictures of the flow: N VTK files evenly over [0, max_tstar t*], the first after the "
                  "deposition (density, pressure, velocity, fluid fraction): images flow_KKKK.vti and "
                  "flow.pvd for ParaView; with refinement the forest's cells flow_KKKK.vtk (and their "
                  "level) and flow.vtk.series")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  cmd->callback([o, &action] {
    action = [o] {
      // Under mpirun with several ranks the pulse is one pulse over all of them (a case with
      // `refinement`, on the partitioned forest): every rank reads and checks the same input, so they
      // refuse it alike, and runs the pulse; rank 0 alone prints and writes.
      const int ranks = studies::mpi_world_size();
      const bool root = ranks == 1 || studies::mpi_rank() == 0;
      const studies::PulseCase c = studies::load_pulse_case(o->file);
      const cfd::AmrComm comm = ranks > 1 ? cfd::AmrComm::world : cfd::AmrComm::self;
      studies::refuse_uniform_over_ranks(c, comm);  // before the directory is made
      namespace fs = std::filesystem;
      std::error_code ec;
      if (fs::exists(o->out, ec) && !fs::is_directory(o->out, ec))
        throw studies::InputError("command line",
                                  studies::InputIssue{"--out", "a directory", o->out + " is a file"});
      studies::require_writable_directory(o->out, "--out");  // before the pulse, not after it
      studies::refuse_output_over_input({"--out", (fs::path(o->out) / "summary.json").string()},
                                        {{"CASE", o->file}});
      studies::refuse_output_over_input({"--out", (fs::path(o->out) / "history.csv").string()},
                                        {{"CASE", o->file}});
      if (c.setup.wall_bins > 0)
        studies::refuse_output_over_input({"--out", (fs::path(o->out) / "wall_impulse.csv").string()},
                                          {{"CASE", o->file}});
      if (c.refinement) {  // the forest's finest lattice over its box (whole trees)
        const coupling::PulseEstimate e = coupling::forest_plan(c.setup, *c.refinement);
        if (root)
          fmt::print(
              "pulse: {} mode on a forest of levels {} to {}, finest {} x {} x {} cells ({:.3g} mm){}\n",
              coupling::to_string(e.mode), c.refinement->min_level, c.refinement->max_level, e.cells[0],
              e.cells[1], e.cells[2], 1e3 * e.spacing_m,
              ranks > 1 ? fmt::format(", over {} MPI ranks", ranks) : "");
      } else {
        const coupling::PulseEstimate e = coupling::estimate(c.setup);
        fmt::print("pulse: {} mode, {} x {} x {} cells ({:.3g} mm), about {:.2g} GB\n",
                   coupling::to_string(e.mode), e.cells[0], e.cells[1], e.cells[2], 1e3 * e.spacing_m,
                   e.memory_bytes / 1e9);
      }
      coupling::FlowSnapshots pictures;
      std::vector<std::pair<double, std::string>> written;
      for (int k = 0; k < o->fields; ++k)
        pictures.times_tstar.push_back(o->fields == 1 ? 0.0 : c.setup.max_tstar * k / (o->fields - 1));
      if (o->fields > 0) {
        if (root) fs::create_directories(o->out);
        pictures.take = [&](cfd::Solver& solver, double t_s, int k) {
          const std::string name = fmt::format("flow_{:04d}.vti", k);
          std::ostringstream vti;
          cfd::write_vti(solver, vti, t_s);
          studies::write_output_file(fs::path(o->out) / name, vti.str());
          written.emplace_back(t_s, name);
        };
        // the forest's cells are gathered to rank 0 (collective), which alone writes
        pictures.take_forest = [&](cfd::AmrSolver& solver, double t_s, int k) {
          const std::string name = fmt::format("flow_{:04d}.vtk", k);
          std::ostringstream vtk;
          cfd::write_vtk(solver, c.setup.solver.gamma, vtk, fmt::format("beamride pulse t={:.9g}", t_s));
          std::exception_ptr failed;
          if (root) try {
              studies::write_output_file(fs::path(o->out) / name, vtk.str());
            } catch (...) {
              failed = std::current_exception();
            }
          solver.agree(failed);  // a failed write ends every rank
          written.emplace_back(t_s, name);
        };
      }
      const coupling::PulseResult r = studies::run_pulse_case(c, {}, pictures, comm);
      if (!root) return 0;
      fs::create_directories(o->out);
      if (o->fields > 0) {
        std::ostringstream series;
        const char* index = c.refinement ? "flow.vtk.series" : "flow.pvd";
        if (c.refinement)
          write_file_series(series, written);
        else
          cfd::write_pvd(series, written);
        studies::write_output_file(fs::path(o->out) / index, series.str());
        fmt::print("{} pictures of the flow in {} ({}){}\n", written.size(), o->out, index,
                   written.size() < std::size_t(o->fields) ? ": the pulse ended before the later times" : "");
      }
      const nlohmann::json s = studies::pulse_summary(c, r);
      studies::OutputFile hist(fs::path(o->out) / "history.csv");
      studies::write_pulse_history(hist.stream(), c.setup.geometry, r);
      hist.commit();
      if (c.setup.wall_bins > 0) {
        studies::OutputFile wall(fs::path(o->out) / "wall_impulse.csv");
        studies::write_wall_impulse(wall.stream(), c.setup.geometry, r, c.setup.wall_bins);
        wall.commit();
      }
      studies::write_output_file(fs::path(o->out) / "summary.json", s.dump(2) + "\n");
      fmt::print(
          "dU = ({:.5g}, {:.5g}, {:.5g}) m/s, dOmega = ({:.5g}, {:.5g}, {:.5g}) rad/s, k_b = {:.4g} N s/J, "
          "interaction time {:.4g} us\n",
          r.dU_mps.x(), r.dU_mps.y(), r.dU_mps.z(), r.dOmega_radps.x(), r.dOmega_radps.y(),
          r.dOmega_radps.z(), r.kb_NsJ, 1e6 * r.interaction_time_s);
      std::string parts;
      for (int q = 0; q < vehicle::kSurfaceParts; ++q)  // in SurfacePart order (the summary's is by name)
        if (const auto part = vehicle::SurfacePart(q); vehicle::has_part(c.setup.geometry, part))
          parts += fmt::format("{}{} {:.5g}", parts.empty() ? "" : ", ", vehicle::to_string(part),
                               r.part_impulse_Ns[std::size_t(q)].x());
      fmt::print("axial impulse by part (N s): {}\n", parts);
      if (c.refinement) {
        const coupling::PulseEstimate f = coupling::forest_plan(c.setup, *c.refinement);
        fmt::print(
            "leaf cells: {} after the deposit, mean {:.0f}, max {} ({:.3g} of the finest lattice's {})\n",
            r.leaf_cells_initial, r.leaf_cells_mean, r.leaf_cells_max,
            r.leaf_cells_mean / double(f.cell_count), f.cell_count);
        std::string levels;
        for (std::size_t l = 0; l < r.leaf_cells_mean_per_level.size(); ++l)
          levels += fmt::format("{}{} {:.0f}", l ? ", " : "", l, r.leaf_cells_mean_per_level[l]);
        fmt::print("mean leaf cells by level: {}; subcycled by level: at least {:.3g} of these updates\n",
                   levels, r.subcycled_update_fraction);
      }
      fmt::print("{} steps to {:.4g} t* ({}) in {:.3g} s ({:.3g} cell updates/s); results in {}\n", r.steps,
                 r.end_time_s / r.tstar_s, r.end_reason, r.wall_s, r.cell_updates_per_s, o->out);
      return 0;
    };
  });
}

}  // namespace beamride::cli
