#pragma once
// `vtolverify report` rendered: the studies' data (studies/grid.hpp) and the judgement's
// findings (judgement/findings.hpp) as a document (md, html, json, csv) with its figures.
// Nothing here flies or analyses.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "vtolverify/output/figures.hpp"
#include "vtolverify/judgement/findings.hpp"
#include "vtolverify/studies/grid.hpp"
#include "vtolverify/judgement/paper_tables.hpp"

namespace vtol {

/// Writes report.md, report.html, report.json and one CSV per table into `dir`, with the
/// findings (judgement/findings.hpp: report_findings) and the figures listed in `figures`
/// (drawn or missing, with the reason). An incomplete grid gives a report marked INCOMPLETE
/// in its title and in report.json ("complete": false): its tables hold the finished cells
/// only, and it has no findings (each needs the grid). Throws std::runtime_error naming the
/// file on failure.
void write_report(const ReportData& data, const std::vector<Finding>& findings, const std::filesystem::path& dir,
                  const std::vector<FigureResult>& figures = {});

/// The figures of the report (see figures.hpp), built from `data`.
std::vector<Figure> report_figures(const ReportData& data);

/// The figures of one `simulate` run from its trajectory.csv (`vtolverify plot`); on bad
/// input returns nothing and sets `error` naming the file and line.
std::vector<Figure> run_figures(const std::filesystem::path& csv, std::string& error);

/// Renders the report's figures into dir/figures on `jobs` threads; see figures.hpp.
std::vector<FigureResult> render_report_figures(const ReportData& data, const std::filesystem::path& dir, int jobs);

}  // namespace vtol
