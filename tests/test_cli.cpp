// The vtolverify executable: outputs, exit statuses and messages, run as a user would.
#define BOOST_TEST_MODULE cli
#include <boost/test/unit_test.hpp>

#include "test_util.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace {

struct Result {
  int status = -1;
  std::string output;  // stdout and stderr together
};

Result run_env(const std::string& env, const std::string& args) {
  const std::string cmd = env + " " + std::string(VTOLVERIFY_EXE) + " " + args + " 2>&1";
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  BOOST_TEST_REQUIRE(p != nullptr);
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int raw = pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

Result run(const std::string& args) { return run_env("", args); }

fs::path fresh_dir(const std::string& name) { return vtol::test::scratch_dir("cli", name, false); }

using vtol::test::slurp;

bool contains(const std::string& hay, const std::string& needle) {
  return hay.find(needle) != std::string::npos;
}

// No NaN or infinity in any output file: the CSV would print "nan"/"inf" (to_chars), and
// JSON writes a non-finite number as null, so every numeric field must be a number.
void check_no_nonfinite(const fs::path& dir) {
  const std::string csv = slurp(dir / "trajectory.csv");
  BOOST_TEST(!contains(csv, "nan"));
  BOOST_TEST(!contains(csv, "inf"));
  const auto j = nlohmann::json::parse(slurp(dir / "summary.json"));
  for (const char* group : {"rms_error", "max_abs_error", "solver_stats"}) {
    for (const auto& [key, value] : j[group].items()) BOOST_TEST(value.is_number(), group << "." << key);
  }
  for (const auto& [key, value] : j["fitness_percent"].items()) {
    // null only where (85) is undefined, i.e. the desired state is zero throughout
    BOOST_TEST((value.is_number() || value.is_null()), "fitness_percent." << key);
  }
  if (j.contains("final_state")) {
    for (const auto& v : j["final_state"]) BOOST_TEST(v.is_number());
  }
  BOOST_TEST(j["wall_s"].is_number());
}

}  // namespace

BOOST_AUTO_TEST_CASE(simulate_writes_trajectory_and_summary) {
  const fs::path d = fresh_dir("ok");
  const Result r = run("simulate --T 2 --ts 0.01 --gains paper86 --out " + d.string());  // (86): admissible at 10 ms
  BOOST_TEST(r.status == 0, r.output);
  const std::string csv = slurp(d / "trajectory.csv");
  // Header plus N = round(T / t_s) = 200 rows.
  BOOST_TEST(std::count(csv.begin(), csv.end(), '\n') == 201);
  BOOST_TEST(contains(csv, "t [s],x [m]"));
  BOOST_TEST(contains(csv, "u_t_cmd [N]"));
  const auto j = nlohmann::json::parse(slurp(d / "summary.json"));
  BOOST_TEST(j["status"] == "ok");
  BOOST_TEST(j["samples_logged"] == 200);
  for (const char* k : {"phi", "theta", "x", "y", "z", "average"}) {
    BOOST_TEST(j["fitness_percent"].contains(k), k);
  }
  BOOST_TEST(j["fitness_percent"]["x"].is_null());  // x_d = 0 over [0, 2] s: undefined
  BOOST_TEST(j["rms_error"].contains("psi"));
  BOOST_TEST(j["config"]["simulation"]["t_s"] == 0.01);
  BOOST_TEST(j["program"]["sundials"] == "6.4.1");
  BOOST_TEST(j["solver_stats"]["rhs_evals"].get<long>() > 0);
  check_no_nonfinite(d);
}

BOOST_AUTO_TEST_CASE(repeated_cli_runs_are_bit_identical) {
  const fs::path a = fresh_dir("rep_a"), b = fresh_dir("rep_b");
  // The sgn law's switching step exceeds the torque range (errata E22): inadmissible, so the
  // verdict is failed (exit 1), and the flight is written all the same.
  BOOST_TEST(run("simulate --T 15 --ts 0.005 --controller dtsmc --out " + a.string()).status == 1);
  BOOST_TEST(run("simulate --T 15 --ts 0.005 --controller dtsmc --out " + b.string()).status == 1);
  BOOST_TEST(slurp(a / "trajectory.csv") == slurp(b / "trajectory.csv"));
  auto ja = nlohmann::json::parse(slurp(a / "summary.json"));
  auto jb = nlohmann::json::parse(slurp(b / "summary.json"));
  ja.erase("wall_s");
  jb.erase("wall_s");
  BOOST_TEST(ja.dump() == jb.dump());
}

