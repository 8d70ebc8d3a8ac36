find_package(Catch2 2 REQUIRED)
include(Catch)

# The tests on a real vcan0 (label vcan: tests/port's SocketCAN test, tests/bus's over-bus runs), one
# User-Mode Linux at a time. Only the release preset runs them (CMakePresets.json: float32 and debug
# set this OFF, and their test presets exclude the label as well); OFF registers none of them and
# builds none of their programs (test_port_vcan; in the sanitizer build also fsmh_replay_ubsan).
option(FSMH_VCAN_TESTS "Register the vcan tests and build their programs" ON)

add_subdirectory(lib)
foreach(part alloc archive bench sim studies port can bus timing report gate budget fuzz freestanding docs capi python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()

# Build time (issue 15): test_sim's and test_studies' test files compile as one translation unit per
# executable (a unity build), so Catch2's header, the standard headers and sim_host's headers are
# parsed and their templates instantiated once, not once per file (test_sim: 23 s of compilation at
# -O3 before, 12 s after). Only test code: lib/, can_dbc/, port/ and sim_host/ keep one object per
# source (the archive symbol checks, the gate and the freestanding link read them file by file). Not
# for the other test executables: test_lib's and test_port's files each define helpers of the same
# names in an anonymous namespace (D(), near(), make_frame()), and test_can and test_bus compiled
# slower as one unit at -O3 than file by file on two cores.
foreach(target test_sim test_studies)
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
endforeach()

# Build time (CI): the Catch2 test executables share one precompiled Catch2 header (about 1 s of
# parsing per test file at -O3, 0.3 s with it), and their own code compiles at -O1 in the optimised
# presets: a test file's code drives the project's archives, which keep the preset's -O3 (lib/,
# can_dbc/, port/, sim_host/ and every program the tests run); -O1 roughly halves the compilation of
# the largest test files (tests/can/test_codec.cpp 23 s at -O3, 14 s at -O1) without slowing the
# runs, whose time is spent in those archives. Not for bench_step (it times the loop it compiles)
# nor fsmh_instr_harness (tests/budget: its instruction counts are budgets).
set(FSMH_CATCH_TESTS test_lib test_sim test_studies test_can test_bus test_ecu_alloc test_port test_port_vcan
    test_capi test_capi_alloc test_alloc)
if(FSMH_SANITIZE)
  # With the sanitizers test_port_vcan is a UBSan-only build of port/'s sources (tests/port): other
  # flags than the header's owner, so it keeps its own parsing.
  list(REMOVE_ITEM FSMH_CATCH_TESTS test_port_vcan)
endif()
set(_fsmh_pch_owner "")
foreach(t IN LISTS FSMH_CATCH_TESTS)
  if(NOT TARGET ${t})
    continue()
  endif()
  target_compile_options(${t} PRIVATE $<$<AND:$<COMPILE_LANGUAGE:CXX>,$<CONFIG:Release>>:-O1>)
  if(FSMH_SANITIZE)
    target_compile_options(${t} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-O0>)  # after the project's -Og (CMakeLists.txt)
  endif()
  if(_fsmh_pch_owner STREQUAL "")
    target_precompile_headers(${t} PRIVATE <catch2/catch.hpp>)
    set(_fsmh_pch_owner ${t})
  else()
    target_precompile_headers(${t} REUSE_FROM ${_fsmh_pch_owner})
  endif()
endforeach()
