# The rattle benchmark through the installed C API (a C-only project):
#   cmake -S examples/c -B build/example-c -DCMAKE_PREFIX_PATH=<gearcore prefix>
#   cmake --build build/example-c && build/example-c/rattle_index_c R2
cmake_minimum_required(VERSION 3.18...3.31)
project(gearcore_example_c LANGUAGES C)

find_package(gearcore CONFIG REQUIRED)

add_executable(rattle_index_c rattle_index.c)
set_target_properties(rattle_index_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
  C_EXTENSIONS OFF)
# gearcore::c is the shared C API library: only gearcore/gearcore_c.h, no C++ needed.
target_link_libraries(rattle_index_c PRIVATE gearcore::c)
