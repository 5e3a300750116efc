#include "vtolverify/cli/cli.hpp"

#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/common.hpp"
#include "vtolverify/version.hpp"

namespace vtol {

int run_cli(int argc, const char* const* argv) {
  CLI::App app{"vtolverify: sampled-data verification of the DTQSMC VTOL controller"};
  app.set_version_flag("--version", std::string("vtolverify ") + kVersion);
  app.require_subcommand(1);
  const std::vector<cli::Subcommand> commands = {
      cli::add_simulate(app), cli::add_campaign(app),    cli::add_report(app), cli::add_plot(app),
      cli::add_check_gains(app), cli::add_certify(app), cli::add_tune(app),
      cli::add_assess(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    std::cerr << "Run 'vtolverify --help' or 'vtolverify SUBCOMMAND --help' for usage.\n";
    return kExitBadInput;
  }
  for (const cli::Subcommand& c : commands) {
    if (c.app->parsed()) return c.run();
  }
  return kExitBadInput;
}

int check_cli(int argc, const char* const* argv) {
  cli::set_dry_run(true);
  int rc = kExitBadInput;
  try {
    rc = run_cli(argc, argv);
  } catch (...) {
    cli::set_dry_run(false);
    throw;
  }
  cli::set_dry_run(false);
  return rc;
}

}  // namespace vtol