BOOST_AUTO_TEST_CASE(bad_flags_give_exit_2_naming_the_problem_and_write_nothing) {
  struct Case { std::string args; std::string needle; };
  const Case cases[] = {
      {"--ts 0", "simulation.t_s"},
      {"--ts -0.001", "simulation.t_s"},
      {"--ts 50", "simulation.t_s"},
      {"--ts abc", "--ts"},
      {"--plant mars", "--plant"},
      {"--controller pid", "--controller"},
      {"--gains paper99", "paper99"},
      {"--feedforward sideways", "--feedforward"},
      {"--gain k_z9=1", "k_z9"},
      {"--gain k_z1=abc", "k_z1"},
      {"--rtol -1", "solver.rtol"},
      {"--frobnicate", "--frobnicate"},
      {"--config /nonexistent/scenario.toml", "/nonexistent/scenario.toml"},
  };
  for (const Case& c : cases) {
    const fs::path d = fresh_dir("bad");
    const Result r = run("simulate " + c.args + " --out " + d.string());
    BOOST_TEST(r.status == 2, c.args << " -> " << r.status << ": " << r.output);
    BOOST_TEST(contains(r.output, c.needle), c.args << " -> " << r.output);
    BOOST_TEST(!fs::exists(d), c.args << " created the output directory");
  }
  const Result no_out = run("simulate");
  BOOST_TEST(no_out.status == 2);
  BOOST_TEST(contains(no_out.output, "--out"));
  BOOST_TEST(run("").status == 2);  // no subcommand
}

BOOST_AUTO_TEST_CASE(bad_scenario_file_gives_exit_2_with_key_and_line) {
  const fs::path dir = fresh_dir("cfg");
  fs::create_directories(dir);
  const fs::path cfg = dir / "bad.toml";
  std::ofstream(cfg) << "[plant]\nm = 3.0\nI_x = -1.0\n";
  const fs::path out = dir / "out";
  const Result r = run("simulate --config " + cfg.string() + " --out " + out.string());
  BOOST_TEST(r.status == 2);
  BOOST_TEST(contains(r.output, "plant.I_x"), r.output);
  BOOST_TEST(contains(r.output, "bad.toml:3"), r.output);
  BOOST_TEST(!fs::exists(out));
}

BOOST_AUTO_TEST_CASE(flags_override_the_file) {
  const fs::path dir = fresh_dir("override");
  fs::create_directories(dir);
  const fs::path cfg = dir / "s.toml";
  std::ofstream(cfg) << "[simulation]\nt_s = 0.01\nT = 1.0\nplant = \"euler\"\n";
  const Result r = run("simulate --config " + cfg.string() + " --ts 0.005 --out " + (dir / "o").string());
  BOOST_TEST(r.status == 0, r.output);
  const auto j = nlohmann::json::parse(slurp(dir / "o" / "summary.json"));
  BOOST_TEST(j["config"]["simulation"]["t_s"] == 0.005);      // flag wins
  BOOST_TEST(j["config"]["simulation"]["plant"] == "euler");  // file value kept
  BOOST_TEST(j["samples_logged"] == 200);
}

BOOST_AUTO_TEST_CASE(unwritable_output_directory_is_bad_input) {
  const fs::path dir = fresh_dir("unwritable");
  fs::create_directories(dir);
  std::ofstream(dir / "afile") << "x";
  // A directory cannot be created below a regular file, even by root.
  const Result r = run("simulate --T 1 --out " + (dir / "afile" / "out").string());
  BOOST_TEST(r.status == 2);
  BOOST_TEST(contains(r.output, "afile"), r.output);
}

BOOST_AUTO_TEST_CASE(failed_run_exits_1_and_keeps_the_trajectory) {
  const fs::path d = fresh_dir("fail");
  const Result r = run("simulate --gain lambda_phi=-5 --out " + d.string());
  BOOST_TEST(r.status == 1, r.output);
  const auto j = nlohmann::json::parse(slurp(d / "summary.json"));
  BOOST_TEST(j["status"] == "attitude_singularity");
  BOOST_TEST(contains(j["failure"]["message"].get<std::string>(), "at t="));
  const long last = j["failure"]["last_good_sample"].get<long>();
  const std::string csv = slurp(d / "trajectory.csv");
  BOOST_TEST(std::count(csv.begin(), csv.end(), '\n') == last + 2);  // header + rows 0..last
  check_no_nonfinite(d);
}

// ---- check-gains ----------------------------------------------------------------------

// The last line of a command's output.
std::string last_line(const std::string& out) {
  const std::size_t end = out.find_last_not_of('\n');
  if (end == std::string::npos) return "";
  const std::size_t begin = out.rfind('\n', end);
  return out.substr(begin == std::string::npos ? 0 : begin + 1, end - (begin == std::string::npos ? 0 : begin + 1) + 1);
}

// The table's line of condition CH.ID ("" if none).
std::string row_of(const std::string& out, const std::string& ch, const std::string& id) {
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(ch + " ", 0) == 0 && contains(line, " " + id + " ")) return line;
  }
  return "";
}

