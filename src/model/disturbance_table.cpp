#include "vtolverify/model/disturbance_table.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "vtolverify/io/files.hpp"
#include "vtolverify/model/scenario.hpp"

namespace vtol {

namespace {

constexpr std::string_view kHeader = "k,t,delta_z,delta_phi,delta_theta,delta_psi";
constexpr int kColumns = 2 + kChannelCount;
constexpr const char* kColumnNames[kColumns] = {"k", "t", "delta_z", "delta_phi", "delta_theta", "delta_psi"};
constexpr const char* kChannelUnits[kChannelCount] = {"m/s^2", "rad/s^2", "rad/s^2", "rad/s^2"};
constexpr double kTimeTolerance = 1e-9;  // of t_s: how far a row's t may be from k t_s

// At most this many bytes of a bad field or header are quoted in a message.
std::string quote(std::string_view s) {
  constexpr std::size_t kQuoted = 60;
  std::string q(1, '\'');  // built by appending: GCC 12 warns falsely (-Wrestrict) on "'" + string
  q.append(s.substr(0, kQuoted));
  q.append(s.size() > kQuoted ? "...'" : "'");
  return q;
}

std::string column_name(int col) {
  return "column " + std::to_string(col + 1) + " (" + kColumnNames[col] + ")";
}

// The bytes of `path`: a regular file of at most kMaxDisturbanceTableBytes.
std::string read_table_text(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string name = "disturbance table '" + path + "'";
  if (!fs::exists(path, ec)) throw ScenarioError(name + " does not exist");
  if (!fs::is_regular_file(path, ec)) throw ScenarioError(name + " is not a regular file");
  const std::string too_large = name + " is more than the 256 MiB a disturbance table may have";
  if (const std::uintmax_t size = fs::file_size(path, ec); !ec && size > kMaxDisturbanceTableBytes) {
    throw ScenarioError(too_large);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError("cannot open " + name + " for reading");
  // In chunks, stopping past the limit: a file that grows meanwhile is still bounded.
  std::string text;
  std::string chunk(1 << 20, '\0');
  while (in && text.size() <= kMaxDisturbanceTableBytes) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    text.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw ScenarioError("cannot read " + name);
  if (text.size() > kMaxDisturbanceTableBytes) throw ScenarioError(too_large);
  return text;
}

// A whole field as a finite double, or the reason it is not one.
std::optional<double> parse_number(std::string_view f, std::string& why) {
  if (f.empty()) {
    why = "is empty";
    return std::nullopt;
  }
  std::string_view digits = f;
  if (digits.size() > 1 && digits[0] == '+' && digits[1] != '-' && digits[1] != '+') digits.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (ec == std::errc::result_out_of_range) {
    why = "is " + quote(f) + ", outside the range of a double";
    return std::nullopt;
  }
  if (ec != std::errc() || end != digits.data() + digits.size()) {
    why = "is " + quote(f) + ", not a number";
    return std::nullopt;
  }
  if (!std::isfinite(v)) {
    why = "is " + quote(f) + ", not a finite number";
    return std::nullopt;
  }
  return v;
}

// Splits `line` at commas into exactly kColumns fields; false when the count differs.
bool split_fields(std::string_view line, std::array<std::string_view, kColumns>& fields, int& count) {
  count = 0;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::string_view f = line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    if (count < kColumns) fields[count] = f;
    ++count;
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return count == kColumns;
}

}  // namespace

DisturbanceTable read_disturbance_table(const std::string& path, double t_s, const Disturbance& bounds_from) {
  const std::string text = read_table_text(path);
  long line_no = 0;
  auto fail = [&](const std::string& what) {
    throw ScenarioError(path + ":" + std::to_string(line_no) + ": " + what);
  };
  DisturbanceTable table;
  table.t_s = t_s;
  table.source = path;
  line_no = 1;
  if (!(std::isfinite(t_s) && t_s > 0.0)) {
    fail("cannot check the rows' times: the sample time t_s = " + format_double(t_s) + " s is not > 0");
  }
  if (text.empty()) fail("the file is empty; expected the header '" + std::string(kHeader) + "'");

  std::size_t pos = 0;
  std::array<std::string_view, kColumns> fields;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    std::string_view line(text.data() + pos, (nl == std::string::npos ? text.size() : nl) - pos);
    pos = nl == std::string::npos ? text.size() : nl + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line_no == 1) {
      if (line != kHeader) fail("the header must be exactly '" + std::string(kHeader) + "', found " + quote(line));
      ++line_no;
      continue;
    }
    if (line.empty()) fail("empty line; every line after the header is one sample");
    int count = 0;
    if (!split_fields(line, fields, count)) {
      fail("expected " + std::to_string(kColumns) + " columns (" + std::string(kHeader) + "), found " +
           std::to_string(count));
    }
    const long k = static_cast<long>(table.rows.size());  // the row's index: its k must be this
    long k_read = -1;
    const auto [k_end, k_ec] = std::from_chars(fields[0].data(), fields[0].data() + fields[0].size(), k_read);
    if (fields[0].empty() || k_ec != std::errc() || k_end != fields[0].data() + fields[0].size()) {
      fail(column_name(0) + " is " + quote(fields[0]) + ", not a sample index (an integer >= 0)");
    }
    if (k_read != k) {
      fail("k is " + std::to_string(k_read) + ", expected " + std::to_string(k) +
           " (rows are the samples 0, 1, 2, ... in order, without a gap or a repeat)");
    }
    std::string why;
    std::array<double, kColumns> v{};
    for (int col = 1; col < kColumns; ++col) {
      const std::optional<double> x = parse_number(fields[col], why);
      if (!x) fail(column_name(col) + " " + why);
      v[col] = *x;
    }
    const double t_expected = static_cast<double>(k) * t_s;
    if (!(std::abs(v[1] - t_expected) <= kTimeTolerance * t_s)) {
      fail("t is " + format_double(v[1]) + " s, expected k t_s = " + format_double(t_expected) +
           " s (within 1e-9 t_s; t_s = " + format_double(t_s) + " s)");
    }
    std::array<double, kChannelCount>& row = table.rows.emplace_back();
    for (int c = 0; c < kChannelCount; ++c) {
      row[c] = v[2 + c];
      const ChannelDisturbance& ch = bounds_from.ch[c];
      if (ch.kind == DistKind::table && !(std::abs(row[c]) <= std::abs(ch.amplitude))) {  // Assumption 1
        fail(column_name(2 + c) + " is " + format_double(row[c]) + " " + kChannelUnits[c] + ", beyond the bound d = " +
             format_double(std::abs(ch.amplitude)) + " " + kChannelUnits[c] + " (|disturbance." + kChannelNames[c] +
             ".amplitude|, Assumption 1)");
      }
    }
    ++line_no;
  }
  if (table.rows.empty()) fail("no rows after the header; at least one sample is needed");
  return table;
}

void write_disturbance_table(const std::string& path, const DisturbanceTable& table) {
  if (!(std::isfinite(table.t_s) && table.t_s > 0.0)) {
    throw std::runtime_error("disturbance table '" + path + "': t_s must be > 0 s, got " + format_double(table.t_s));
  }
  std::string out(kHeader);
  out += '\n';
  out.reserve(out.size() + table.rows.size() * 120);
  char buf[256];
  for (std::size_t k = 0; k < table.rows.size(); ++k) {
    const std::array<double, kChannelCount>& r = table.rows[k];
    for (int c = 0; c < kChannelCount; ++c) {
      if (!std::isfinite(r[c])) {
        throw std::runtime_error("disturbance table '" + path + "': row " + std::to_string(k) + ", " +
                                 kColumnNames[2 + c] + " is not finite");
      }
    }
    const int n = std::snprintf(buf, sizeof buf, "%zu,%.17g,%.17g,%.17g,%.17g,%.17g\n", k,
                                static_cast<double>(k) * table.t_s, r[0], r[1], r[2], r[3]);
    out.append(buf, static_cast<std::size_t>(n));
  }
  write_file_atomic(path, out);
}

}  // namespace vtol
