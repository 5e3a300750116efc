# Layer 5: `vtolverify report`: the grid, the findings, the document and its figures.
# verification/ data compiled into the program; edits re-run the configure step.
file(READ ${PROJECT_SOURCE_DIR}/verification/paper_tables.csv VTV_PAPER_TABLES)
file(READ ${PROJECT_SOURCE_DIR}/verification/errata.md VTV_ERRATA)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/verification/paper_tables.csv ${PROJECT_SOURCE_DIR}/verification/errata.md)
configure_file(embedded.cpp.in ${PROJECT_BINARY_DIR}/generated/embedded.cpp @ONLY)
vtolverify_layer(report
  SOURCES grid.cpp variants.cpp paper_tables.cpp findings.cpp verdict_inputs.cpp sections.cpp report_json.cpp report.cpp report_figures.cpp robustness.cpp certify.cpp certificates.cpp repair.cpp repair_section.cpp tune.cpp assess.cpp assess_output.cpp ${PROJECT_BINARY_DIR}/generated/embedded.cpp
  PUBLIC vtolverify::output)
