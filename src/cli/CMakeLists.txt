# Layer 6: the command line (main.cpp is the executable's, in the top CMakeLists.txt).
vtolverify_layer(cli
  SOURCES cli.cpp common.cpp cmd_simulate.cpp cmd_campaign.cpp cmd_check_gains.cpp cmd_report.cpp
          cmd_certify.cpp cmd_tune.cpp cmd_assess.cpp
  PUBLIC vtolverify::rendering vtolverify::campaign
  PRIVATE CLI11::CLI11)