BOOST_AUTO_TEST_CASE(check_gains_table_json_and_exit_status) {
  const fs::path d = fresh_dir("gains");
  fs::create_directories(d);
  // By default the proof's k_z1 < 1 counts (errata E10) and the ZOH model: (84) at 1 ms
  // holds (its phi ZOH radius reaches 1 at 4.76 ms; the ZOH cascade decays). Theorem 1's
  // k_z1 < -1 is shown, not counted; the evaluated k_z1 < 1 shows what the paper prints.
  Result r = run("check-gains --json " + (d / "c.json").string());
  BOOST_TEST(r.status == 0, r.output);
  BOOST_TEST(last_line(r.output) == "all counted conditions hold");
  BOOST_TEST(contains(row_of(r.output, "z", "k1_theorem"), "fail (not counted)"));
  BOOST_TEST(contains(row_of(r.output, "z", "k1_proof"), "pass               printed: k_z1 < -1 (Theorem 1) (E10)"));
  BOOST_TEST(contains(row_of(r.output, "x", "cascade_euler_spectral_radius"), "fail (not counted)"));
  const auto j = nlohmann::json::parse(slurp(d / "c.json"));
  BOOST_TEST(j["all_pass"] == true);
  BOOST_TEST(j["k1_sign"] == "proof");
  BOOST_TEST(j["verdict"] == "all counted conditions hold");
  const std::set<std::string> channels = {"z", "phi", "theta", "psi", "x", "y"};
  int zoh = 0;
  for (const auto& c : j["conditions"]) {
    for (const char* k : {"channel", "id", "reference", "value", "limit", "pass", "printed", "erratum", "result", "applies"}) {
      BOOST_TEST(c.contains(k), k);
    }
    BOOST_TEST(channels.count(c["channel"].get<std::string>()) == 1u);
    if (c["id"] == "zoh_spectral_radius") {
      ++zoh;
      BOOST_TEST(c["reference"] == "sampled-data");
      BOOST_TEST(c["erratum"] == "E21");
      BOOST_TEST(c["counts_for_exit_status"] == true);
    }
    if (c["channel"] == "z" && c["id"] == "k1_proof") {
      BOOST_TEST(c["printed"] == "k_z1 < -1 (Theorem 1)");
      BOOST_TEST(c["erratum"] == "E10");
      BOOST_TEST(c["counts_for_exit_status"] == true);
    }
    if (c["channel"] == "z" && c["id"] == "k1_theorem") {
      BOOST_TEST(c["counts_for_exit_status"] == false);
      BOOST_TEST(c["result"] == "fail (not counted)");
    }
  }
  BOOST_TEST(zoh == 4);
  // As printed, Theorem 1's k_z1 < -1 fails for (84), and it alone: exit 1, named.
  r = run("check-gains --k1-sign theorem");
  BOOST_TEST(r.status == 1);
  BOOST_TEST(last_line(r.output) == "FAIL: z.k1_theorem");
  BOOST_TEST(contains(row_of(r.output, "z", "k1_theorem"), "FAIL"));
  BOOST_TEST(contains(row_of(r.output, "z", "k1_proof"), "pass (not counted)"));
  // At 5 ms: p(-1) = 2 (1 + k1 - t_s (k2 + lambda)) of the ZOH loop (admissibility.hpp) is
  // 2 (0.5 - 0.525) < 0 for phi; theta's is 0 (marginal, rounding decides), psi's 2 (0.5 - 0.51) < 0.
  r = run("check-gains --ts 0.005");
  BOOST_TEST(r.status == 1);
  BOOST_TEST(contains(last_line(r.output), "FAIL: phi.zoh_spectral_radius"));
  BOOST_TEST(contains(last_line(r.output), "psi.zoh_spectral_radius"));
  BOOST_TEST(!contains(last_line(r.output), "euler"));
  // (86) at 12.5 ms: t_s lambda_phi = 0.625, p(-1) = 2 (0.75 - 0.0125 * 52.5) > 0: stable.
  r = run("check-gains --gains paper86 --ts 0.0125");
  BOOST_TEST(r.status == 0, r.output);
  BOOST_TEST(last_line(r.output) == "all counted conditions hold");
}

// --json's sampled-data matrices for (84) at 5 ms against the closed forms: the double
// integrator's ZOH map A = [[1, t], [0, 1]], B = [t^2 / 2, t], Euler's B = [0, t]; phi's
// closed loops by hand (c = k1 - t k2 = -0.525, lambda = 100): Euler
// [[1, t], [lambda (c - 1), c - t lambda]] = [[1, 0.005], [-152.5, -1.025]], ZOH first row
// [1 + t lambda (c - 1) / 2, t (1 + c - t lambda) / 2] = [0.61875, -6.25e-5]; and each
// closed loop equal to A + B K from the file. Entries are O(1) sums of three terms: 1e-12.
BOOST_AUTO_TEST_CASE(check_gains_json_has_the_sampled_data_matrices) {
  const fs::path d = fresh_dir("matrices");
  fs::create_directories(d);
  BOOST_TEST(run("check-gains --ts 0.005 --json " + (d / "m.json").string()).status == 1);
  const auto j = nlohmann::json::parse(slurp(d / "m.json"))["sampled_data"];
  const double t = 0.005;
  BOOST_TEST(j["ts"].get<double>() == t);
  BOOST_TEST(j["design_model"] == "euler");
  auto near = [](const nlohmann::json& v, double x) { return std::abs(v.get<double>() - x) <= 1e-12; };
  for (const char* ch : {"z", "phi", "theta", "psi"}) {
    BOOST_TEST_CONTEXT(ch) {
      const auto& c = j["channels"][ch];
      BOOST_TEST(c["state"][0].get<std::string>() == (std::string(ch) == "z" ? "e_z (m)" : "e (rad)"));
      BOOST_TEST(c["state"][1].get<std::string>() == (std::string(ch) == "z" ? "e_z_dot (m/s)" : "e_dot (rad/s)"));
      for (const char* m : {"euler", "zoh"}) {
        const auto& A = c[m]["A"];
        BOOST_TEST((near(A[0][0], 1.0) && near(A[0][1], t) && near(A[1][0], 0.0) && near(A[1][1], 1.0)));
        const double b0 = std::string(m) == "zoh" ? t * t / 2.0 : 0.0;
        BOOST_TEST((near(c[m]["B"][0][0], b0) && near(c[m]["B"][1][0], t)));
        for (int r = 0; r < 2; ++r) {
          for (int k = 0; k < 2; ++k) {
            const double abk = A[r][k].get<double>() + c[m]["B"][r][0].get<double>() * c["K"][0][k].get<double>();
            BOOST_TEST(near(c[m]["closed_loop"][r][k], abk), m << " " << r << k);
          }
        }
      }
    }
  }
  const auto& phi = j["channels"]["phi"];
  BOOST_TEST((near(phi["euler"]["closed_loop"][0][0], 1.0) && near(phi["euler"]["closed_loop"][0][1], 0.005) &&
              near(phi["euler"]["closed_loop"][1][0], -152.5) && near(phi["euler"]["closed_loop"][1][1], -1.025)));
  BOOST_TEST((near(phi["zoh"]["closed_loop"][0][0], 0.61875) && near(phi["zoh"]["closed_loop"][0][1], -6.25e-5) &&
              near(phi["zoh"]["closed_loop"][1][0], -152.5) && near(phi["zoh"]["closed_loop"][1][1], -1.025)));
}

