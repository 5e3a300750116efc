#pragma once
// Scenario variants: the report's grid flown again on a changed base scenario, whose findings
// (judgement/findings.hpp: judge_variants) show the reader which verdicts depend on a
// doubtful input of the paper.
//
// The one variant is `plausible_inertia` (errata E26): Table 1's I_x = I_y = 3.0671 kg*m^2,
// I_z = 0.012579 kg*m^2 replaced by I_x = I_y = 0.04 kg*m^2, I_z = 0.07 kg*m^2, the inertias
// of `verification/scenarios/plausible_inertia.toml` (a test checks that they agree), in the
// true plant and, when the scenario sets one, in the controller's model. Everything else is
// kept. It is run only when the base scenario's plant has Table 1's inertias: for a user's own
// vehicle, replacing its inertias by these would answer no question (the result says so).
#include <vector>

#include "vtolverify/studies/grid.hpp"

namespace vtol {

inline constexpr double kPlausibleIxy = 0.04;  // kg*m^2, I_x = I_y
inline constexpr double kPlausibleIz = 0.07;   // kg*m^2

/// `base` with the plausible inertias in its plant (and controller model, if any).
Scenario plausible_inertia(const Scenario& base);

/// Each variant's grid run, kept in VariantResult::data for the judgement (opts.variants is
/// ignored: a variant has no variants of its own). A variant interrupted by a signal is
/// recorded as skipped.
std::vector<VariantResult> run_variants(const Scenario& base, const ReportOptions& opts);

}  // namespace vtol
