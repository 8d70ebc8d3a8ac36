file(GLOB FSMH_SIM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(test_sim ${FSMH_SIM_TEST_SOURCES})
target_link_libraries(test_sim PRIVATE fsmh_sim Catch2::Catch2WithMain fsmh_warnings)
target_include_directories(test_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)  # fsmh_test_thin.hpp
# The public reference's results that the tests compare with are carried in the
# repository (tests/data/README.md says where they come from): no test reads
# anything outside the project.
set(FSMH_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/tests/data")
target_compile_definitions(test_sim PRIVATE FSMH_TEST_DATA_DIR="${FSMH_TEST_DATA_DIR}")
catch_discover_tests(test_sim TEST_PREFIX "sim: " PROPERTIES LABELS "sim")

# End-to-end command-line checks (need /usr/bin/python3 for the CSV/JSON checks).
foreach(mode reduced-sweep threads case-file trace errors occupied)
  add_test(NAME "sim: cli ${mode}"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh ${mode} $<TARGET_FILE:fsmh-sim> ${FSMH_TEST_DATA_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/cli_${mode})
  set_tests_properties("sim: cli ${mode}" PROPERTIES LABELS "sim;cli")
endforeach()
add_test(NAME "sim: cli full paper sweep"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh full-sweep $<TARGET_FILE:fsmh-sim> ${FSMH_TEST_DATA_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/cli_full)
set_tests_properties("sim: cli full paper sweep" PROPERTIES LABELS "sim;slow")
add_test(NAME "sim: fast path equals --exhaustive on the full grids"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fast_path_full.sh $<TARGET_FILE:fsmh-sim> ${CMAKE_CURRENT_BINARY_DIR}/fast_full)
set_tests_properties("sim: fast path equals --exhaustive on the full grids" PROPERTIES LABELS "sim;slow")
# g++ and clang++ write the same bytes (issue 15): this build's fsmh-sim against the clang preset's
# (build/clang, built by scripts/test-all.sh before the release ctest; absent -> the test exits 77).
# Registered only where the two can agree: a g++ build with the double scalar and no sanitizers (the
# float32 and debug presets compute, or are instrumented, differently; README.md "Tests per preset").
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT FSMH_SCALAR_FLOAT AND NOT FSMH_SANITIZE)
  set(FSMH_CLANG_SIM "${PROJECT_SOURCE_DIR}/build/clang/sim_host/fsmh-sim" CACHE FILEPATH
      "fsmh-sim built by clang++ (the clang preset), compared byte for byte with this build's")
  add_test(NAME "sim: g++ and clang++ builds write identical sweeps"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/compiler_identity.sh $<TARGET_FILE:fsmh-sim> ${FSMH_CLANG_SIM}
                   ${CMAKE_CURRENT_BINARY_DIR}/compiler_identity)
  set_tests_properties("sim: g++ and clang++ builds write identical sweeps" PROPERTIES
                       LABELS "sim;compiler" SKIP_RETURN_CODE 77 PROCESSORS 2 TIMEOUT 600 COST 200)
endif()
