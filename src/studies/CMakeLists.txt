# Layer 5: the studies that fly and return data: the report's grid (ReportData), its
# variant, the robustness searches, the certificates, the repair, and the certify, tune and
# assess commands' runs.
vtolverify_layer(studies
  SOURCES grid.cpp variants.cpp robustness.cpp certify.cpp certificates.cpp repair.cpp tune.cpp assess.cpp
  PUBLIC vtolverify::output)
