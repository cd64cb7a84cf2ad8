# The versions CMake needs, read from the files that define them, so nothing is written
# twice:
#   python/gearcore/_version.py          __version__ = "X.Y.Z[suffix]" (the package version;
#                                        pyproject.toml reads the same line)
#   cpp/include/gearcore/gearcore_c.h    #define GEARCORE_C_API_VERSION N (the C interface)
# Sets GEARCORE_VERSION_FULL ("0.2.0rc1"), GEARCORE_VERSION ("0.2.0", what project()
# accepts) and GEARCORE_C_API_VERSION (N). Included before project(): plain file reads.

set(_gearcore_version_py "${CMAKE_CURRENT_LIST_DIR}/../python/gearcore/_version.py")
file(STRINGS "${_gearcore_version_py}" _gearcore_version_line
  REGEX "^__version__ = \"[^\"]+\"")
if(NOT _gearcore_version_line MATCHES "^__version__ = \"(([0-9]+\\.[0-9]+\\.[0-9]+)[^\"]*)\"")
  message(FATAL_ERROR "gearcore: no line `__version__ = \"X.Y.Z\"` in ${_gearcore_version_py}")
endif()
set(GEARCORE_VERSION_FULL "${CMAKE_MATCH_1}")
set(GEARCORE_VERSION "${CMAKE_MATCH_2}")

set(_gearcore_c_header "${CMAKE_CURRENT_LIST_DIR}/../cpp/include/gearcore/gearcore_c.h")
file(STRINGS "${_gearcore_c_header}" _gearcore_api_line
  REGEX "^#define GEARCORE_C_API_VERSION [0-9]+")
if(NOT _gearcore_api_line MATCHES "^#define GEARCORE_C_API_VERSION ([0-9]+)")
  message(FATAL_ERROR "gearcore: no `#define GEARCORE_C_API_VERSION N` in ${_gearcore_c_header}")
endif()
set(GEARCORE_C_API_VERSION "${CMAKE_MATCH_1}")

# A wheel build: scikit-build-core read the version from the same file; a mismatch would
# mean the regex of pyproject.toml and the one above disagree about that file.
if(DEFINED SKBUILD_PROJECT_VERSION_FULL
   AND NOT SKBUILD_PROJECT_VERSION_FULL STREQUAL GEARCORE_VERSION_FULL)
  message(FATAL_ERROR "gearcore: pyproject.toml's version ${SKBUILD_PROJECT_VERSION_FULL} "
    "differs from ${GEARCORE_VERSION_FULL} in ${_gearcore_version_py}")
endif()
