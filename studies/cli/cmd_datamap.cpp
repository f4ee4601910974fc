// beamride datamap build --builder NAME [--vehicle NAME] [-o FILE] [--option KEY=VALUE …]
//                        [--y-m LO:HI:N] [--z-m LO:HI:N] [--tilt-deg LO:HI:N]
// beamride datamap show FILE [--tilt-deg T] [--z-m Z] [--format table|csv|json]
// beamride datamap compare A.json B.json … | crossval FILE (studies/cli/datamap_compare.cpp)
// beamride datamap builders
// Builders are looked up by name (studies/builders/impulse_builders.hpp): table, ray-impulse, …
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "optimizers/nearest_names.hpp"
#include "studies/builders/impulse_builders.hpp"
#include "studies/cli/commands.hpp"
#include "studies/cli/datamap_compare.hpp"
#include "studies/cli/format.hpp"
#include "studies/files/altitude_table.hpp"
#include "studies/files/impulse_map_file.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/input_file.hpp"
#include "studies/files/output_file.hpp"

namespace beamride::cli {

namespace {

constexpr double deg = std::numbers::pi / 180.0;

// "LO:HI:N" -> N nodes uniform on [LO, HI], times `unit`. Each part must be a whole number token
// ("3xyz" and "1e6" are not node counts), N at most impulse::kMaxNodes.
std::vector<double> parse_axis(const std::string& text, const char* flag, double unit) {
  const auto bad = [&] {
    return studies::InputError(
        "command line",
        studies::InputIssue{flag,
                            "LO:HI:N with numbers LO < HI (or N = 1) and an integer N from 1 to " +
                                std::to_string(impulse::kMaxNodes),
                            "'" + text + "'"});
  };
  const auto a = text.find(':'), b = text.rfind(':');
  if (a == std::string::npos || a == b) throw bad();
  const auto lo = parse_number_token(text.substr(0, a));
  const auto hi = parse_number_token(text.substr(a + 1, b - a - 1));
  const auto n = parse_count_token(text.substr(b + 1));
  if (!lo || !hi || !n || *n < 1 || *n > impulse::kMaxNodes || (*n > 1 && !(*hi > *lo))) throw bad();
  std::vector<double> v(static_cast<std::size_t>(*n));
  for (std::size_t i = 0; i < v.size(); ++i)
    v[i] = unit * (*n == 1 ? *lo : *lo + (*hi - *lo) * static_cast<double>(i) / static_cast<double>(*n - 1));
  return v;
}

// An --option VALUE: JSON when it parses (within the input limits), else the text as a string. A
// value that starts like an array or object must be JSON.
nlohmann::json option_value(const std::string& text) {
  const auto first = text.find_first_not_of(" \t");
  const bool structured = first != std::string::npos && (text[first] == '[' || text[first] == '{');
  try {
    return studies::parse_json_text(text, "--option");
  } catch (const studies::InputError&) {
    if (structured) throw;
    return text;
  }
}

std::size_t nearest(const std::vector<double>& axis, double x) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < axis.size(); ++i)
    if (std::abs(axis[i] - x) < std::abs(axis[best] - x)) best = i;
  return best;
}

std::string axis_line(const std::vector<double>& v, double unit) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += fmt::format("{}{:.6g}", i ? " " : "", v[i] / unit);
  return s;
}

