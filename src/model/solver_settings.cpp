#include "vtolverify/model/solver_settings.hpp"

namespace vtol {

namespace {

// The Butcher tables that sim/arkode_integrator.cpp builds or takes from ARKODE; the
// integrator refuses a name that is not here (test_integrator flies every one).
struct TableName {
  const char* name;
  bool embedded;  // has an error estimate (adaptive mode needs one)
};
constexpr TableName kTables[] = {
    {"rk4", false},
    {"zonneveld", true},
    {"dormand-prince", true},
    {"verner", true},
};

const TableName* find(const std::string& name) {
  for (const TableName& t : kTables) {
    if (name == t.name) return &t;
  }
  return nullptr;
}

}  // namespace

bool arkode_table_known(const std::string& name) { return find(name) != nullptr; }

std::vector<std::string> arkode_table_names() {
  std::vector<std::string> out;
  for (const TableName& t : kTables) out.emplace_back(t.name);
  return out;
}

bool arkode_table_embedded(const std::string& name) {
  const TableName* t = find(name);
  return t != nullptr && t->embedded;
}

}  // namespace vtol
