#pragma once
// Reading TOML tables key by key (internal to the library): every accessor records where
// the value came from (file:line) and which keys were asked for, so that finish() can
// reject unknown keys; type errors and non-finite numbers throw ScenarioError naming the
// key and its line. Shared by the scenario and the campaign readers.
#include <cmath>
#include <initializer_list>
#include <set>
#include <sstream>
#include <string>
#include <utility>

#include <toml.hpp>

#include "vtolverify/scenario.hpp"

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
    double x = 0.0;
    if (v->is_floating()) {
      x = v->as_floating();
    } else if (v->is_integer()) {
      x = static_cast<double>(v->as_integer());
    } else {
      throw ScenarioError(where(*v) + ": key '" + full(key) + "' must be a number, got " +
                          type_name(*v));
    }
    if (!std::isfinite(x)) {
      throw ScenarioError(where(*v) + ": key '" + full(key) + "' must be finite");
    }
    target = x;
  }

  void integer(const char* key, long& target) {
    const toml::value* v = find(key);
    if (!v) return;
    if (!v->is_integer()) {
      throw ScenarioError(where(*v) + ": key '" + full(key) + "' must be an integer, got " +
                          type_name(*v));
    }
    target = static_cast<long>(v->as_integer());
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
        throw ScenarioError(where(value) + ": unknown key '" + full(key) + "'");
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
