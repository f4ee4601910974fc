// beamride scaling --mass KG [--mass KG …] [--vehicle NAME] [--length-exponent a] [--area-exponent β]
//                  [--inertia-exponent ξ] [--energy-exponent ε] [--altitude-m H | --ambient-density RHO]
//                  [--from-study NAME [--db F]] [--format table|json]
// The air of t* and u_lim is the US Standard Atmosphere 1976 at the launch altitude (0 m by default),
// the state `beamride pulse` fires its pulse in; --ambient-density names another (the paper's 1.0).
// --from-study takes k_b and Δt_b0 from a single_pulse study (studies/files/pulse_constants.hpp)
// instead of the vehicle file's typed-in values.
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <cmath>

#include "core/vehicle/scaling.hpp"
#include "studies/cli/commands.hpp"
#include "studies/cli/format.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/pulse_constants.hpp"
#include "studies/files/scaling_table.hpp"
#include "studies/files/vehicle_file.hpp"

namespace beamride::cli {

void add_scaling_command(CLI::App& app, Action& action) {
  struct Options {
    std::vector<double> masses;
    std::string vehicle = "type200", format = "table";
    std::optional<double> a, beta, xi, eps, density;
    double altitude_m = 0;
    std::string from_study, db = "results.db";
  };
  auto o = std::make_shared<Options>();
  auto* cmd =
      app.add_subcommand("scaling", "Scaled vehicle quantities of the paper's scaling theory (Eqs. 14-37)");
  cmd->add_option("--mass", o->masses, "vehicle mass in kg (repeatable)")->required();
  cmd->add_option("--vehicle", o->vehicle, "reference vehicle file or name")->capture_default_str();
  cmd->add_option("--length-exponent", o->a, "a in r = k^a r0");
  cmd->add_option("--area-exponent", o->beta, "beta in S = k^beta S0");
  cmd->add_option("--inertia-exponent", o->xi, "xi in I = k^xi I0");
  cmd->add_option("--energy-exponent", o->eps, "epsilon in E = k^epsilon E0");
  cmd->add_option("--altitude-m", o->altitude_m,
                  "launch altitude: the air of t* and u_lim is the US Standard Atmosphere 1976's there")
      ->capture_default_str();
  cmd->add_option("--ambient-density", o->density,
                  "ambient density in kg/m^3 instead of the atmosphere's (the paper's Eq. 34 takes 1.0)");
  cmd->add_option("--from-study", o->from_study,
                  "take k_b and the interaction time from this single_pulse study");
  cmd->add_option("--db", o->db, "results database of --from-study")->capture_default_str();
  cmd->add_option("--format", o->format, "table or json")->capture_default_str();
  cmd->callback([o, &action] {
    action = [o] {
      if (o->format != "table" && o->format != "json")
        throw studies::InputError("command line",
                                  studies::InputIssue{"--format", "table or json", "'" + o->format + "'"});
      for (const auto& [flag, v] : {std::pair{"--length-exponent", o->a},
                                    {"--area-exponent", o->beta},
                                    {"--inertia-exponent", o->xi},
                                    {"--energy-exponent", o->eps}})
        if (v && !std::isfinite(*v))
          throw studies::InputError("command line",
                                    studies::InputIssue{flag, "a finite number", fmt::format("{}", *v)});
      const double density = studies::scaling_air_density(o->altitude_m, o->density, "command line",
                                                          "--altitude-m", "--ambient-density");
      auto file = studies::load_at_field("--vehicle", [&] { return studies::load_vehicle(o->vehicle); });
      if (!o->from_study.empty()) {
        const auto db = open_results_database(o->db);
        const studies::PulseConstants pc = studies::pulse_constants(*db, o->from_study);
        file.vehicle.pulse.impulse_coupling_Ns_per_J = pc.kb_NsJ;
        file.vehicle.pulse.interaction_time_s =
            pc.interaction_time_s * std::pow(file.vehicle.pulse.energy_J / pc.reference_energy_J, 1.0 / 3.0);
        fmt::print(stderr,
                   "from study {} ({} runs): k_b = {:.4g} N s/J (runs {:.4g} to {:.4g}), interaction time "
                   "{:.4g} us at {} J\n",
                   o->from_study, pc.runs, pc.kb_NsJ, pc.kb_min, pc.kb_max, 1e6 * pc.interaction_time_s,
                   pc.reference_energy_J);
      }
      vehicle::ScalingExponents e = file.vehicle.scaling;
      if (o->a) e.length = *o->a;
      if (o->beta) e.area = *o->beta;
      if (o->xi) e.inertia = *o->xi;
      if (o->eps) e.energy = *o->eps;
      const db::QueryResult table =
          studies::scaling_table(file.vehicle, o->masses, e, density, "command line", "--mass");
      nlohmann::json rows = nlohmann::json::array();
      for (const auto& cells : table.rows) {
        nlohmann::json row = nlohmann::json::object();
        for (std::size_t i = 0; i < cells.size(); ++i) row[table.columns[i]] = std::get<double>(cells[i]);
        rows.push_back(row);
      }
      if (o->format == "json")
        fmt::print("{}\n", rows.dump(2));
      else
        fmt::print("{}", format_result(table, Format::table));
      return 0;
    };
  });
}

}  // namespace beamride::cli
