# Studies beyond the paper (issue 11): sensitivity sweeps, the imperfect sensor, shards and merge, MPI.
# Reduced grids throughout, so the CI (2 cores) stays fast. Labels: studies (one process), mpi (ranks).
add_executable(test_studies test_sensor.cpp test_study.cpp)
target_link_libraries(test_studies PRIVATE fsmh_sim Catch2::Catch2WithMain fsmh_warnings)
catch_discover_tests(test_studies TEST_PREFIX "studies: " PROPERTIES LABELS "studies")

# End-to-end checks of the command line (need /usr/bin/python3 for the CSV/JSON checks).
set(FSMH_STUDIES_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/studies_test.sh)
foreach(mode sensitivity shards sensor errors)
  add_test(NAME "studies: cli ${mode}"
           COMMAND ${FSMH_STUDIES_SCRIPT} ${mode} $<TARGET_FILE:fsmh-sim> - ${CMAKE_CURRENT_BINARY_DIR}/cli_${mode})
  set_tests_properties("studies: cli ${mode}" PROPERTIES LABELS "studies;cli")
endforeach()

# fsmh-sim-mpi on one machine: mpirun --oversubscribe --allow-run-as-root -np 3. Without MPI at build time
# (or without mpirun) the tests exit 77 with the reason; scripts/setup.sh installs Open MPI so CI runs them.
if(FSMH_HAVE_MPI)
  set(FSMH_SIM_MPI $<TARGET_FILE:fsmh-sim-mpi>)
else()
  set(FSMH_SIM_MPI "not-built")
endif()
foreach(mode mpi-sweep mpi-sensitivity mpi-errors)
  add_test(NAME "studies: ${mode}"
           COMMAND ${FSMH_STUDIES_SCRIPT} ${mode} $<TARGET_FILE:fsmh-sim> ${FSMH_SIM_MPI} ${CMAKE_CURRENT_BINARY_DIR}/${mode})
  set_tests_properties("studies: ${mode}" PROPERTIES LABELS "studies;mpi" SKIP_RETURN_CODE 77)
endforeach()
