# Freestanding float32 build of the ECU-side code (lib/ and can_dbc/, the
# generated codec included) and its -nostdlib link with a tiny main
# (tests/freestanding/run_freestanding.py). The link is the proof that nothing
# needs libstdc++, malloc/free, operator new/delete or exception support; the
# self-tests prove that the same link rejects each of them.
find_program(FSMH_PYTHON3 NAMES python3 REQUIRED)
foreach(tool IN ITEMS AR NM READELF)
  if(NOT CMAKE_${tool})
    string(TOLOWER ${tool} _name)
    find_program(CMAKE_${tool} ${_name} REQUIRED)
  endif()
endforeach()

set(FSMH_FREESTANDING ${CMAKE_CURRENT_SOURCE_DIR}/run_freestanding.py)
set(FSMH_FREESTANDING_ARGS --build ${CMAKE_BINARY_DIR} --src ${PROJECT_SOURCE_DIR} --cxx ${CMAKE_CXX_COMPILER}
    --ar ${CMAKE_AR} --nm ${CMAKE_NM} --readelf ${CMAKE_READELF})

add_test(NAME "freestanding: float32 archive of lib/ and can_dbc/ links with -nostdlib and runs"
  COMMAND ${FSMH_PYTHON3} ${FSMH_FREESTANDING} ${FSMH_FREESTANDING_ARGS} --out ${CMAKE_CURRENT_BINARY_DIR}/out)
set_tests_properties("freestanding: float32 archive of lib/ and can_dbc/ links with -nostdlib and runs"
  PROPERTIES LABELS "freestanding" TIMEOUT 300 FIXTURES_SETUP fsmh_freestanding_archive)

# The self-tests link against the archive the test above built (same link command).
function(fsmh_freestanding_selftest name title)
  cmake_parse_arguments(PARSE_ARGV 2 arg "EXCEPTIONS" "" "EXPECT")
  set(args ${FSMH_FREESTANDING_ARGS} --out ${CMAKE_CURRENT_BINARY_DIR}/selftest_${name}
      --fixture ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/${name}.cpp
      --archive ${CMAKE_CURRENT_BINARY_DIR}/out/libfsmh_freestanding.a)
  if(arg_EXCEPTIONS)
    list(APPEND args --fixture-exceptions)
  endif()
  foreach(e IN LISTS arg_EXPECT)
    list(APPEND args --expect-undefined ${e})
  endforeach()
  set(test_name "freestanding: self-test: the link rejects ${title}")
  add_test(NAME "${test_name}" COMMAND ${FSMH_PYTHON3} ${FSMH_FREESTANDING} ${args})
  set_tests_properties("${test_name}" PROPERTIES LABELS "freestanding" TIMEOUT 300
    FIXTURES_REQUIRED fsmh_freestanding_archive)
endfunction()
fsmh_freestanding_selftest(uses_malloc "malloc/free" EXPECT "^(malloc|free)$")
fsmh_freestanding_selftest(uses_new "operator new/delete" EXPECT "operator new" "operator delete")
fsmh_freestanding_selftest(uses_exceptions "exception support" EXCEPTIONS EXPECT "__cxa_throw" "__gxx_personality")
