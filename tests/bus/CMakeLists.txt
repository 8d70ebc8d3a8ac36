# The CAN data path end to end: the ECU core's reactions, the ECU loop's
# allocation count, and (label vcan) equivalence, replay, bad frames and the
# real-time loop on a real SocketCAN vcan0 (scripts/with-vcan: native or
# User-Mode Linux; exit 77 = skipped when neither is available).
add_executable(test_bus test_ecu_core.cpp test_ecu_status.cpp test_ecu_objects.cpp)
target_link_libraries(test_bus PRIVATE fsmh::ecu_core fsmh::can Catch2::Catch2WithMain fsmh_warnings)
catch_discover_tests(test_bus TEST_PREFIX "bus: " PROPERTIES LABELS "bus")

set(FSMH_ALLOC_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../alloc)
add_executable(test_ecu_alloc test_ecu_alloc.cpp ${FSMH_ALLOC_DIR}/counting_alloc.cpp)
target_include_directories(test_ecu_alloc PRIVATE ${FSMH_ALLOC_DIR})
target_link_libraries(test_ecu_alloc PRIVATE fsmh_sim fsmh_timing Catch2::Catch2WithMain fsmh_warnings)
foreach(fn malloc calloc realloc free aligned_alloc posix_memalign)
  target_link_options(test_ecu_alloc PRIVATE "LINKER:--wrap=${fn}")
endforeach()
catch_discover_tests(test_ecu_alloc TEST_PREFIX "bus: alloc: " PROPERTIES LABELS "bus")

# The host-only part of the equivalence, in every preset (float32 and debug too):
# codec and loopback give byte-identical cases.csv over 2,044 paper-grid cases.
add_test(NAME "bus: codec and loopback equivalence (host)"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/host_equivalence.sh $<TARGET_FILE:fsmh-sim>
                 ${CMAKE_CURRENT_BINARY_DIR}/host_equivalence)
# COST: the longest test of the float32 and debug presets (59 s in debug); started first, it no longer
# decides the end of the run.
set_tests_properties("bus: codec and loopback equivalence (host)" PROPERTIES LABELS "bus" COST 60)

if(NOT FSMH_VCAN_TESTS)
  message(STATUS "tests/bus: FSMH_VCAN_TESTS is OFF, the vcan tests are not registered (the release preset runs them)")
  return()
endif()
set(FSMH_WITH_VCAN ${PROJECT_SOURCE_DIR}/scripts/with-vcan)
foreach(t equivalence replay bad_frames realtime no_ecu)
  add_test(NAME "vcan: ${t}"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${t}.sh $<TARGET_FILE:fsmh-sim> $<TARGET_FILE:fsmh-ecu>
                   ${FSMH_WITH_VCAN} ${CMAKE_CURRENT_BINARY_DIR}/${t} $<TARGET_FILE:fsmh-replay>)
  set_tests_properties("vcan: ${t}" PROPERTIES LABELS "vcan" SKIP_RETURN_CODE 77 TIMEOUT 1500)
endforeach()
# RUN_SERIAL for the equivalence run only: its two User-Mode Linux instances keep both cores busy
# (user + system time ~1.75 x its wall time) and UML is slow to switch between its processes when
# the host is busy (tried for issue 15: with other tests beside it, it took 108 s instead of 67 s and
# the release ctest was no shorter). The other vcan tests mostly wait (on sleeps, timeouts and the
# real-time run): 3-14 s of CPU time for 15-33 s of wall time, so each takes one of ctest's slots
# beside the other tests (with one core busy beside them they took ~10 % longer and passed; the
# real-time test prints its figures, it does not assert them).
set_tests_properties("vcan: equivalence" PROPERTIES RUN_SERIAL TRUE)
# COST (ctest starts the costliest tests first; a fresh build has no timings of its own). Seconds
# measured in an idle release ctest.
set_tests_properties("vcan: equivalence" PROPERTIES COST 70)
set_tests_properties("vcan: replay" PROPERTIES COST 21)
set_tests_properties("vcan: bad_frames" PROPERTIES COST 15)
set_tests_properties("vcan: realtime" PROPERTIES COST 15)
# no_ecu: the SocketCAN transport's "no answer" and "no such interface" ends (one User-Mode Linux).
set_tests_properties("vcan: no_ecu" PROPERTIES COST 5)

# The bench-client test (issue 14): python-can + canmatrix against the DBC alone,
# separately started fsmh-ecu processes on vcan0 (label vcan: release preset only).
add_test(NAME "vcan: bench client (python-can, canmatrix, DBC only)"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_client.sh $<TARGET_FILE:fsmh-sim> $<TARGET_FILE:fsmh-ecu>
                 ${FSMH_WITH_VCAN} ${CMAKE_CURRENT_BINARY_DIR}/bench_client ${FSMH_DBC})
set_tests_properties("vcan: bench client (python-can, canmatrix, DBC only)"
                     PROPERTIES LABELS "vcan" SKIP_RETURN_CODE 77 TIMEOUT 1500 COST 35)
