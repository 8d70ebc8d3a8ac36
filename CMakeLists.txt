cmake_minimum_required(VERSION 3.25)
project(fsmh VERSION 0.1.0 LANGUAGES CXX)

# fsmh: hybrid braking/evasive Fuzzy Safety Model (FSM-H) reference.
# Layers (docs/design.md): sim_host -> port -> can_dbc -> lib; sim_host -> lib.

option(FSMH_SCALAR_FLOAT "Build with float as the scalar type (float32 preset)" OFF)
option(FSMH_SANITIZE "Build everything with ASan + UBSan (debug preset)" OFF)
option(FSMH_BUILD_TESTS "Build the Catch2 test suite" ON)
option(FSMH_C_API "Build the C ABI: c_api/, libfsmh_c.a and libfsmh_c.so (fsmh_c.h)" ON)
# The Python module `fsmh` (python/, pybind11 from Debian): ON in the release and float32 presets;
# without pybind11 or the Python headers it is skipped with a warning and its tests exit 77.
option(FSMH_PYTHON "Build the Python module fsmh (python/; needs pybind11-dev, python3-dev)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Everything: no FMA contraction, never fast-math (docs/design.md "Determinism").
add_compile_options(-ffp-contract=off -fno-fast-math)
if(FSMH_SCALAR_FLOAT)
  add_compile_definitions(FSMH_SCALAR_FLOAT=1)
endif()
if(FSMH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # -Og for the project's code: the debug preset's tests spend their time in lib/, sim_host/ and
  # the programs they run, which are about twice as fast as at -O0, while -Og compiles nearly as fast
  # as -O0 (sim_host/src/distribute.cpp under ASan: -O0 5.4 s, -Og 5.8 s, -O1 14.7 s). Fresh
  # builds, 17 Dec 2026: -O0 build 92 s + ctest 209 s (in .ci/run); alone, -O1 164 s + 78 s and
  # -Og 129 s + 95 s (README.md "Tests per preset").
  # The Catch2 test files keep -O0 (tests/CMakeLists.txt): at -O1 under ASan
  # tests/can/test_codec.cpp alone took 100 s to compile, against 22 s.
  # -DFSMH_SANITIZE_OPT=-O0 builds everything at -O0 (to step through the code in a debugger).
  set(FSMH_SANITIZE_OPT "-Og" CACHE STRING "Optimisation of the project's code in the sanitizer build (-Og or -O0)")
  add_compile_options(${FSMH_SANITIZE_OPT})
endif()

# Warnings as errors for project code (attached per target, not to third-party code).
add_library(fsmh_warnings INTERFACE)
target_compile_options(fsmh_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Werror
  -Wconversion -Wsign-conversion -Wshadow -Wfloat-equal -Wdouble-promotion -Wold-style-cast
  -Wcast-qual -Wnon-virtual-dtor -Woverloaded-virtual -Wnull-dereference -Wundef)

add_subdirectory(lib)
add_subdirectory(can_dbc)
add_subdirectory(port)
add_subdirectory(sim_host)
# Adapters for other languages, after the libraries they wrap (c_api -> lib; python -> sim_host, lib).
if(FSMH_C_API)
  enable_language(C)  # the C ABI's test program is C (tests/capi)
  add_subdirectory(c_api)
endif()
if(FSMH_PYTHON)
  add_subdirectory(python)
endif()

if(FSMH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
