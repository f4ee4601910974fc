// beamride report STUDY [STUDY…] [--db results.db] [-o report.html] [--format html|md|csv]
//                 [--figures DIR]   (every figure as DIR/NAME.svg, .png with rsvg-convert, .csv)
//                 [--uncertainty-from STUDY]...  (the convergence studies whose grid uncertainty the
//                 report quotes; default every complete one in the database:
//                 docs/convergence.md#grid-uncertainty-in-the-reports)
#include <fmt/core.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "db/query.hpp"
#include "reports/report.hpp"
#include "studies/cli/commands.hpp"
#include "studies/cli/format.hpp"
#include "studies/contract/kind.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/output_file.hpp"
#include "studies/kinds/aero/aero_case.hpp"
#include "studies/kinds/single_pulse/pulse_case.hpp"

namespace beamride::cli {

namespace {

namespace fs = std::filesystem;

// rsvg-convert (Debian's librsvg2-bin) for the PNG files: BEAMRIDE_RSVG_CONVERT names it (empty: none),
// else the first rsvg-convert on PATH; "" when there is none.
std::string find_rsvg_convert() {
  if (const char* env = std::getenv("BEAMRIDE_RSVG_CONVERT")) return ::access(env, X_OK) == 0 ? env : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string d; std::getline(dirs, d, ':');)
    if (!d.empty() && ::access((fs::path(d) / "rsvg-convert").c_str(), X_OK) == 0)
      return (fs::path(d) / "rsvg-convert").string();
  return "";
}

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// PNG bytes of an SVG file at twice its size (print resolution), or an exception saying why not.
std::string png_of(const std::string& rsvg, const fs::path& svg, const fs::path& tmp_png) {
  const std::string cmd = quoted(rsvg) + " --zoom 2 --format png -o " + quoted(tmp_png.string()) + " " +
                          quoted(svg.string()) + " 2>/dev/null";
  if (std::system(cmd.c_str()) != 0)
    throw studies::OutputError("rsvg-convert could not convert " + svg.string() + " to PNG");
  std::ifstream in(tmp_png, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  std::error_code ec;
  fs::remove(tmp_png, ec);
  return ss.str();
}

void write_figures(const reports::Report& report, const std::string& dir, const std::string& db) {
  const std::vector<reports::FigureFile> files = reports::figure_files(report);
  std::vector<nlohmann::json> specs;
  for (const auto& f : files) specs.push_back(f.spec);
  std::vector<std::string> svgs;
  try {
    svgs = reports::render_svg(specs);
  } catch (const std::runtime_error& e) {
    throw studies::OutputError(e.what());
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw studies::OutputError("cannot create the --figures directory " + dir + ": " + ec.message());
  const std::string rsvg = find_rsvg_convert();
  const fs::path d = dir;
  for (std::size_t i = 0; i < files.size(); ++i) {
    for (const char* ext : {".svg", ".csv", ".png"})
      studies::refuse_output_over_input({"--figures", (d / (files[i].name + ext)).string()}, {{"--db", db}});
    studies::write_output_file(d / (files[i].name + ".svg"), svgs[i]);
    studies::write_output_file(d / (files[i].name + ".csv"), files[i].csv);
    if (!rsvg.empty())
      studies::write_output_file(
          d / (files[i].name + ".png"),
          png_of(rsvg, d / (files[i].name + ".svg"), d / ("." + files[i].name + ".png.tmp")));
  }
  studies::write_output_file(d / "figures.csv", reports::figure_index_csv(files));
  fmt::print(stderr, "{} figure{} -> {} (SVG{} and CSV; figures.csv lists them)\n", files.size(),
             files.size() == 1 ? "" : "s", dir, rsvg.empty() ? "" : ", PNG");
  if (rsvg.empty())
    fmt::print(stderr,
               "no PNG files: rsvg-convert is missing (Debian package librsvg2-bin; scripts/setup.sh "
               "installs it)\n");
}

}  // namespace

void add_report_command(CLI::App& app, Action& action) {
  struct Options {
    std::vector<std::string> studies, uncertainty_from;
    std::string db = "results.db", output, format, figures;
  };
  auto o = std::make_shared<Options>();
  auto* cmd =
      app.add_subcommand("report", "Comparison report of one or more studies (HTML, Markdown or CSV)");
  cmd->add_option("study", o->studies, "study names (default: every study in the database)");
  cmd->add_option("--db", o->db, "results database")->capture_default_str();
  cmd->add_option("-o,--output", o->output, "output file (default report.html / report.md / report.csv)");
  cmd->add_option("--format", o->format,
                  "html, md or csv (default: from the output file's extension, else html)");
  auto* figures =
      cmd->add_option("--figures", o->figures,
                      "also write every figure to this directory (created if missing): NAME.svg, NAME.png "
                      "(with rsvg-convert), NAME.csv (its data) and figures.csv (the index)");
  cmd->add_option("--uncertainty-from", o->uncertainty_from,
                  "a complete convergence study whose grid uncertainties the report quotes (repeatable; "
                  "default: every complete convergence study in the database whose base case is a "
                  "reported run's case but for its grid)");
  cmd->callback([o, figures, &action] {
    const bool with_figures = figures->count() > 0;  // an empty name given is an error, not "none"
    action = [o, with_figures] {
      std::string format = o->format;
      if (format.empty()) {
        const std::string ext = std::filesystem::path(o->output).extension().string();
        format = ext == ".md" ? "md" : ext == ".csv" ? "csv" : "html";
      }
      if (format != "html" && format != "md" && format != "csv")
        throw studies::InputError("command line",
                                  studies::InputIssue{"--format", "html, md or csv", "'" + format + "'"});
      const std::string out = o->output.empty() ? "report." + format : o->output;
      require_output_directory(out, "-o");
      studies::refuse_output_over_input({"-o", out}, {{"--db", o->db}});
      if (with_figures) {
        studies::require_writable_directory(o->figures, "--figures");
        if (std::filesystem::exists(o->figures) && studies::same_file(o->figures, out))
          throw studies::InputError(
              "command line",
              studies::InputIssue{"--figures", "a directory", "'" + o->figures + "', the -o output"});
      }
      const auto database = open_results_database(o->db);
      reports::Report report;
      try {
        reports::ReportOptions options;
        options.declared = [](const std::string& kind) {
          const studies::StudyKind* k = studies::find_kind(kind);
          return k ? &k->quantities() : nullptr;
        };
        // The physics of a case without its grid, for the kinds that have one.
        options.case_key = [](const std::string& kind,
                              const nlohmann::json& params) -> std::optional<nlohmann::json> {
          if (kind == "single_pulse") return studies::pulse_physics_key(params);
          if (kind == "aero") return studies::aero_physics_key(params);
          return std::nullopt;
        };
        options.uncertainty_from = o->uncertainty_from;
        report = reports::build_report(*database, o->studies, options);
      } catch (const reports::OptionError& e) {
        throw studies::InputError("command line", studies::InputIssue{e.option, e.expected, e.found});
      } catch (const std::invalid_argument& e) {
        throw studies::InputError(
            o->db, studies::InputIssue{"study", "the name of a study in the database", e.what()});
      }
      const std::string text = format == "md"    ? reports::render_markdown(report)
                               : format == "csv" ? reports::render_csv(report)
                                                 : reports::render_html(report);
      // The figure files first: a report whose figures cannot be rendered writes nothing.
      if (with_figures) write_figures(report, o->figures, o->db);
      studies::write_output_file(out, text);
      fmt::print(stderr, "report of {} stud{} -> {}\n", report.studies.size(),
                 report.studies.size() == 1 ? "y" : "ies", out);
      return 0;
    };
  });
}

}  // namespace beamride::cli
