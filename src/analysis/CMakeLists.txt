# Layer 3: what is computed from trajectories and gains: fitness (85), gain admissibility,
# the quasi-sliding band, chattering, discretisation mismatch, the falsifier (CMA-ES, pagmo2).
vtolverify_layer(analysis
  SOURCES metrics.cpp admissibility.cpp qsm.cpp chattering.cpp mismatch.cpp outer_loop.cpp falsifier.cpp
          interval.cpp certificate.cpp tuning.cpp online.cpp
  PUBLIC vtolverify::sim
  PRIVATE Pagmo::pagmo vtolverify_arb)
