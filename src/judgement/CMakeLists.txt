# Layer 6: the judgement of the studies' data: the findings and their thresholds, the
# paper's published tables, and the verification/ data compiled into the program (edits
# re-run the configure step).
file(READ ${PROJECT_SOURCE_DIR}/verification/paper_tables.csv VTV_PAPER_TABLES)
file(READ ${PROJECT_SOURCE_DIR}/verification/errata.md VTV_ERRATA)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/verification/paper_tables.csv ${PROJECT_SOURCE_DIR}/verification/errata.md)
configure_file(embedded.cpp.in ${PROJECT_BINARY_DIR}/generated/embedded.cpp @ONLY)
vtolverify_layer(judgement
  SOURCES paper_tables.cpp findings.cpp own_findings.cpp verdict_inputs.cpp robustness_text.cpp certificate_check.cpp ${PROJECT_BINARY_DIR}/generated/embedded.cpp
  PUBLIC vtolverify::studies)
