# fsmh-report (sim_host/report/fsmh-report and its fsmh_report package): figures and report.md from sweep
# directories, one or several (--combined).
# Needs /usr/bin/python3 with Debian's python3-matplotlib, python3-numpy, python3-scipy (scripts/setup.sh).
set(FSMH_REPORT_SCRIPT ${PROJECT_SOURCE_DIR}/sim_host/report/fsmh-report)
foreach(mode figures errors no-crash scenarios combined scenario-errors occupied)
  add_test(NAME "report: ${mode}"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report_test.sh ${mode} $<TARGET_FILE:fsmh-sim> ${FSMH_REPORT_SCRIPT}
                   $<TARGET_FILE_DIR:fsmh-sim>/fsmh-report ${CMAKE_CURRENT_BINARY_DIR}/report_${mode})
  set_tests_properties("report: ${mode}" PROPERTIES LABELS "report")
endforeach()
# COST: ctest starts the costliest tests first (a fresh build has no timings of its own): combined
# 24 s idle (40 s in CI beside the other tests), figures and occupied 15 s.
set_tests_properties("report: combined" PROPERTIES COST 24)
set_tests_properties("report: figures" "report: occupied" PROPERTIES COST 15)
