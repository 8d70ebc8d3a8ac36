# The host timing run of the real-time ECU loop (scripts/timing.sh; README
# "Real time on the host clock"): fsmh-ecu --bus unix:NAME --period-ms N
# --stats FILE against fsmh-stimulus over the AF_UNIX datagram bus, no kernel
# CAN needed. Label "timing".
#
# The smoke runs scripts/timing.sh for 5 s at 100 Hz and 5 s at 1 kHz and
# checks that both runs complete and their reports are well-formed, with
# p50 <= p99 <= p99.9 <= max and steps > 0 (tests/timing/check_stats.py); it
# asserts no wall-clock figure. It runs in every preset, the ASan + UBSan one
# included: ASan makes the loop slower, not late (a 1 kHz cycle takes well
# under a millisecond even instrumented), and its runtime turns mlockall into
# a no-op, which the report then records as "memory not locked".
find_program(FSMH_PYTHON3 NAMES python3 REQUIRED)

add_test(NAME "timing: the report checker rejects broken reports"
         COMMAND ${FSMH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_stats.py --self-test
                 ${CMAKE_CURRENT_SOURCE_DIR}/good_report.json)
add_test(NAME "timing: fsmh-ecu --stats/--bus unix: and fsmh-stimulus reject bad input"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli.sh $<TARGET_FILE:fsmh-ecu> $<TARGET_FILE:fsmh-stimulus>
                 ${CMAKE_CURRENT_BINARY_DIR}/cli)
add_test(NAME "timing: host timing smoke, 5 s at 100 Hz and 5 s at 1 kHz, reports well-formed"
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/timing.sh 5)
set_tests_properties("timing: host timing smoke, 5 s at 100 Hz and 5 s at 1 kHz, reports well-formed" PROPERTIES
  ENVIRONMENT "FSMH_TIMING_BUILD=${CMAKE_BINARY_DIR};FSMH_TIMING_OUT=${CMAKE_CURRENT_BINARY_DIR}/smoke"
  TIMEOUT 300 COST 15)
set_tests_properties("timing: the report checker rejects broken reports"
                     "timing: fsmh-ecu --stats/--bus unix: and fsmh-stimulus reject bad input"
                     "timing: host timing smoke, 5 s at 100 Hz and 5 s at 1 kHz, reports well-formed"
                     PROPERTIES LABELS "timing")
