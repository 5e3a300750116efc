#pragma once
// The report's findings: each claim of the paper (or, marked as such, beyond it) judged on
// the grid's results. A finding is one entry of a registry: its id, the claim, where the
// paper makes it, and a function from the report data to a verdict with its evidence.
// Adding a finding is adding an entry (findings.cpp); the report, report.json and
// findings.csv list every entry in registry order.
//
// Verdicts: "holds", "fails", or "not testable" (the grid cannot decide it: the evidence
// says why). Every number in an evidence text is computed from the data handed in.
#include <functional>
#include <string>
#include <vector>

#include "vtolverify/report/grid.hpp"

namespace vtol {

struct FindingVerdict {
  std::string verdict;   // holds | fails | not testable
  std::string headline;  // one sentence: the numbers that decide the verdict
  std::string details;   // the rest of the evidence (cells, examples), "" if none
};

struct FindingRule {
  std::string id;         // "F1", "F2", ...: stable anchors, in the report's order
  std::string claim;      // as the paper states it (or the suite frames it, beyond the paper)
  std::string reference;  // equations, theorem or section of the paper
  std::function<FindingVerdict(const ReportData&)> evaluate;  // needs the complete grid
};

struct Finding {
  std::string id, claim, reference, verdict;
  std::string headline, details;  // as in FindingVerdict
  std::string evidence() const { return details.empty() ? headline : headline + " " + details; }
};

/// Every finding of the report, in order.
const std::vector<FindingRule>& finding_rules();

/// Each rule evaluated on `data` (a complete grid: data.complete()).
std::vector<Finding> evaluate_findings(const ReportData& data);

}  // namespace vtol
