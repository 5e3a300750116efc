# Layer 7: rendering only. The report, and the certify, tune and assess outputs, as
# Markdown, HTML, JSON, CSV and gnuplot figures, from the studies' data and the judgement's
# findings. Nothing here flies or analyses (tests/check_layers.py).
vtolverify_layer(rendering
  SOURCES sections.cpp repair_section.cpp report_json.cpp report.cpp report_figures.cpp assess_output.cpp certify_output.cpp tune_output.cpp
  PUBLIC vtolverify::judgement)