int show(const std::string& path, double tilt_deg, double z_m, const std::string& format_text) {
  const Format format = parse_format(format_text);
  const impulse::DataMap m = studies::load_impulse_map(path);
  const std::size_t it = nearest(m.axes.tilt_rad, tilt_deg * deg), iz = nearest(m.axes.z_m, z_m);
  db::QueryResult slice;
  slice.columns = {"y_m", "dU_mps", "dV_mps", "dW_mps", "dP_radps", "dQ_radps", "dR_radps"};
  for (std::size_t iy = 0; iy < m.ny(); ++iy) {
    const impulse::Increment& v = m.at(iy, iz, it);
    slice.rows.push_back({m.axes.y_m[iy], v.dU_mps[0], v.dU_mps[1], v.dU_mps[2], v.dOmega_radps[0],
                          v.dOmega_radps[1], v.dOmega_radps[2]});
  }
  if (format == Format::json) {
    nlohmann::json out = studies::map_to_json(m);
    out.erase("values");
    out["slice"] = {
        {"z_m", m.axes.z_m[iz]}, {"tilt_rad", m.axes.tilt_rad[it]}, {"rows", nlohmann::json::array()}};
    for (const auto& row : slice.rows) {
      nlohmann::json r = nlohmann::json::object();
      for (std::size_t c = 0; c < row.size(); ++c) r[slice.columns[c]] = std::get<double>(row[c]);
      out["slice"]["rows"].push_back(r);
    }
    fmt::print("{}\n", out.dump(2));
    return 0;
  }
  if (format == Format::table) {
    fmt::print("impulse map {}\n", path);
    fmt::print(
        "  vehicle {}  builder {}  mass {} kg  energy {} J  reference radius {} m  outside: {}  "
        "interpolation: {}\n",
        m.vehicle, m.builder, m.mass_kg, m.energy_J, m.reference_radius_m, impulse::to_string(m.outside),
        impulse::to_string(m.interpolation));
    fmt::print("  inertia {} {} {} kg m^2  ambient {:.6g} kg/m^3, {:.6g} Pa\n", m.inertia_kgm2[0],
               m.inertia_kgm2[1], m.inertia_kgm2[2], m.ambient_density_kgm3, m.ambient_pressure_Pa);
    fmt::print("  y_m      ({:2} nodes): {}\n", m.ny(), axis_line(m.axes.y_m, 1.0));
    fmt::print("  z_m      ({:2} nodes): {}\n", m.nz(), axis_line(m.axes.z_m, 1.0));
    fmt::print("  tilt_deg ({:2} nodes): {}\n", m.nt(), axis_line(m.axes.tilt_rad, deg));
    for (const auto& [k, v] : m.resolution) fmt::print("  resolution {} = {}\n", k, v);
    for (const auto& [k, v] : m.provenance) fmt::print("  provenance {} = {}\n", k, v);
    fmt::print("slice at z = {} m, tilt = {:.6g} deg (tilt-aligned frame):\n", m.axes.z_m[iz],
               m.axes.tilt_rad[it] / deg);
  }
  fmt::print("{}", format_result(slice, format));
  return 0;
}

}  // namespace

