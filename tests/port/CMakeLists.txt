# Tests of the OS-facing port backends (port/: fsmh_port_os, fsmh-replay).
#
# test_port       loopback bus, AF_UNIX datagram bus, candump log format, clock,
#                 timing statistics, fsmh-replay argument errors: no CAN needed,
#                 discovered per test case (label "port").
# test_port_vcan  SocketCAN on a real vcan0 and can-utils compatibility: run as
#                 one ctest test through scripts/with-vcan (native vcan0, else
#                 User-Mode Linux, else exit 77 = skipped), label "vcan".
#
# Both link the allocation counters of tests/alloc to prove that send and
# receive allocate nothing.
find_package(Threads REQUIRED)
set(FSMH_PORT_ALLOC_WRAPPED malloc calloc realloc free aligned_alloc posix_memalign)
set(FSMH_ALLOC_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../alloc)

add_executable(test_port
  test_loopback.cpp
  test_unix_dgram.cpp
  test_candump.cpp
  test_clock.cpp
  test_timing_stats.cpp
  test_replay_cli.cpp
  port_test_support.cpp
  ${FSMH_ALLOC_DIR}/counting_alloc.cpp)
target_include_directories(test_port PRIVATE ${FSMH_ALLOC_DIR})
target_link_libraries(test_port PRIVATE fsmh_port_os fsmh_timing Catch2::Catch2WithMain fsmh_warnings)
target_compile_definitions(test_port PRIVATE
  FSMH_REPLAY_EXE="$<TARGET_FILE:fsmh-replay>"
  FSMH_TEST_TMPDIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(test_port fsmh-replay)
foreach(fn IN LISTS FSMH_PORT_ALLOC_WRAPPED)
  target_link_options(test_port PRIVATE "LINKER:--wrap=${fn}")
endforeach()
catch_discover_tests(test_port TEST_PREFIX "port: " PROPERTIES LABELS "port")

if(NOT FSMH_VCAN_TESTS)
  message(STATUS "tests/port: FSMH_VCAN_TESTS is OFF, the SocketCAN test on vcan0 is not registered (the release preset runs it)")
  return()
endif()
set(FSMH_PORT_VCAN_SOURCES
  test_socketcan_vcan.cpp
  test_canutils_vcan.cpp
  port_test_support.cpp
  ${FSMH_ALLOC_DIR}/counting_alloc.cpp)
if(NOT FSMH_SANITIZE)
  add_executable(test_port_vcan ${FSMH_PORT_VCAN_SOURCES})
  target_link_libraries(test_port_vcan PRIVATE fsmh_port_os)
  set(FSMH_PORT_VCAN_REPLAY fsmh-replay)
else()
  # ASan cannot run inside User-Mode Linux: its fixed shadow range
  # [0x7fff8000, 0x10007fff7fff] overlaps the UML guest's address space
  # ("Shadow memory range interleaves with an existing memory mapping").
  # So in sanitizer builds the vcan test binary, and the fsmh-replay it
  # starts, are compiled from the port sources with UBSan only.
  get_target_property(_port_srcs fsmh_port_os SOURCES)
  get_target_property(_port_dir fsmh_port_os SOURCE_DIR)
  list(TRANSFORM _port_srcs PREPEND "${_port_dir}/")
  add_executable(test_port_vcan ${FSMH_PORT_VCAN_SOURCES} ${_port_srcs})
  add_executable(fsmh_replay_ubsan ${_port_dir}/src/replay_main.cpp ${_port_srcs})
  foreach(t test_port_vcan fsmh_replay_ubsan)
    target_include_directories(${t} PRIVATE $<TARGET_PROPERTY:fsmh_port_os,INTERFACE_INCLUDE_DIRECTORIES>)
    target_link_libraries(${t} PRIVATE Threads::Threads fsmh_warnings)
    foreach(prop COMPILE_OPTIONS LINK_OPTIONS)
      get_target_property(_opts ${t} ${prop})
      if(_opts)
        list(TRANSFORM _opts REPLACE "^-fsanitize=address,undefined$" "-fsanitize=undefined")
        set_target_properties(${t} PROPERTIES ${prop} "${_opts}")
      endif()
    endforeach()
  endforeach()
  set(FSMH_PORT_VCAN_REPLAY fsmh_replay_ubsan)
endif()
target_include_directories(test_port_vcan PRIVATE ${FSMH_ALLOC_DIR})
target_link_libraries(test_port_vcan PRIVATE Catch2::Catch2WithMain fsmh_warnings)
target_compile_definitions(test_port_vcan PRIVATE
  FSMH_REPLAY_EXE="$<TARGET_FILE:${FSMH_PORT_VCAN_REPLAY}>"
  FSMH_TEST_TMPDIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(test_port_vcan ${FSMH_PORT_VCAN_REPLAY})
foreach(fn IN LISTS FSMH_PORT_ALLOC_WRAPPED)
  target_link_options(test_port_vcan PRIVATE "LINKER:--wrap=${fn}")
endforeach()
# One test (one User-Mode Linux boot, ~4 s) for every SocketCAN case.
add_test(NAME "port: socketcan on vcan0 (with-vcan)"
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/with-vcan $<TARGET_FILE:test_port_vcan> --durations yes
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties("port: socketcan on vcan0 (with-vcan)" PROPERTIES
  LABELS "vcan" SKIP_RETURN_CODE 77 TIMEOUT 300)
