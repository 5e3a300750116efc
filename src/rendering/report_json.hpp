#pragma once
// Internal to the report layer: report.json, every number of the report in machine form.
#include <vector>

#include <nlohmann/json.hpp>

#include "vtolverify/judgement/findings.hpp"
#include "vtolverify/studies/grid.hpp"

namespace vtol {

/// report.json of `d` with the evaluated findings `fs` (empty on an incomplete grid).
nlohmann::json report_json(const ReportData& d, const std::vector<Finding>& fs);

}  // namespace vtol
