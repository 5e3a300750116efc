cmake_minimum_required(VERSION 3.25)
project(vtolverify VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Sampled-data verification of a discrete-time quasi-sliding-mode VTOL controller")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VTOLVERIFY_TESTS "Build the Boost.Test suites and register them with CTest" ON)
option(VTOLVERIFY_BENCH "Build the benchmark executable" ON)
option(VTOLVERIFY_WERROR "Treat compiler warnings as errors" OFF)
option(VTOLVERIFY_MPI "Campaigns over MPI ranks (OpenMPI from Debian: libopenmpi-dev openmpi-bin)" OFF)
option(VTOLVERIFY_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VTOLVERIFY_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang; implies VTOLVERIFY_SANITIZE)" OFF)

# Sanitizers apply to every target, dependencies' inline code included: -O1 keeps the
# suite fast enough to run whole; a UB report is fatal, so a test cannot pass over one.
if(VTOLVERIFY_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VTOLVERIFY_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(VTOLVERIFY_SANITIZE ON)
  # Coverage instrumentation on the code the fuzzers explore: the layers (vtolverify_layer)
  # and the fuzz targets; only the fuzz targets link libFuzzer's main.
  set(VTOLVERIFY_COVERAGE_FLAGS -fsanitize=fuzzer-no-link)
endif()
if(VTOLVERIFY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(VTOLVERIFY_SANITIZED)
endif()

# All dependencies are Debian packages (see scripts/deps.sh).
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvode arkode nvecserial sunnonlinsolfixedpoint)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(toml11 3.7 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
# gnuplot-iostream is header-only over Boost.Iostreams; zlib decodes PNGs for the checks.
find_package(Boost 1.74 REQUIRED COMPONENTS iostreams system filesystem)
find_package(ZLIB REQUIRED)
# md4c (GitHub-dialect Markdown) renders the report's Markdown text as HTML.
find_package(md4c REQUIRED)
# pagmo2 (CMA-ES) drives the falsifier's search (analysis/falsifier.hpp).
find_package(pagmo REQUIRED)
# xsimd (header-only, in the system include path): the SIMD lanes (src/sim/lane_ops.hpp).
find_package(xsimd 8.1 REQUIRED)
find_path(GNUPLOT_IOSTREAM_INCLUDE_DIR gnuplot-iostream.h REQUIRED)
# Arb (FLINT's ball arithmetic; libflint-arb-dev) for the certificates' outward rounding.
find_path(ARB_INCLUDE_DIR arb.h REQUIRED)
find_library(ARB_LIBRARY NAMES flint-arb arb REQUIRED)
find_library(FLINT_LIBRARY NAMES flint REQUIRED)
add_library(vtolverify_arb INTERFACE)
target_include_directories(vtolverify_arb INTERFACE ${ARB_INCLUDE_DIR})
target_link_libraries(vtolverify_arb INTERFACE ${ARB_LIBRARY} ${FLINT_LIBRARY})

include(GNUInstallDirs)
configure_file(include/vtolverify/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/vtolverify/version.hpp @ONLY)

# Every unit performs exactly the floating-point operations its source writes: no
# contraction of a*b+c into a fused multiply-add, whatever -m flags a unit or a user's
# CMAKE_CXX_FLAGS add, so that a flight gives the same bits on every CPU (docs/lanes.md).
add_compile_options(-ffp-contract=off)
# A compiler cache, where one is installed (it changes no output, only rebuild times).
find_program(VTOLVERIFY_CCACHE ccache)
if(VTOLVERIFY_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${VTOLVERIFY_CCACHE})
endif()

add_library(vtolverify_warnings INTERFACE)
target_compile_options(vtolverify_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  $<$<BOOL:${VTOLVERIFY_WERROR}>:-Werror>)

# One static library per layer, in the order data flows (docs/design.md, "Layers"); each
# links only the layers below it, and tests/check_layers.py fails on an include that
# reaches upwards. vtolverify::core is all of them, for the executable, tests and benchmark.
#   io -> model -> sim -> analysis -> output -> {studies -> judgement -> rendering, campaign} -> cli
function(vtolverify_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(vtolverify_${name} STATIC ${L_SOURCES})
  add_library(vtolverify::${name} ALIAS vtolverify_${name})
  target_include_directories(vtolverify_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(vtolverify_${name} PROPERTIES EXPORT_NAME ${name})
  # Internal headers of a layer (src/<layer>/*.hpp) are reached as "<layer>/name.hpp".
  target_include_directories(vtolverify_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(vtolverify_${name} PUBLIC ${L_PUBLIC} PRIVATE ${L_PRIVATE} vtolverify_warnings)
  target_compile_options(vtolverify_${name} PRIVATE ${VTOLVERIFY_COVERAGE_FLAGS})
  # Unity batches of four units: the layers' units share heavy headers (Eigen, CLI11,
  # toml11, nlohmann-json) whose parsing and instantiation would otherwise be paid per unit.
  # A unit with its own flags (the lanes' instruction sets) is compiled alone.
  set_target_properties(vtolverify_${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
endfunction()

foreach(layer io model sim analysis output studies judgement rendering campaign cli)
  add_subdirectory(src/${layer})
endforeach()

add_library(vtolverify_core INTERFACE)
target_link_libraries(vtolverify_core INTERFACE vtolverify::cli)
add_library(vtolverify::core ALIAS vtolverify_core)
set_target_properties(vtolverify_core PROPERTIES EXPORT_NAME core)

add_executable(vtolverify src/cli/main.cpp)
target_link_libraries(vtolverify PRIVATE vtolverify::core vtolverify_warnings)
# The executable sits at the top of the build tree: build/vtolverify.
set_target_properties(vtolverify PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(VTOLVERIFY_BENCH)
  add_executable(vtolverify_bench bench/bench_simulate.cpp)
  target_link_libraries(vtolverify_bench PRIVATE vtolverify::core vtolverify_warnings)
  set_target_properties(vtolverify_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  add_executable(vtolverify_bench_lanes bench/bench_lanes.cpp)
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
    target_sources(vtolverify_bench_lanes PRIVATE bench/soundness_avx2.cpp)
    target_compile_definitions(vtolverify_bench_lanes PRIVATE VTOLVERIFY_BENCH_AVX2)
    set_source_files_properties(bench/soundness_avx2.cpp PROPERTIES COMPILE_OPTIONS
      "-mavx2;-mfma;-DEIGEN_MAX_STATIC_ALIGN_BYTES=16;-Dxsimd=xsimd_avx2")
  endif()
  target_link_libraries(vtolverify_bench_lanes PRIVATE vtolverify::core vtolverify_warnings)
  target_include_directories(vtolverify_bench_lanes PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(vtolverify_bench_lanes PRIVATE -ffp-contract=off)
  set_target_properties(vtolverify_bench_lanes PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  add_executable(vtolverify_bench_certify bench/bench_certify.cpp)
  target_link_libraries(vtolverify_bench_certify PRIVATE vtolverify::core vtolverify_warnings)
  set_target_properties(vtolverify_bench_certify PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  add_executable(vtolverify_bench_repair bench/bench_repair.cpp)
  target_link_libraries(vtolverify_bench_repair PRIVATE vtolverify::core vtolverify_warnings)
  set_target_properties(vtolverify_bench_repair PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  add_executable(vtolverify_bench_signoff bench/bench_signoff.cpp)
  target_link_libraries(vtolverify_bench_signoff PRIVATE vtolverify::core vtolverify_warnings)
  set_target_properties(vtolverify_bench_signoff PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()

if(VTOLVERIFY_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VTOLVERIFY_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

install(TARGETS vtolverify RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The library (docs/library.md): the public headers, the layers' static libraries and a
# CMake package, so that another project does find_package(vtolverify) and links
# vtolverify::core. The layers' internal headers (src/<layer>/*.hpp) stay out.
install(DIRECTORY include/vtolverify DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/vtolverify/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vtolverify)
# Arb and the warnings are link-only dependencies of the layers; the package config
# points vtolverify::arb at the installing machine's Arb and FLINT.
set_target_properties(vtolverify_arb PROPERTIES EXPORT_NAME arb)
set_target_properties(vtolverify_warnings PROPERTIES EXPORT_NAME warnings)
set(vtolverify_layers)
foreach(layer io model sim analysis output studies judgement rendering campaign cli)
  list(APPEND vtolverify_layers vtolverify_${layer})
endforeach()
install(TARGETS ${vtolverify_layers} vtolverify_core vtolverify_arb vtolverify_warnings
        EXPORT vtolverifyTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
set(vtolverify_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/vtolverify)
install(EXPORT vtolverifyTargets NAMESPACE vtolverify:: DESTINATION ${vtolverify_cmake_dir})
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/vtolverifyConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/vtolverifyConfig.cmake INSTALL_DESTINATION ${vtolverify_cmake_dir})
# 0.y: a minor version may change the interface, so only the same minor version matches.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/vtolverifyConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/vtolverifyConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/vtolverifyConfigVersion.cmake
        DESTINATION ${vtolverify_cmake_dir})