// The cascade's conditions in text and JSON: every condition names its laws; the ZOH
// damping ratio of (84) at 1 ms against the continuous-time value
// g lambda_x2 / (2 sqrt(g lambda_x1)) = 9.81e-4 / (2 sqrt(9.81)) = 1.566e-4 (measured 1.5 %
// below it, the O(t_s) shift of the inner loop and hold; 3 %); the Euler radius above 1 and
// the ZOH radius below, the text showing the decay rate.
BOOST_AUTO_TEST_CASE(check_gains_cascade_and_laws) {
  const fs::path d = fresh_dir("cascade");
  fs::create_directories(d);
  const Result r = run("check-gains --json " + (d / "c.json").string());
  BOOST_TEST(contains(r.output, "cascade_zoh_spectral_radius"));
  BOOST_TEST(contains(r.output, "cascade_damping_ratio"));
  BOOST_TEST(contains(r.output, "Re(s) = "));
  BOOST_TEST(contains(r.output, " laws "));
  const auto j = nlohmann::json::parse(slurp(d / "c.json"));
  BOOST_TEST(j["controller"] == "dtqsmc");
  int cascade = 0;
  const double zeta0 = 9.81 * 1e-4 / (2.0 * std::sqrt(9.81));
  for (const auto& c : j["conditions"]) {
    const std::string laws = c["laws"];
    BOOST_TEST((laws == "sgn" || laws == "tanh" || laws == "both"));
    const std::string id = c["id"];
    if (id == "k2_lower_bound" || id == "k2_ts_bound" || id == "k2_crossing") {
      BOOST_TEST(laws == "sgn");
      BOOST_TEST(c["counts_for_exit_status"] == false);  // the tanh law flies
    }
    if (id.rfind("cascade_", 0) != 0) continue;
    ++cascade;
    BOOST_TEST((c["channel"] == "x" || c["channel"] == "y"));
    if (id == "cascade_euler_spectral_radius") BOOST_TEST(c["value"].get<double>() > 1.0);
    if (id == "cascade_zoh_spectral_radius") BOOST_TEST(c["value"].get<double>() < 1.0);
    if (id == "cascade_damping_ratio") {
      BOOST_TEST(std::abs(c["value"].get<double>() - zeta0) < 0.03 * zeta0);
      BOOST_TEST(c["informational"] == true);
      BOOST_TEST(c["counts_for_exit_status"] == false);
    }
  }
  BOOST_TEST(cascade == 6);
}

// Errata E23 through the CLI: k_phi2 = 0.05 in (d/3, d) for d_phi = 0.1. With the sgn law
// every phi condition passes but k2_crossing (exit 1, the crossing counts); with the tanh
// law the crossing is shown as information. Errata E22: the switching step reads 2 I k2.
// The marginal theta radius at 5 ms is called so.
BOOST_AUTO_TEST_CASE(check_gains_crossing_switching_and_marginal) {
  const fs::path d = fresh_dir("crossing");
  fs::create_directories(d);
  Result r = run("check-gains --controller dtsmc --gain k_phi2=0.05 --json " + (d / "c.json").string());
  BOOST_TEST(r.status == 1);
  const auto j = nlohmann::json::parse(slurp(d / "c.json"));
  std::set<std::string> phi_failing;
  for (const auto& c : j["conditions"]) {
    if (c["channel"] == "phi" && c["pass"] == false) phi_failing.insert(c["id"].get<std::string>());
    if (c["channel"] == "phi" && c["id"] == "k2_crossing") {
      BOOST_TEST(c["limit"].get<double>() == 0.1);
      BOOST_TEST(c["counts_for_exit_status"] == true);
    }
  }
  BOOST_TEST((phi_failing == std::set<std::string>{"k2_crossing"}));
  BOOST_TEST(contains(r.output, "2 I k2"));
  // The sgn law's last line names what fails: the crossing, and theta's switching step
  // 2 I k2 = 2 * 3.0671 * 10 = 61 N m against 2 tau_max = 4 N m (phi's 0.31 fits).
  BOOST_TEST(last_line(r.output) == "FAIL: phi.k2_crossing, theta.switching_authority");
  BOOST_TEST(contains(row_of(r.output, "phi", "zoh_spectral_radius"), "n/a (tanh only)"));
  // With the tanh law the crossing does not apply: neither a failure nor counted.
  r = run("check-gains --gain k_phi2=0.05");
  BOOST_TEST(r.status == 0);
  BOOST_TEST(contains(row_of(r.output, "phi", "k2_crossing"), "n/a (sgn only)"));
  BOOST_TEST(!contains(row_of(r.output, "phi", "k2_crossing"), "fail"));
  BOOST_TEST(!contains(r.output, "phi.k2_crossing:"));  // no failure note for it either
  r = run("check-gains --ts 0.005");
  BOOST_TEST(contains(r.output, "theta.zoh_spectral_radius: linearised euler-designed law on the double integrator under zero-order hold; "
                                "marginal: |lambda| = 1 within rounding"));
}

