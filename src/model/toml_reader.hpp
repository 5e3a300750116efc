#pragma once
// Reading TOML input (internal to the library), shared by the scenario and the campaign
// readers:
//   - read_toml_file: the file's bytes checked before toml11 sees them (exists, not empty,
//     at most 1 MiB, no NUL byte, valid UTF-8), then parsed; every failure throws
//     ScenarioError naming the file and the problem (line and column where there is one);
//   - number_of / integer_of: a value's type and range. toml11 3.7 clamps a literal beyond
//     the range of double or int64 to the limit (1e400 reads as 1.8e308, 1e-400 as 0), so the
//     literal is read again from the source line and rejected when it does not fit;
//   - TableReader: a table key by key; every accessor records where the value came from
//     (file:line) and which keys were asked for, so that finish() can reject unknown keys.
// Duplicate keys and tables are rejected by toml11 itself (a syntax error naming the line).
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <toml.hpp>

#include "vtolverify/io/names.hpp"
#include "vtolverify/model/scenario.hpp"

namespace vtol::detail {

inline std::string where(const toml::value& v) {
  const auto loc = v.location();
  if (loc.line() == 0) return loc.file_name();
  return loc.file_name() + ":" + std::to_string(loc.line());
}

inline std::string type_name(const toml::value& v) {
  std::ostringstream os;
  os << v.type();
  return os.str();
}

// Where `text` stops being UTF-8 (RFC 3629: no overlong forms, no surrogates, nothing
// above U+10FFFF), or nullopt when it is valid.
inline std::optional<std::size_t> utf8_error_offset(const std::string& text) {
  const auto* b = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  std::size_t i = 0;
  while (i < n) {
    const unsigned c = b[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t len = 0;
    unsigned lo = 0x80, hi = 0xBF;  // allowed range of the second byte
    if (c >= 0xC2 && c <= 0xDF) {
      len = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3;
      if (c == 0xE0) lo = 0xA0;  // overlong
      if (c == 0xED) hi = 0x9F;  // surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4;
      if (c == 0xF0) lo = 0x90;  // overlong
      if (c == 0xF4) hi = 0x8F;  // above U+10FFFF
    } else {
      return i;
    }
    if (i + len > n) return i;
    if (b[i + 1] < lo || b[i + 1] > hi) return i;
    for (std::size_t k = 2; k < len; ++k) {
      if (b[i + k] < 0x80 || b[i + k] > 0xBF) return i;
    }
    i += len;
  }
  return std::nullopt;
}

// "line L, column C" of byte `offset` of `text` (both from 1; columns count bytes).
inline std::string line_column(const std::string& text, std::size_t offset) {
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

inline constexpr std::uintmax_t kMaxInputBytes = 1u << 20;  // 1 MiB: far above any real input

/// The bytes of input file `path` ("scenario file", "campaign file", ... in `what`),
/// checked: a regular file, not empty, at most 1 MiB, no NUL byte, valid UTF-8.
inline std::string read_input_text(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string name = what + " '" + path + "'";
  if (!fs::exists(path, ec)) throw ScenarioError(name + " does not exist");
  if (!fs::is_regular_file(path, ec)) throw ScenarioError(name + " is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError("cannot open " + name + " for reading");
  // Read in chunks, stopping past the limit: a file that grew since, or reports no size
  // (procfs), is still bounded.
  std::string text;
  char chunk[16384];
  while (in && text.size() <= kMaxInputBytes) {
    in.read(chunk, sizeof chunk);
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw ScenarioError("cannot read " + name);
  if (text.size() > kMaxInputBytes) throw ScenarioError(name + " is more than the 1 MiB an input file may have");
  if (text.empty()) throw ScenarioError(name + " is empty");
  if (const auto nul = text.find('\0'); nul != std::string::npos) {
    throw ScenarioError(name + " is a binary file, not TOML text (a NUL byte at " + line_column(text, nul) + ")");
  }
  if (const auto bad = utf8_error_offset(text)) {
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned>(static_cast<unsigned char>(text[*bad])));
    throw ScenarioError(name + " is not UTF-8 text (TOML must be): byte " + byte + " at " + line_column(text, *bad) +
                        " does not begin a valid UTF-8 sequence");
  }
  return text;
}

/// `text` (the checked contents of `path`) parsed as TOML; a syntax error (duplicate keys
/// and tables included) throws ScenarioError with toml11's message, which names the line.
/// A document with no keys at all (only comments or blank lines) is refused too.
inline toml::value parse_toml_text(const std::string& text, const std::string& path, const std::string& what) {
  toml::value root;
  try {
    std::istringstream in(text);
    root = toml::parse(in, path);
  } catch (const toml::syntax_error& e) {
    throw ScenarioError(what + " '" + path + "' is not valid TOML:\n" + e.what());
  } catch (const std::exception& e) {
    throw ScenarioError("cannot parse " + what + " '" + path + "': " + e.what());
  }
  if (!root.is_table() || root.as_table().empty()) {
    throw ScenarioError(what + " '" + path + "' holds no keys (only blank lines or comments)");
  }
  return root;
}

// The literal of value `v` as written in the source (from its location), "" if unknown.
inline std::string source_literal(const toml::value& v) {
  const auto loc = v.location();
  const std::string line = loc.line_str();
  if (loc.line() == 0 || loc.column() == 0 || loc.column() > line.size()) return "";
  std::size_t i = loc.column() - 1, j = i;
  while (j < line.size() && line.find_first_of(" \t,]}#", j) != j) ++j;
  return line.substr(i, j - i);
}

// The integer of `v`, or ScenarioError when its literal lies outside int64 (toml11 clamps).
inline long integer_literal_check(const toml::value& v, const std::string& key) {
  const auto x = v.as_integer();
  if (x != std::numeric_limits<std::int64_t>::max() && x != std::numeric_limits<std::int64_t>::min()) {
    return static_cast<long>(x);
  }
  std::string lit = source_literal(v);
  std::erase(lit, '_');
  int base = 10;
  std::string digits = lit;
  if (lit.size() > 2 && lit[0] == '0' && (lit[1] == 'x' || lit[1] == 'o' || lit[1] == 'b')) {
    base = lit[1] == 'x' ? 16 : lit[1] == 'o' ? 8 : 2;
    digits = lit.substr(2);
  }
  errno = 0;
  char* end = nullptr;
  (void)std::strtoll(digits.c_str(), &end, base);
  if (lit.empty() || errno == ERANGE) {
    throw ScenarioError(where(v) + ": key '" + key + "' has value " + (lit.empty() ? std::string("at the limit") : lit) +
                        ", outside the range of a 64-bit integer");
  }
  return static_cast<long>(x);
}

/// A TOML number (integer or float) as a double: finite and within the range of double.
inline double number_of(const toml::value& v, const std::string& key) {
  double x = 0.0;
  if (v.is_floating()) {
    x = v.as_floating();
  } else if (v.is_integer()) {
    x = static_cast<double>(v.as_integer());
  } else {
    throw ScenarioError(where(v) + ": key '" + key + "' must be a number, got " + type_name(v));
  }
  if (!std::isfinite(x)) throw ScenarioError(where(v) + ": key '" + key + "' must be finite");
  if (v.is_floating()) {
    std::string lit = source_literal(v);
    std::erase(lit, '_');
    if (!lit.empty()) {
      errno = 0;
      char* end = nullptr;
      (void)std::strtod(lit.c_str(), &end);
      // ERANGE: beyond the range (overflow) or below the smallest normal double (underflow).
      if (end != lit.c_str() && errno == ERANGE) {
        throw ScenarioError(where(v) + ": key '" + key + "' has value " + lit +
                            ", outside the range of a double (magnitudes 2.2e-308 to 1.8e308, or 0)");
      }
    } else if (std::abs(x) == std::numeric_limits<double>::max()) {
      throw ScenarioError(where(v) + ": key '" + key + "' is too large for a double");
    }
  } else {
    (void)integer_literal_check(v, key);
  }
  return x;
}

/// A TOML integer, rejected when its literal does not fit in 64 bits.
inline long integer_of(const toml::value& v, const std::string& key) {
  if (!v.is_integer()) {
    throw ScenarioError(where(v) + ": key '" + key + "' must be an integer, got " + type_name(v));
  }
  return integer_literal_check(v, key);
}

// Reads the keys of one TOML table, remembering which were used so that unknown keys can
// be reported. Every accessor leaves its target unchanged when the key is absent.
class TableReader {
 public:
  TableReader(const toml::value& table, std::string prefix, KeyOrigins& origins)
      : table_(table), prefix_(std::move(prefix)), origins_(origins) {
    if (!table_.is_table()) {
      throw ScenarioError(where(table_) + ": '" + prefix_ + "' must be a table, got " +
                          type_name(table_));
    }
  }

  const toml::value* find(const char* key) {
    used_.insert(key);
    const auto& t = table_.as_table();
    const auto it = t.find(key);
    if (it == t.end()) return nullptr;
    origins_[full(key)] = where(it->second);
    return &it->second;
  }

  std::string full(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }

  void number(const char* key, double& target) {
    const toml::value* v = find(key);
    if (!v) return;
    target = number_of(*v, full(key));
  }

  void integer(const char* key, long& target) {
    const toml::value* v = find(key);
    if (!v) return;
    target = integer_of(*v, full(key));
  }

  void boolean(const char* key, bool& target) {
    const toml::value* v = find(key);
    if (!v) return;
    if (!v->is_boolean()) {
      throw ScenarioError(where(*v) + ": key '" + full(key) + "' must be true or false, got " +
                          type_name(*v));
    }
    target = v->as_boolean();
  }

  bool string(const char* key, std::string& target) {
    const toml::value* v = find(key);
    if (!v) return false;
    if (!v->is_string()) {
      throw ScenarioError(where(*v) + ": key '" + full(key) + "' must be a string, got " +
                          type_name(*v));
    }
    target = v->as_string().str;
    return true;
  }

  template <class E>
  void choice(const char* key, E& target, std::initializer_list<std::pair<const char*, E>> opts) {
    std::string s;
    if (!string(key, s)) return;
    std::string allowed;
    for (const auto& [name, value] : opts) {
      if (s == name) {
        target = value;
        return;
      }
      allowed += allowed.empty() ? name : std::string(", ") + name;
    }
    throw ScenarioError(where(*find(key)) + ": key '" + full(key) + "' has value '" + s +
                        "'; expected one of: " + allowed);
  }

  /// Sub-table, or nullptr when absent.
  const toml::value* table(const char* key) {
    const toml::value* v = find(key);
    if (v && !v->is_table()) {
      throw ScenarioError(where(*v) + ": key '" + full(key) + "' must be a table, got " +
                          type_name(*v));
    }
    return v;
  }

  /// Rejects every key that no accessor asked for.
  void finish() const {
    for (const auto& [key, value] : table_.as_table()) {
      if (!used_.count(key)) {
        std::string valid;
        for (const std::string& k : used_) valid += (valid.empty() ? "" : ", ") + k;
        const std::string guess = closest_name(key, std::vector<std::string>(used_.begin(), used_.end()));
        throw ScenarioError(where(value) + ": unknown key '" + full(key) + "'" +
                            (guess.empty() ? std::string() : "; did you mean '" + full(guess) + "'?") +
                            (valid.empty() ? std::string() : "; valid keys" + (prefix_.empty() ? std::string() : " of [" + prefix_ + "]") + ": " + valid));
      }
    }
  }

 private:
  const toml::value& table_;
  std::string prefix_;
  KeyOrigins& origins_;
  std::set<std::string> used_;
};

}  // namespace vtol::detail
