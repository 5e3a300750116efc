# Layer 3: what is computed from trajectories and gains: fitness (85), gain admissibility,
# the quasi-sliding band, chattering, discretisation mismatch, the falsifier (CMA-ES, pagmo2),
# and flights in SIMD lanes analysed as they fly (lanes.hpp).
vtolverify_layer(analysis
  SOURCES metrics.cpp admissibility.cpp radius_maps.cpp qsm.cpp chattering.cpp mismatch.cpp outer_loop.cpp margins.cpp signal_search.cpp falsifier.cpp
          horizon_falsifier.cpp interval.cpp rounded.cpp flown_rounding.cpp outer_enclosure.cpp certificate.cpp tuning.cpp online.cpp lanes.cpp lanes_scalar.cpp
  PUBLIC vtolverify::sim
  PRIVATE Pagmo::pagmo vtolverify_arb)
# The lane units: every unit performs exactly the operations its source writes
# (-ffp-contract=off, from the top CMakeLists.txt), so that 1, 4 and 8 lanes agree bit for
# bit; the instruction-set units on x86-64 only, with Eigen's alignment pinned to the baseline's
# and xsimd's namespace renamed per unit, so that no inline function of xsimd's compiled
# for one instruction set can be linked in for another (tests/check_isa_symbols.sh).
# Each lane unit is compiled alone, outside the layer's unity batches.
set_source_files_properties(lanes_scalar.cpp lanes_avx2.cpp lanes_avx512.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_sources(vtolverify_analysis PRIVATE lanes_avx2.cpp lanes_avx512.cpp)
  set_source_files_properties(lanes_avx2.cpp PROPERTIES COMPILE_OPTIONS
    "-mavx2;-mfma;-DEIGEN_MAX_STATIC_ALIGN_BYTES=16;-Dxsimd=xsimd_avx2")
  set_source_files_properties(lanes_avx512.cpp PROPERTIES COMPILE_OPTIONS
    "-mavx512f;-mfma;-DEIGEN_MAX_STATIC_ALIGN_BYTES=16;-Dxsimd=xsimd_avx512;$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>")
  target_compile_definitions(vtolverify_analysis PRIVATE VTOLVERIFY_HAVE_ISA_UNITS)
endif()
