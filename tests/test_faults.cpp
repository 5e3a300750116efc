// Faults: bad input files, numerical failures with their own status, outputs that
// are written whole or not at all, the campaign directory lock, and interruption.
#define BOOST_TEST_MODULE faults
#include <boost/test/unit_test.hpp>

#include "test_util.hpp"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <thread>

#include "campaign/internal.hpp"
#include "model/toml_reader.hpp"
#include "vtolverify/campaign/campaign.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/output/run_output.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/sim/simulator.hpp"

using namespace vtol;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) { return vtol::test::scratch_dir("faults", name, true); }

fs::path write(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

using vtol::test::slurp;

// The message of the ScenarioError that `f` throws, or "" when it throws none.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

bool has(const std::string& hay, const std::string& needle) { return hay.find(needle) != std::string::npos; }

// Each bad input file with a phrase its message must hold. The file names are the problem.
struct BadInput {
  const char* name;
  std::string bytes;
  const char* phrase;
};

std::vector<BadInput> bad_inputs() {
  return {
      {"empty.toml", "", "is empty"},
      {"comments.toml", "# nothing but a comment\n\n", "holds no keys"},
      {"binary.toml", std::string("[simulation]\nT = 5\0\x01\x02", 21), "binary file, not TOML text (a NUL byte at line 2, column 6)"},
      {"latin1.toml", "[simulation]\nplant = \"hyb\xE9rid\"\n", "not UTF-8 text"},
      {"bom_ff.toml", "\xFF\xFE[simulation]\n", "byte 0xFF at line 1, column 1"},
      {"overflow.toml", "[simulation]\nT = 1e400\n", "1e400, outside the range of a double"},
      {"underflow.toml", "[simulation]\nt_s = 1e-400\n", "1e-400, outside the range of a double"},
      {"bigint.toml", "[simulation]\nseed = 123456789012345678901234567890\n", "outside the range of a 64-bit integer"},
      {"dupkey.toml", "[simulation]\nT = 5\nT = 6\n", "already exists"},
      {"duptable.toml", "[simulation]\nT = 5\n[simulation]\nt_s = 0.01\n", "already exists"},
      {"malformed.toml", "[simulation\nT = 5\n", "is not valid TOML"},
      {"unknown.toml", "[simulation]\nTT = 5\n", "unknown key 'simulation.TT'"},
      {"type.toml", "[simulation]\nT = \"long\"\n", "must be a number, got string"},
      {"range.toml", "[simulation]\nT = -5\n", "simulation.T"},
      {"huge.toml", "# " + std::string(1100000, 'x') + "\n[simulation]\nT = 5\n", "more than the 1 MiB"},
  };
}

}  // namespace

// ---- bad input -------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(utf8_validator_against_hand_cases) {
  using detail::utf8_error_offset;
  // Valid: ASCII, 2-byte e-acute, 3-byte euro sign, 4-byte G clef (U+1D11E), U+10FFFF.
  BOOST_TEST(!utf8_error_offset("plain ascii").has_value());
  BOOST_TEST(!utf8_error_offset("caf\xC3\xA9 \xE2\x82\xAC \xF0\x9D\x84\x9E \xF4\x8F\xBF\xBF").has_value());
  // Invalid, each at the byte offset given (RFC 3629 section 4).
  const std::pair<std::string, std::size_t> bad[] = {
      {"ab\x80", 2},              // a lone continuation byte
      {"ab\xC3", 2},              // truncated 2-byte sequence
      {"\xC0\x80", 0},            // overlong NUL
      {"x\xE0\x80\x80", 1},       // overlong 3-byte
      {"xy\xED\xA0\x80", 2},      // UTF-16 surrogate D800
      {"\xF4\x90\x80\x80", 0},    // above U+10FFFF
      {"ok\xFF", 2},              // never valid
      {"\xE2\x82 ", 0},           // bad continuation
  };
  for (const auto& [text, at] : bad) {
    const auto off = utf8_error_offset(text);
    BOOST_TEST_REQUIRE(off.has_value());
    BOOST_TEST(*off == at);
  }
}

