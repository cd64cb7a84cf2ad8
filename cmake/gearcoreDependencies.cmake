# Eigen and SUNDIALS, found through their CMake packages only (no downloads, nothing
# vendored). A machine without them gets one message naming the package to install on
# each platform instead of CMake's generic "Could not find a package configuration file".
#
# GEARCORE_STATIC_SUNDIALS=ON links SUNDIALS' static archives (SUNDIALS::<c>_static), so
# the extension module and the C library carry CVODE and need no libsundials at run time:
# what a self-contained wheel needs (pyproject.toml turns it on for pip builds).

set(_gearcore_install_hint
  "Install it with your package manager, then build again:\n"
  "  Debian/Ubuntu:  apt-get install libeigen3-dev libsundials-dev\n"
  "  Fedora:         dnf install eigen3-devel sundials-devel\n"
  "  Homebrew:       brew install eigen sundials\n"
  "  conda-forge:    conda install -c conda-forge eigen sundials\n"
  "If it is installed under a non-standard prefix, pass -DCMAKE_PREFIX_PATH=<prefix> "
  "(pip: -C cmake.define.CMAKE_PREFIX_PATH=<prefix>).")

find_package(Eigen3 3.3 NO_MODULE QUIET)
if(NOT Eigen3_FOUND)
  message(FATAL_ERROR "gearcore needs Eigen >= 3.3 (its CMake package Eigen3Config.cmake "
    "was not found).\n" ${_gearcore_install_hint})
endif()

find_package(SUNDIALS 6 CONFIG QUIET COMPONENTS ${GEARCORE_SUNDIALS_COMPONENTS})
if(NOT SUNDIALS_FOUND)
  message(FATAL_ERROR "gearcore needs SUNDIALS >= 6 with the components "
    "${GEARCORE_SUNDIALS_COMPONENTS} (its CMake package SUNDIALSConfig.cmake was not found"
    "${SUNDIALS_NOT_FOUND_MESSAGE}).\n" ${_gearcore_install_hint})
endif()

# The SUNDIALS targets gearcore links: GEARCORE_SUNDIALS_LIBS.
set(GEARCORE_SUNDIALS_LIBS "")
foreach(_component IN LISTS GEARCORE_SUNDIALS_COMPONENTS)
  if(GEARCORE_STATIC_SUNDIALS)
    if(NOT TARGET SUNDIALS::${_component}_static)
      message(FATAL_ERROR "GEARCORE_STATIC_SUNDIALS=ON, but this SUNDIALS (${SUNDIALS_DIR}) "
        "has no static library for ${_component} (no target SUNDIALS::${_component}_static). "
        "Build with "
        "-DGEARCORE_STATIC_SUNDIALS=OFF (pip: -C cmake.define.GEARCORE_STATIC_SUNDIALS=OFF); "
        "the module then needs SUNDIALS' shared libraries at run time, which a wheel gets from "
        "auditwheel repair (Linux), delocate (macOS) or delvewheel (Windows).")
    endif()
    list(APPEND GEARCORE_SUNDIALS_LIBS SUNDIALS::${_component}_static)
  else()
    list(APPEND GEARCORE_SUNDIALS_LIBS SUNDIALS::${_component})
  endif()
endforeach()
