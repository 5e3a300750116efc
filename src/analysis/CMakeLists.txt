# Layer 3: what is computed from trajectories and gains, in five rooms (docs/design.md, "Layers"):
#   measures  what a flight is measured by: fitness (85), the quasi-sliding band, chattering,
#             the discretisation mismatch, and their accumulators (online.hpp)
#   linear    the linearised loops: gain admissibility, spectral radii and their maps, the
#             outer cascade, margins, one channel's one-sample map
#   proofs    outward-rounded arithmetic and the certificate (Arb)
#   searches  searches that fly or certify: the falsifiers (CMA-ES, pagmo2) and the tuning
#   lanes     flights in SIMD lanes, analysed as they fly
vtolverify_layer(analysis
  SOURCES measures/metrics.cpp measures/qsm.cpp measures/chattering.cpp measures/mismatch.cpp measures/online.cpp
          linear/admissibility.cpp linear/radius_maps.cpp linear/outer_loop.cpp linear/margins.cpp
          proofs/interval.cpp proofs/rounded.cpp proofs/flown_rounding.cpp proofs/outer_enclosure.cpp proofs/envelope.cpp proofs/certificate.cpp proofs/certificate_flights.cpp
          searches/signal_search.cpp searches/falsifier.cpp searches/horizon_falsifier.cpp searches/tuning.cpp
          lanes/lanes.cpp lanes/lanes_scalar.cpp
  PUBLIC vtolverify::sim
  PRIVATE Pagmo::pagmo vtolverify_arb)
# The lane units: every unit performs exactly the operations its source writes
# (-ffp-contract=off, from the top CMakeLists.txt), so that 1, 4 and 8 lanes agree bit for
# bit; the instruction-set units on x86-64 only, with Eigen's alignment pinned to the baseline's
# and xsimd's namespace renamed per unit, so that no inline function of xsimd's compiled
# for one instruction set can be linked in for another (tests/check_isa_symbols.sh).
# Each lane unit is compiled alone, outside the layer's unity batches.
set_source_files_properties(lanes/lanes_scalar.cpp lanes/lanes_avx2.cpp lanes/lanes_avx512.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_sources(vtolverify_analysis PRIVATE lanes/lanes_avx2.cpp lanes/lanes_avx512.cpp)
  set_source_files_properties(lanes/lanes_avx2.cpp PROPERTIES COMPILE_OPTIONS
    "-mavx2;-mfma;-DEIGEN_MAX_STATIC_ALIGN_BYTES=16;-Dxsimd=xsimd_avx2")
  set_source_files_properties(lanes/lanes_avx512.cpp PROPERTIES COMPILE_OPTIONS
    "-mavx512f;-mfma;-DEIGEN_MAX_STATIC_ALIGN_BYTES=16;-Dxsimd=xsimd_avx512;$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>")
  target_compile_definitions(vtolverify_analysis PRIVATE VTOLVERIFY_HAVE_ISA_UNITS)
endif()
