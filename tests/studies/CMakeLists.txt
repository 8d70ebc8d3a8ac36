# Studies beyond the paper (issue 11): sensitivity sweeps, the imperfect sensor, shards and merge, MPI.
# Reduced grids in CI (2 cores); the full paper grid under label slow. Labels: studies, mpi (ranks), report, slow.
add_executable(test_studies test_sensor.cpp test_study.cpp)
target_link_libraries(test_studies PRIVATE fsmh_sim Catch2::Catch2WithMain fsmh_warnings)
target_include_directories(test_studies PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)  # fsmh_test_thin.hpp
catch_discover_tests(test_studies TEST_PREFIX "studies: " PROPERTIES LABELS "studies")

# End-to-end checks of the command line (need /usr/bin/python3 for the CSV/JSON checks).
set(FSMH_STUDIES_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/studies_test.sh)
foreach(mode sensitivity shards sensor errors)
  add_test(NAME "studies: cli ${mode}"
           COMMAND ${FSMH_STUDIES_SCRIPT} ${mode} $<TARGET_FILE:fsmh-sim> - ${CMAKE_CURRENT_BINARY_DIR}/cli_${mode})
  set_tests_properties("studies: cli ${mode}" PROPERTIES LABELS "studies;cli")
endforeach()
# COST: started early (ctest starts the costliest first): 21 s in debug, 6 s in release.
set_tests_properties("studies: cli shards" PROPERTIES COST 21)
# fsmh-report on study directories (the fsmh-report copied next to fsmh-sim; Debian's matplotlib).
add_test(NAME "studies: report"
         COMMAND ${FSMH_STUDIES_SCRIPT} report $<TARGET_FILE:fsmh-sim> - ${CMAKE_CURRENT_BINARY_DIR}/report)
set_tests_properties("studies: report" PROPERTIES LABELS "studies;report")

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

# The same identities on the full paper grid (75,600 cases; minutes on 2 cores): label slow.
add_test(NAME "studies: slow-shards"
         COMMAND ${FSMH_STUDIES_SCRIPT} slow-shards $<TARGET_FILE:fsmh-sim> - ${CMAKE_CURRENT_BINARY_DIR}/slow-shards)
set_tests_properties("studies: slow-shards" PROPERTIES LABELS "studies;slow")
add_test(NAME "studies: slow-mpi"
         COMMAND ${FSMH_STUDIES_SCRIPT} slow-mpi $<TARGET_FILE:fsmh-sim> ${FSMH_SIM_MPI} ${CMAKE_CURRENT_BINARY_DIR}/slow-mpi)
set_tests_properties("studies: slow-mpi" PROPERTIES LABELS "studies;mpi;slow" SKIP_RETURN_CODE 77)