BOOST_AUTO_TEST_CASE(check_gains_sweep_by_hand) {
  const fs::path d = fresh_dir("sweep");
  fs::create_directories(d);
  Result r = run("check-gains --sweep-ts 0.0011:0.0201:20 --json " + (d / "s.json").string());
  BOOST_TEST(r.status == 1);  // the sweep's verdict, though everything counted holds at 1 ms
  BOOST_TEST(contains(r.output, "\nat the scenario's t_s = 0.001 s: all counted conditions hold\n"));
  const auto j = nlohmann::json::parse(slurp(d / "s.json"));
  auto largest = [&](const std::string& ch, const std::string& id) -> nlohmann::json {
    for (const auto& e : j["sweep_ts"]) {
      if (e["channel"] == ch && e["id"] == id) return e["largest_ts"];
    }
    return "missing";
  };
  // Grid 0.0011, 0.0021, ..., 0.0201 (no point on a boundary, where round-off would decide).
  // t_s lambda_phi < 1 holds up to 0.0091 (100 * 0.0101 > 1); t_s lambda_theta < 1 up to
  // 0.0111 (90 * 0.0111 = 0.999); |1 - 50 t_s| < 1 for z through 0.0201; Theorem 1 never.
  BOOST_TEST(std::abs(largest("phi", "lambda_monotone").get<double>() - 0.0091) < 1e-12);
  BOOST_TEST(std::abs(largest("theta", "lambda_monotone").get<double>() - 0.0111) < 1e-12);
  BOOST_TEST(std::abs(largest("z", "lambda_convergence").get<double>() - 0.0201) < 1e-12);
  BOOST_TEST(largest("z", "k1_theorem").is_null());
  // ZOH radius of phi exceeds 1 between 0.004 and 0.005 s (1.03 at 0.005).
  const double zoh = largest("phi", "zoh_spectral_radius").get<double>();
  BOOST_TEST((zoh >= 0.0011 && zoh <= 0.0041 + 1e-12));
  // Everything counted holds up to phi's ZOH edge 4.76 ms (grid point 0.0041); at 0.0051
  // p(-1) = 2 (0.5 - t_s (k2 + lambda)) < 0 for phi (105), theta (100) and psi (102); the
  // cascades, which hold those loops, follow them.
  const std::string v = last_line(r.output);
  BOOST_TEST(contains(v, "all counted conditions hold for t_s in [0.0011, 0.0041]; first failing beyond, at t_s = 0.0051: "
                         "phi.zoh_spectral_radius, theta.zoh_spectral_radius, psi.zoh_spectral_radius"), v);
  BOOST_TEST(j["sweep_verdict"] == v);
  BOOST_TEST(j["sweep_all_pass"] == false);
  // The exit status is the sweep's: 0 over [1, 4] ms though the scenario's 5 ms fails.
  r = run("check-gains --ts 0.005 --sweep-ts 0.001:0.004:4");
  BOOST_TEST(r.status == 0, r.output);
  BOOST_TEST(contains(r.output, "at the scenario's t_s = 0.005 s: FAIL: phi.zoh_spectral_radius"));
  BOOST_TEST(last_line(r.output) == "all counted conditions hold for t_s in [0.001, 0.004] (the whole sweep)");
  // Failing already at MIN; the sgn-only conditions are n/a in the sweep's table too.
  r = run("check-gains --sweep-ts 0.006:0.008:3");
  BOOST_TEST(r.status == 1);
  BOOST_TEST(contains(last_line(r.output), "FAIL at t_s = MIN = 0.006: phi.zoh_spectral_radius"));
  BOOST_TEST(contains(r.output, "n/a (sgn only)"));
}

BOOST_AUTO_TEST_CASE(check_gains_and_report_bad_input) {
  for (const char* args : {"check-gains --sweep-ts 0.01:0.001:5", "check-gains --sweep-ts abc",
                           "check-gains --sweep-ts 0.001:0.01:1", "check-gains --ts 0", "check-gains --k1-sign maybe",
                           "check-gains --gain lambda_q=1", "report --jobs -1 --out /tmp/vtolverify_test_cli/r",
                           "report --ts -1 --out /tmp/vtolverify_test_cli/r", "report"}) {
    const Result r = run(args);
    BOOST_TEST(r.status == 2, args << " -> " << r.status << ": " << r.output);
    BOOST_TEST(contains(r.output, "error"), args);
  }
}

