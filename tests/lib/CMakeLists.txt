# Unit tests of lib/: every test_*.cpp here goes into one Catch2 binary.
file(GLOB FSMH_LIB_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
if(NOT FSMH_LIB_TEST_SOURCES)
  message(FATAL_ERROR "tests/lib has no test_*.cpp")
endif()
add_executable(test_lib ${FSMH_LIB_TEST_SOURCES})
target_link_libraries(test_lib PRIVATE fsmh::lib Catch2::Catch2WithMain fsmh_warnings)
catch_discover_tests(test_lib TEST_PREFIX "lib: " PROPERTIES LABELS "lib")
