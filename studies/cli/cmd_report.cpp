// beamride report STUDY [STUDY…] [--db results.db] [-o report.html] [--format html|md|csv]
#include <fmt/core.h>

#include <filesystem>

#include "db/query.hpp"
#include "reports/report.hpp"
#include "studies/cli/commands.hpp"
#include "studies/cli/format.hpp"
#include "studies/contract/kind.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/output_file.hpp"

namespace beamride::cli {

void add_report_command(CLI::App& app, Action& action) {
  struct Options {
    std::vector<std::string> studies;
    std::string db = "results.db", output, format;
  };
  auto o = std::make_shared<Options>();
  auto* cmd =
      app.add_subcommand("report", "Comparison report of one or more studies (HTML, Markdown or CSV)");
  cmd->add_option("study", o->studies, "study names (default: every study in the database)");
  cmd->add_option("--db", o->db, "results database")->capture_default_str();
  cmd->add_option("-o,--output", o->output, "output file (default report.html / report.md / report.csv)");
  cmd->add_option("--format", o->format,
                  "html, md or csv (default: from the output file's extension, else html)");
  cmd->callback([o, &action] {
    action = [o] {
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
      const auto database = open_results_database(o->db);
      reports::Report report;
      try {
        report = reports::build_report(*database, o->studies, [](const std::string& kind) {
          const studies::StudyKind* k = studies::find_kind(kind);
          return k ? &k->quantities() : nullptr;
        });
      } catch (const std::invalid_argument& e) {
        throw studies::InputError(
            o->db, studies::InputIssue{"study", "the name of a study in the database", e.what()});
      }
      const std::string text = format == "md"    ? reports::render_markdown(report)
                               : format == "csv" ? reports::render_csv(report)
                                                 : reports::render_html(report);
      studies::write_output_file(out, text);
      fmt::print(stderr, "report of {} stud{} -> {}\n", report.studies.size(),
                 report.studies.size() == 1 ? "y" : "ies", out);
      return 0;
    };
  });
}

}  // namespace beamride::cli
