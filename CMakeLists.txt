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
  # Coverage instrumentation everywhere; only the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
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
find_path(GNUPLOT_IOSTREAM_INCLUDE_DIR gnuplot-iostream.h REQUIRED)

configure_file(include/vtolverify/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/vtolverify/version.hpp @ONLY)
# verification/ data compiled into the program; edits re-run the configure step.
file(READ verification/paper_tables.csv VTV_PAPER_TABLES)
file(READ verification/errata.md VTV_ERRATA)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             verification/paper_tables.csv verification/errata.md)
configure_file(src/embedded.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded.cpp @ONLY)

add_library(vtolverify_warnings INTERFACE)
target_compile_options(vtolverify_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  $<$<BOOL:${VTOLVERIFY_WERROR}>:-Werror>)

# The library holds everything; the executable, tests and benchmark link it.
add_library(vtolverify_core
  src/plant.cpp
  src/design_model.cpp
  src/reference.cpp
  src/disturbance.cpp
  src/controller.cpp
  src/scenario.cpp
  src/ode.cpp
  src/cvode_integrator.cpp
  src/arkode_integrator.cpp
  src/simulator.cpp
  src/metrics.cpp
  src/admissibility.cpp
  src/qsm.cpp
  src/chattering.cpp
  src/mismatch.cpp
  src/output.cpp
  src/report.cpp
  src/figures.cpp
  src/report_figures.cpp
  src/campaign.cpp
  src/campaign_run.cpp
  src/campaign_output.cpp
  src/campaign_mpi.cpp
  src/interrupt.cpp
  src/cli.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded.cpp)
add_library(vtolverify::core ALIAS vtolverify_core)
if(VTOLVERIFY_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_link_libraries(vtolverify_core PRIVATE MPI::MPI_CXX)
  target_compile_definitions(vtolverify_core PRIVATE VTOLVERIFY_HAVE_MPI)
endif()
target_include_directories(vtolverify_core PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_include_directories(vtolverify_core SYSTEM PRIVATE ${GNUPLOT_IOSTREAM_INCLUDE_DIR})
target_link_libraries(vtolverify_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE toml11::toml11 CLI11::CLI11 Boost::iostreams Boost::system Boost::filesystem ZLIB::ZLIB
          SUNDIALS::cvode SUNDIALS::arkode SUNDIALS::nvecserial SUNDIALS::sunnonlinsolfixedpoint
          vtolverify_warnings)

add_executable(vtolverify src/main.cpp)
target_link_libraries(vtolverify PRIVATE vtolverify::core vtolverify_warnings)
# The executable sits at the top of the build tree: build/vtolverify.
set_target_properties(vtolverify PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(VTOLVERIFY_BENCH)
  add_executable(vtolverify_bench bench/bench_simulate.cpp)
  target_link_libraries(vtolverify_bench PRIVATE vtolverify::core vtolverify_warnings)
  set_target_properties(vtolverify_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()

if(VTOLVERIFY_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VTOLVERIFY_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(GNUInstallDirs)
install(TARGETS vtolverify RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
