# fsmh-report (sim_host/report/fsmh_report.py): figures and report.md from a sweep directory.
# Needs /usr/bin/python3 with Debian's python3-matplotlib, python3-numpy, python3-scipy (scripts/setup.sh).
set(FSMH_REPORT_SCRIPT ${PROJECT_SOURCE_DIR}/sim_host/report/fsmh_report.py)
foreach(mode figures errors no-crash)
  add_test(NAME "report: ${mode}"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report_test.sh ${mode} $<TARGET_FILE:fsmh-sim> ${FSMH_REPORT_SCRIPT}
                   $<TARGET_FILE_DIR:fsmh-sim>/fsmh-report ${CMAKE_CURRENT_BINARY_DIR}/report_${mode})
  set_tests_properties("report: ${mode}" PROPERTIES LABELS "report")
endforeach()