// ---- figures ---------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(plot_draws_a_simulate_run) {
  const fs::path d = fresh_dir("plot");
  BOOST_TEST(run("simulate --T 15 --ts 0.005 --out " + d.string()).status == 1);  // (84) unstable under the hold at 5 ms
  const Result r = run("plot " + d.string());
  BOOST_TEST(r.status == 0, r.output);
  for (const char* f : {"run_position", "run_attitude", "run_inputs", "run_sliding"}) {
    BOOST_TEST(fs::exists(d / "figures" / (std::string(f) + ".png")), f);
    BOOST_TEST(fs::exists(d / "figures" / (std::string(f) + ".gp")), f);
  }
  BOOST_TEST(fs::exists(d / "figures" / "trajectory.dat"));  // one data file for the four
  BOOST_TEST(fs::exists(d / "figures" / "style.gp"));
  BOOST_TEST(contains(r.output, "trajectory.dat"), r.output);
  BOOST_TEST(run("plot /nonexistent/run").status == 2);
  std::ofstream(d / "trajectory.csv", std::ios::app) << "1,2,oops\n";
  const Result bad = run("plot " + d.string());
  BOOST_TEST(bad.status == 2);
  BOOST_TEST(contains(bad.output, "line"), bad.output);
}

// With gnuplot unavailable the whole report still completes, names the missing figures and
// why, and exits 4. A 5-s flight without the robustness searches and the variant: the grid
// and its figures are the same as at 50 s, and nothing checked here depends on the flight's
// length, the searches or the variant (test_report, test_robustness and test_variants check
// those).
BOOST_AUTO_TEST_CASE(report_without_gnuplot_completes_and_says_so) {
  const fs::path d = fresh_dir("report_nognuplot");
  const Result r = run_env("VTOLVERIFY_GNUPLOT=/nonexistent/gnuplot", "report --T 5 --no-robustness --no-variants --out " + d.string());
  BOOST_TEST(r.status == 4, r.output);
  BOOST_TEST(contains(r.output, "missing"));
  BOOST_TEST(contains(r.output, "gnuplot not found"));
  const std::string md = slurp(d / "report.md");
  BOOST_TEST(contains(md, "Figures not drawn"));
  BOOST_TEST_REQUIRE(fs::exists(d / "report.json"));
  const auto j = nlohmann::json::parse(slurp(d / "report.json"));
  BOOST_TEST(j["variants"].empty());                    // --no-variants
  BOOST_TEST(j["robustness"]["edges"].empty());         // --no-robustness
  BOOST_TEST(fs::exists(d / "figures" / "attitude_paper84.gp"));   // scripts and data are still written
  BOOST_TEST(fs::exists(d / "figures" / "flights_paper84.dat"));  // its data, shared with other figures
  BOOST_TEST(fs::exists(d / "figures" / "style.gp"));
  BOOST_TEST(!fs::exists(d / "figures" / "attitude_paper84.png"));
}

// A campaign as a user runs it: the one command, its files, a replay that reproduces a
// recorded row exactly, and resumption that runs nothing twice.
BOOST_AUTO_TEST_CASE(campaign_runs_replays_and_resumes) {
  const fs::path dir = fresh_dir("campaign");
  fs::create_directories(dir);
  const fs::path cfg = dir / "c.toml";
  std::ofstream(cfg) << "[campaign]\nname = \"cli\"\nsamples = 2\n[axes]\nt_s = [0.005, 0.01]\n"
                        "disturbance = [\"random\"]\njitter = [0.1]\n";
  const fs::path out = dir / "out";
  const Result r = run("campaign --config " + cfg.string() + " --out " + out.string() + " --quiet");
  BOOST_TEST(r.status == 0, r.output);
  for (const char* f : {"runs.csv", "cells.csv", "cells.json", "campaign.md", "campaign.toml"}) {
    BOOST_TEST(fs::exists(out / f), f);
  }
  BOOST_TEST(fs::exists(out / "figures" / "distribution_position_error.png"));
  const Result rp = run("simulate --replay " + out.string() + " --run 3 --out " + (dir / "replay").string());
  BOOST_TEST(rp.status == 0, rp.output);
  BOOST_TEST(contains(rp.output, "reproduces its runs.csv row exactly"), rp.output);
  BOOST_TEST(contains(slurp(dir / "replay" / "summary.json"), "\"matches_recorded_row\": true"));
  BOOST_TEST(r.output.empty(), r.output);  // --quiet: nothing but errors
  const Result again = run("campaign --config " + cfg.string() + " --out " + out.string() + " --no-figures");
  BOOST_TEST(again.status == 0, again.output);
  BOOST_TEST(contains(again.output, "4 runs (4 already recorded, 0 run now"), again.output);
  BOOST_TEST(contains(again.output, "\nwrote " + out.string() +
                                        "/runs.csv, cells.csv, cells.json and campaign.md (no figures: --no-figures)\n"),
             again.output);
  BOOST_TEST(contains(slurp(out / "campaign.md"), "None drawn: the campaign ran with --no-figures."));
  // Replay refuses scenario flags, and a run index out of range.
  BOOST_TEST(run("simulate --replay " + out.string() + " --run 3 --ts 0.002 --out " + (dir / "x").string()).status == 2);
  const Result range = run("simulate --replay " + out.string() + " --run 99 --out " + (dir / "x").string());
  BOOST_TEST(range.status == 2);
  BOOST_TEST(contains(range.output, "runs 0..3"), range.output);
}

