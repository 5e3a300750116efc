find_package(Boost 1.74 REQUIRED COMPONENTS unit_test_framework)

# One test executable per module, registered with CTest. A test's own code is compiled at
# -O1 (-O0 under the sanitizers, but OPTIMISED suites): what it tests is the library, built as the build type
# says; the lower level halves the tests' compile time and, with -ffp-contract=off, gives
# the same floating-point results as -O3 (test_lanes checks it: its lane flights, compiled
# here, equal the library's bit for bit).
# A suite that flies in its own unit (the lanes, the accumulator) says OPTIMISED: -O1 in
# every build. (The level is chosen here, once: CMake drops a repeated -O1, so a later
# target_compile_options(-O1) cannot undo the -O0.)
function(vtolverify_add_test name)
  add_executable(test_${name} test_${name}.cpp)
  if("OPTIMISED" IN_LIST ARGN OR NOT VTOLVERIFY_SANITIZE)
    target_compile_options(test_${name} PRIVATE -O1)
  else()
    target_compile_options(test_${name} PRIVATE -O0)
  endif()
  target_link_libraries(test_${name} PRIVATE vtolverify::core Boost::unit_test_framework
                        vtolverify_warnings)
  target_compile_definitions(test_${name} PRIVATE BOOST_TEST_DYN_LINK
    VTOLVERIFY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    VTOLVERIFY_EXE="$<TARGET_FILE:vtolverify>")
  # A case labelled end_to_end (Boost.Test's label decorator: a flight-heavy case) runs in
  # the Release suite only, like the CTest tests of that label (scripts/run-tests.sh).
  if(VTOLVERIFY_SANITIZE)
    add_test(NAME ${name} COMMAND test_${name} "--run_test=!@end_to_end")
  else()
    add_test(NAME ${name} COMMAND test_${name})
  endif()
endfunction()

vtolverify_add_test(plant)
vtolverify_add_test(design_model)
vtolverify_add_test(reference)
vtolverify_add_test(controller)
vtolverify_add_test(integrator)
vtolverify_add_test(metrics)
vtolverify_add_test(scenario)
vtolverify_add_test(settings)
vtolverify_add_test(simulator)
vtolverify_add_test(admissibility)
vtolverify_add_test(outer_loop)
vtolverify_add_test(analyses)
vtolverify_add_test(figures)
vtolverify_add_test(document)
vtolverify_add_test(rendering)
vtolverify_add_test(robustness)
vtolverify_add_test(effects)
vtolverify_add_test(campaign)
vtolverify_add_test(outputs)
vtolverify_add_test(faults)
vtolverify_add_test(variants)
vtolverify_add_test(guards)
vtolverify_add_test(replay)
vtolverify_add_test(table)
vtolverify_add_test(falsifier)
vtolverify_add_test(zoh_design)
vtolverify_add_test(tuning)
vtolverify_add_test(assess)
vtolverify_add_test(control_law)
vtolverify_add_test(statistics)
# The installed package from outside: install into a scratch prefix, build and run
# examples/pd_attitude against it alone (examples/check_installed.sh). Needs the whole build
# (the install takes every layer and the executable); not in the sanitizer build, whose
# instrumented libraries an uninstrumented example could not link.
if(NOT VTOLVERIFY_SANITIZE)
  add_test(NAME installed_example
           COMMAND ${PROJECT_SOURCE_DIR}/examples/check_installed.sh ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/installed_example ${CMAKE_CXX_COMPILER})
