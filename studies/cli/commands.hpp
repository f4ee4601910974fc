// The command line: one file per command (studies/cli/cmd_*.cpp), each adding its subcommand.
// A command's callback stores the action to run; main() runs it and maps exceptions to exit
// statuses: InputError and CLI11 parse errors -> 2, anything else -> 1.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace beamride::cli {

using Action = std::function<int()>;  // returns the exit status

void add_run_command(CLI::App& app, Action& action);
void add_validate_command(CLI::App& app, Action& action);
void add_merge_command(CLI::App& app, Action& action);
void add_query_commands(CLI::App& app, Action& action);  // studies, runs, metrics, query
void add_report_command(CLI::App& app, Action& action);
void add_cfd_command(CLI::App& app, Action& action);
void add_optimizers_command(CLI::App& app, Action& action);

// The kinds' own commands: one add_<cmd>_command for each line of the kind table that says
// command(<cmd>).
#define BEAMRIDE_COMMAND_none
#define BEAMRIDE_COMMAND_command(cmd) void add_##cmd##_command(CLI::App& app, Action& action);
#define BEAMRIDE_KIND(name, report, command) BEAMRIDE_COMMAND_##command
#include "studies/contract/kinds.def"
#undef BEAMRIDE_KIND
#undef BEAMRIDE_COMMAND_command
#undef BEAMRIDE_COMMAND_none

}  // namespace beamride::cli