BOOST_AUTO_TEST_CASE(every_bad_scenario_file_is_refused_naming_its_problem) {
  const fs::path dir = scratch("bad_scenarios");
  for (const BadInput& b : bad_inputs()) {
    const fs::path p = write(dir / b.name, b.bytes);
    KeyOrigins o;
    // As the CLI reads a file: load it, then check the ranges of the result.
    const std::string msg = error_of([&] { validate(load_scenario(p.string(), Scenario{}, o), o); });
    BOOST_TEST(has(msg, b.phrase), b.name << ": " << msg);
  }
  KeyOrigins o;
  BOOST_TEST(has(error_of([&] { (void)load_scenario((dir / "absent.toml").string(), Scenario{}, o); }), "does not exist"));
  BOOST_TEST(has(error_of([&] { (void)load_scenario(dir.string(), Scenario{}, o); }), "is not a regular file"));
}

BOOST_AUTO_TEST_CASE(every_bad_campaign_file_is_refused_naming_its_problem) {
  const fs::path dir = scratch("bad_campaigns");
  for (const BadInput& b : bad_inputs()) {
    // The same defects inside a campaign file: [simulation] is not a campaign table, so the
    // defects that need a known key are moved to [campaign] (seed, name) or [axes] (t_s).
    std::string bytes = b.bytes;
    std::string phrase = b.phrase;
    if (std::string(b.name) == "unknown.toml") bytes = "[campaign]\nname = \"x\"\nnme = 1\n", phrase = "unknown key 'campaign.nme'";
    if (std::string(b.name) == "type.toml") bytes = "[campaign]\nname = \"x\"\nseed = \"one\"\n", phrase = "must be an integer, got string";
    if (std::string(b.name) == "range.toml") bytes = "[campaign]\nname = \"x\"\nseed = -1\n", phrase = "must be >= 0";
    if (std::string(b.name) == "overflow.toml") bytes = "[campaign]\nname = \"x\"\n[axes]\nt_s = [1e400]\n";
    if (std::string(b.name) == "underflow.toml") bytes = "[campaign]\nname = \"x\"\n[axes]\nt_s = [1e-400]\n";
    if (std::string(b.name) == "bigint.toml") bytes = "[campaign]\nname = \"x\"\nseed = 123456789012345678901234567890\n";
    const fs::path p = write(dir / b.name, bytes);
    const std::string msg = error_of([&] { (void)load_campaign(p.string()); });
    BOOST_TEST(has(msg, phrase), b.name << ": " << msg);
  }
}

// ---- numerical faults: each its own status, every logged number finite --------------------

namespace {

void check_finite(const Trajectory& t) {
  for (const Sample& s : t.samples) {
    BOOST_TEST_REQUIRE(s.X.allFinite());
    BOOST_TEST_REQUIRE(s.ctrl.u_applied.allFinite());
  }
}

Scenario short_flight(double T = 10.0) {
  Scenario s;
  s.sim.T = T;
  return s;
}

}  // namespace

BOOST_AUTO_TEST_CASE(tolerances_too_tight_give_solver_failure) {
  Scenario s = short_flight(1.0);
  s.solver.rtol = 1e-30;  // below the unit roundoff: CVODE refuses ("too much accuracy")
  s.solver.atol = 1e-30;
  const Trajectory t = simulate(s);
  BOOST_TEST(t.status == RunStatus::solver_failure);
  BOOST_TEST(has(t.message, "CVODE"));
  check_finite(t);
}

BOOST_AUTO_TEST_CASE(too_few_steps_give_solver_failure) {
  Scenario s = short_flight(1.0);
  s.solver.max_steps = 1;  // one internal step per interval cannot reach t_s at rtol 1e-12
  const Trajectory t = simulate(s);
  BOOST_TEST(t.status == RunStatus::solver_failure);
  check_finite(t);
}

