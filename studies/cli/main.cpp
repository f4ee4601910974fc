// beamride: the command line (README.md#commands). Exit status: 0 success, 1 a run or command failed,
// 2 bad usage or bad input.
#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include "db/database.hpp"
#include "db/provenance.hpp"
#include "optimizers/nearest_names.hpp"
#include "studies/cli/commands.hpp"
#include "studies/files/input_error.hpp"

namespace {

// The subcommand CLI11 was parsing when it stopped: the deepest one the arguments named.
CLI::App* innermost(CLI::App* app) {
  for (CLI::App* sub : app->get_subcommands())
    if (sub->parsed()) return innermost(sub);
  return app;
}

// For each argument the parse left over, the nearest subcommands or flags of the command it was
// given to ("did you mean", as git does); printed before CLI11's own message.
void suggest(CLI::App& app) {
  CLI::App* at = innermost(&app);
  std::vector<std::string> flags, commands;
  for (const CLI::Option* o : at->get_options()) {
    for (const std::string& l : o->get_lnames()) flags.push_back("--" + l);
    for (const std::string& s : o->get_snames()) flags.push_back("-" + s);
  }
  for (const CLI::App* sub : at->get_subcommands([](const CLI::App*) { return true; }))
    commands.push_back(sub->get_name());
  std::vector<std::string> left = at->remaining();
  if (at != &app)
    for (const std::string& a : app.remaining()) left.push_back(a);
  const std::string command = at == &app ? "beamride" : "beamride " + at->get_name();
  for (const std::string& arg : left) {
    const bool flag = arg.starts_with("-");
    const std::string name = flag ? arg.substr(0, arg.find('=')) : arg;
    const std::string hint = beamride::opt::did_you_mean(name, flag ? flags : commands);
    if (!hint.empty())
      fmt::print(stderr, "{}: unknown {} \"{}\"{}\n", command, flag ? "flag" : "subcommand", name, hint);
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace beamride;
  CLI::App app{"beamride: design studies of laser-propelled beam-riding vehicles"};
  app.set_version_flag("--version", fmt::format("beamride {} ({})", db::tool_version(), db::git_commit()));
  app.require_subcommand(1);
  cli::Action action;
  cli::add_run_command(app, action);
  cli::add_validate_command(app, action);
  cli::add_merge_command(app, action);
  cli::add_query_commands(app, action);
  cli::add_report_command(app, action);
  cli::add_cfd_command(app, action);
  cli::add_optimizers_command(app, action);
  // The kinds' own commands, from the kind table.
#define BEAMRIDE_COMMAND_none
#define BEAMRIDE_COMMAND_command(cmd) cli::add_##cmd##_command(app, action);
#define BEAMRIDE_KIND(name, report, command) BEAMRIDE_COMMAND_##command
#include "studies/contract/kinds.def"
#undef BEAMRIDE_KIND
#undef BEAMRIDE_COMMAND_command
#undef BEAMRIDE_COMMAND_none
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() != 0) suggest(app);
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    return action ? action() : 0;
  } catch (const studies::InputError& e) {
    std::fputs(e.what(), stderr);
    std::fputc('\n', stderr);
    return 2;
  } catch (const db::BadDatabaseFile& e) {  // a file named as a results database that is not one
    fmt::print(stderr, "invalid input: {}\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 1;
  } catch (...) {
    fmt::print(stderr, "error: unknown exception\n");
    return 1;
  }
}
