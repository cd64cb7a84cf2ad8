cmake_minimum_required(VERSION 3.18...3.31)
# The package version comes from python/gearcore/_version.py, the C API version from
# gearcore_c.h (cmake/gearcoreVersion.cmake): written once each.
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/gearcoreVersion.cmake)
project(gearcore VERSION ${GEARCORE_VERSION} DESCRIPTION "Gear-train vibration simulation core"
  LANGUAGES CXX)

option(GEARCORE_PYTHON "Build the Python extension module gearcore._core" ON)
option(GEARCORE_TESTS "Build the C++ tests (ctest)" OFF)
option(GEARCORE_WERROR "Treat compiler warnings as errors" OFF)
option(GEARCORE_INSTALL "Install the C++ core and the C API (component 'development')" ON)
option(GEARCORE_STATIC_SUNDIALS "Link SUNDIALS' static libraries (self-contained wheels)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
include(GNUInstallDirs)

# Dependencies come from the system (Debian: libeigen3-dev, libsundials-dev) through
# find_package only (cmake/gearcoreDependencies.cmake: a message naming the package per
# platform when one is missing; GEARCORE_SUNDIALS_LIBS, static or shared). Imported
# targets' include directories are SYSTEM includes, so the warnings below apply to
# gearcore's code alone.
# The same calls are repeated by the installed package config (cmake/gearcoreConfig.cmake.in).
set(GEARCORE_SUNDIALS_COMPONENTS cvode nvecserial sunlinsoldense sunmatrixdense)
include(cmake/gearcoreDependencies.cmake)
find_package(Threads REQUIRED)  # std::thread in the batch runner and the signal kernels

add_library(gearcore_warnings INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(gearcore_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wno-sign-conversion $<$<BOOL:${GEARCORE_WERROR}>:-Werror>)
endif()

# The core: no Python in it, embeddable.
add_library(gearcore_core STATIC
  cpp/src/clearance.cpp
  cpp/src/batch.cpp
  cpp/src/clutch_damper.cpp
  cpp/src/cvode_solver.cpp
  cpp/src/defaults.cpp
  cpp/src/drag.cpp
  cpp/src/element.cpp
  cpp/src/gear_mesh.cpp
  cpp/src/linearization.cpp
  cpp/src/moments.cpp
  cpp/src/model.cpp
  cpp/src/network.cpp
  cpp/src/rack_mesh.cpp
  cpp/src/rattle.cpp
  cpp/src/solution.cpp
  cpp/src/spring_damper.cpp
  cpp/src/stick_slip.cpp
)
add_library(gearcore::core ALIAS gearcore_core)
# Installed as libgearcore.a, imported by consumers as gearcore::core.
set_target_properties(gearcore_core PROPERTIES POSITION_INDEPENDENT_CODE ON
  OUTPUT_NAME gearcore EXPORT_NAME core)
target_compile_features(gearcore_core PUBLIC cxx_std_17)  # the headers use std::optional
# The signal reductions' inner loops (cpp/src/moments_kernel.cpp), compiled once for the
# baseline and, on x86-64, once for AVX2 + FMA; moments.cpp dispatches at run time.
# `omp simd` vectorizes without OpenMP's runtime or -ffast-math; contracting a*b+c into
# an FMA (one rounding instead of two) is allowed there.
set(GEARCORE_KERNEL_VARIANTS base)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  list(APPEND GEARCORE_KERNEL_VARIANTS avx2)
  target_compile_definitions(gearcore_core PRIVATE GEARCORE_HAVE_AVX2_KERNELS)
endif()
foreach(variant IN LISTS GEARCORE_KERNEL_VARIANTS)
  add_library(gearcore_kernel_${variant} OBJECT cpp/src/moments_kernel.cpp)
  set_target_properties(gearcore_kernel_${variant} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(gearcore_kernel_${variant} PRIVATE cpp/include cpp/src)
  target_compile_definitions(gearcore_kernel_${variant} PRIVATE GEARCORE_KERNEL_NS=kernel_${variant})
  target_link_libraries(gearcore_kernel_${variant} PRIVATE gearcore_warnings)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(gearcore_kernel_${variant} PRIVATE -fopenmp-simd -ffp-contract=fast
      $<$<STREQUAL:${variant},avx2>:-mavx2 -mfma>)
  endif()
  target_sources(gearcore_core PRIVATE $<TARGET_OBJECTS:gearcore_kernel_${variant}>)
endforeach()
# Public headers in cpp/include/gearcore/ (installed; gearcore.hpp includes them all),
# internal ones beside their sources in cpp/src/ (never installed).
target_include_directories(gearcore_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
target_link_libraries(gearcore_core
  PUBLIC Eigen3::Eigen
  PRIVATE ${GEARCORE_SUNDIALS_LIBS} Threads::Threads $<BUILD_INTERFACE:gearcore_warnings>)

# The C API (cpp/capi/c_api.cpp; its header, installed as gearcore/gearcore_c.h, is
# cpp/include/gearcore/gearcore_c.h): a shared library exporting only the gearcore_*
# functions, with the core linked in and hidden, so C programs and other languages' FFIs
# (ctypes, ...) need neither the C++ headers nor a C++ linker.
add_library(gearcore_c SHARED cpp/capi/c_api.cpp)
add_library(gearcore::c ALIAS gearcore_c)
# SOVERSION = GEARCORE_C_API_VERSION of gearcore_c.h, read from the header, not the
# package version. The rule: the C API version goes up with every change of gearcore_c.h
# a program compiled against the previous header could notice (a function or struct
# changed or removed; while gearcore is 0.x, additions too), and the soname
# (libgearcore_c.so.N) with it, so the loader refuses a library of another C API instead
# of a program calling into it blindly; gearcore_api_version() tells a program at run
# time which one it got. Package releases that leave the header alone keep the soname.
set_target_properties(gearcore_c PROPERTIES EXPORT_NAME c SOVERSION ${GEARCORE_C_API_VERSION}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# gearcore_version(): the full package version ("0.2.0rc1"), as gearcore.__version__.
target_compile_definitions(gearcore_c PRIVATE GEARCORE_C_BUILDING
  GEARCORE_VERSION="${GEARCORE_VERSION_FULL}")
# Built with the core, the C API shares its argument checks (cpp/src/validate.hpp), so
# its messages read as the C++ API's.
target_include_directories(gearcore_c PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
target_link_libraries(gearcore_c PRIVATE gearcore_core gearcore_warnings)
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  # The core's objects come from a static library: keep their symbols out of the
  # shared library's interface.
  target_link_options(gearcore_c PRIVATE "LINKER:--exclude-libs,ALL")
endif()

if(GEARCORE_PYTHON)
  # requires-python of pyproject.toml: modelfile.py needs tomllib (3.11).
  find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.11 CONFIG REQUIRED)
  pybind11_add_module(_core MODULE
    cpp/bindings/module.cpp
    cpp/bindings/bind_model.cpp
    cpp/bindings/bind_simulate.cpp
    cpp/bindings/bind_linear.cpp
    cpp/bindings/bind_signal.cpp
    cpp/bindings/bind_sweep.cpp
    cpp/bindings/bind_queries.cpp
  )
  target_link_libraries(_core PRIVATE gearcore::core gearcore_warnings)
  if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
    # Static SUNDIALS and the core live inside the module: keep their symbols out of its
    # dynamic symbol table, so another extension loading its own SUNDIALS into the same
    # process neither binds to ours nor we to theirs.
    target_link_options(_core PRIVATE "LINKER:--exclude-libs,ALL")
  endif()
  # Component 'python': the only one the wheel installs (pyproject.toml install.components).
  install(TARGETS _core LIBRARY DESTINATION gearcore COMPONENT python)
endif()

# `cmake --install <build> --component development --prefix <prefix>`: the static core,
# the C API library, the public headers and the CMake package (find_package(gearcore)).
if(GEARCORE_INSTALL)
  include(CMakePackageConfigHelpers)
  set(GEARCORE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/gearcore)
  install(TARGETS gearcore_core gearcore_c EXPORT gearcoreTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT development)
  install(DIRECTORY cpp/include/gearcore DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
    COMPONENT development)
  install(EXPORT gearcoreTargets NAMESPACE gearcore:: DESTINATION ${GEARCORE_CMAKE_DIR}
    COMPONENT development)
  configure_package_config_file(cmake/gearcoreConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/gearcoreConfig.cmake INSTALL_DESTINATION ${GEARCORE_CMAKE_DIR})
  # 0.x: a minor version may change the API.
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gearcoreConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gearcoreConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/gearcoreConfigVersion.cmake
    DESTINATION ${GEARCORE_CMAKE_DIR} COMPONENT development)
endif()

if(GEARCORE_TESTS)
  enable_testing()
  find_package(doctest REQUIRED)
  add_executable(gearcore_cpp_tests
    cpp/tests/main.cpp
    cpp/tests/test_angle_load.cpp
    cpp/tests/test_batch.cpp
    cpp/tests/test_c_api.cpp
    cpp/tests/test_clutch_damper.cpp
    cpp/tests/test_elements.cpp
    cpp/tests/test_gear_mesh.cpp
    cpp/tests/test_grazing.cpp
    cpp/tests/test_linearization.cpp
    cpp/tests/test_moments.cpp
    cpp/tests/test_motion.cpp
    cpp/tests/test_rack_mesh.cpp
    cpp/tests/test_rattle.cpp
    cpp/tests/test_simulate.cpp
    cpp/tests/test_start_on_surface.cpp
    cpp/tests/test_stick_slip.cpp
    cpp/tests/test_window.cpp
  )
  # The tests also reach the core's internal headers (the Network, the argument checks).
  target_include_directories(gearcore_cpp_tests PRIVATE cpp/src)
  target_link_libraries(gearcore_cpp_tests PRIVATE gearcore::core gearcore::c doctest::doctest
    gearcore_warnings)
  add_test(NAME gearcore_cpp_tests COMMAND gearcore_cpp_tests)

  # The public/private boundary, checked at build time: every header under
  # cpp/include/gearcore/ compiles on its own with nothing but the public include
  # directory (and Eigen) on the path, so none of them reaches into cpp/src/; and the
  # umbrella gearcore.hpp names every C++ one.
  file(GLOB_RECURSE _gearcore_public_headers RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include
    CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include/gearcore/*.hpp
    ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include/gearcore/*.h)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include/gearcore/gearcore.hpp _gearcore_umbrella)
  set(_gearcore_header_checks)
  foreach(header IN LISTS _gearcore_public_headers)
    if(header MATCHES "\\.hpp$" AND NOT header STREQUAL "gearcore/gearcore.hpp")
      string(FIND "${_gearcore_umbrella}" "#include \"${header}\"" _found)
      if(_found EQUAL -1)
        message(FATAL_ERROR
          "gearcore: cpp/include/gearcore/gearcore.hpp does not include ${header}")
      endif()
    endif()
    string(MAKE_C_IDENTIFIER "${header}" _id)
    set(_check ${CMAKE_CURRENT_BINARY_DIR}/header_check/${_id}.cpp)
    file(CONFIGURE OUTPUT ${_check} CONTENT "#include \"${header}\"  // compiles on its own\n")
    list(APPEND _gearcore_header_checks ${_check})
  endforeach()
  add_library(gearcore_header_check OBJECT ${_gearcore_header_checks})
  target_include_directories(gearcore_header_check PRIVATE cpp/include)
  target_link_libraries(gearcore_header_check PRIVATE Eigen3::Eigen gearcore_warnings)
  add_dependencies(gearcore_cpp_tests gearcore_header_check)
endif()

# The performance floor of bench/: a bare CVODE program for the rattle benchmark cases,
# built beside the tests so the benchmarks find it in the same build directory.
if(GEARCORE_TESTS)
  add_executable(gearcore_rattle_floor bench/floor/rattle_floor.cpp)
  target_link_libraries(gearcore_rattle_floor PRIVATE ${GEARCORE_SUNDIALS_LIBS})
endif()
