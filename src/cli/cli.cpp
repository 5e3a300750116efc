#include "vtolverify/cli/cli.hpp"

#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/common.hpp"
#include "vtolverify/io/names.hpp"
#include "vtolverify/version.hpp"

namespace vtol {

namespace {

// After a parse error, the suggestion for the first word of argv that names nothing: a
// subcommand (argv[1]) or a flag of the subcommand given; "" when there is none to make.
// CLI11 2.1 has no suggestions of its own (its errors only list the unexpected words).
std::string did_you_mean(const CLI::App& app, int argc, const char* const* argv) {
  if (argc < 2) return "";
  const std::string first = argv[1];
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
  const CLI::App* cmd = nullptr;
  for (const CLI::App* sub : app.get_subcommands({})) {
    if (sub->get_name() == first) cmd = sub;
  }
  if (!cmd) {
    if (first.rfind('-', 0) == 0) return "";
    const std::string guess = closest_name(first, names);
    return guess.empty() ? "" : "'" + first + "' is not a subcommand; did you mean '" + guess + "'?";
  }
  std::vector<std::string> flags;
  for (const CLI::Option* o : cmd->get_options()) {
    for (const std::string& l : o->get_lnames()) flags.push_back("--" + l);
  }
  for (int i = 2; i < argc; ++i) {
    std::string word = argv[i];
    if (word.rfind("--", 0) != 0 || word.size() < 3) continue;
    word = word.substr(0, word.find('='));
    if (std::find(flags.begin(), flags.end(), word) != flags.end()) continue;
    const std::string guess = closest_name(word, flags);
    if (!guess.empty()) return "'" + word + "' is not a flag of " + first + "; did you mean '" + guess + "'?";
  }
  return "";
}

}  // namespace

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
    if (const std::string hint = did_you_mean(app, argc, argv); !hint.empty()) std::cerr << "vtolverify: " << hint << "\n";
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
