// runs.csv: its columns, the text of a row (with its checksum), and the reading back of
// every complete row.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "campaign/internal.hpp"
#include "vtolverify/analysis/measures/metrics.hpp"
#include "vtolverify/campaign/rows.hpp"
#include "vtolverify/io/files.hpp"

namespace vtol {

namespace fs = std::filesystem;
using detail::csv_number;
using detail::fnv1a;

namespace {

std::string hex16(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::vector<std::string> run_columns() {
  std::vector<std::string> cols = {"run", "cell", "sample", "seed"};
  for (const char* a : kCampaignAxes) cols.emplace_back(a);
  for (const char* x : {"status", "fail_time_s", "samples_planned", "samples_logged", "dropped"}) cols.emplace_back(x);
  for (const char* x : {"phi", "theta", "x", "y", "z", "average"}) cols.push_back(std::string("fitness_") + x + "_pct");
  for (int i = 0; i < kTrackedCount; ++i) {
    cols.push_back(std::string("max_err_") + kTrackedNames[i] + (i < 3 ? "_rad" : "_m"));
  }
  cols.emplace_back("max_position_error_m");
  for (const char* ch : kChannelNames) cols.push_back(std::string("band_") + ch);
  for (const char* ch : kChannelNames) cols.push_back(std::string("max_abs_S_") + ch);
  for (const char* ch : kChannelNames) cols.push_back(std::string("inside_") + ch);
  for (const char* x : {"band_holds", "torque_nyquist_share", "torque_variation_Nm_per_s", "saturation_fraction",
                        "rhs_evals", "steps", "integrator", "reference_diff_m", "reference_status", "success",
                        "wall_s", "check"}) {
    cols.emplace_back(x);
  }
  return cols;
}


std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string::size_type start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    out.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

bool parse_long(const std::string& s, long& v) {
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}
bool parse_u64(const std::string& s, std::uint64_t& v) {
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}
bool parse_double(const std::string& s, double& v) {
  if (s.empty()) {
    v = NAN;
    return true;
  }
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(v);
}
bool parse_opt(const std::string& s, std::optional<double>& v) {
  double x = 0;
  if (!parse_double(s, x)) return false;
  v = s.empty() ? std::nullopt : std::optional<double>(x);
  return true;
}
bool parse_bool(const std::string& s, bool& v) {
  if (s != "0" && s != "1") return false;
  v = s == "1";
  return true;
}

}  // namespace

std::string runs_csv_header() {
  std::string h;
  for (const std::string& c : run_columns()) h += (h.empty() ? "" : ",") + c;
  return h;
}

std::string format_run_row(const RunRow& r) {
  std::string s = std::to_string(r.run) + "," + std::to_string(r.cell) + "," + std::to_string(r.sample) + "," +
                  std::to_string(r.seed);
  auto add = [&](const std::string& v) {
    s += ',';
    s += v;
  };
  for (const std::string& a : r.axis) add(a);
  add(r.status);
  add(csv_number(r.fail_time_s));
  add(std::to_string(r.samples_planned));
  add(std::to_string(r.samples_logged));
  add(std::to_string(r.dropped));
  // Measured over the logged samples: empty when there are none (nothing was measured).
  auto measured = [&](double v) { return r.samples_logged > 0 ? csv_number(v) : std::string(); };
  for (const auto& f : r.fitness) add(csv_number(f));
  for (double e : r.max_abs_error) add(measured(e));
  add(measured(r.max_position_error_m));
  for (const auto& b : r.band) add(csv_number(b));
  for (double v : r.max_abs_S) add(measured(v));
  for (double v : r.inside_fraction) add(measured(v));
  add(r.band_holds ? "1" : "0");
  add(measured(r.torque_nyquist_share));
  add(measured(r.torque_variation));
  add(measured(r.saturation_fraction));
  add(std::to_string(r.rhs_evals));
  add(std::to_string(r.steps));
  add(r.integrator);
  add(csv_number(r.reference_diff_m));
  add(r.reference_status);
  add(r.success ? "1" : "0");
  add(csv_number(r.wall_s));
  add(hex16(fnv1a(s)));
  return s;
}

std::optional<RunRow> parse_run_row(const std::string& line) {
  static const std::size_t kColumns = run_columns().size();
  const auto last = line.rfind(',');
  if (last == std::string::npos || line.substr(last + 1) != hex16(fnv1a(line.substr(0, last)))) return std::nullopt;
  const std::vector<std::string> f = split(line);
  if (f.size() != kColumns) return std::nullopt;
  RunRow r;
  std::size_t i = 0;
  bool ok = parse_long(f[i++], r.run) && parse_long(f[i++], r.cell) && parse_long(f[i++], r.sample) &&
            parse_u64(f[i++], r.seed);
  for (std::string& a : r.axis) a = f[i++];
  r.status = f[i++];
  ok = ok && parse_double(f[i++], r.fail_time_s) && parse_long(f[i++], r.samples_planned) &&
       parse_long(f[i++], r.samples_logged) && parse_long(f[i++], r.dropped);
  // A measured field is empty exactly when no sample was logged (format_run_row).
  auto measured = [&](const std::string& s, double& v) {
    if (r.samples_logged == 0) {
      v = 0.0;
      return s.empty();
    }
    return parse_double(s, v);
  };
  for (auto& v : r.fitness) ok = ok && parse_opt(f[i++], v);
  for (double& v : r.max_abs_error) ok = ok && measured(f[i++], v);
  ok = ok && measured(f[i++], r.max_position_error_m);
  for (auto& v : r.band) ok = ok && parse_opt(f[i++], v);
  for (double& v : r.max_abs_S) ok = ok && measured(f[i++], v);
  for (double& v : r.inside_fraction) ok = ok && measured(f[i++], v);
  ok = ok && parse_bool(f[i++], r.band_holds) && measured(f[i++], r.torque_nyquist_share) &&
       measured(f[i++], r.torque_variation) && measured(f[i++], r.saturation_fraction) &&
       parse_long(f[i++], r.rhs_evals) && parse_long(f[i++], r.steps);
  r.integrator = f[i++];
  ok = ok && parse_opt(f[i++], r.reference_diff_m);
  r.reference_status = f[i++];
  ok = ok && parse_bool(f[i++], r.success) && parse_double(f[i++], r.wall_s);
  if (!ok || r.status.empty()) return std::nullopt;
  return r;
}

std::vector<RunRow> read_runs(const fs::path& runs_csv) {
  std::vector<RunRow> rows;
  std::ifstream in(runs_csv, std::ios::binary);
  if (!in) return rows;
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (in.eof()) break;  // no newline after it: a row cut short, never a result
    if (first) {
      first = false;
      if (line == runs_csv_header()) continue;
    }
    if (auto r = parse_run_row(line)) rows.push_back(std::move(*r));
  }
  return rows;
}

}  // namespace vtol
