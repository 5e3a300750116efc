# Layer 6: the command line (main.cpp is the executable's, in the top CMakeLists.txt).
vtolverify_layer(cli
  SOURCES cli.cpp
  PUBLIC vtolverify::report vtolverify::campaign
  PRIVATE CLI11::CLI11)