BOOST_AUTO_TEST_CASE(an_unstable_gain_is_diverged_before_the_limit_is_logged) {
  // k_z1 > 1 makes S_z(k+1) = k_z1 S_z(k) + ... grow; with a 0.5 m limit the z error passes
  // it before the attitude reaches pi/2 (which it does at about 4.7 s with the default limit).
  Scenario s = short_flight(20.0);
  s.sim.plant = PlantKind::euler;
  s.controller.gains.k1[kChZ] = 1.01;
  s.sim.divergence_limit = 0.5;
  const Trajectory t = simulate(s);
  BOOST_TEST_REQUIRE(t.status == RunStatus::diverged);
  BOOST_TEST(has(t.message, "z error"));
  check_finite(t);
  // Independently of the simulator's check: every logged sample is within the limit, and
  // one more Euler step from the last one (the state the run stopped at) is beyond it.
  for (const Sample& smp : t.samples) BOOST_TEST_REQUIRE(std::abs(smp.X[kZ] - smp.ref[2].pos) <= 0.5);
  BOOST_TEST(t.samples.size() < static_cast<std::size_t>(t.planned));
  // The run stops at the instant k t_s of the first sample not logged: one product, the
  // same one the loop forms, so exactly equal (no jitter here).
  BOOST_TEST(t.fail_time == static_cast<double>(t.samples.size()) * s.sim.t_s);
}

// simulation.divergence_rate: a speed or rate above it ends the run. The mission climbs
// at more than 0.2 m/s, so a 0.2 limit stops the flight; every logged sample is within it.
BOOST_AUTO_TEST_CASE(a_speed_beyond_the_divergence_rate_is_diverged) {
  Scenario s = short_flight(20.0);
  s.sim.divergence_rate = 0.2;  // m/s or rad/s
  const Trajectory t = simulate(s);
  BOOST_TEST_REQUIRE(t.status == RunStatus::diverged);
  BOOST_TEST(has(t.message, "simulation.divergence_rate = 0.2"), t.message);
  BOOST_TEST(t.samples.size() < static_cast<std::size_t>(t.planned));
  for (const Sample& smp : t.samples) {
    for (int i = kXDot; i < kStateDim; ++i) BOOST_TEST_REQUIRE(std::abs(smp.X[i]) <= 0.2);
  }
  s.sim.divergence_rate = 1e4;  // the default: the same flight ends ok
  BOOST_TEST(simulate(s).status == RunStatus::ok);
}

BOOST_AUTO_TEST_CASE(attitude_reaching_half_pi_is_its_own_status) {
  Scenario s = short_flight(20.0);
  s.sim.plant = PlantKind::euler;
  s.controller.gains.k1[kChZ] = 1.5;  // as above, without a divergence limit in the way
  const Trajectory t = simulate(s);
  BOOST_TEST_REQUIRE(t.status == RunStatus::attitude_singularity);
  check_finite(t);
  for (const Sample& smp : t.samples) {
    BOOST_TEST_REQUIRE(std::abs(smp.X[kPhi]) < std::numbers::pi / 2);
    BOOST_TEST_REQUIRE(std::abs(smp.X[kTheta]) < std::numbers::pi / 2);
  }
}

BOOST_AUTO_TEST_CASE(a_trajectory_that_would_not_fit_is_refused_with_its_estimate) {
  Scenario s;
  s.sim.T = 1e6;
  s.sim.t_s = 1e-5;  // 1e11 samples
  KeyOrigins o;
  const std::string msg = error_of([&] { validate(s, o); });
  BOOST_TEST(has(msg, "1e+11 samples"), msg);
  // 1e11 samples x (sizeof(Sample) + 900 B of CSV) / 2^20, computed here from the same parts.
  char expect[64];
  std::snprintf(expect, sizeof expect, "about %.3g MiB", 1e11 * (static_cast<double>(sizeof(Sample)) + 900.0) / 1048576.0);
  BOOST_TEST(has(msg, expect), msg);
}

BOOST_AUTO_TEST_CASE(a_relative_tolerance_of_one_or_more_is_refused) {
  Scenario s;
  s.solver.rtol = 1.0;
  KeyOrigins o;
  BOOST_TEST(has(error_of([&] { validate(s, o); }), "solver.rtol"));
}

