# Layer 3: what is computed from trajectories and gains: fitness (85), gain admissibility,
# the quasi-sliding band, chattering, discretisation mismatch.
vtolverify_layer(analysis
  SOURCES metrics.cpp admissibility.cpp qsm.cpp chattering.cpp mismatch.cpp outer_loop.cpp
          interval.cpp certificate.cpp
  PUBLIC vtolverify::sim
  PRIVATE vtolverify_arb)
