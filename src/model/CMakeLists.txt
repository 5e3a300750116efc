# Layer 1: the plant (1)-(6), the design model (19)-(24), the controller, the mission and
# disturbances, and the scenario that configures them (read from TOML). No solver type.
vtolverify_layer(model
  SOURCES plant.cpp design_model.cpp reference.cpp disturbance.cpp disturbance_table.cpp
          controller.cpp solver_settings.cpp scenario.cpp settings.cpp
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json vtolverify::io
  PRIVATE toml11::toml11)
# The flown arithmetic's headers (elementary.hpp, kernel.hpp) give the same bits everywhere
# only without contraction: every unit that links the library, inside this tree or outside
# (the installed package), compiles with -ffp-contract=off.
target_compile_options(vtolverify_model PUBLIC -ffp-contract=off)