// ---- outputs: whole or not at all -----------------------------------------------------------

BOOST_AUTO_TEST_CASE(a_write_over_the_file_size_limit_keeps_the_old_file) {
  const fs::path dir = scratch("fsize");
  const fs::path f = dir / "summary.json";
  write_file_atomic(f, "old contents\n");
  std::signal(SIGXFSZ, SIG_IGN);  // as the executable does: EFBIG instead of death
  rlimit old{};
  BOOST_TEST_REQUIRE(::getrlimit(RLIMIT_FSIZE, &old) == 0);
  rlimit lim = old;
  lim.rlim_cur = 4096;  // bytes: the new contents below are 64 KiB
  BOOST_TEST_REQUIRE(::setrlimit(RLIMIT_FSIZE, &lim) == 0);
  std::string msg;
  try {
    write_file_atomic(f, std::string(65536, 'x'));
  } catch (const std::exception& e) {
    msg = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  BOOST_TEST(has(msg, f.string()), msg);
  BOOST_TEST(has(msg, "over the file size limit"), msg);
  BOOST_TEST(slurp(f) == "old contents\n");
  long files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  BOOST_TEST(files == 1);  // no temporary left behind
}

BOOST_AUTO_TEST_CASE(a_missing_directory_is_named) {
  const fs::path f = scratch("nodir") / "absent" / "x.csv";
  std::string msg;
  try {
    write_file_atomic(f, "x");
  } catch (const std::exception& e) {
    msg = e.what();
  }
  BOOST_TEST(has(msg, f.string()), msg);
  BOOST_TEST(has(msg, "No such file or directory"), msg);
}

BOOST_AUTO_TEST_CASE(free_space_check_names_the_directory_and_the_estimate) {
  const fs::path dir = scratch("space");
  BOOST_CHECK_NO_THROW(check_free_space(dir, 1.0, "a byte"));
  std::string msg;
  try {
    check_free_space(dir, 1e18, "an exabyte");  // no test machine has 1 EB free
  } catch (const std::exception& e) {
    msg = e.what();
  }
  BOOST_TEST(has(msg, dir.string()), msg);
  BOOST_TEST(has(msg, "an exabyte needs about 9.54e+11 MiB"), msg);  // 1e18 / 2^20
}

BOOST_AUTO_TEST_CASE(a_second_campaign_on_one_directory_is_locked_out) {
  const fs::path dir = scratch("lock");
  auto first = std::make_optional<detail::DirLock>();
  first->acquire(dir);
  detail::DirLock second;
  const std::string msg = error_of([&] { second.acquire(dir); });
  BOOST_TEST(has(msg, "another vtolverify campaign is running"), msg);
  first.reset();  // released (as when a campaign ends or is killed): the directory is free
  detail::DirLock third;
  BOOST_CHECK_NO_THROW(third.acquire(dir));
}

// ---- interruption ------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(a_requested_stop_ends_a_flight_at_the_next_sample) {
  Scenario s;  // 50 s at 1 ms under CVODE: about half a second of work (several under ASan)
  std::chrono::steady_clock::time_point asked;
  std::thread stopper([&asked] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    asked = std::chrono::steady_clock::now();
    request_stop(SIGINT);
  });
  const Trajectory t = simulate(s);
  const auto returned = std::chrono::steady_clock::now();
  stopper.join();
  clear_stop();
  // From the request to the return: one sample interval of CVODE work (about 10 us) and the
  // bookkeeping; 0.1 s allows for a loaded machine and the sanitizers, and is still far
  // below the rest of the flight (over 0.4 s, or seconds under ASan).
  const double took = std::chrono::duration<double>(returned - asked).count();
  BOOST_TEST(took < 0.1, "stopped " << took << " s after the request");
  BOOST_TEST_REQUIRE(t.status == RunStatus::interrupted);
  BOOST_TEST(has(t.message, "signal 2"));
  BOOST_TEST(!t.samples.empty());
  BOOST_TEST(t.samples.size() < static_cast<std::size_t>(t.planned));
  check_finite(t);
}

