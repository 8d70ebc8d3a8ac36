# Step-time benchmark (docs/design.md: cost per step is reported, never asserted in
# a unit test). Deliberately not registered with ctest: run scripts/bench.sh.
# Debian's Catch2WithMain is built without benchmark support, so bench_step has
# its own main (CATCH_CONFIG_ENABLE_BENCHMARKING + CATCH_CONFIG_RUNNER) and
# links only the header-only Catch2::Catch2 interface.
add_executable(bench_step bench_step.cpp)
target_include_directories(bench_step PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
target_link_libraries(bench_step PRIVATE fsmh::lib Catch2::Catch2 fsmh_warnings)
# No ctest test runs it: the release and float32 builds keep it compiling in both scalars (warnings
# are errors, and FSMH_BENCH_PRESET=float32 scripts/bench.sh times the float build); the debug
# (ASan + UBSan) build leaves it out, no one times a sanitized step (bench.sh builds it on demand).
if(FSMH_SANITIZE)
  set_target_properties(bench_step PROPERTIES EXCLUDE_FROM_ALL TRUE)
endif()
