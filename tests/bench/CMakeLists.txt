# Step-time benchmark (docs/design.md: cost per step is reported, never asserted in
# a unit test). Deliberately not registered with ctest: run scripts/bench.sh.
# Debian's Catch2WithMain is built without benchmark support, so bench_step has
# its own main (CATCH_CONFIG_ENABLE_BENCHMARKING + CATCH_CONFIG_RUNNER) and
# links only the header-only Catch2::Catch2 interface.
# The benchmarks (bench_step.cpp) are an object library of the release build, so that they keep
# compiling with warnings as errors; the program (their objects and bench_main.cpp, Catch2's runner,
# ~20 s to compile whatever the optimisation) is built on demand: scripts/bench.sh builds the target
# bench_step in the preset it times (FSMH_BENCH_PRESET=float32 scripts/bench.sh times the float
# build; no one times a sanitized step, and neither float32 nor debug compiles the benchmarks).
add_library(bench_step_cases OBJECT bench_step.cpp)
target_include_directories(bench_step_cases PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
target_link_libraries(bench_step_cases PRIVATE fsmh::lib Catch2::Catch2 fsmh_warnings)
add_executable(bench_step EXCLUDE_FROM_ALL bench_main.cpp $<TARGET_OBJECTS:bench_step_cases>)
target_link_libraries(bench_step PRIVATE fsmh::lib Catch2::Catch2 fsmh_warnings)
if(FSMH_SANITIZE OR FSMH_SCALAR_FLOAT)
  set_target_properties(bench_step_cases PROPERTIES EXCLUDE_FROM_ALL TRUE)
endif()
