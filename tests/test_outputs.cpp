// simulate's verdict and sliding bands in summary.json, plot's band shading, and the
// manifests that remove a command's stale outputs: run as a user would, and the manifest
// functions of io/files.hpp directly.
#define BOOST_TEST_MODULE outputs
#include <boost/test/unit_test.hpp>

#include "test_util.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <vector>

#include <nlohmann/json.hpp>

#include "vtolverify/io/files.hpp"

namespace fs = std::filesystem;

namespace {

using Result = vtol::test::ShellResult;  // stdout and stderr together

Result run(const std::string& args) { return vtol::test::run_shell(std::string(VTOLVERIFY_EXE) + " " + args + " 2>&1"); }

fs::path fresh_dir(const std::string& name) { return vtol::test::scratch_dir("outputs", name, false); }

using vtol::test::slurp;

bool contains(const std::string& hay, const std::string& needle) { return hay.find(needle) != std::string::npos; }

bool has_warning(const nlohmann::json& j, const std::string& code) {
  for (const auto& w : j["warnings"]) {
    if (w["code"] == code) return true;
  }
  return false;
}

// The S columns of trajectory.csv (S_z, S_phi, S_theta, S_psi), read by header name.
std::array<std::vector<double>, 4> sliding_columns(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::stringstream hs(line);
    for (std::string n; std::getline(hs, n, ',');) names.push_back(n);
  }
  const char* wanted[4] = {"S_z [m/s]", "S_phi [rad/s]", "S_theta [rad/s]", "S_psi [rad/s]"};
  std::array<std::size_t, 4> col{};
  for (int c = 0; c < 4; ++c) {
    col[c] = static_cast<std::size_t>(std::find(names.begin(), names.end(), wanted[c]) - names.begin());
    BOOST_TEST_REQUIRE(col[c] < names.size());
  }
  std::array<std::vector<double>, 4> S;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) v.push_back(std::stod(cell));
    for (int c = 0; c < 4; ++c) S[c].push_back(v[col[c]]);
  }
  return S;
}

}  // namespace

// The sgn law's band has a closed form (Gao, Bartoszewicz; qsm.hpp): for -1 < k1 < 1 and
// k2 >= d, b = t_s (k2 + d) / (1 + min(k1, 0)). By hand for (84) at t_s = 1 ms with the
// paper's disturbance bounds d = (0.1, 0.1, 0.12, 0.06):
//   z:     1e-3 (1 + 0.1)  / (1 - 1e-5) = 1.100011e-3 m/s
//   phi:   1e-3 (5 + 0.1)  / 0.5        = 1.02e-2 rad/s
//   theta: 1e-3 (10 + 0.12) / 0.5       = 2.024e-2 rad/s
//   psi:   1e-3 (7 + 0.06) / 0.5        = 1.412e-2 rad/s
// max |S| after reaching and the inside fraction are recomputed here from trajectory.csv's
// S columns (the first sample with |S| <= b, then every later sample).
BOOST_AUTO_TEST_CASE(summary_bands_match_the_closed_form_and_the_trajectory) {
  const fs::path d = fresh_dir("bands");
  // The sgn law's switching step exceeds the torque range (errata E22): its gains are not
  // admissible, so the verdict is failed (exit 1); the summary and the flight are written.
  const Result r = run("simulate --controller dtsmc --T 2 --ts 0.001 --out " + d.string());
  BOOST_TEST_REQUIRE(r.status == 1, r.output);
  const auto j = nlohmann::json::parse(slurp(d / "summary.json"));
  const char* names[4] = {"z", "phi", "theta", "psi"};
  const double by_hand[4] = {1.1e-3 / (1.0 - 1e-5), 1.02e-2, 2.024e-2, 1.412e-2};
  const auto S = sliding_columns(d / "trajectory.csv");
  for (int c = 0; c < 4; ++c) {
    const auto& b = j["sliding_bands"][names[c]];
    BOOST_TEST_REQUIRE(b["band"].is_number(), names[c]);
    // 1e-12 relative: a closed form evaluated in double against the code's, a few roundings.
    BOOST_TEST(b["band"].get<double>() == by_hand[c], boost::test_tools::tolerance(1e-12));
    const double band = b["band"].get<double>();
    std::size_t k0 = 0;
    while (k0 < S[c].size() && !(std::abs(S[c][k0]) <= band)) ++k0;
    if (k0 == S[c].size()) {
      BOOST_TEST(b["reaching_step"].is_null(), names[c]);
      continue;
    }
    double mx = 0.0;
    long inside = 0;
    for (std::size_t k = k0; k < S[c].size(); ++k) {
      mx = std::max(mx, std::abs(S[c][k]));
      inside += std::abs(S[c][k]) <= band ? 1 : 0;
    }
    const double frac = static_cast<double>(inside) / static_cast<double>(S[c].size() - k0);
    BOOST_TEST(b["reaching_step"].get<long>() == static_cast<long>(k0), names[c]);
    // The CSV holds S in shortest round-trip form: the same doubles, exactly.
    BOOST_TEST(b["max_abs_S_after_reaching"].get<double>() == mx, names[c]);
    BOOST_TEST(b["inside_fraction_after_reaching"].get<double>() == frac, names[c]);
    BOOST_TEST(b["band_holds"].get<bool>() == (inside == static_cast<long>(S[c].size() - k0)), names[c]);
  }
  BOOST_TEST(contains(j["sliding_bands_units"].get<std::string>(), "m/s for z"));
}

