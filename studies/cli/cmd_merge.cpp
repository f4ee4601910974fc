// beamride merge OUT.db IN.db [IN.db…]
#include <fmt/core.h>

#include <filesystem>

#include "db/database.hpp"
#include "db/merge.hpp"
#include "db/query.hpp"
#include "studies/cli/commands.hpp"
#include "studies/cli/format.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/output_file.hpp"

namespace beamride::cli {

void add_merge_command(CLI::App& app, Action& action) {
  struct Options {
    std::string out;
    std::vector<std::string> inputs;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("merge",
                                 "Merge results databases of the same study file (e.g. shards) into OUT, "
                                 "keeping the most complete run of each key");
  cmd->add_option("out", o->out, "output database (created if missing)")->required();
  cmd->add_option("inputs", o->inputs, "input databases (read only)")->required();
  cmd->callback([o, &action] {
    action = [o] {
      namespace fs = std::filesystem;
      require_output_directory(o->out, "OUT");
      // What a name is when it is not a file: said as it is ("no such file" only when nothing is there).
      const auto not_a_file = [](const std::string& path) -> std::string {
        std::error_code ec;
        const fs::file_status st = fs::status(path, ec);
        if (!fs::exists(st)) return "no such file '" + path + "'";
        if (fs::is_directory(st)) return "'" + path + "', a directory";
        if (!fs::is_regular_file(st)) return "'" + path + "', not a regular file (a device, FIFO or socket)";
        return "";
      };
      for (std::size_t k = 0; k < o->inputs.size(); ++k)
        if (const std::string what = not_a_file(o->inputs[k]); !what.empty())
          throw studies::InputError(
              "command line",
              studies::InputIssue{"IN " + std::to_string(k + 1), "an existing results database", what});
      std::vector<studies::NamedPath> inputs;
      for (std::size_t k = 0; k < o->inputs.size(); ++k)
        inputs.push_back({"IN " + std::to_string(k + 1), o->inputs[k]});
      studies::refuse_output_over_input({"OUT", o->out}, inputs);
      // OUT, when it is there, must be a results database (read-only check: nothing is written yet).
      std::error_code ec;
      if (fs::exists(fs::symlink_status(o->out, ec))) {
        if (const std::string what = not_a_file(o->out); !what.empty())
          throw studies::InputError("command line",
                                    studies::InputIssue{"OUT", "a results database or a new file", what});
        if (fs::file_size(o->out, ec) > 0) {
          try {
            db::ReadOnlyDatabase check(o->out);
          } catch (const db::BadDatabaseFile& e) {
            throw studies::InputError(
                "command line",
                studies::InputIssue{"OUT", "a beamride results database or a new file", e.what()});
          }
        }
      }
      db::MergeSummary s;
      try {
        s = db::merge_databases(o->out, o->inputs);
      } catch (const db::MergeRefused& e) {
        throw studies::InputError("command line",
                                  studies::InputIssue{"IN", "databases of the same study file", e.what()});
      } catch (const db::BadDatabaseFile& e) {  // a file that SQLite cannot read or of another program
        throw studies::InputError("command line",
                                  studies::InputIssue{"IN", "beamride results databases", e.what()});
      }
      fmt::print(stderr,
                 "merged {} databases into {}: {} runs added, {} replaced by a more complete one, {} kept; "
                 "{} of {} runs complete, {} studies\n",
                 o->inputs.size(), o->out, s.runs_added, s.runs_replaced, s.runs_kept, s.complete, s.total,
                 s.studies);
      return 0;
    };
  });
}

}  // namespace beamride::cli
