# libFuzzer targets with ASan + UBSan (clang 14, Debian's libclang-rt-14-dev):
# step() with arbitrary perception bytes (NaN and inf included), prepare() with
# arbitrary parameters, and - when can_dbc is built - step() behind the codec
# and one target per decode() of the generated codec (tests/fuzz/build_fuzz.py
# finds them in the generated header). The seed corpus is committed
# (tests/fuzz/corpus: make_seeds.py's seeds, regression reproducers, and the
# entries scripts/fuzz-long.sh merged in from a long campaign); each run starts
# from it and never writes into it.
#
# Time budget (CI has 2 cores): FSMH_FUZZ_SECONDS for each of the step/prepare/
# wire targets (one ctest test each, so ctest -j2 runs them in pairs), and
# FSMH_FUZZ_DECODE_RUNS executions of each decode target (one test running them
# one at a time, beside the other tests). With the defaults (release 15 s and
# 300,000: 3 x 15 s + 14 x ~1 s of fuzzing, about 70 s of one core with the
# targets' start-up; float32 8 s and 300,000, about 45 s), plus 10-80 s to
# build the targets.
# A decode target gets 300,000 executions (FSMH_FUZZ_DECODE_RUNS, about 1 s): its
# coverage is whole after the committed seeds (in 4 s, 1.8-3.1 million
# executions per target added no unit to the corpus, 17 Dec 2026), so longer
# runs spent CI time finding nothing new; a long campaign (scripts/fuzz-long.sh)
# is where new decode inputs would come from. A count rather than
# -max_total_time=1, which libFuzzer checks on whole seconds: each target ran
# 2.0-2.2 s with it, 1.3-1.5 s with the count (the 14 targets' test 30 -> 20 s).
#
# Not registered in the sanitizer build: the targets carry their own ASan +
# UBSan build (with clang); the release and float32 presets run them (both
# scalar types are fuzzed that way).
if(FSMH_SANITIZE)
  message(STATUS "tests/fuzz: not registered with FSMH_SANITIZE (the fuzz targets build their own ASan + UBSan "
                 "instrumentation with clang; the release and float32 presets run them)")
  return()
endif()

# The float32 preset fuzzes step/prepare/wire for about half the time (8 s);
# the decode targets get their 300,000 executions in both presets.
if(FSMH_SCALAR_FLOAT)
  set(_fsmh_fuzz_s 8)
else()
  set(_fsmh_fuzz_s 15)
endif()
set(_fsmh_fuzz_decode_s 1)
set(FSMH_FUZZ_SECONDS ${_fsmh_fuzz_s} CACHE STRING "Seconds of fuzzing for each of the step/prepare/wire targets")
set(FSMH_FUZZ_DECODE_SECONDS ${_fsmh_fuzz_decode_s} CACHE STRING
    "Seconds of fuzzing for each decode target (when FSMH_FUZZ_DECODE_RUNS is 0)")
set(FSMH_FUZZ_DECODE_RUNS 300000 CACHE STRING
    "Executions of each decode target in the CI run (0: FSMH_FUZZ_DECODE_SECONDS instead)")
find_program(FSMH_PYTHON3 NAMES python3 REQUIRED)
find_program(FSMH_CLANGXX NAMES clang++-14 clang++ REQUIRED)
if(NOT CMAKE_AR)
  find_program(CMAKE_AR ar REQUIRED)
endif()
execute_process(COMMAND ${FSMH_CLANGXX} -print-resource-dir OUTPUT_VARIABLE _fsmh_rt_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _fsmh_rt_rc)
file(GLOB _fsmh_libfuzzer "${_fsmh_rt_dir}/lib/linux/libclang_rt.fuzzer-*.a")
if(NOT _fsmh_rt_rc EQUAL 0 OR NOT _fsmh_libfuzzer)
  message(FATAL_ERROR "tests/fuzz: ${FSMH_CLANGXX} has no libFuzzer runtime under ${_fsmh_rt_dir}/lib/linux "
                      "(install libclang-rt-14-dev: scripts/setup.sh)")
endif()

set(FSMH_FUZZ_BIN ${CMAKE_CURRENT_BINARY_DIR}/bin)
set(FSMH_FUZZ_RUN ${FSMH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.py --bin ${FSMH_FUZZ_BIN}
    --corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus --out ${CMAKE_CURRENT_BINARY_DIR}/results)

add_test(NAME "fuzz: build the libFuzzer targets (clang 14, ASan + UBSan)"
  COMMAND ${FSMH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/build_fuzz.py --build ${CMAKE_BINARY_DIR}
          --src ${PROJECT_SOURCE_DIR} --out ${FSMH_FUZZ_BIN} --cxx ${FSMH_CLANGXX} --ar ${CMAKE_AR} --jobs 2)
set_tests_properties("fuzz: build the libFuzzer targets (clang 14, ASan + UBSan)" PROPERTIES
  LABELS "fuzz" PROCESSORS 2 TIMEOUT 900 FIXTURES_SETUP fsmh_fuzz_targets COST 300)

function(fsmh_fuzz_test title regex seconds processors)
  add_test(NAME "fuzz: ${title}"
    COMMAND ${FSMH_FUZZ_RUN} --targets "${regex}" --seconds ${seconds} --parallel ${processors} ${ARGN})
  set_tests_properties("fuzz: ${title}" PROPERTIES LABELS "fuzz" PROCESSORS ${processors} TIMEOUT 900
    FIXTURES_REQUIRED fsmh_fuzz_targets COST ${seconds})
endfunction()
fsmh_fuzz_test("self-test: a planted crash fails the run" "fuzz_planted" 5 1 --expect-finding)
fsmh_fuzz_test("step() of every controller with arbitrary perception bytes" "fuzz_step" ${FSMH_FUZZ_SECONDS} 1)
fsmh_fuzz_test("prepare() with arbitrary parameters, then step()" "fuzz_prepare" ${FSMH_FUZZ_SECONDS} 1)
if(TARGET fsmh_can)
  fsmh_fuzz_test("step() behind the CAN codec with arbitrary perception bytes" "fuzz_wire" ${FSMH_FUZZ_SECONDS} 1)
  # One target at a time (PROCESSORS 1): 14 x FSMH_FUZZ_DECODE_RUNS on one core beside the other
  # tests, rather than half of that on both cores: a two-core test waits until both are free, and
  # ran alone near the end of the release ctest.
  if(FSMH_FUZZ_DECODE_RUNS GREATER 0)
    set(_fsmh_decode_budget --runs ${FSMH_FUZZ_DECODE_RUNS})
  else()
    set(_fsmh_decode_budget)
  endif()
  fsmh_fuzz_test("every decode() of the codec, one target per message" "fuzz_decode_.*"
                 ${FSMH_FUZZ_DECODE_SECONDS} 1 ${_fsmh_decode_budget})
  set_tests_properties("fuzz: every decode() of the codec, one target per message" PROPERTIES COST 32)
else()
  message(STATUS "tests/fuzz: no fsmh_can target: the codec's decode targets are not registered")
endif()
