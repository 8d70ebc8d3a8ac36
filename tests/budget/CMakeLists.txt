# Budgets of the ECU-side code (README.md "Assurance"):
#  - stack: -fstack-usage/-fcallgraph-info over lib/ and can_dbc/, deepest
#    step() call chain against tests/budget/stack_budget.txt; no recursion, no
#    VLA, no dynamic frame (run_stack.py);
#  - instructions: callgrind counts per step() for each controller in each
#    phase against tests/budget/instruction_budget.txt (run_instructions.py).
# Both measure the optimised build, so they are not registered in the
# sanitizer build (valgrind cannot run ASan binaries, and -O0 frames are not
# the shipped ones); the release and float32 presets run them.
if(FSMH_SANITIZE)
  message(STATUS "tests/budget: not registered with FSMH_SANITIZE (valgrind and ASan do not mix; "
                 "the release and float32 presets run the budgets)")
  return()
endif()

find_program(FSMH_PYTHON3 NAMES python3 REQUIRED)
find_program(FSMH_VALGRIND NAMES valgrind REQUIRED)
find_path(FSMH_VALGRIND_INCLUDE_DIR valgrind/callgrind.h REQUIRED)
if(FSMH_SCALAR_FLOAT)
  set(FSMH_BUDGET_SCALAR float)
else()
  set(FSMH_BUDGET_SCALAR double)
endif()

# --- stack -------------------------------------------------------------------
set(FSMH_STACK ${CMAKE_CURRENT_SOURCE_DIR}/run_stack.py)
set(FSMH_STACK_ARGS --build ${CMAKE_BINARY_DIR} --src ${PROJECT_SOURCE_DIR} --cxx ${CMAKE_CXX_COMPILER})
add_test(NAME "budget: stack of the deepest step() call chain within budget (no recursion, no VLA)"
  COMMAND ${FSMH_PYTHON3} ${FSMH_STACK} ${FSMH_STACK_ARGS} --out ${CMAKE_CURRENT_BINARY_DIR}/stack
          --budget ${CMAKE_CURRENT_SOURCE_DIR}/stack_budget.txt)
set_tests_properties("budget: stack of the deepest step() call chain within budget (no recursion, no VLA)"
  PROPERTIES LABELS "budget" TIMEOUT 300)
function(fsmh_stack_selftest name title expect)
  set(test_name "budget: stack self-test: ${title} fails the check")
  add_test(NAME "${test_name}"
    COMMAND ${FSMH_PYTHON3} ${FSMH_STACK} ${FSMH_STACK_ARGS} --out ${CMAKE_CURRENT_BINARY_DIR}/stack_selftest_${name}
            --budget ${CMAKE_CURRENT_SOURCE_DIR}/stack_budget.txt
            --extra ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/stack_${name}.cpp --roots fsmh_stack_fixture --expect ${expect})
  set_tests_properties("${test_name}" PROPERTIES LABELS "budget" TIMEOUT 120)
endfunction()
fsmh_stack_selftest(recursion "recursion" recursion)
fsmh_stack_selftest(vla "a variable-length array" vla)
fsmh_stack_selftest(deep "a frame over budget" budget)

# --- instructions ------------------------------------------------------------
add_executable(fsmh_instr_harness instr_harness.cpp)
target_include_directories(fsmh_instr_harness SYSTEM PRIVATE ${FSMH_VALGRIND_INCLUDE_DIR})
target_link_libraries(fsmh_instr_harness PRIVATE fsmh::lib)
# Bind every dynamic symbol at load time: with lazy binding the first call to a libm function (sqrt,
# cbrt) costs the dynamic linker's lookup, some 600 instructions, in whichever step() makes it first.
# That is a once-per-process cost of the host's dynamic linking, not of the step (an ECU links
# statically); before the jerk-limited command no measured step happened to make the first call.
target_link_options(fsmh_instr_harness PRIVATE "LINKER:-z,now")
set(FSMH_INSTR ${CMAKE_CURRENT_SOURCE_DIR}/run_instructions.py)
add_test(NAME "budget: instructions per step (callgrind) within budget for every controller and phase"
  COMMAND ${FSMH_PYTHON3} ${FSMH_INSTR} --harness $<TARGET_FILE:fsmh_instr_harness> --valgrind ${FSMH_VALGRIND}
          --budget ${CMAKE_CURRENT_SOURCE_DIR}/instruction_budget.txt --scalar ${FSMH_BUDGET_SCALAR}
          --out ${CMAKE_CURRENT_BINARY_DIR}/instructions)
set_tests_properties("budget: instructions per step (callgrind) within budget for every controller and phase"
  PROPERTIES LABELS "budget" TIMEOUT 300)
add_test(NAME "budget: instructions self-test: a tight budget fails the check"
  COMMAND ${FSMH_PYTHON3} ${FSMH_INSTR} --harness $<TARGET_FILE:fsmh_instr_harness> --valgrind ${FSMH_VALGRIND}
          --budget ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/tight_instruction_budget.txt --scalar ${FSMH_BUDGET_SCALAR}
          --out ${CMAKE_CURRENT_BINARY_DIR}/instructions_selftest --expect-over-budget)
set_tests_properties("budget: instructions self-test: a tight budget fails the check" PROPERTIES
  LABELS "budget" TIMEOUT 300)