void add_datamap_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("datamap", "Build and inspect impulse data-maps (beamride-impulse-map/1)");
  cmd->require_subcommand(1);

  struct BuildOptions {
    std::string builder, vehicle = "type200", output, db = "results.db", interpolation = "trilinear";
    std::vector<std::string> options;
    std::optional<std::string> y, z, tilt, from_study, variant;
  };
  auto b = std::make_shared<BuildOptions>();
  auto* build = cmd->add_subcommand("build", "Build a map with a named builder and write it as JSON");
  build->add_option("--builder", b->builder, "builder name (beamride datamap builders)")->required();
  CLI::Option* vehicle_option =
      build->add_option("--vehicle", b->vehicle, "vehicle file or name (not with cfd: the study names it)")
          ->capture_default_str();
  build->add_option("-o,--output", b->output, "output file")->required();
  build->add_option("--option", b->options,
                    "builder option KEY=VALUE (VALUE is JSON or a string; repeatable)");
  build->add_option("--y-m", b->y, "y axis LO:HI:N in metres (default: the builder's)");
  build->add_option("--z-m", b->z, "z axis LO:HI:N in metres");
  build->add_option("--tilt-deg", b->tilt, "tilt axis LO:HI:N in degrees");
  build->add_option("--from-study", b->from_study,
                    "cfd: the datamap study whose complete runs are the nodes");
  build->add_option("--db", b->db, "cfd: the results database")->capture_default_str();
  build->add_option("--variant", b->variant, "cfd: the study's variant (one map per variant)");
  build->add_option("--interpolation", b->interpolation, "trilinear or monotone_cubic: the map's interpolant")
      ->capture_default_str();
  build->callback([b, vehicle_option, &action] {
    const bool vehicle_given = vehicle_option->count() > 0;
    action = [b, vehicle_given] {
      const studies::MapBuilderInfo* builder = studies::find_map_builder(b->builder);
      if (!builder) {
        std::string names;
        std::vector<std::string> list;
        for (const auto& x : studies::map_builders()) {
          names += (names.empty() ? "" : " | ") + x.name;
          list.push_back(x.name);
        }
        throw studies::InputError(
            "command line",
            studies::InputIssue{"--builder", names,
                                "'" + b->builder + "'" + opt::did_you_mean(b->builder, list)});
      }
      require_output_directory(b->output, "-o");
      // The cfd builder reads --db; the others read --vehicle.
      studies::refuse_output_over_input({"-o", b->output}, {{builder->name == "cfd" ? "--db" : "--vehicle",
                                                             builder->name == "cfd" ? b->db : b->vehicle}});
      impulse::Interpolation interpolation = impulse::Interpolation::trilinear;
      try {
        interpolation = impulse::interpolation_from_string(b->interpolation);
      } catch (const std::invalid_argument&) {
        throw studies::InputError("command line",
                                  studies::InputIssue{"--interpolation", "trilinear or monotone_cubic",
                                                      "'" + b->interpolation + "'"});
      }
      studies::MapBuildRequest request;
      const bool cfd = builder->name == "cfd";
      if (cfd != b->from_study.has_value() || (!cfd && b->variant))
        throw studies::InputError(
            "command line",
            studies::InputIssue{cfd ? "--from-study" : "--from-study/--variant",
                                cfd ? "the datamap study whose runs are the nodes (the cfd builder)"
                                    : "only with --builder cfd",
                                cfd ? "none" : "given with --builder " + b->builder});
      if (cfd) {
        if (b->y || b->z || b->tilt || !b->options.empty())
          throw studies::InputError(
              "command line",
              studies::InputIssue{"--option/--y-m/--z-m/--tilt-deg",
                                  "none with --builder cfd (the study defines the map)", "some"});
        if (vehicle_given)
          throw studies::InputError(
              "command line",
              studies::InputIssue{"--vehicle", "none with --builder cfd (the study's runs name the vehicle)",
                                  "'" + b->vehicle + "'"});
        request.options = {{"study", *b->from_study}, {"db", b->db}};
        if (b->variant) request.options["variant"] = *b->variant;
        impulse::DataMap map = builder->build(request);
        map.interpolation = interpolation;
        studies::save_impulse_map(map, b->output);
        fmt::print("wrote {} (cfd builder, {} x {} x {} nodes from {} runs of study {})\n", b->output,
                   map.ny(), map.nz(), map.nt(), static_cast<long>(map.resolution.at("computed_nodes")),
                   *b->from_study);
        return 0;
      }
      request.vehicle =
          studies::load_at_field("--vehicle", [&] { return studies::load_vehicle(b->vehicle); });
      for (const std::string& kv : b->options) {
        const auto eq = kv.find('=');
        if (eq == std::string::npos || eq == 0)
          throw studies::InputError("command line",
                                    studies::InputIssue{"--option", "KEY=VALUE", "'" + kv + "'"});
        const std::string key = kv.substr(0, eq), text = kv.substr(eq + 1);
        request.options[key] = option_value(text);
      }
      if (b->y || b->z || b->tilt) {
        if (!(b->y && b->z && b->tilt))
          throw studies::InputError("command line", studies::InputIssue{"--y-m/--z-m/--tilt-deg",
                                                                        "all three axes or none", "some"});
        request.axes = impulse::Axes{parse_axis(*b->y, "--y-m", 1.0), parse_axis(*b->z, "--z-m", 1.0),
                                     parse_axis(*b->tilt, "--tilt-deg", deg)};
        try {
          impulse::node_count(*request.axes);
        } catch (const std::invalid_argument& e) {
          throw studies::InputError("command line",
                                    studies::InputIssue{"--y-m/--z-m/--tilt-deg",
                                                        "at most " + std::to_string(impulse::kMaxNodes) +
                                                            " nodes in all (N_y x N_z x N_tilt)",
                                                        e.what()});
        }
      }
      impulse::DataMap map = builder->build(request);
      map.interpolation = interpolation;
      studies::save_impulse_map(map, b->output);
      fmt::print("wrote {} ({} builder, {} x {} x {} nodes)\n", b->output, map.builder, map.ny(), map.nz(),
                 map.nt());
      return 0;
    };
  });

  struct ShowOptions {
    std::string file, format = "table";
    double tilt_deg = 0, z_m = 0;
  };
  auto s = std::make_shared<ShowOptions>();
  auto* show_cmd =
      cmd->add_subcommand("show", "Print a map's axes, provenance and a slice (ΔU, ΔΩ against y)");
  show_cmd->add_option("file", s->file, "map file")->required();
  show_cmd->add_option("--tilt-deg", s->tilt_deg, "tilt of the slice (nearest node)")->capture_default_str();
  show_cmd->add_option("--z-m", s->z_m, "z offset of the slice (nearest node)")->capture_default_str();
  show_cmd->add_option("--format", s->format, "table, csv or json")->capture_default_str();
  show_cmd->callback(
      [s, &action] { action = [s] { return show(s->file, s->tilt_deg, s->z_m, s->format); }; });

  add_datamap_compare_commands(*cmd, action);

  // The computed altitude factor of the thrust decay (docs/flight.md#thrust-decay-with-altitude).
  struct AltitudeOptions {
    std::string study, db = "results.db", output, vehicle = "type200";
    int resolution = 0;
  };
  auto at = std::make_shared<AltitudeOptions>();
  auto* alt_cmd = cmd->add_subcommand("altitude-table",
                                      "Write the impulse factor I(h)/I(0) of a single_pulse study over "
                                      "altitude_m (beamride-altitude-table/1)");
  alt_cmd->add_option("--from-study", at->study, "the single_pulse study over altitude_m")->required();
  alt_cmd->add_option("--db", at->db, "results database")->capture_default_str();
  alt_cmd->add_option("--resolution", at->resolution, "cells per radius of the runs to use (0: the finest)")
      ->capture_default_str();
  alt_cmd->add_option("--vehicle", at->vehicle, "the vehicle's name recorded in the table")
      ->capture_default_str();
  alt_cmd->add_option("-o,--output", at->output, "table file to write")->required();
  alt_cmd->callback([at, &action] {
    action = [at] {
      if (at->resolution < 0)
        throw studies::InputError("command line",
                                  studies::InputIssue{"--resolution", "0 or a number of cells > 0",
                                                      std::to_string(at->resolution)});
      require_output_directory(at->output, "-o");
      studies::refuse_output_over_input({"-o", at->output}, {{"--db", at->db}});
      const auto db = open_results_database(at->db);
      nlohmann::json doc = studies::altitude_table_from_study(*db, at->study, at->resolution);
      doc["vehicle"] = at->vehicle;
      doc["provenance"] = {
          {"study", at->study},
          {"command", fmt::format("beamride datamap altitude-table --from-study {} --resolution {} -o {}",
                                  at->study, doc.at("cells_per_radius").get<int>(), at->output)}};
      studies::write_output_file(at->output, doc.dump(2) + "\n");
      fmt::print("wrote {} ({} altitudes at {} cells per radius from study {})\n", at->output,
                 doc.at("altitude_m").size(), doc.at("cells_per_radius").get<int>(), at->study);
      return 0;
    };
  });

  auto* list = cmd->add_subcommand("builders", "List the registered map builders");
  list->callback([&action] {
    action = [] {
      for (const auto& x : studies::map_builders()) fmt::print("{:12} {}\n", x.name, x.description);
      return 0;
    };
  });
}

}  // namespace beamride::cli
