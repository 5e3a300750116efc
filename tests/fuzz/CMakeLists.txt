# libFuzzer targets (clang, -DVTOLVERIFY_FUZZ=ON). Run one for a bounded time on a copy of
# its seed corpus, e.g.  build-asan/fuzz_scenario -max_total_time=30 corpus-copy/ SEED_DIR
# (scripts/run-tests.sh does this for each). Every crash it finds goes into
# tests/fuzz/corpus/<target>/ as a regression input (replayed by CTest in every build).
foreach(target scenario campaign cli)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE vtolverify::core vtolverify_warnings)
  target_compile_options(fuzz_${target} PRIVATE ${VTOLVERIFY_COVERAGE_FLAGS})
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endforeach()
