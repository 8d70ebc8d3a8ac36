// fsmh tests — clocks and real-time setup (port/include/fsmh_port/clock.hpp).
// Timing is printed, never asserted tightly (docs/design.md: no wall-clock limits
// in unit tests); only "not early" is asserted.
#include <catch2/catch.hpp>

#include <cerrno>
#include <cstdio>
#include <ctime>
#include <string>

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include "fsmh_port/clock.hpp"

TEST_CASE("clock: monotonic and realtime clocks", "[port][clock]") {
    const std::int64_t a = fsmh_port::monotonic_ns();
    const std::int64_t b = fsmh_port::monotonic_ns();
    CHECK(a > 0);
    CHECK(b >= a);
    const std::int64_t rt = fsmh_port::realtime_ns();
    const std::int64_t now_s = static_cast<std::int64_t>(std::time(nullptr));
    CHECK(rt / 1000000000 >= now_s - 2);
    CHECK(rt / 1000000000 <= now_s + 2);
}

TEST_CASE("clock: sleep_until_ns sleeps to an absolute deadline, never early", "[port][clock]") {
    CHECK(fsmh_port::sleep_until_ns(-1) == EINVAL);
    const std::int64_t t0 = fsmh_port::monotonic_ns();
    CHECK(fsmh_port::sleep_until_ns(t0 - 1000000) == 0);  // in the past: at once
    CHECK(fsmh_port::sleep_until_ns(0) == 0);
    std::int64_t worst = 0;
    for (int k = 0; k < 5; ++k) {
        const std::int64_t deadline = fsmh_port::monotonic_ns() + 2000000;
        REQUIRE(fsmh_port::sleep_until_ns(deadline) == 0);
        const std::int64_t late = fsmh_port::monotonic_ns() - deadline;
        CHECK(late >= 0);
        if (late > worst) {
            worst = late;
        }
    }
    std::printf("clock: sleep_until_ns 2 ms x5: worst wake-up latency %.3f ms (informational)\n",
                static_cast<double>(worst) * 1e-6);
}

TEST_CASE("clock: sleep_for_ns sleeps at least the duration", "[port][clock]") {
    CHECK(fsmh_port::sleep_for_ns(0) == 0);
    CHECK(fsmh_port::sleep_for_ns(-5) == 0);
    const std::int64_t t0 = fsmh_port::monotonic_ns();
    REQUIRE(fsmh_port::sleep_for_ns(3000000) == 0);
    const std::int64_t slept = fsmh_port::monotonic_ns() - t0;
    CHECK(slept >= 3000000);
    std::printf("clock: sleep_for_ns(3 ms) slept %.3f ms (informational)\n", static_cast<double>(slept) * 1e-6);
}

TEST_CASE("clock: try_realtime_setup succeeds or says why in one line", "[port][clock]") {
    std::string warning = "stale";
    const bool ok = fsmh_port::try_realtime_setup(10, warning);
    if (ok) {
        CHECK(warning.empty());
        std::printf("clock: real-time setup permitted here (SCHED_FIFO + mlockall); reverting\n");
        (void)munlockall();
        sched_param sp{};
        sp.sched_priority = 0;
        CHECK(pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp) == 0);
    } else {
        CHECK_FALSE(warning.empty());
        CHECK(warning.find('\n') == std::string::npos);
        CHECK(warning.rfind("real-time setup: ", 0) == 0U);
        std::printf("clock: %s\n", warning.c_str());
    }
}
