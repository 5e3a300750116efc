# Layer 5 (beside studies): campaigns over axes, their runs, rows, aggregates and MPI.
vtolverify_layer(campaign
  SOURCES reader.cpp run.cpp rows.cpp aggregate.cpp statistics.cpp driver.cpp output.cpp mpi.cpp
  PUBLIC vtolverify::output
  PRIVATE toml11::toml11 Boost::headers)  # Boost.Math: the Clopper–Pearson bounds
if(VTOLVERIFY_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_link_libraries(vtolverify_campaign PRIVATE MPI::MPI_CXX)
  target_compile_definitions(vtolverify_campaign PRIVATE VTOLVERIFY_HAVE_MPI)
endif()
