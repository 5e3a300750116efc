// simulate --replay of a campaign row, through the executable: a row that reproduces exits 0
// and says so; a row that does not (here, a recorded row whose value was changed and its
// checksum recomputed, as a campaign run by a different build would leave it) exits 1, says
// DIFFERS with both rows, and records matches_recorded_row = false in summary.json.
#define BOOST_TEST_MODULE replay
#include <boost/test/unit_test.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "test_util.hpp"
#include "vtolverify/campaign/rows.hpp"

namespace fs = std::filesystem;
using namespace vtol;
using vtol::test::slurp;

namespace {

struct Result {
  int status = -1;
  std::string output;  // stdout and stderr together
};

Result run(const std::string& args) {
  const std::string cmd = std::string(VTOLVERIFY_EXE) + " " + args + " 2>&1";
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) r.output += buf;
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

bool contains(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }

}  // namespace

BOOST_AUTO_TEST_CASE(a_row_that_does_not_reproduce_exits_1_and_says_so) {
  const fs::path dir = fs::temp_directory_path() / ("vtolverify-test-replay-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "base.toml") << "[simulation]\nT = 0.5\n";
  std::ofstream(dir / "c.toml") << "[campaign]\nname = \"replay\"\nscenario = \"base.toml\"\nsamples = 2\n"
                                   "[axes]\nt_s = [0.005]\ndisturbance = [\"random\"]\n";
  const fs::path out = dir / "out";
  const Result c = run("campaign --config " + (dir / "c.toml").string() + " --out " + out.string() +
                       " --quiet --no-figures");
  BOOST_TEST_REQUIRE(c.status == 0, c.output);

  // As recorded: it reproduces.
  const Result same = run("simulate --replay " + out.string() + " --run 1 --out " + (dir / "same").string());
  BOOST_TEST(same.status == 0, same.output);
  BOOST_TEST(contains(same.output, "reproduces its runs.csv row exactly"), same.output);
  BOOST_TEST(nlohmann::json::parse(slurp(dir / "same" / "summary.json"))["campaign"]["matches_recorded_row"] == true);

  // Run 1's recorded error changed by 1 mm, the row's checksum made valid again.
  std::vector<RunRow> rows = read_runs(out / "runs.csv");
  BOOST_TEST_REQUIRE(rows.size() == 2u);
  {
    std::ofstream f(out / "runs.csv", std::ios::binary | std::ios::trunc);
    f << runs_csv_header() << "\n";
    for (RunRow r : rows) {
      if (r.run == 1) r.max_position_error_m += 1e-3;
      f << format_run_row(r) << "\n";
    }
  }
  BOOST_TEST_REQUIRE(read_runs(out / "runs.csv").size() == 2u);  // both rows still read back
  const Result diff = run("simulate --replay " + out.string() + " --run 1 --out " + (dir / "diff").string());
  BOOST_TEST(diff.status == 1, diff.output);
  BOOST_TEST(contains(diff.output, "replay of run 1 DIFFERS from its runs.csv row"), diff.output);
  BOOST_TEST(contains(diff.output, "recorded: "), diff.output);
  BOOST_TEST(contains(diff.output, "replayed: "), diff.output);
  BOOST_TEST(nlohmann::json::parse(slurp(dir / "diff" / "summary.json"))["campaign"]["matches_recorded_row"] == false);
  // The untouched row still reproduces.
  BOOST_TEST(run("simulate --replay " + out.string() + " --run 0 --out " + (dir / "zero").string()).status == 0);
  fs::remove_all(dir);
}
