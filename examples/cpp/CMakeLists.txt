# The rattle benchmark through the installed C++ core:
#   cmake -S examples/cpp -B build/example-cpp -DCMAKE_PREFIX_PATH=<gearcore prefix>
#   cmake --build build/example-cpp && build/example-cpp/rattle_index R2
cmake_minimum_required(VERSION 3.18...3.31)
project(gearcore_example_cpp LANGUAGES CXX)

find_package(gearcore CONFIG REQUIRED)

add_executable(rattle_index rattle_index.cpp)
# gearcore::core brings the headers, C++17, Eigen, CVODE and threads.
target_link_libraries(rattle_index PRIVATE gearcore::core)
