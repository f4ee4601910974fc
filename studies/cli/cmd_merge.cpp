// beamride merge OUT.db IN.db [IN.db…]
#include <fmt/core.h>

#include <filesystem>

#include "db/database.hpp"
#include "db/merge.hpp"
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
      require_output_directory(o->out, "OUT");
      for (std::size_t k = 0; k < o->inputs.size(); ++k)
        if (!std::filesystem::is_regular_file(o->inputs[k]))
          throw studies::InputError(
              "command line",
              studies::InputIssue{"IN " + std::to_string(k + 1), "an existing results database",
                                  "no such file '" + o->inputs[k] + "'"});
      std::vector<studies::NamedPath> inputs;
      for (std::size_t k = 0; k < o->inputs.size(); ++k)
        inputs.push_back({"IN " + std::to_string(k + 1), o->inputs[k]});
      studies::refuse_output_over_input({"OUT", o->out}, inputs);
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
