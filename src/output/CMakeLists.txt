# Layer 4: results as files: a run's CSV and JSON, gnuplot figures.
# plots/style.gp compiled into the program; edits re-run the configure step.
file(READ ${PROJECT_SOURCE_DIR}/plots/style.gp VTV_FIGURE_STYLE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/plots/style.gp)
configure_file(style.cpp.in ${PROJECT_BINARY_DIR}/generated/style.cpp @ONLY)
vtolverify_layer(output
  SOURCES run_output.cpp figures.cpp document.cpp ${PROJECT_BINARY_DIR}/generated/style.cpp
  PUBLIC vtolverify::analysis
  PRIVATE Boost::iostreams Boost::system Boost::filesystem ZLIB::ZLIB md4c::md4c-html)
target_include_directories(vtolverify_output SYSTEM PRIVATE ${GNUPLOT_IOSTREAM_INCLUDE_DIR})
