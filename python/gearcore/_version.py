# The one place the package version is written. pyproject.toml reads it (scikit-build-core's
# regex metadata provider), CMakeLists.txt reads it (project(VERSION), the C API's
# gearcore_version()), and gearcore.__version__ is this value.
# Keep the line in this exact form: both readers match `__version__ = "X.Y.Z"`.
__version__ = "0.1.0"
