# Layer 2: the simulator (zero-order hold over the true plant, or the Euler model), its
# integrators (CVODE, ARKODE, RK4) and the trajectory it records.
vtolverify_layer(sim
  SOURCES ode.cpp cvode_integrator.cpp arkode_integrator.cpp simulator.cpp lane_run.cpp
  PUBLIC vtolverify::model
  PRIVATE SUNDIALS::cvode SUNDIALS::arkode SUNDIALS::nvecserial SUNDIALS::sunnonlinsolfixedpoint)
