# A conda environment to build and run gearcore from source (conda-forge packages):
#   conda env create -f environment.yml && conda activate gearcore
#   pip install --no-build-isolation -C cmake.define.GEARCORE_STATIC_SUNDIALS=OFF .
# GEARCORE_STATIC_SUNDIALS=OFF: the module links conda's shared SUNDIALS, which the
# environment provides at run time. Not tested on the machine this was written on (no
# conda channel reachable there); the versions are pyproject.toml's minimums.
name: gearcore
channels:
  - conda-forge
dependencies:
  - python>=3.11
  - cxx-compiler
  - cmake>=3.18
  - ninja
  - eigen>=3.3
  - sundials>=6
  - scikit-build-core>=0.11
  - pybind11>=2.11
  - numpy>=1.23.2
  - scipy>=1.9.2
  - pandas>=1.5
  - matplotlib-base>=3.6
  - tqdm>=4.60
  - pip
