#pragma once
// The robustness searches' rules and reach in words (studies/robustness.hpp), for the
// findings, the report and report.json. Every number is the study's.
#include <string>

#include "vtolverify/studies/grid.hpp"
#include "vtolverify/studies/robustness.hpp"

namespace vtol {

/// The survival definition as one paragraph of text (report and report.json).
std::string survival_definition(const RobustnessOptions& o);

/// One sentence for the tracking findings: what "tracks" covers for `gains` at the smallest
/// searched t_s, e.g. "... only within the measured region: initial offsets up to 1.4 cm in
/// x, ..., x moves no faster than 9.3 s (hybrid) ...". Every number from `d.robustness`.
std::string tracking_scope(const ReportData& d, const std::string& gains);

}  // namespace vtol
