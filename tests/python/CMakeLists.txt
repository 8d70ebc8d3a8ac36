# The Python module fsmh (python/): ctest -L python, pytest from Debian (python3-pytest) run by
# /usr/bin/python3 with PYTHONPATH=<build>/python (the package as built, not an installed one).
if(NOT FSMH_PYTHON)
  return()
endif()
set(FSMH_PYTEST_RUNNER ${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.py)
if(FSMH_PYTHON_MISSING)
  add_test(NAME "python: module built" COMMAND ${FSMH_PYTHON_EXECUTABLE} ${FSMH_PYTEST_RUNNER}
           --missing "${FSMH_PYTHON_MISSING}" --)
  set_tests_properties("python: module built" PROPERTIES LABELS "python" SKIP_RETURN_CODE 77)
  return()
endif()

# lib's own step over a recorded stream (no pybind11): the reference side of test_cxx_equivalence.py.
add_executable(fsmh_step_stream step_stream.cpp)
target_link_libraries(fsmh_step_stream PRIVATE fsmh::lib fsmh_warnings)

set(FSMH_PYTEST_ENV
    PYTHONPATH=${PROJECT_BINARY_DIR}/python
    FSMH_STEP_STREAM=$<TARGET_FILE:fsmh_step_stream>
    PYTHONDONTWRITEBYTECODE=1
    FSMH_SIM=$<TARGET_FILE:fsmh-sim>
    FSMH_TEST_DATA=${PROJECT_SOURCE_DIR}/tests/data
    FSMH_SOURCE_DIR=${PROJECT_SOURCE_DIR}
    FSMH_BUILD_DIR=${PROJECT_BINARY_DIR}
    FSMH_PROJECT_VERSION=${PROJECT_VERSION}
    FSMH_CMAKE=${CMAKE_COMMAND})

# fsmh_pytest(<file> <title> [REQUIRE module...] [LABELS ...])
function(fsmh_pytest file title)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "REQUIRE;LABELS")
  set(requires)
  foreach(r IN LISTS arg_REQUIRE)
    list(APPEND requires --require ${r})
  endforeach()
  set(test_name "python: ${title}")
  add_test(NAME "${test_name}"
           COMMAND ${FSMH_PYTHON_EXECUTABLE} ${FSMH_PYTEST_RUNNER} ${requires} --
                   ${CMAKE_CURRENT_SOURCE_DIR}/${file} --basetemp=${CMAKE_CURRENT_BINARY_DIR}/tmp_${file})
  set_tests_properties("${test_name}" PROPERTIES LABELS "python;${arg_LABELS}" SKIP_RETURN_CODE 77
                       ENVIRONMENT "${FSMH_PYTEST_ENV}")
endfunction()

fsmh_pytest(test_step.py "step API: params, prepare, controllers, commands")
fsmh_pytest(test_step_many.py "step_many equals looping step, arrays in and out")
fsmh_pytest(test_cxx_equivalence.py "the module's controllers equal lib's C++ step bit for bit")
fsmh_pytest(test_sweep_cli.py "sweep equals fsmh-sim sweep's cases.csv row for row, case equals its trace")
fsmh_pytest(test_gil.py "the GIL is released while C++ runs")
fsmh_pytest(test_errors.py "bad input raises one clear error and leaves nothing half done")
fsmh_pytest(test_reference.py "the public reference samples from Python")
fsmh_pytest(test_pandas.py "pandas DataFrame in and out" REQUIRE pandas)
fsmh_pytest(test_install.py "cmake --install gives an importable package with the project version")
