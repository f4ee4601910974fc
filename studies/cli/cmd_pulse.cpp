// beamride pulse CASE.json [--out DIR]: one coupled pulse (flow solver + 6-DOF), docs/coupling.md.
// Writes DIR/summary.json and DIR/history.csv.
#include <fmt/core.h>

#include <filesystem>
#include <memory>

#include "core/coupling/pulse.hpp"
#include "studies/cli/commands.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/output_file.hpp"
#include "studies/kinds/single_pulse/pulse_case.hpp"

namespace beamride::cli {

void add_pulse_command(CLI::App& app, Action& action) {
  struct Options {
    std::string file, out = "pulse_out";
  };
  auto o = std::make_shared<Options>();
  auto* cmd =
      app.add_subcommand("pulse",
                         "Run one laser pulse on the lightcraft: flow solver coupled to the 6-DOF body "
                         "(docs/coupling.md)");
  cmd->add_option("case", o->file, "case file (JSON, studies/kinds/single_pulse/single_pulse.schema.json)")
      ->required();
  cmd->add_option("--out", o->out, "output directory (summary.json, history.csv)")->capture_default_str();
  cmd->callback([o, &action] {
    action = [o] {
      const studies::PulseCase c = studies::load_pulse_case(o->file);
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
      const coupling::PulseEstimate e = coupling::estimate(c.setup);
      fmt::print("pulse: {} mode, {} x {} x {} cells ({:.3g} mm), about {:.2g} GB\n",
                 coupling::to_string(e.mode), e.cells[0], e.cells[1], e.cells[2], 1e3 * e.spacing_m,
                 e.memory_bytes / 1e9);
      const coupling::PulseResult r = studies::run_pulse_case(c);
      fs::create_directories(o->out);
      const nlohmann::json s = studies::pulse_summary(c, r);
      studies::OutputFile hist(fs::path(o->out) / "history.csv");
      studies::write_pulse_history(hist.stream(), r);
      hist.commit();
      studies::write_output_file(fs::path(o->out) / "summary.json", s.dump(2) + "\n");
      fmt::print(
          "dU = ({:.5g}, {:.5g}, {:.5g}) m/s, dOmega = ({:.5g}, {:.5g}, {:.5g}) rad/s, k_b = {:.4g} N s/J, "
          "interaction time {:.4g} us\n",
          r.dU_mps.x(), r.dU_mps.y(), r.dU_mps.z(), r.dOmega_radps.x(), r.dOmega_radps.y(),
          r.dOmega_radps.z(), r.kb_NsJ, 1e6 * r.interaction_time_s);
      fmt::print("{} steps to {:.4g} t* ({}) in {:.3g} s ({:.3g} cell updates/s); results in {}\n", r.steps,
                 r.end_time_s / r.tstar_s, r.end_reason, r.wall_s, r.cell_updates_per_s, o->out);
      return 0;
    };
  });
}

}  // namespace beamride::cli
