# The archive check (docs/design.md: lib/ is "no heap, no exceptions, no RTTI, no
# OS"; "no statics, no globals"): tests/lib/check_archive_symbols.sh runs nm
# (raw and -C) and objdump on libfsmh.a and fails on any heap, operator
# new/delete, exception, RTTI or mutable static data reference.
#
# The script is itself tested: it must accept a clean fixture archive and must
# fail, for the right reason, on small deliberately bad ones (its --expect mode
# inverts the exit status and checks the reported categories).
set(FSMH_ARCHIVE_CHECK ${CMAKE_CURRENT_SOURCE_DIR}/../lib/check_archive_symbols.sh)

foreach(tool IN ITEMS NM OBJDUMP)
  if(NOT CMAKE_${tool})
    string(TOLOWER ${tool} _name)
    find_program(CMAKE_${tool} ${_name} REQUIRED)
  endif()
endforeach()
find_program(FSMH_BASH bash REQUIRED)

set(FSMH_ARCHIVE_CHECK_MODE "")
if(NOT FSMH_SANITIZE)
  # Anonymous writable data (a mutable table without a symbol) is fatal too.
  list(APPEND FSMH_ARCHIVE_CHECK_MODE --strict-sections)
endif()
if(FSMH_SANITIZE)
  # ASan/UBSan instrument every object: the check then ignores the
  # instrumentation's own symbols (__asan_*, __ubsan_*), module constructors
  # and data sections, and still rejects everything else.
  list(APPEND FSMH_ARCHIVE_CHECK_MODE --sanitized)
endif()

add_test(NAME "lib: archive has no heap/exception/RTTI references"
  COMMAND ${FSMH_BASH} ${FSMH_ARCHIVE_CHECK} ${FSMH_ARCHIVE_CHECK_MODE}
          ${CMAKE_NM} ${CMAKE_OBJDUMP} $<TARGET_FILE:fsmh_lib>)
set_tests_properties("lib: archive has no heap/exception/RTTI references" PROPERTIES LABELS "lib")

# --- self-test fixtures ------------------------------------------------------
# fsmh_archive_fixture(<name> TITLE <test title> [NO_EXCEPTIONS] [STRICT] [PLACEMENT] [EXPECT <category>...])
# builds fixture_<name>.cpp into a static library and checks it; without
# EXPECT the check must pass, with EXPECT it must fail reporting every category.
function(fsmh_archive_fixture name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "NO_EXCEPTIONS;STRICT;PLACEMENT" "TITLE;SOURCE" "EXPECT")
  if(NOT arg_SOURCE)
    set(arg_SOURCE ${name})
  endif()
  add_library(fsmh_archive_fixture_${name} STATIC fixture_${arg_SOURCE}.cpp)
  target_link_libraries(fsmh_archive_fixture_${name} PRIVATE fsmh_warnings)
  if(arg_NO_EXCEPTIONS)
    target_compile_options(fsmh_archive_fixture_${name} PRIVATE -fno-exceptions -fno-rtti -fno-threadsafe-statics)
  endif()
  set(args ${FSMH_ARCHIVE_CHECK_MODE})
  if(arg_STRICT)
    list(APPEND args --strict-sections)
  endif()
  if(arg_PLACEMENT)
    list(APPEND args --allow-placement-new)
  endif()
  foreach(category IN LISTS arg_EXPECT)
    list(APPEND args --expect ${category})
  endforeach()
  set(test_name "lib: archive check self-test: ${arg_TITLE}")
  add_test(NAME "${test_name}"
    COMMAND ${FSMH_BASH} ${FSMH_ARCHIVE_CHECK} ${args}
            ${CMAKE_NM} ${CMAKE_OBJDUMP} $<TARGET_FILE:fsmh_archive_fixture_${name}>)
  set_tests_properties("${test_name}" PROPERTIES LABELS "lib")
endfunction()

fsmh_archive_fixture(clean TITLE "accepts a clean archive" NO_EXCEPTIONS STRICT)
fsmh_archive_fixture(heap TITLE "rejects malloc/free" NO_EXCEPTIONS EXPECT heap)
fsmh_archive_fixture(new TITLE "rejects operator new/delete" NO_EXCEPTIONS EXPECT new-delete)
# --allow-placement-new (the C ABI's adapter, tests/capi): placement new is allowed, nothing else.
fsmh_archive_fixture(placement TITLE "rejects placement new by default" NO_EXCEPTIONS EXPECT new-delete)
fsmh_archive_fixture(placement_allowed SOURCE placement TITLE "--allow-placement-new accepts placement new"
  NO_EXCEPTIONS PLACEMENT)
fsmh_archive_fixture(new_placement_allowed SOURCE new TITLE "--allow-placement-new still rejects operator new/delete"
  NO_EXCEPTIONS PLACEMENT EXPECT new-delete)
fsmh_archive_fixture(throw TITLE "rejects throw/catch" EXPECT exceptions rtti)
fsmh_archive_fixture(rtti TITLE "rejects typeinfo/vtables" EXPECT rtti)
fsmh_archive_fixture(data TITLE "rejects mutable static data" NO_EXCEPTIONS EXPECT mutable-data)
fsmh_archive_fixture(static_init TITLE "rejects dynamic initialisation" NO_EXCEPTIONS
  EXPECT static-init mutable-data)
if(NOT FSMH_SANITIZE)
  # (In --sanitized mode the writable sections are the instrumentation's and
  # are not scanned.)
  # Writable data that no symbol names (validate()'s kRules pattern) is caught
  # by the section scan, which --strict-sections makes fatal.
  fsmh_archive_fixture(anon_data TITLE "strict mode rejects anonymous writable data" NO_EXCEPTIONS STRICT
    EXPECT mutable-section)
endif()
# A missing archive is a tool error (exit 2), never a pass.
add_test(NAME "lib: archive check self-test: a missing archive is an error"
  COMMAND ${FSMH_BASH} ${FSMH_ARCHIVE_CHECK} ${CMAKE_NM} ${CMAKE_OBJDUMP}
          ${CMAKE_CURRENT_BINARY_DIR}/no-such-archive.a)
set_tests_properties("lib: archive check self-test: a missing archive is an error"
  PROPERTIES LABELS "lib" WILL_FAIL TRUE)
