# Included by CMake at the `project()` call of MuJoCo 2.2.2's Python bindings
# (CMAKE_PROJECT_INCLUDE, set by tests/mujoco/install_bindings.sh): Debian's
# abseil, Eigen and pybind11 define the targets the bindings' CMakeLists asks
# for, so that its FetchContent of them from GitHub (not reachable here) is
# skipped.
cmake_policy(SET CMP0057 NEW)  # IN_LIST, used by pybind11's tools
find_package(absl REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(Python3 COMPONENTS Interpreter Development REQUIRED)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 REQUIRED)