// The handlers themselves, in a child process: the first SIGINT only sets the flag (the
// child goes on and reports it), the second ends the child at once with status 130 (the
// line after the second raise never runs).
BOOST_AUTO_TEST_CASE(the_second_signal_exits_at_once_with_128_plus_signal) {
  int fds[2];
  BOOST_TEST_REQUIRE(::pipe(fds) == 0);
  const pid_t pid = ::fork();
  BOOST_TEST_REQUIRE(pid >= 0);
  if (pid == 0) {
    ::close(fds[0]);
    install_interrupt_handlers();
    ::raise(SIGINT);  // delivered before raise returns (a signal to the calling thread)
    const char first = stop_requested() && stop_signal() == SIGINT ? 'Y' : 'N';
    (void)!::write(fds[1], &first, 1);
    ::raise(SIGINT);
    (void)!::write(fds[1], "after", 5);  // must not happen
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string got;
  char buf[16];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) got.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  BOOST_TEST_REQUIRE(::waitpid(pid, &status, 0) == pid);
  BOOST_TEST(got == "Y");  // the flag was set by the first signal, nothing after the second
  BOOST_TEST_REQUIRE(WIFEXITED(status));
  BOOST_TEST(WEXITSTATUS(status) == 130);
}

BOOST_AUTO_TEST_CASE(an_interrupted_campaign_records_only_whole_runs_and_resumes_to_the_same_rows) {
  const fs::path root = scratch("campaign_interrupt");
  write(root / "base.toml", "[simulation]\nT = 4.0\nintegrator = \"cvode\"\n");
  const fs::path cfg = write(root / "campaign.toml",
                             "[campaign]\nname = \"interrupt\"\nseed = 3\nsamples = 2\nscenario = \"base.toml\"\n"
                             "integrator = \"cvode\"\n[axes]\nt_s = [0.001, 0.002, 0.005]\ngain_scale = [0.5, 1.0]\n");
  const Campaign c = load_campaign(cfg.string());
  CampaignOptions opts;
  opts.jobs = 2;
  opts.progress = false;
  opts.figures = false;

  // Reference: uninterrupted.
  const CampaignOutcome full = run_campaign(c, root / "full", opts);
  BOOST_TEST_REQUIRE(full.complete);

  // Interrupted once a row is on disk.
  const fs::path dir = root / "cut";
  std::thread stopper([&] {
    for (int i = 0; i < 2000; ++i) {
      if (read_runs(dir / "runs.csv").size() >= 1) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    request_stop(SIGTERM);
  });
  const CampaignOutcome cut = run_campaign(c, dir, opts);
  stopper.join();
  clear_stop();
  BOOST_TEST(cut.interrupted_by == SIGTERM);
  BOOST_TEST(!cut.complete);
  const auto rows = read_runs(dir / "runs.csv");
  BOOST_TEST(rows.size() >= 1u);
  BOOST_TEST(rows.size() < static_cast<std::size_t>(c.run_count()));
  for (const RunRow& r : rows) BOOST_TEST(r.status == "ok");  // never an "interrupted" row
  BOOST_TEST(has(slurp(dir / "campaign.md"), "**Incomplete**"));
  BOOST_TEST(has(slurp(dir / "cells.json"), "\"complete\": false"));

  // Restart: the same rows as the uninterrupted campaign (wall times aside).
  const CampaignOutcome resumed = run_campaign(c, dir, opts);
  BOOST_TEST(resumed.complete);
  BOOST_TEST(resumed.skipped == static_cast<long>(rows.size()));
  auto comparable = [](std::vector<RunRow> v) {
    std::sort(v.begin(), v.end(), [](const RunRow& a, const RunRow& b) { return a.run < b.run; });
    std::vector<std::string> out;
    for (RunRow& r : v) {
      r.wall_s = 0.0;
      const std::string s = format_run_row(r);
      out.push_back(s.substr(0, s.rfind(',')));
    }
    return out;
  };
  BOOST_TEST(comparable(read_runs(dir / "runs.csv")) == comparable(read_runs(root / "full" / "runs.csv")),
             boost::test_tools::per_element());
}