// --ts 4 meant as milliseconds: 13 samples over 50 s. The integration completes (status ok)
// but the altitude error is hundreds of metres against a 10-m mission: the verdict is
// failed, the exit status 1, and the inadmissible gains and the coarse sample time are named.
BOOST_AUTO_TEST_CASE(seconds_for_milliseconds_fails_the_verdict) {
  const fs::path d = fresh_dir("ts4");
  const Result r = run("simulate --ts 4 --out " + d.string());
  BOOST_TEST(r.status == 1, r.output);
  const auto j = nlohmann::json::parse(slurp(d / "summary.json"));
  BOOST_TEST(j["verdict"] == "failed");
  BOOST_TEST(has_warning(j, "tracking_error"));
  BOOST_TEST(has_warning(j, "gains_inadmissible"));
  BOOST_TEST(has_warning(j, "sample_time_coarse"));
  BOOST_TEST(contains(r.output, "verdict: failed"));
  BOOST_TEST(j["integrator"] == "cvode");
}

// The paper's flight at 1 ms tracks and its gains are admissible under ZOH: no tracking or
// admissibility entry. t_s = 12 ms keeps the flight tracking (the reference moves 10 m in z),
// but (84)'s attitude loops are unstable under the hold there: failed, exit 1, whatever the
// torque limits make of the flight. 50 samples at 1 ms (T = 0.05 s) are fewer than 100: a
// warning alone, exit 0. The inputs' saturation and chattering are in the summary.
BOOST_AUTO_TEST_CASE(a_tracking_flight_with_a_coarse_sample_time_warns) {
  const fs::path d = fresh_dir("paper");
  const Result r = run("simulate --T 5 --out " + d.string());
  BOOST_TEST(r.status == 0, r.output);
  const auto j = nlohmann::json::parse(slurp(d / "summary.json"));
  BOOST_TEST(!has_warning(j, "tracking_error"));
  BOOST_TEST(!has_warning(j, "sample_time_coarse"));
  BOOST_TEST(j["verdict"] != "failed");
  for (const char* in : {"u_t", "tau_phi", "tau_theta", "tau_psi"}) {
    const double sat = j["inputs"][in]["saturation_fraction"].get<double>();
    const double flip = j["inputs"][in]["sign_flip_rate"].get<double>();
    BOOST_TEST((sat >= 0.0 && sat <= 1.0 && flip >= 0.0 && flip <= 1.0), in);
  }
  const fs::path u = fresh_dir("unstable");
  const Result ru = run("simulate --T 5 --ts 0.012 --out " + u.string());
  BOOST_TEST(ru.status == 1, ru.output);
  const auto ju = nlohmann::json::parse(slurp(u / "summary.json"));
  BOOST_TEST(ju["verdict"] == "failed");
  BOOST_TEST(has_warning(ju, "gains_inadmissible"));
  BOOST_TEST(!has_warning(ju, "tracking_error"));
  BOOST_TEST(fs::exists(u / "trajectory.csv"));  // the flight is kept
  const fs::path w = fresh_dir("coarse");
  const Result rw = run("simulate --T 0.05 --out " + w.string());
  BOOST_TEST(rw.status == 0, rw.output);
  const auto jw = nlohmann::json::parse(slurp(w / "summary.json"));
  BOOST_TEST(jw["verdict"] == "warning");
  BOOST_TEST(has_warning(jw, "sample_time_coarse"));
  BOOST_TEST(!has_warning(jw, "tracking_error"));
}