BOOST_AUTO_TEST_CASE(bad_campaign_gives_exit_2_naming_the_key) {
  const fs::path dir = fresh_dir("badcampaign");
  fs::create_directories(dir);
  const fs::path cfg = dir / "c.toml";
  std::ofstream(cfg) << "[axes]\ngain_scale = [1.0, \"big\"]\n";
  const Result r = run("campaign --config " + cfg.string() + " --out " + (dir / "out").string());
  BOOST_TEST(r.status == 2);
  BOOST_TEST(contains(r.output, "axes.gain_scale"), r.output);
  BOOST_TEST(contains(r.output, "c.toml:2"), r.output);
  BOOST_TEST(!fs::exists(dir / "out"));
  // A missing campaign file: exit 2 before anything starts (with or without --mpi).
  const Result m = run("campaign --mpi --config " + (dir / "none.toml").string() + " --out " + (dir / "o").string());
  BOOST_TEST(m.status == 2);
}

// --set sets any scenario key: the same flight as a --config file holding the same keys
// (byte for byte), over the file, under the dedicated flags.
BOOST_AUTO_TEST_CASE(set_flag_equals_the_file_and_keeps_its_precedence) {
  const fs::path dir = fresh_dir("set");
  fs::create_directories(dir);
  const fs::path cfg = dir / "s.toml";
  std::ofstream(cfg) << "[plant]\nm = 1.3\n[controller]\ntype = \"dtsmc\"\n[saturation]\nenabled = false\n";
  const std::string common = "simulate --T 1 --ts 0.01 ";
  const Result f = run(common + "--config " + cfg.string() + " --out " + (dir / "file").string());
  const Result s = run(common + "--set plant.m=1.3 --set controller.type=dtsmc --set saturation.enabled=false --out " +
                       (dir / "set").string());
  // The flight's fate is not the point (dtsmc at 10 ms may diverge, exit 1): the same one.
  BOOST_TEST((f.status == 0 || f.status == 1), f.output);
  BOOST_TEST(s.status == f.status, s.output);
  BOOST_TEST(slurp(dir / "file" / "trajectory.csv") == slurp(dir / "set" / "trajectory.csv"));
  const auto j = nlohmann::json::parse(slurp(dir / "set" / "summary.json"));
  BOOST_TEST(j["config"]["plant"]["m"] == 1.3);
  BOOST_TEST(j["config"]["controller"]["type"] == "dtsmc");
  // Over --config, under --ts: plant.m from --set, t_s from --ts.
  const Result p = run("simulate --T 1 --config " + cfg.string() + " --set plant.m=1.1 --set simulation.t_s=0.02 --ts 0.01 --out " +
                       (dir / "prec").string());
  BOOST_TEST((p.status == 0 || p.status == 1), p.output);
  const auto jp = nlohmann::json::parse(slurp(dir / "prec" / "summary.json"));
  BOOST_TEST(jp["config"]["plant"]["m"] == 1.1);
  BOOST_TEST(jp["config"]["simulation"]["t_s"] == 0.01);
  // A bad pair: exit 2, the reader's message, nothing written.
  const Result bad = run("simulate --set plant.mass=2 --out " + (dir / "bad").string());
  BOOST_TEST(bad.status == 2);
  BOOST_TEST(contains(bad.output, "vtolverify: error: --set: unknown key 'plant.mass'; valid keys of [plant]: I_x, I_y, I_z, g, m\n"),
             bad.output);
  BOOST_TEST(!fs::exists(dir / "bad"));
  for (const char* cmd : {"check-gains", "certify --out x", "tune --out x", "report --out x"}) {
    const Result r = run(std::string(cmd) + " --set plant.m=-1");
    BOOST_TEST(r.status == 2, cmd << ": " << r.output);
    BOOST_TEST(contains(r.output, "invalid value for 'plant.m' (set at --set): must be > 0 kg, got -1"), cmd << ": " << r.output);
  }
}

// A mistyped subcommand or flag gets the closest name; a word far from every name none.
BOOST_AUTO_TEST_CASE(mistyped_names_get_a_suggestion) {
  const Result sub = run("simulte --out x");
  BOOST_TEST(sub.status == 2);
  BOOST_TEST(contains(sub.output, "\nvtolverify: 'simulte' is not a subcommand; did you mean 'simulate'?\n"), sub.output);
  const Result chk = run("chek-gains");
  BOOST_TEST(contains(chk.output, "did you mean 'check-gains'?"), chk.output);
  const fs::path d = fresh_dir("typo");
  const Result flag = run("simulate --tss 0.01 --out " + d.string());
  BOOST_TEST(flag.status == 2);
  BOOST_TEST(contains(flag.output, "\nvtolverify: '--tss' is not a flag of simulate; did you mean '--ts'?\n"), flag.output);
  BOOST_TEST(!fs::exists(d));
  const Result cmp = run("campaign --config c.toml --out o --no-figure");
  BOOST_TEST(contains(cmp.output, "'--no-figure' is not a flag of campaign; did you mean '--no-figures'?"), cmp.output);
  const Result far = run("xyzzy");
  BOOST_TEST(far.status == 2);
  BOOST_TEST(!contains(far.output, "did you mean"), far.output);
}

