#include "vtolverify/judgement/paper_tables.hpp"

#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "vtolverify/judgement/embedded.hpp"

namespace vtol {

namespace {

// (gains, ts, state) -> published percent, from verification/paper_tables.csv.
std::map<std::tuple<std::string, double, std::string>, double> paper_values() {
  std::map<std::tuple<std::string, double, std::string>, double> out;
  std::istringstream in(embedded_paper_tables());
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    if (f.size() == 4) out[{f[0], std::stod(f[1]), f[2]}] = std::stod(f[3]);
  }
  return out;
}

std::optional<double> paper_value(const std::map<std::tuple<std::string, double, std::string>, double>& pv,
                                  const std::string& gains, double ts, const std::string& state) {
  const auto it = pv.find({gains, ts, state});
  if (it == pv.end()) return std::nullopt;
  return it->second;
}

}  // namespace

std::optional<double> paper_fitness(const std::string& gains, double ts, const std::string& state) {
  static const auto pv = paper_values();
  return paper_value(pv, gains, ts, state);
}

}  // namespace vtol
