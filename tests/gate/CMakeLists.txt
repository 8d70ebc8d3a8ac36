# The static-analysis gate (misra_notes/README.md "The gate"): clang-tidy 14
# with misra_notes/clang-tidy.yaml and cppcheck's general checks over every
# ECU-side unit and header of lib/ and can_dbc/ (including the generated codec:
# the units come from this build's compile_commands.json, so can_dbc is
# covered as soon as it is built). Zero findings, or the test fails.
#
# Not registered in the sanitizer build: the analysis does not depend on
# instrumentation, and the release and float32 presets run it (both scalar
# branches of the code are analysed that way).
if(FSMH_SANITIZE)
  message(STATUS "tests/gate: not registered with FSMH_SANITIZE (the release and float32 presets run the gate)")
  return()
endif()

find_program(FSMH_CLANG_TIDY NAMES clang-tidy-14 clang-tidy REQUIRED)
find_program(FSMH_CPPCHECK NAMES cppcheck REQUIRED)
find_program(FSMH_PYTHON3 NAMES python3 REQUIRED)

set(FSMH_GATE ${CMAKE_CURRENT_SOURCE_DIR}/run_gate.py)
set(FSMH_GATE_ARGS --build ${CMAKE_BINARY_DIR} --src ${PROJECT_SOURCE_DIR}
    --clang-tidy ${FSMH_CLANG_TIDY} --cppcheck ${FSMH_CPPCHECK} --jobs 2)

add_test(NAME "gate: clang-tidy and cppcheck find nothing in lib/ and can_dbc/"
  COMMAND ${FSMH_PYTHON3} ${FSMH_GATE} ${FSMH_GATE_ARGS} --out ${CMAKE_CURRENT_BINARY_DIR}/results)
set_tests_properties("gate: clang-tidy and cppcheck find nothing in lib/ and can_dbc/" PROPERTIES
  LABELS "gate" PROCESSORS 2 TIMEOUT 600 COST 250)

# The gate tests itself: each deliberately violating snippet, analysed exactly as
# lib/'s code is (lib/'s flags, the same configuration), must make it fail, and
# for the expected check.
function(fsmh_gate_selftest name title expect)
  set(test_name "gate: self-test: ${title} fails the gate")
  add_test(NAME "${test_name}"
    COMMAND ${FSMH_PYTHON3} ${FSMH_GATE} ${FSMH_GATE_ARGS} --out ${CMAKE_CURRENT_BINARY_DIR}/selftest_${name}
            --only-extra --extra ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/violation_${name}.cpp --expect "${expect}")
  set_tests_properties("${test_name}" PROPERTIES LABELS "gate" TIMEOUT 300)
endfunction()
fsmh_gate_selftest(heap "a heap allocation" "cppcoreguidelines-no-malloc|cppcoreguidelines-owning-memory")
fsmh_gate_selftest(cstyle_cast "a C-style cast" "google-readability-casting|clang-diagnostic-old-style-cast")
fsmh_gate_selftest(float_equal "a floating-point equality" "clang-diagnostic-float-equal")
fsmh_gate_selftest(recursion "recursion" "misc-no-recursion")
fsmh_gate_selftest(out_of_bounds "an out-of-bounds index (cppcheck)" "containerOutOfBounds|arrayIndexOutOfBounds")

# Constructs the ECU-side code never uses (the library and language rules of
# MISRA C++:2023 that a token check decides), and its self-test.
add_test(NAME "gate: banned constructs absent from lib/ and can_dbc/"
  COMMAND ${FSMH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_plan.py banned --src ${PROJECT_SOURCE_DIR}
          --build ${CMAKE_BINARY_DIR} --json ${CMAKE_CURRENT_BINARY_DIR}/banned.json)
set_tests_properties("gate: banned constructs absent from lib/ and can_dbc/" PROPERTIES LABELS "gate")
add_test(NAME "gate: self-test: banned constructs fail the check"
  COMMAND ${FSMH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_plan.py banned --src ${PROJECT_SOURCE_DIR}
          --build ${CMAKE_BINARY_DIR} --extra ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/violation_banned.cpp
          --expect "Rule 24.5.2" --expect "Rule 9.6.1" --expect "Rule 30.0.1" --expect "Rule 21.2.2"
          --expect "Rule 6.9.2" --expect "Rule 5.13.3")
set_tests_properties("gate: self-test: banned constructs fail the check" PROPERTIES LABELS "gate")

# The plan checks itself: every disabled check and suppression is justified,
# and the guideline table is complete and names only real, enabled checks.
add_test(NAME "gate: configuration documents every disabled check and suppression"
  COMMAND ${FSMH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_plan.py config --src ${PROJECT_SOURCE_DIR}
          --clang-tidy ${FSMH_CLANG_TIDY})
set_tests_properties("gate: configuration documents every disabled check and suppression" PROPERTIES LABELS "gate")
add_test(NAME "gate: guideline table lists every MISRA C++:2023 guideline with its enforcement"
  COMMAND ${FSMH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_plan.py guidelines --src ${PROJECT_SOURCE_DIR}
          --build ${CMAKE_BINARY_DIR} --clang-tidy ${FSMH_CLANG_TIDY} --cppcheck ${FSMH_CPPCHECK})
set_tests_properties("gate: guideline table lists every MISRA C++:2023 guideline with its enforcement" PROPERTIES
  LABELS "gate")

# The compliance summary, regenerated from this run's tool results (gate,
# banned constructs, budgets, freestanding link, fuzzing) into the build tree;
# misra_notes/COMPLIANCE.md is a committed copy made the same way. Ordered after
# the checks it reads (DEPENDS only orders: a failed check is reported by its
# own test, and here as "finding"/"not run").
add_test(NAME "gate: compliance summary regenerated from the tool runs"
  COMMAND ${FSMH_PYTHON3} ${PROJECT_SOURCE_DIR}/misra_notes/tools/compliance_summary.py --src ${PROJECT_SOURCE_DIR}
          --build ${CMAKE_BINARY_DIR} --out ${CMAKE_BINARY_DIR}/COMPLIANCE.md)
set_tests_properties("gate: compliance summary regenerated from the tool runs" PROPERTIES LABELS "gate"
  DEPENDS "gate: clang-tidy and cppcheck find nothing in lib/ and can_dbc/;gate: banned constructs absent from lib/ and can_dbc/;budget: stack of the deepest step() call chain within budget (no recursion, no VLA);budget: instructions per step (callgrind) within budget for every controller and phase;freestanding: float32 archive of lib/ and can_dbc/ links with -nostdlib and runs;fuzz: step() of every controller with arbitrary perception bytes;fuzz: prepare() with arbitrary parameters, then step();fuzz: step() behind the CAN codec with arbitrary perception bytes;fuzz: every decode() of the codec, one target per message")
