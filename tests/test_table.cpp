// The table disturbance: its CSV file read and written bit for bit, the scenario keys that
// select it, the simulator replaying it on both plants, and every bad input refused with
// the file and line named.
#define BOOST_TEST_MODULE table
#include <boost/test/unit_test.hpp>

#include "test_util.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "vtolverify/model/disturbance_table.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/sim/simulator.hpp"

using namespace vtol;
namespace fs = std::filesystem;

namespace {

const char* const kHeader = "k,t,delta_z,delta_phi,delta_theta,delta_psi\n";

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / "vtolverify_test_table";
  fs::create_directories(d);
  return d;
}

fs::path write_temp(const std::string& name, const std::string& text) {
  const fs::path p = temp_dir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

bool contains(const std::string& hay, const std::string& needle) { return hay.find(needle) != std::string::npos; }

// The paper's disturbances with every channel of kind table: bounds d = 0.1, 0.1, 0.12, 0.06.
Disturbance table_bounds() {
  Disturbance d = Disturbance::paper();
  for (ChannelDisturbance& c : d.ch) c.kind = DistKind::table;
  return d;
}

// The message of read_disturbance_table on `text` at t_s = 1 ms ("" when it reads).
std::string read_error(const std::string& text) {
  const fs::path p = write_temp("bad.csv", text);
  try {
    (void)read_disturbance_table(p.string(), 0.001, table_bounds());
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

// The message of loading and validating scenario `toml` (written beside the tables).
std::string scenario_error(const std::string& toml) {
  const fs::path p = write_temp("bad.toml", toml);
  try {
    KeyOrigins o;
    validate(load_scenario(p.string(), Scenario{}, o), o);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

// A short flight: T = 2 s at t_s = 10 ms (200 samples).
Scenario short_flight(PlantKind plant, IntegratorKind integrator) {
  Scenario s;
  s.sim.t_s = 0.01;
  s.sim.T = 2.0;
  s.sim.plant = plant;
  s.sim.integrator = integrator;
  return s;
}

}  // namespace

// Random doubles of every exponent (their bit patterns drawn at random, the non-finite
// ones skipped), zeros of both signs and the extremes survive write -> read bit for bit.
BOOST_AUTO_TEST_CASE(round_trip_is_bit_exact) {
  std::mt19937_64 gen(20261217);
  DisturbanceTable t;
  t.t_s = 0.0037;
  t.rows.push_back({0.0, -0.0, std::numeric_limits<double>::max(), -std::numeric_limits<double>::denorm_min()});
  t.rows.push_back({std::numeric_limits<double>::min(), 0.1, -0.12, 1.0 / 3.0});
  while (t.rows.size() < 2000) {
    std::array<double, 4> r{};
    for (double& v : r) {
      do {
        v = std::bit_cast<double>(gen());
      } while (!std::isfinite(v));
    }
    t.rows.push_back(r);
  }
  const fs::path p = temp_dir() / "round_trip.csv";
  write_disturbance_table(p.string(), t);
  Disturbance unbounded = Disturbance::paper();  // no channel of kind table: no bound applies
  const DisturbanceTable back = read_disturbance_table(p.string(), t.t_s, unbounded);
  BOOST_TEST_REQUIRE(back.rows.size() == t.rows.size());
  std::size_t differing = 0;
  for (std::size_t k = 0; k < t.rows.size(); ++k) {
    for (int c = 0; c < 4; ++c) {
      differing += std::bit_cast<std::uint64_t>(back.rows[k][c]) != std::bit_cast<std::uint64_t>(t.rows[k][c]);
    }
  }
  BOOST_TEST(differing == 0u);
  BOOST_TEST(back.t_s == t.t_s);
  BOOST_TEST(back.source == p.string());
  // The file is the documented format: header, then "k,k t_s,..." (row 1: t = 0.0037).
  const std::string text = vtol::test::slurp(p);
  BOOST_TEST(text.rfind(kHeader, 0) == 0u);
  BOOST_TEST(contains(text, "\n1,0.0037000000000000002,"), text.substr(0, 200));
  // A non-finite value is refused before anything is written.
  DisturbanceTable bad = t;
  bad.rows[5][2] = std::nan("");
  const fs::path q = temp_dir() / "never.csv";
  fs::remove(q);
  BOOST_CHECK_THROW(write_disturbance_table(q.string(), bad), std::runtime_error);
  BOOST_TEST(!fs::exists(q));
}

// A table holding d on every row is, step for step, the constant disturbance d: the same
// doubles reach the plant by another path (file, scenario, the simulator's per-sample
// assignment), so the trajectories must agree exactly, on the Euler plant and on the
// hybrid one with CVODE and with ARKODE.
BOOST_AUTO_TEST_CASE(constant_table_flies_as_the_constant_kind) {
  const std::array<double, 4> d = {0.1, -0.1, 0.12, 0.06};
  DisturbanceTable t;
  t.t_s = 0.01;
  t.rows.assign(200, d);
  const fs::path csv = temp_dir() / "constant.csv";
  write_disturbance_table(csv.string(), t);
  const std::pair<PlantKind, IntegratorKind> cases[] = {{PlantKind::euler, IntegratorKind::cvode},
                                                        {PlantKind::hybrid, IntegratorKind::cvode},
                                                        {PlantKind::hybrid, IntegratorKind::arkode}};
  for (const auto& [plant, integrator] : cases) {
    Scenario constant = short_flight(plant, integrator);
    for (int c = 0; c < kChannelCount; ++c) constant.disturbance.ch[c] = {DistKind::constant, d[c], 1.0};
    std::string toml = std::string("[simulation]\nt_s = 0.01\nT = 2.0\nplant = \"") + to_string(plant) +
                       "\"\nintegrator = \"" + to_string(integrator) + "\"\n[disturbance]\ntable = \"constant.csv\"\n";
    for (int c = 0; c < kChannelCount; ++c) {
      toml += std::string("[disturbance.") + kChannelNames[c] + "]\nkind = \"table\"\namplitude = " +
              std::to_string(std::abs(d[c])) + "\n";
    }
    KeyOrigins o;
    const Scenario table = load_scenario(write_temp("constant.toml", toml).string(), Scenario{}, o);
    validate(table, o);
    BOOST_TEST_REQUIRE(table.disturbance.table != nullptr);
    const Trajectory a = simulate(constant), b = simulate(table);
    BOOST_TEST_REQUIRE(a.status == RunStatus::ok);
    BOOST_TEST_REQUIRE(b.status == RunStatus::ok);
    BOOST_TEST_REQUIRE(a.samples.size() == b.samples.size());
    std::size_t differing = 0;
    for (std::size_t k = 0; k < a.samples.size(); ++k) {
      differing += a.samples[k].X != b.samples[k].X;
      differing += a.samples[k].delta != b.samples[k].delta;
      for (int c = 0; c < kChannelCount; ++c) differing += a.samples[k].ctrl.S[c] != b.samples[k].ctrl.S[c];
    }
    BOOST_TEST(differing == 0u, to_string(plant) << "/" << to_string(integrator));
    BOOST_TEST((a.final_state == b.final_state));
    // And the comparison sees a change: the same table with one row altered moves the flight.
    auto changed = std::make_shared<DisturbanceTable>(*table.disturbance.table);
    changed->rows[100][kChZ] = -0.1;
    Scenario c = table;
    c.disturbance.table = changed;
    BOOST_TEST((simulate(c).final_state != b.final_state));
  }
}

// Each sample logs its own row, and after the last row the disturbance is 0 (ARKODE).
BOOST_AUTO_TEST_CASE(each_sample_holds_its_row_then_zero) {
  Scenario s = short_flight(PlantKind::hybrid, IntegratorKind::arkode);
  s.disturbance = table_bounds();
  auto t = std::make_shared<DisturbanceTable>();
  t->t_s = s.sim.t_s;
  for (int k = 0; k < 150; ++k) {
    const double f = std::sin(0.37 * k);  // in [-1, 1]
    t->rows.push_back({0.1 * f, -0.1 * f, 0.12 * f * f, 0.06 * (k % 2 ? 1.0 : -1.0)});
  }
  s.disturbance.table = t;
  validate(s, KeyOrigins{});
  const Trajectory traj = simulate(s);
  BOOST_TEST_REQUIRE(traj.status == RunStatus::ok);
  BOOST_TEST_REQUIRE(traj.samples.size() == 200u);
  std::size_t differing = 0;
  for (std::size_t k = 0; k < traj.samples.size(); ++k) {
    for (int c = 0; c < kChannelCount; ++c) {
      const double expected = k < t->rows.size() ? t->rows[k][c] : 0.0;
      differing += traj.samples[k].delta[c] != expected;
    }
  }
  BOOST_TEST(differing == 0u);
}

// The Euler plant with the consistent feed-forward obeys the reaching law (36) exactly
// (controller.hpp): S_z(k+1) = k_z1 S_z(k) - t_s k_z2 tanh(S_z(k)) + t_s delta_z(k). With
// delta_z = +d, -d, +d, ... from a table and the flight starting at rest on the reference
// (S_z(0) = 0), the S_z sequence is that scalar map's, computed here by hand.
BOOST_AUTO_TEST_CASE(alternating_table_follows_the_reaching_law_on_euler) {
  Scenario s = short_flight(PlantKind::euler, IntegratorKind::cvode);
  s.controller.feedforward = Feedforward::consistent;  // gains (84): k_z1 = -1e-5, k_z2 = 1
  s.disturbance = Disturbance::paper();
  for (int c = 0; c < kChannelCount; ++c) s.disturbance.ch[c] = {DistKind::none, 0.0, 1.0};
  const double d = 0.1, t_s = s.sim.t_s;  // m/s^2, s
  s.disturbance.ch[kChZ] = {DistKind::table, d, 1.0};
  auto t = std::make_shared<DisturbanceTable>();
  t->t_s = t_s;
  for (int k = 0; k < 200; ++k) t->rows.push_back({k % 2 ? -d : d, 0.0, 0.0, 0.0});
  s.disturbance.table = t;
  validate(s, KeyOrigins{});
  const Trajectory traj = simulate(s);
  BOOST_TEST_REQUIRE(traj.status == RunStatus::ok);

  const double k1 = s.controller.gains.k1[kChZ], k2 = s.controller.gains.k2[kChZ];
  // The first two by hand: S(1) = t_s d = 1e-3, S(2) = k1 S(1) - t_s k2 tanh(S(1)) - t_s d.
  const double S1 = t_s * d;
  const double S2 = k1 * S1 - t_s * k2 * std::tanh(S1) - t_s * d;
  BOOST_TEST(S1 == 1e-3, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(S2 == -1e-8 - 0.01 * std::tanh(1e-3) - 1e-3, boost::test_tools::tolerance(1e-12));
  // Tolerance: the controller forms S_z from z, z_dot and the reference (|z| < 2e-2 m,
  // |z_dot| < 5e-2 m/s over the first 0.4 s), each rounded to ~1e-17 relative, and the
  // thrust cancels g = 9.81 m/s^2 to about 2e-15 m/s^2, i.e. t_s * 2e-15 = 2e-17 m/s of S
  // per sample; the map contracts (|k1| + t_s k2 < 1), so the errors stay near 1e-16.
  // 1e-14 m/s is 1e-11 of |S| ~ 1e-3 and far below a one-sample change of delta (t_s d = 1e-3).
  double S = 0.0, worst = 0.0;
  BOOST_TEST(std::abs(traj.samples[0].ctrl.S[kChZ]) <= 1e-14);
  for (std::size_t k = 1; k <= 40; ++k) {
    S = k1 * S - t_s * k2 * std::tanh(S) + t_s * t->rows[k - 1][kChZ];  // (36)
    if (k == 1) BOOST_TEST(S == S1);
    if (k == 2) BOOST_TEST(S == S2);
    BOOST_TEST(std::abs(traj.samples[k].ctrl.S[kChZ] - S) <= 1e-14, "k = " << k << ": S_z " << traj.samples[k].ctrl.S[kChZ]
                                                                            << " against " << S);
    worst = std::max(worst, std::abs(traj.samples[k].ctrl.S[kChZ] - S));
  }
  BOOST_TEST_MESSAGE("S_z against the reaching law over 40 samples: largest difference " << worst << " m/s");
}

// --- bad input: each names the file and the line ---

BOOST_AUTO_TEST_CASE(a_good_file_reads) {
  const std::string e = read_error(std::string(kHeader) + "0,0,0.1,-0.1,0.12,-0.06\r\n1,0.001,0,0,0,+0.06");
  BOOST_TEST(e.empty(), e);  // CRLF, no final newline and a leading + are accepted
}

BOOST_AUTO_TEST_CASE(bad_header) {
  const std::string e = read_error("k,t,dz,dphi,dtheta,dpsi\n0,0,0,0,0,0\n");
  BOOST_TEST(contains(e, "bad.csv:1: the header must be exactly"), e);
  BOOST_TEST(contains(e, "found 'k,t,dz"), e);
}

BOOST_AUTO_TEST_CASE(a_gap_or_a_repeat_in_k) {
  const std::string gap = read_error(std::string(kHeader) + "0,0,0,0,0,0\n2,0.002,0,0,0,0\n");
  BOOST_TEST(contains(gap, "bad.csv:3: k is 2, expected 1"), gap);
  const std::string repeat = read_error(std::string(kHeader) + "0,0,0,0,0,0\n1,0.001,0,0,0,0\n1,0.001,0,0,0,0\n");
  BOOST_TEST(contains(repeat, "bad.csv:4: k is 1, expected 2"), repeat);
  const std::string not_int = read_error(std::string(kHeader) + "0.0,0,0,0,0,0\n");
  BOOST_TEST(contains(not_int, "bad.csv:2: column 1 (k) is '0.0', not a sample index"), not_int);
}

BOOST_AUTO_TEST_CASE(a_t_off_its_sample) {
  // 1e-9 t_s = 1e-12 s is allowed; 1e-8 s is not.
  BOOST_TEST(read_error(std::string(kHeader) + "0,0,0,0,0,0\n1,0.0010000000005,0,0,0,0\n").empty());
  const std::string e = read_error(std::string(kHeader) + "0,0,0,0,0,0\n1,0.00100001,0,0,0,0\n");
  BOOST_TEST(contains(e, "bad.csv:3: t is 0.00100001 s, expected k t_s = 0.001 s"), e);
}

BOOST_AUTO_TEST_CASE(nan_inf_empty_and_garbage) {
  const std::string nan = read_error(std::string(kHeader) + "0,0,nan,0,0,0\n");
  BOOST_TEST(contains(nan, "bad.csv:2: column 3 (delta_z) is 'nan', not a finite number"), nan);
  const std::string inf = read_error(std::string(kHeader) + "0,0,0,0,0,0\n1,0.001,0,-inf,0,0\n");
  BOOST_TEST(contains(inf, "bad.csv:3: column 4 (delta_phi) is '-inf', not a finite number"), inf);
  const std::string empty = read_error(std::string(kHeader) + "0,0,0,0,,0\n");
  BOOST_TEST(contains(empty, "bad.csv:2: column 5 (delta_theta) is empty"), empty);
  const std::string garbage = read_error(std::string(kHeader) + "0,0,0,0,0,0.01x\n");
  BOOST_TEST(contains(garbage, "bad.csv:2: column 6 (delta_psi) is '0.01x', not a number"), garbage);
  const std::string space = read_error(std::string(kHeader) + "0,0, 0,0,0,0\n");
  BOOST_TEST(contains(space, "bad.csv:2: column 3 (delta_z) is ' 0', not a number"), space);
  const std::string huge = read_error(std::string(kHeader) + "0,0,1e400,0,0,0\n");
  BOOST_TEST(contains(huge, "bad.csv:2: column 3 (delta_z) is '1e400', outside the range"), huge);
  const std::string blank = read_error(std::string(kHeader) + "0,0,0,0,0,0\n\n1,0.001,0,0,0,0\n");
  BOOST_TEST(contains(blank, "bad.csv:3: empty line"), blank);
}

BOOST_AUTO_TEST_CASE(a_value_beyond_d) {
  // d_theta = 0.12 rad/s^2: 0.12 itself is allowed (|delta| <= d), the next double is not.
  BOOST_TEST(read_error(std::string(kHeader) + "0,0,-0.1,0.1,-0.12,0.06\n").empty());
  const std::string e = read_error(std::string(kHeader) + "0,0,0,0,0,0\n1,0.001,0,0,-0.12000000000000001,0\n");
  BOOST_TEST(contains(e, "bad.csv:3: column 5 (delta_theta) is -0.12000000000000001 rad/s^2, beyond the bound d = 0.12"), e);
  // A channel of another kind is not bounded by its amplitude.
  const fs::path p = write_temp("unbounded.csv", std::string(kHeader) + "0,0,5,0,0,0\n");
  Disturbance mixed = table_bounds();
  mixed.ch[kChZ].kind = DistKind::sine;
  BOOST_TEST(read_disturbance_table(p.string(), 0.001, mixed).rows[0][kChZ] == 5.0);
}

BOOST_AUTO_TEST_CASE(wrong_column_count) {
  const std::string few = read_error(std::string(kHeader) + "0,0,0,0,0\n");
  BOOST_TEST(contains(few, "bad.csv:2: expected 6 columns"), few);
  BOOST_TEST(contains(few, "found 5"), few);
  const std::string many = read_error(std::string(kHeader) + "0,0,0,0,0,0,0\n");
  BOOST_TEST(contains(many, "bad.csv:2: expected 6 columns"), many);
  BOOST_TEST(contains(many, "found 7"), many);
}

BOOST_AUTO_TEST_CASE(empty_header_only_missing_and_oversized_files) {
  const std::string empty = read_error("");
  BOOST_TEST(contains(empty, "bad.csv:1: the file is empty"), empty);
  const std::string header_only = read_error(kHeader);
  BOOST_TEST(contains(header_only, "bad.csv:2: no rows after the header"), header_only);
  try {
    (void)read_disturbance_table((temp_dir() / "absent.csv").string(), 0.001, table_bounds());
    BOOST_FAIL("a missing file was read");
  } catch (const ScenarioError& e) {
    BOOST_TEST(contains(e.what(), "absent.csv' does not exist"), e.what());
  }
  // 256 MiB + 1 byte, sparse: refused from its size before any of it is read.
  const fs::path big = temp_dir() / "big.csv";
  std::ofstream(big, std::ios::binary) << kHeader;
  fs::resize_file(big, kMaxDisturbanceTableBytes + 1);
  try {
    (void)read_disturbance_table(big.string(), 0.001, table_bounds());
    BOOST_FAIL("an oversized file was read");
  } catch (const ScenarioError& e) {
    BOOST_TEST(contains(e.what(), "more than the 256 MiB"), e.what());
  }
  fs::remove(big);
}

BOOST_AUTO_TEST_CASE(scenario_key_reads_the_file_beside_the_scenario) {
  write_temp("w.csv", std::string(kHeader) + "0,0,0.05,0,0,0\n1,0.001,-0.05,0,0,0\n");
  KeyOrigins o;
  const Scenario s = load_scenario(write_temp("ok.toml", "[disturbance]\ntable = \"w.csv\"\n[disturbance.z]\nkind = \"table\"\n").string(),
                                   Scenario{}, o);
  validate(s, o);
  BOOST_TEST_REQUIRE(s.disturbance.table != nullptr);
  BOOST_TEST(s.disturbance.table->rows.size() == 2u);
  BOOST_TEST(s.disturbance.table->rows[1][kChZ] == -0.05);
  BOOST_TEST((s.disturbance.ch[kChZ].kind == DistKind::table));
  BOOST_TEST(s.disturbance.ch[kChZ].amplitude == 0.1);  // the default stays the bound
  BOOST_TEST(o.at("disturbance.table") == (temp_dir() / "ok.toml").string() + ":2");
  const nlohmann::json j = to_json(s)["disturbance"]["table"];
  BOOST_TEST(j["source"] == (temp_dir() / "w.csv").string());
  BOOST_TEST(j["rows"] == 2);
  BOOST_TEST(!to_json(Scenario{})["disturbance"].contains("table"));  // no null in the JSON
}

BOOST_AUTO_TEST_CASE(scenario_errors_name_the_key_and_line) {
  write_temp("w.csv", std::string(kHeader) + "0,0,0.05,0,0,0\n1,0.001,-0.05,0,0,0\n");
  const std::string no_file = scenario_error("[disturbance.phi]\nkind = \"table\"\n");
  BOOST_TEST(contains(no_file, "bad.toml:2: key 'disturbance.phi.kind' is \"table\", but [disturbance] has no key 'table'"),
             no_file);
  const std::string no_channel = scenario_error("[disturbance]\ntable = \"w.csv\"\n");
  BOOST_TEST(contains(no_channel, "bad.toml:2: key 'disturbance.table' names a file, but no channel has kind"), no_channel);
  const std::string bad_row = scenario_error("[disturbance]\ntable = \"w.csv\"\n[disturbance.z]\nkind = \"table\"\namplitude = 0.01\n");
  BOOST_TEST(contains(bad_row, "bad.toml:2: key 'disturbance.table': "), bad_row);
  BOOST_TEST(contains(bad_row, "w.csv:2: column 3 (delta_z) is 0.05 m/s^2, beyond the bound d = 0.01 m/s^2"),
             bad_row);
  const std::string missing = scenario_error("[disturbance]\ntable = \"nowhere.csv\"\n[disturbance.z]\nkind = \"table\"\n");
  BOOST_TEST(contains(missing, "bad.toml:2: key 'disturbance.table': disturbance table '"), missing);
  BOOST_TEST(contains(missing, "nowhere.csv' does not exist"), missing);
  // The rows were read for the file's t_s = 2 ms: at the default 1 ms, line 3's t is off.
  const std::string off = scenario_error("[disturbance]\ntable = \"w.csv\"\n[disturbance.z]\nkind = \"table\"\n"
                                         "[simulation]\nt_s = 0.002\n");
  BOOST_TEST(contains(off, "w.csv:3: t is 0.001 s, expected k t_s = 0.002 s"), off);
}

// The table was read for the file's t_s; a later change (a flag) is caught by validate().
BOOST_AUTO_TEST_CASE(t_s_changed_after_the_file_is_refused) {
  write_temp("w.csv", std::string(kHeader) + "0,0,0.05,0,0,0\n1,0.001,-0.05,0,0,0\n");
  KeyOrigins o;
  Scenario s = load_scenario(write_temp("ok.toml", "[disturbance]\ntable = \"w.csv\"\n[disturbance.z]\nkind = \"table\"\n").string(),
                             Scenario{}, o);
  s.sim.t_s = 0.002;
  o["simulation.t_s"] = "--ts";
  try {
    validate(s, o);
    BOOST_FAIL("a table spaced by 1 ms was accepted for t_s = 2 ms");
  } catch (const ScenarioError& e) {
    const std::string m = e.what();
    BOOST_TEST(contains(m, "invalid value for 'disturbance.table' (set at " + (temp_dir() / "ok.toml").string() + ":2)"), m);
    BOOST_TEST(contains(m, "spaced by t_s = 0.001 s, but simulation.t_s = 0.002 s (set at --ts)"), m);
  }
  // Within 1e-9 relative it stands; an amplitude lowered below a row's value does not.
  s.sim.t_s = 0.001 * (1.0 + 5e-10);
  validate(s, o);
  s.sim.t_s = 0.001;
  s.disturbance.ch[kChZ].amplitude = 0.04;
  try {
    validate(s, o);
    BOOST_FAIL("a row beyond the final bound was accepted");
  } catch (const ScenarioError& e) {
    BOOST_TEST(contains(e.what(), "line 2: delta_z = 0.050000000000000003 is beyond the bound d = 0.040000000000000001"),
               e.what());
  }
  // A channel of kind table with no table at all (built in code) is refused too.
  Scenario bare;
  bare.disturbance.ch[kChPsi].kind = DistKind::table;
  BOOST_CHECK_THROW(validate(bare, KeyOrigins{}), ScenarioError);
}

// --- through the executable ---

namespace {

using Result = vtol::test::ShellResult;

Result run(const std::string& args) { return vtol::test::run_shell(std::string(VTOLVERIFY_EXE) + " " + args + " 2>&1"); }

}  // namespace

BOOST_AUTO_TEST_CASE(cli_bad_tables_exit_2_naming_the_line) {
  const fs::path dir = temp_dir() / "cli";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "bad.csv") << kHeader << "0,0,0,0,0,0\n1,0.001,nan,0,0,0\n";
  std::ofstream(dir / "bad.toml") << "[simulation]\nT = 0.1\n[disturbance]\ntable = \"bad.csv\"\n[disturbance.z]\nkind = \"table\"\n";
  const fs::path out = dir / "out";
  const Result r = run("simulate --config " + (dir / "bad.toml").string() + " --out " + out.string());
  BOOST_TEST(r.status == 2, r.output);
  BOOST_TEST(contains(r.output, "bad.toml:4: key 'disturbance.table': "), r.output);
  BOOST_TEST(contains(r.output, "bad.csv:3: column 3 (delta_z) is 'nan', not a finite number"), r.output);
  BOOST_TEST(!fs::exists(out));
  // A good table, then --ts: refused by validation, naming the key.
  std::ofstream(dir / "good.csv") << kHeader << "0,0,0.1,0,0,0\n1,0.001,-0.1,0,0,0\n";
  std::ofstream(dir / "good.toml") << "[simulation]\nT = 0.1\n[disturbance]\ntable = \"good.csv\"\n[disturbance.z]\nkind = \"table\"\n";
  const Result ts = run("simulate --config " + (dir / "good.toml").string() + " --ts 0.002 --out " + out.string());
  BOOST_TEST(ts.status == 2, ts.output);
  BOOST_TEST(contains(ts.output, "'disturbance.table' (set at " + (dir / "good.toml").string() + ":4)"), ts.output);
  BOOST_TEST(contains(ts.output, "(set at --ts)"), ts.output);
  const Result flag = run("simulate --T 0.1 --disturbance-table " + (dir / "bad.csv").string() + " --out " + out.string());
  BOOST_TEST(flag.status == 2, flag.output);
  BOOST_TEST(contains(flag.output, "--disturbance-table: " + (dir / "bad.csv").string() + ":3: column 3"), flag.output);
  BOOST_TEST(!fs::exists(out));
}

// simulate --disturbance-table replays the file: the logged disturbance is its rows, then 0,
// and summary.json records where it came from.
BOOST_AUTO_TEST_CASE(cli_replays_a_table) {
  const fs::path dir = temp_dir() / "cli_replay";
  fs::remove_all(dir);
  fs::create_directories(dir);
  DisturbanceTable t;
  t.t_s = 0.01;
  for (int k = 0; k < 7; ++k) t.rows.push_back({k % 2 ? 0.1 : -0.1, 0.03 * k / 7.0, -0.12, 0.06});
  write_disturbance_table((dir / "w.csv").string(), t);
  const Result r = run("simulate --plant euler --ts 0.01 --T 0.1 --disturbance-table " + (dir / "w.csv").string() +
                       " --out " + (dir / "out").string());
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const auto j = nlohmann::json::parse(vtol::test::slurp(dir / "out" / "summary.json"));
  BOOST_TEST(j["config"]["disturbance"]["table"]["rows"] == 7);
  BOOST_TEST(j["config"]["disturbance"]["z"]["kind"] == "table");
  // trajectory.csv's delta columns, in shortest round-trip form, read back as the rows.
  std::ifstream in(dir / "out" / "trajectory.csv");
  std::string header, line;
  std::getline(in, header);
  int first = -1, col = 0;
  for (std::size_t pos = 0; pos != std::string::npos; ++col) {
    const std::size_t comma = header.find(',', pos);
    if (header.compare(pos, 7, "delta_z") == 0 && first < 0) first = col;
    pos = comma == std::string::npos ? comma : comma + 1;
  }
  BOOST_TEST_REQUIRE(first >= 0, header);
  std::size_t k = 0, differing = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    for (std::size_t pos = 0; pos != std::string::npos;) {
      const std::size_t comma = line.find(',', pos);
      f.push_back(line.substr(pos, comma == std::string::npos ? comma : comma - pos));
      pos = comma == std::string::npos ? comma : comma + 1;
    }
    for (int c = 0; c < 4; ++c) differing += std::stod(f[first + c]) != t.at(static_cast<long>(k), c);
    ++k;
  }
  BOOST_TEST(k == 10u);
  BOOST_TEST(differing == 0u);
}
