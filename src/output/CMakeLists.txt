# Layer 4: results as files: a run's CSV and JSON, gnuplot figures.
vtolverify_layer(output
  SOURCES run_output.cpp figures.cpp document.cpp
  PUBLIC vtolverify::analysis
  PRIVATE Boost::iostreams Boost::system Boost::filesystem ZLIB::ZLIB md4c::md4c-html)
target_include_directories(vtolverify_output SYSTEM PRIVATE ${GNUPLOT_IOSTREAM_INCLUDE_DIR})
