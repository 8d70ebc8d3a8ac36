# The C ABI (c_api/, fsmh_c.h): ctest -L capi, in every preset.
#   - a C program (tests/capi/test_c_abi.c) compiled as C99 and linked by the C compiler, without
#     the C++ runtime, against libfsmh_c.a; the same compiled as C11 (the header's _Static_asserts
#     on) against libfsmh_c.so: layouts, versions, parameters, errors, hand-computed commands;
#   - the C ABI against the C++ API (every model, field by field) and its allocation count;
#   - nm/readelf: both libraries export exactly fsmh_c.h's functions and need no C++ runtime
#     (check_exports.py, with self-tests that must fail), and libfsmh_c.a passes lib/'s archive
#     check (no heap, exceptions, RTTI or mutable statics).
if(NOT FSMH_C_API)
  return()
endif()
find_program(FSMH_CAPI_PYTHON3 NAMES python3 REQUIRED)
foreach(tool IN ITEMS NM OBJDUMP READELF)
  if(NOT CMAKE_${tool})
    string(TOLOWER ${tool} _name)
    find_program(CMAKE_${tool} ${_name} REQUIRED)
  endif()
endforeach()

# --- the C program ----------------------------------------------------------------------------
set(FSMH_C_WARNINGS -Wall -Wextra -Wpedantic -Werror -Wconversion -Wshadow -Wstrict-prototypes
                    -Wmissing-prototypes -Wold-style-definition)