endif()
# The fault tests reach the library's internal readers and the campaign directory lock.
target_include_directories(test_faults PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(test_faults PRIVATE toml11::toml11)
# Signals, kills and restarts, unwritable directories and full disks, through the executable.
add_test(NAME faults_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/faults_cli.sh $<TARGET_FILE:vtolverify> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/faults_cli)
# The CLI, replay and table tests run the executable.
add_dependencies(test_statistics vtolverify)  # its bad-input cases run the executable
add_dependencies(test_replay vtolverify)
add_dependencies(test_table vtolverify)
add_dependencies(test_tuning vtolverify)
add_dependencies(test_assess vtolverify)
# CI: the campaign under `mpirun -np 2` against the threaded result (needs VTOLVERIFY_MPI).
if(VTOLVERIFY_MPI)
  add_test(NAME campaign_mpi
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_campaign.sh $<TARGET_FILE:vtolverify>
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/mpi_campaign.toml ${CMAKE_CURRENT_BINARY_DIR}/mpi_campaign)
endif()
# The fuzz corpus as regression tests in every build: each target's LLVMFuzzerTestOneInput
# over tests/fuzz/corpus/<target> (run from the source tree, where the CLI seeds' paths are).
foreach(target scenario campaign cli)
  add_executable(fuzz_replay_${target} fuzz/fuzz_${target}.cpp fuzz/replay_main.cpp)
  target_link_libraries(fuzz_replay_${target} PRIVATE vtolverify::core vtolverify_warnings)
  add_test(NAME fuzz_corpus_${target}
           COMMAND fuzz_replay_${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${target}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endforeach()
# The layers: no file includes a header of a higher layer (and the checker catches one).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layers COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME layers_self_test COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py --self-test)
vtolverify_add_test(certificate)
vtolverify_add_test(certify)
add_dependencies(test_certify vtolverify)
# The three end-to-end suites that drive the executable over whole flights, reports and
# faults (60 to 75 s each in Release on 2 cores, 4 to 5 times that under the sanitizers): the Release
# pass runs them; the sanitizer pass (scripts/run-tests.sh) leaves them out, its fuzz
# targets and every other suite covering the same code under ASan + UBSan.
# The sanitizer build does not even build the two end-to-end executables.
if(NOT VTOLVERIFY_SANITIZE)
  vtolverify_add_test(report)
  vtolverify_add_test(cli)
  add_dependencies(test_cli vtolverify)
  set_tests_properties(cli report PROPERTIES LABELS end_to_end)
endif()
set_tests_properties(faults_cli PROPERTIES LABELS end_to_end)

# The lane-parallel simulator: scalar lanes in the test, AVX2 lanes in their own unit.
# Its lane flights are compiled here, not in the library (at -O0 the suite takes 196 s under
# the sanitizers).
vtolverify_add_test(lanes OPTIMISED)
target_sources(test_lanes PRIVATE lanes/avx2.cpp lanes/avx512.cpp)
target_include_directories(test_lanes PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
set_source_files_properties(lanes/avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-DEIGEN_MAX_STATIC_ALIGN_BYTES=16;-Dxsimd=xsimd_avx2")
set_source_files_properties(lanes/avx512.cpp PROPERTIES COMPILE_OPTIONS
  "-mavx512f;-mfma;-DEIGEN_MAX_STATIC_ALIGN_BYTES=16;-Dxsimd=xsimd_avx512;$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_test(NAME isa_symbols COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_isa_symbols.sh
           $<TARGET_OBJECTS:vtolverify_analysis> COMMAND_EXPAND_LISTS)
endif()
vtolverify_add_test(campaign_lanes)
# The loop's elementary functions against Arb (model/elementary.hpp).
vtolverify_add_test(elementary)
target_link_libraries(test_elementary PRIVATE vtolverify_arb)
# The rounding bounds of the flown code (analysis/proofs/rounded.hpp) against Arb at random points.
vtolverify_add_test(rounded)
target_link_libraries(test_rounded PRIVATE vtolverify_arb)
# The online analyses (the internal header analysis/measures/online.hpp): 4 AVX2 + FMA lanes in
# test_online_lanes.cpp against one lane, bit for bit, so no fused multiply-add the source
# does not ask for in either file; only the lanes file is built for AVX2 (Eigen's Sample
# changes size under AVX, so it never includes sim/trajectory.hpp).
vtolverify_add_test(online OPTIMISED)  # the accumulator runs in this unit
target_sources(test_online PRIVATE test_online_lanes.cpp)
target_include_directories(test_online PRIVATE ${PROJECT_SOURCE_DIR}/src)
set_source_files_properties(test_online.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
set_source_files_properties(test_online_lanes.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=off;-DEIGEN_MAX_STATIC_ALIGN_BYTES=16;-Dxsimd=xsimd_avx2")

# The longest suites start first (CTest runs higher COST first; a fresh clone has no timing
# history): their seconds in each pass, measured on 2 cores (2026-12-25).
if(VTOLVERIFY_SANITIZE)
  set(VTOLVERIFY_LONG_TESTS certificate 34 tuning 27 certify 24 campaign_mpi 23 online 20 falsifier 18 effects 16
      lanes 15 campaign_lanes 14 robustness 12)
else()
  set(VTOLVERIFY_LONG_TESTS report 64 faults_cli 38 assess 37 certify 25 tuning 20 cli 18 campaign_lanes 15
      certificate 13 online 8 variants 5)
endif()
while(VTOLVERIFY_LONG_TESTS)
  list(POP_FRONT VTOLVERIFY_LONG_TESTS test seconds)
  if(TEST ${test})  # campaign_mpi exists only with VTOLVERIFY_MPI
    set_tests_properties(${test} PROPERTIES COST ${seconds})
  endif()
endwhile()
