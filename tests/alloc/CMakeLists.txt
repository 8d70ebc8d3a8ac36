# Allocation-counting test of lib/ (docs/design.md: the ECU side "allocates nothing
# after start-up"). counting_alloc.cpp replaces global operator new/delete and
# the linker wraps the C allocator of every object in this binary.
set(FSMH_ALLOC_WRAPPED malloc calloc realloc free aligned_alloc posix_memalign)

add_executable(test_alloc test_alloc.cpp counting_alloc.cpp)
target_include_directories(test_alloc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
target_link_libraries(test_alloc PRIVATE fsmh::lib Catch2::Catch2WithMain fsmh_warnings)
foreach(fn IN LISTS FSMH_ALLOC_WRAPPED)
  target_link_options(test_alloc PRIVATE "LINKER:--wrap=${fn}")
endforeach()
catch_discover_tests(test_alloc TEST_PREFIX "alloc: " PROPERTIES LABELS "lib")
