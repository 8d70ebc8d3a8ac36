// fsmh — bench_step's Catch2 runner: main() and Catch2's own implementation (with benchmark
// support, which Debian's prebuilt Catch2WithMain lacks). Its own file because compiling Catch2's
// implementation is most of bench_step's build (~20 s): the release build compiles the benchmarks
// (bench_step.cpp, warnings as errors) but links the program only when scripts/bench.sh asks for it.
#define CATCH_CONFIG_ENABLE_BENCHMARKING
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

void fsmh_bench_describe_windows();  // bench_step.cpp

int main(int argc, char* argv[]) {
    fsmh_bench_describe_windows();
    return Catch::Session().run(argc, argv);
}
