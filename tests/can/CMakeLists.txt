# Tests of can_dbc/: the generated codec, E2E, mapping (Catch2), the DBC
# against the generated metadata and canmatrix (Python), the generator's
# refusals, and the archive check of libfsmh_can.a (no heap/exceptions/RTTI/
# mutable statics). Every test is labelled "can".
file(GLOB FSMH_CAN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(test_can ${FSMH_CAN_TEST_SOURCES})
target_include_directories(test_can PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/can_dbc/src)
target_link_libraries(test_can PRIVATE fsmh::can Catch2::Catch2WithMain fsmh_warnings)
catch_discover_tests(test_can TEST_PREFIX "can: " PROPERTIES LABELS "can")

# Host helper: metadata dump and candump log + JSON of encoded frames.
add_executable(fsmh-can-selftest fsmh_can_selftest.cpp)
target_include_directories(fsmh-can-selftest PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fsmh-can-selftest PRIVATE fsmh::can fsmh_warnings)

add_test(NAME "can: dbc consistency (own parse, canmatrix, generated metadata)"
  COMMAND ${FSMH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_dbc.py ${FSMH_DBC}
          $<TARGET_FILE:fsmh-can-selftest> ${CMAKE_CURRENT_BINARY_DIR}/check_dbc
          ${PROJECT_SOURCE_DIR}/lib/include)
add_test(NAME "can: canmatrix decodes the codec's frames (candump log)"
  COMMAND ${FSMH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_canmatrix.py ${FSMH_DBC}
          $<TARGET_FILE:fsmh-can-selftest> ${CMAKE_CURRENT_BINARY_DIR}/check_canmatrix)
add_test(NAME "can: generator rejects DBC files that break the wire rules"
  COMMAND ${FSMH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_generator.py
          ${PROJECT_SOURCE_DIR}/can_dbc/gen_codec.py ${FSMH_DBC} ${CMAKE_CURRENT_BINARY_DIR}/check_generator)
set_tests_properties(
  "can: dbc consistency (own parse, canmatrix, generated metadata)"
  "can: canmatrix decodes the codec's frames (candump log)"
  "can: generator rejects DBC files that break the wire rules"
  PROPERTIES LABELS "can")

# libfsmh_can.a: the same nm/objdump check as lib/ (tests/lib/check_archive_symbols.sh).
foreach(tool IN ITEMS NM OBJDUMP)
  if(NOT CMAKE_${tool})
    string(TOLOWER ${tool} _name)
    find_program(CMAKE_${tool} ${_name} REQUIRED)
  endif()
endforeach()
find_program(FSMH_BASH bash REQUIRED)
if(FSMH_SANITIZE)
  set(FSMH_CAN_ARCHIVE_MODE --sanitized)
else()
  set(FSMH_CAN_ARCHIVE_MODE --strict-sections)
endif()
add_test(NAME "can: archive has no heap/exception/RTTI/mutable-static references"
  COMMAND ${FSMH_BASH} ${PROJECT_SOURCE_DIR}/tests/lib/check_archive_symbols.sh ${FSMH_CAN_ARCHIVE_MODE}
          ${CMAKE_NM} ${CMAKE_OBJDUMP} $<TARGET_FILE:fsmh_can>)
set_tests_properties("can: archive has no heap/exception/RTTI/mutable-static references" PROPERTIES LABELS "can")
