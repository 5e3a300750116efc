#pragma once
// Internal to the report layer: the report as a document, section by section. Each section
// adds its paragraphs, tables and figures to the document, and every table (shown or not)
// to the list written as CSV.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "vtolverify/output/document.hpp"
#include "vtolverify/judgement/findings.hpp"
#include "vtolverify/studies/grid.hpp"

namespace vtol {

// A table with more rows than this is shown collapsed (its caption as the summary).
inline constexpr std::size_t kOpenTableRows = 24;

struct DocBuilder {
  const ReportData& d;
  const std::vector<FigureResult>& figs;
  const std::filesystem::path& dir;  // the report directory (figures/ inside it)
  Document doc;
  std::vector<Table> tables;  // every table, each written as NAME.csv

  void add(Table t);                              // shown, and written as CSV
  void csv_only(Table t);                         // written as CSV only
  void figures_of(const std::string& section);    // the figures of `section`, in order
};

/// 5d. The repair (repair_section.cpp).
void repair_section(DocBuilder& rb);

/// The whole report: `fs` are the evaluated findings (empty on an incomplete grid);
/// `tables_out` receives every table for its CSV.
Document build_document(const ReportData& d, const std::vector<Finding>& fs, std::vector<Table>& tables_out,
                        const std::vector<FigureResult>& figs, const std::filesystem::path& dir);

}  // namespace vtol
