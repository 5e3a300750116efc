#pragma once
// The paper's published Tables 2 and 3 (verification/paper_tables.csv, compiled into the
// program): shown beside the suite's values, never used in place of one.
#include <optional>
#include <string>

namespace vtol {

/// The paper's published fitness (verification/paper_tables.csv) of a state ("phi", ...,
/// "average") for gain set and t_s; nullopt where the paper has none.
std::optional<double> paper_fitness(const std::string& gains, double ts, const std::string& state);

}  // namespace vtol