add_executable(test_c_abi_c99_static test_c_abi.c)
set_target_properties(test_c_abi_c99_static PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(test_c_abi_c99_static PRIVATE ${FSMH_C_WARNINGS})
target_link_libraries(test_c_abi_c99_static PRIVATE fsmh::c_static m)

add_executable(test_c_abi_c11_shared test_c_abi.c)
set_target_properties(test_c_abi_c11_shared PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(test_c_abi_c11_shared PRIVATE ${FSMH_C_WARNINGS})
target_link_libraries(test_c_abi_c11_shared PRIVATE fsmh::c_shared m)

add_test(NAME "capi: C99 program against the static library (linked as C, no C++ runtime)"
         COMMAND test_c_abi_c99_static ${PROJECT_VERSION})
add_test(NAME "capi: C11 program against the shared library (header static asserts on)"
         COMMAND test_c_abi_c11_shared ${PROJECT_VERSION})
set_tests_properties("capi: C99 program against the static library (linked as C, no C++ runtime)"
                     "capi: C11 program against the shared library (header static asserts on)"
                     PROPERTIES LABELS "capi")

# --- C ABI against the C++ API, and allocation counting -----------------------------------------
add_executable(test_capi test_c_vs_cpp.cpp)
target_link_libraries(test_capi PRIVATE fsmh::lib fsmh::c_static Catch2::Catch2WithMain fsmh_warnings)
catch_discover_tests(test_capi TEST_PREFIX "capi: " PROPERTIES LABELS "capi")

set(FSMH_ALLOC_WRAPPED malloc calloc realloc free aligned_alloc posix_memalign)
add_executable(test_capi_alloc test_c_alloc.cpp ${PROJECT_SOURCE_DIR}/tests/alloc/counting_alloc.cpp)
target_include_directories(test_capi_alloc PRIVATE ${PROJECT_SOURCE_DIR}/tests/alloc)
target_link_libraries(test_capi_alloc PRIVATE fsmh::c_static Catch2::Catch2WithMain fsmh_warnings)
foreach(fn IN LISTS FSMH_ALLOC_WRAPPED)
  target_link_options(test_capi_alloc PRIVATE "LINKER:--wrap=${fn}")
endforeach()
catch_discover_tests(test_capi_alloc TEST_PREFIX "capi: alloc: " PROPERTIES LABELS "capi")

# --- exports and dependencies -----------------------------------------------------------------
set(FSMH_EXPORTS ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.py)
set(FSMH_EXPORTS_ARGS --nm ${CMAKE_NM} --readelf ${CMAKE_READELF} --header ${PROJECT_SOURCE_DIR}/c_api/include/fsmh_c.h)
if(FSMH_SANITIZE)
  list(APPEND FSMH_EXPORTS_ARGS --sanitized)
endif()
get_target_property(FSMH_C_STATIC_FILE fsmh_c_static IMPORTED_LOCATION)
add_test(NAME "capi: both libraries export exactly the functions of fsmh_c.h and need no C++ runtime"
         COMMAND ${FSMH_CAPI_PYTHON3} ${FSMH_EXPORTS} ${FSMH_EXPORTS_ARGS} --shared $<TARGET_FILE:fsmh_c_shared>
                 --static ${FSMH_C_STATIC_FILE} --program $<TARGET_FILE:test_c_abi_c99_static>
                 --program $<TARGET_FILE:test_c_abi_c11_shared>)
set_tests_properties("capi: both libraries export exactly the functions of fsmh_c.h and need no C++ runtime"
                     PROPERTIES LABELS "capi")

# Self-tests: copies of the shared library with one flaw each must fail the check, for that reason.
add_library(fsmh_c_fixture_extra_export SHARED EXCLUDE_FROM_ALL fixtures/extra_export.c
            $<TARGET_OBJECTS:fsmh_c_objects> $<TARGET_OBJECTS:fsmh_lib_pic>)
add_library(fsmh_c_fixture_cxx_runtime SHARED EXCLUDE_FROM_ALL fixtures/cxx_runtime.cpp
            $<TARGET_OBJECTS:fsmh_c_objects> $<TARGET_OBJECTS:fsmh_lib_pic>)
foreach(fixture fsmh_c_fixture_extra_export fsmh_c_fixture_cxx_runtime)
  set_target_properties(${fixture} PROPERTIES SOVERSION 1 OUTPUT_NAME ${fixture} C_VISIBILITY_PRESET hidden
                                              CXX_VISIBILITY_PRESET hidden)
  target_link_libraries(${fixture} PRIVATE m)
endforeach()
# the SONAME of the fixtures is deliberately not libfsmh_c.so.1: the self-tests expect `soname` too
add_library(fsmh_c_fixture_comdat STATIC EXCLUDE_FROM_ALL fixtures/comdat_group.cpp)
add_custom_target(fsmh_c_fixtures ALL DEPENDS fsmh_c_fixture_extra_export fsmh_c_fixture_cxx_runtime
                                              fsmh_c_fixture_comdat)
add_test(NAME "capi: export check self-test: an undeclared export fails the check"
         COMMAND ${FSMH_CAPI_PYTHON3} ${FSMH_EXPORTS} ${FSMH_EXPORTS_ARGS}
                 --shared $<TARGET_FILE:fsmh_c_fixture_extra_export> --expect extra-export --expect soname)
add_test(NAME "capi: export check self-test: a C++ runtime dependency fails the check"
         COMMAND ${FSMH_CAPI_PYTHON3} ${FSMH_EXPORTS} ${FSMH_EXPORTS_ARGS}
                 --shared $<TARGET_FILE:fsmh_c_fixture_cxx_runtime> --expect cxx-runtime --expect needs-libstdcxx)
add_test(NAME "capi: export check self-test: a declared function missing from the libraries fails the check"
         COMMAND ${FSMH_CAPI_PYTHON3} ${FSMH_EXPORTS} ${FSMH_EXPORTS_ARGS}
                 --header ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/fsmh_c_extra_declaration.h
                 --static ${FSMH_C_STATIC_FILE} --expect missing-export)
add_test(NAME "capi: export check self-test: a COMDAT group in the static library fails the check"
         COMMAND ${FSMH_CAPI_PYTHON3} ${FSMH_EXPORTS} ${FSMH_EXPORTS_ARGS}
                 --static $<TARGET_FILE:fsmh_c_fixture_comdat> --expect comdat)
set_tests_properties("capi: export check self-test: an undeclared export fails the check"
                     "capi: export check self-test: a COMDAT group in the static library fails the check"
                     "capi: export check self-test: a C++ runtime dependency fails the check"
                     "capi: export check self-test: a declared function missing from the libraries fails the check"
                     PROPERTIES LABELS "capi")

# lib/'s archive check on the static C library (heap, exceptions, RTTI, mutable statics).
# --allow-placement-new: the adapter constructs a controller in the caller's memory (placement
# new, out of line at -O0); every allocating operator new/delete is still a violation.
set(FSMH_CAPI_ARCHIVE_MODE --allow-placement-new)
if(FSMH_SANITIZE)
  list(APPEND FSMH_CAPI_ARCHIVE_MODE --sanitized)
else()
  list(APPEND FSMH_CAPI_ARCHIVE_MODE --strict-sections)
endif()
add_test(NAME "capi: libfsmh_c.a has no heap/exception/RTTI/mutable-static references"
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/lib/check_archive_symbols.sh ${FSMH_CAPI_ARCHIVE_MODE}
                 ${CMAKE_NM} ${CMAKE_OBJDUMP} ${FSMH_C_STATIC_FILE})
set_tests_properties("capi: libfsmh_c.a has no heap/exception/RTTI/mutable-static references" PROPERTIES LABELS "capi")
