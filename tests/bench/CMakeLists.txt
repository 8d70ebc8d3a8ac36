# Step-time benchmark (docs/design.md: cost per step is reported, never asserted in
# a unit test). Deliberately not registered with ctest: run scripts/bench.sh.
# Debian's Catch2WithMain is built without benchmark support, so bench_step has
# its own main (CATCH_CONFIG_ENABLE_BENCHMARKING + CATCH_CONFIG_RUNNER) and
# links only the header-only Catch2::Catch2 interface.
add_executable(bench_step bench_step.cpp)
target_include_directories(bench_step PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
target_link_libraries(bench_step PRIVATE fsmh::lib Catch2::Catch2 fsmh_warnings)
# No ctest test runs it: the release build keeps it compiling (warnings are errors); the float32 and
# debug builds leave it out (build time, issue 15: its one translation unit compiles Catch2's runner,
# ~20 s at -O3), and scripts/bench.sh builds it on demand in the preset it times
# (FSMH_BENCH_PRESET=float32 scripts/bench.sh times the float build; no one times a sanitized step).
if(FSMH_SANITIZE OR FSMH_SCALAR_FLOAT)
  set_target_properties(bench_step PROPERTIES EXCLUDE_FROM_ALL TRUE)
endif()