// plot's run_sliding script shades +-b per channel from summary.json and labels S by the
// paper's symbols in UTF-8.
BOOST_AUTO_TEST_CASE(plot_shades_the_band_and_names_the_symbols) {
  const fs::path d = fresh_dir("plot");
  BOOST_TEST_REQUIRE(run("simulate --T 1 --ts 0.001 --out " + d.string()).status == 0);
  const Result r = run("plot " + d.string());
  BOOST_TEST((r.status == 0 || r.status == 4), r.output);  // 4: gnuplot missing, the script is still written
  const std::string gp = slurp(d / "figures" / "run_sliding.gp");
  const auto j = nlohmann::json::parse(slurp(d / "summary.json"));
  BOOST_TEST(contains(gp, "filledcurves"));
  BOOST_TEST(contains(gp, "b_z = " + vtol::format_double(j["sliding_bands"]["z"]["band"].get<double>())));
  BOOST_TEST(contains(gp, "b_psi = " + vtol::format_double(j["sliding_bands"]["psi"]["band"].get<double>())));
  for (const char* s : {"S_z", "S_φ", "S_θ", "S_ψ"}) BOOST_TEST(contains(gp, s), s);
  BOOST_TEST(contains(gp, "set encoding utf8"));
  if (r.status == 0) BOOST_TEST(fs::exists(d / "figures" / "run_sliding.png"));
}

// A 2-s flight drawn, then a 1-s flight into the same directory: the figures of the first
// (plot's manifest) go, the new trajectory stays, a file no manifest lists stays.
BOOST_AUTO_TEST_CASE(a_new_simulate_removes_the_stale_figures_only) {
  const fs::path d = fresh_dir("stale");
  BOOST_TEST_REQUIRE(run("simulate --T 2 --ts 0.001 --out " + d.string()).status == 0);
  const Result p = run("plot " + d.string());
  BOOST_TEST_REQUIRE((p.status == 0 || p.status == 4), p.output);
  BOOST_TEST_REQUIRE(fs::exists(d / "figures" / "run_sliding.gp"));
  BOOST_TEST_REQUIRE(fs::exists(d / ".vtolverify-plot.files"));
  {
    std::ofstream(d / "notes.txt") << "mine\n";
    std::ofstream(d / "figures" / "mine.gp") << "# mine\n";
  }
  const Result r = run("simulate --T 1 --ts 0.001 --out " + d.string());
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(!fs::exists(d / "figures" / "run_sliding.gp"));
  BOOST_TEST(!fs::exists(d / "figures" / "trajectory.dat"));
  BOOST_TEST(!fs::exists(d / ".vtolverify-plot.files"));
  BOOST_TEST(fs::exists(d / "figures" / "mine.gp"));  // not in a manifest: kept, and so is figures/
  BOOST_TEST(fs::exists(d / "notes.txt"));
  BOOST_TEST(fs::exists(d / "trajectory.csv"));
  BOOST_TEST(fs::exists(d / "summary.json"));
  const auto j = nlohmann::json::parse(slurp(d / "summary.json"));
  BOOST_TEST(j["samples_planned"].get<long>() == 1000);
  BOOST_TEST(slurp(d / ".vtolverify-simulate.files") == "summary.json\ntrajectory.csv\n");
}

// commit_manifest directly: a file of the previous manifest not written now goes (and its
// emptied directory), a written one stays, as do a file no manifest lists, an `extra`, and
// the entries that would leave OUT.
BOOST_AUTO_TEST_CASE(commit_manifest_removes_only_stale_manifest_entries) {
  const fs::path root = fresh_dir("manifest");
  const fs::path d = root / "out";
  fs::create_directories(d / "sub");
  auto touch = [](const fs::path& p) { std::ofstream(p) << "x\n"; };
  for (const char* f : {"a.txt", "b.txt", "kept.csv", "sub/c.txt"}) touch(d / f);
  touch(root / "outside.txt");
  fs::create_directories(root / "elsewhere");
  touch(root / "elsewhere" / "f.txt");
  fs::create_directory_symlink(root / "elsewhere", d / "link");  // a directory inside OUT leading out of it
  vtol::write_file_atomic(vtol::manifest_path(d, "cmd"), "a.txt\nsub/c.txt\nkept.csv\n../outside.txt\nlink/f.txt\n" +
                                                             root.string() + "/outside.txt\n");
  vtol::start_output_record();
  vtol::write_file_atomic(d / "a.txt", "new\n");
  const std::vector<std::string> removed = vtol::commit_manifest(d, "cmd", {"kept.csv"});
  BOOST_TEST(removed == std::vector<std::string>{"sub/c.txt"});
  BOOST_TEST(!fs::exists(d / "sub"));  // emptied
  BOOST_TEST(fs::exists(d / "a.txt"));
  BOOST_TEST(fs::exists(d / "b.txt"));
  BOOST_TEST(fs::exists(d / "kept.csv"));
  BOOST_TEST(fs::exists(root / "outside.txt"));
  BOOST_TEST(fs::exists(root / "elsewhere" / "f.txt"));
  BOOST_TEST(slurp(vtol::manifest_path(d, "cmd")) == "a.txt\nkept.csv\n");
}
