// beamride: the command line (README.md#commands). Exit status: 0 success, 1 a run or command failed,
// 2 bad usage or bad input.
#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <new>

#include "db/database.hpp"
#include "db/provenance.hpp"
#include "studies/cli/commands.hpp"
#include "studies/files/input_error.hpp"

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
  cli::add_scaling_command(app, action);
  cli::add_cfd_command(app, action);
  cli::add_optimizers_command(app, action);
  cli::add_datamap_command(app, action);
  cli::add_optics_command(app, action);
  cli::add_pulse_command(app, action);
  cli::add_aero_command(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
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
