# A standalone project using the installed vtolverify package (docs/library.md):
#   cmake -S examples/pd_attitude -B build-example -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build build-example && build-example/pd_attitude
cmake_minimum_required(VERSION 3.25)
project(pd_attitude LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(vtolverify 0.1 REQUIRED)
add_executable(pd_attitude main.cpp)
target_link_libraries(pd_attitude PRIVATE vtolverify::core)
