#pragma once
// Numbers and text as the studies, the judgement and the documents print them. Every value
// is printed from what an analysis computed; nothing here computes a result.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vtolverify/model/scenario.hpp"

namespace vtol {

inline std::string fmt(double v, const char* spec = "%.4g") {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, v);
  return buf;
}

// Six significant digits: the certificates', the tuning's and the assessment's values.
inline std::string fmt6(double v) { return fmt(v, "%.6g"); }

inline std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

inline std::string opt_fixed(const std::optional<double>& v, int decimals) { return v ? fixed(*v, decimals) : "undefined"; }

inline std::string ts_str(double ts) { return fmt(ts, "%g"); }

// An optional value, or "none" where there is none (the assessment's tables).
inline std::string num(const std::optional<double>& v) { return v ? fmt(*v) : std::string("none"); }

// The unit of a channel's sliding variable S: m/s for z, rad/s for the three angles.
inline const char* unit_of(int channel) { return channel == kChZ ? "m/s" : "rad/s"; }

// v to the significant digits that survive a change of `delta` in the repeats (1 to 4).
inline std::string sig(double v, double delta) {
  int digits = 4;
  if (delta > 0.0 && v != 0.0) {
    digits = static_cast<int>(std::clamp(std::floor(std::log10(std::abs(v) / (2.0 * delta))) + 1.0, 1.0, 4.0));
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

inline std::string plant_name(PlantKind p) { return to_string(p); }

inline nlohmann::json opt_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

// Computed text in a Markdown paragraph: the characters that would start emphasis, a link,
// code or an HTML tag are escaped, so the text reads as written (intraword _ is literal in
// the GitHub dialect and stays as it is).
inline std::string md_text(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    const bool tag = c == '<' && i + 1 < s.size() && (std::isalpha(static_cast<unsigned char>(s[i + 1])) || s[i + 1] == '/' || s[i + 1] == '!');
    if (c == '*' || c == '[' || c == ']' || c == '`' || c == '\\' || tag) out += '\\';
    out += c;
  }
  return out;
}

inline std::string join(const std::vector<std::string>& v, const std::string& sep = "; ") {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

}  // namespace vtol