// A number with a unit: the flag, its unit, and the number to write, word for word.
BOOST_AUTO_TEST_CASE(values_with_units_are_refused_naming_the_unit) {
  struct Case { std::string args, message; };
  const Case cases[] = {
      {"--ts 4ms", "vtolverify: error: --ts: '4ms' is not a number; t_s is in seconds: write 0.004\n"},
      {"--T 10s", "vtolverify: error: --T: '10s' is not a number; T is in seconds: write 10\n"},
      {"--T 2min", "vtolverify: error: --T: '2min' is not a number; T is in seconds: write 120\n"},
      {"--ts 250us", "vtolverify: error: --ts: '250us' is not a number; t_s is in seconds: write 0.00025\n"},
      {"--ts 4kg", "vtolverify: error: --ts: '4kg' is not a number; t_s is in seconds: write a plain number\n"},
      {"--rtol 1e-6x", "vtolverify: error: --rtol: '1e-6x' is not a number; the relative tolerance rtol has no unit: "
                       "write a plain number\n"},
      {"--atol 1e-9m", "vtolverify: error: --atol: '1e-9m' is not a number; atol is in the state's units (m, rad, m/s, "
                       "rad/s): write a plain number\n"},
  };
  for (const Case& c : cases) {
    const fs::path d = fresh_dir("unit");
    const Result r = run("simulate " + c.args + " --out " + d.string());
    BOOST_TEST(r.status == 2, c.args);
    BOOST_TEST(contains(r.output, c.message), c.args << " -> " << r.output);
    BOOST_TEST(!fs::exists(d));
  }
  const Result of = run("certify --T 50s --out x");
  BOOST_TEST(contains(of.output, "--T: '50s' is not a number; T is in seconds: write 50\n"), of.output);
  // A sample time of a second or more is taken as given, with a note naming milliseconds;
  // below a second there is none.
  const Result seven = run("check-gains --ts 7");
  BOOST_TEST(contains(seven.output, "vtolverify: note: t_s = 7 s (--ts): sample times are in seconds; 7 ms would be "
                                    "--ts 0.007\n"), seven.output);
  BOOST_TEST(!contains(run("check-gains --ts 0.999").output, "note: t_s"));
}

// --jobs: 0 is all cores, a negative count is refused by every command that has it.
BOOST_AUTO_TEST_CASE(negative_jobs_are_refused_everywhere) {
  const fs::path dir = fresh_dir("jobs");
  fs::create_directories(dir);
  const fs::path cfg = dir / "c.toml";
  std::ofstream(cfg) << "[campaign]\nname = \"j\"\n";
  for (const std::string& cmd : {"certify --out " + (dir / "a").string(), "report --out " + (dir / "b").string(),
                                "campaign --config " + cfg.string() + " --out " + (dir / "c").string()}) {
    const Result r = run(cmd + " --jobs -2");
    BOOST_TEST(r.status == 2, cmd);
    BOOST_TEST(contains(r.output, "vtolverify: error: --jobs: must be >= 0 (0: all cores), got -2\n"), cmd << ": " << r.output);
  }
  BOOST_TEST(!fs::exists(dir / "a"));
  BOOST_TEST(!fs::exists(dir / "b"));
  BOOST_TEST(!fs::exists(dir / "c"));
}

// Heat maps only over pairs with at least 6 cells; campaign.md names the pairs left out.
BOOST_AUTO_TEST_CASE(campaign_draws_only_legible_heat_maps) {
  const fs::path dir = fresh_dir("heat");
  fs::create_directories(dir);
  std::ofstream(dir / "s.toml") << "[simulation]\nT = 0.5\n";
  std::ofstream(dir / "c.toml") << "[campaign]\nname = \"heat\"\nscenario = \"s.toml\"\nreference_check = false\n"
                                   "[axes]\nt_s = [0.005, 0.01]\ngains = [\"paper84\", \"paper86\"]\n"
                                   "gain_scale = [0.5, 1.0, 1.5]\n";
  const fs::path out = dir / "out";
  const Result r = run("campaign --quiet --config " + (dir / "c.toml").string() + " --out " + out.string());
  BOOST_TEST((r.status == 0 || r.status == 4), r.output);  // 4: gnuplot missing, the figures named
  const std::string md = slurp(out / "campaign.md");
  // t_s x gains is 2 x 2: left out; t_s x gain_scale and gains x gain_scale are 2 x 3: drawn.
  BOOST_TEST(contains(md, "\n## Heat maps not drawn\n\nA heat map needs at least 6 cells (fewer say no more than the cells "
                          "table above); not drawn over: t_s x gains (2 x 2 values).\n"), md);
  BOOST_TEST(!contains(md, "figures/heat_t_s_gains_"), md);
  BOOST_TEST(contains(md, "figures/heat_t_s_gain_scale_paper84_success.png"), md);
  BOOST_TEST(contains(md, "figures/heat_gains_gain_scale_0_005_success.png"), md);
}
