# References to the repository's own documents stay true (tests/docs/check_doc_refs.py):
# every referenced markdown file exists, every quoted section name is a heading of
# its document, nothing points outside the repository. Registered in every preset
# (it needs only the source tree and python3). Each self-test runs the check on a
# miniature repository under fixtures/ that it must fail on (or pass, `clean`).
find_program(FSMH_DOCS_PYTHON3 NAMES python3 REQUIRED)
set(FSMH_DOC_REFS ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_refs.py)

add_test(NAME "docs: references to documents, sections and files inside the repository"
         COMMAND ${FSMH_DOCS_PYTHON3} ${FSMH_DOC_REFS} --root ${PROJECT_SOURCE_DIR})
set_tests_properties("docs: references to documents, sections and files inside the repository"
                     PROPERTIES LABELS "docs")

foreach(pair "missing_document|a missing document" "missing_section|a missing section or anchor"
             "outside_reference|a reference outside the repository" "old_name|an old background file name"
             "clean|a fixture with true references passes")
  string(REPLACE "|" ";" pair "${pair}")
  list(GET pair 0 fixture)
  list(GET pair 1 title)
  if(fixture STREQUAL "clean")
    set(test_name "docs: self-test: ${title}")
  else()
    set(test_name "docs: self-test: ${title} fails the check")
  endif()
  add_test(NAME "${test_name}" COMMAND ${FSMH_DOCS_PYTHON3} ${FSMH_DOC_REFS} --self-test ${fixture})
  set_tests_properties("${test_name}" PROPERTIES LABELS "docs")
endforeach()
