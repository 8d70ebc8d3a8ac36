// fsmh — clocks and real-time setup (see clock.hpp).
#include "fsmh_port/clock.hpp"

#include <cerrno>
#include <cstring>
#include <ctime>

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

namespace fsmh_port {

namespace {

constexpr std::int64_t kNsPerSec = 1000000000;

std::int64_t read_clock(clockid_t id) noexcept {
    timespec ts{};
    if (clock_gettime(id, &ts) != 0) {
        return 0;
    }
    return static_cast<std::int64_t>(ts.tv_sec) * kNsPerSec + static_cast<std::int64_t>(ts.tv_nsec);
}

}  // namespace

std::int64_t monotonic_ns() noexcept { return read_clock(CLOCK_MONOTONIC); }

std::int64_t realtime_ns() noexcept { return read_clock(CLOCK_REALTIME); }

int sleep_until_ns(std::int64_t deadline_ns) noexcept {
    if (deadline_ns < 0) {
        return EINVAL;
    }
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(deadline_ns / kNsPerSec);
    ts.tv_nsec = static_cast<long>(deadline_ns % kNsPerSec);
    for (;;) {
        // clock_nanosleep returns the error number (it does not set errno).
        const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
        if (rc != EINTR) {
            return rc;
        }
        // Absolute deadline: simply sleep again after a signal.
    }
}

int sleep_for_ns(std::int64_t duration_ns) noexcept {
    if (duration_ns <= 0) {
        return 0;
    }
    timespec req{};
    req.tv_sec = static_cast<time_t>(duration_ns / kNsPerSec);
    req.tv_nsec = static_cast<long>(duration_ns % kNsPerSec);
    timespec rem{};
    for (;;) {
        const int rc = clock_nanosleep(CLOCK_MONOTONIC, 0, &req, &rem);
        if (rc != EINTR) {
            return rc;
        }
        req = rem;
    }
}

bool try_realtime_setup(int priority, std::string& warning) {
    warning.clear();
    std::string failures;

    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
        const int err = errno;
        failures += "mlockall failed (";
        failures += std::strerror(err);
        failures += ")";
    }

    const int lo = sched_get_priority_min(SCHED_FIFO);
    const int hi = sched_get_priority_max(SCHED_FIFO);
    int prio = priority;
    if (prio < lo) {
        prio = lo;
    }
    if (prio > hi) {
        prio = hi;
    }
    sched_param sp{};
    sp.sched_priority = prio;
    // pthread_setschedparam returns the error number.
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc != 0) {
        if (!failures.empty()) {
            failures += "; ";
        }
        failures += "SCHED_FIFO ";
        failures += std::to_string(prio);
        failures += " failed (";
        failures += std::strerror(rc);
        failures += ")";
    }

    if (failures.empty()) {
        return true;
    }
    warning = "real-time setup: " + failures + ": running with normal scheduling/paging";
    return false;
}

bool try_batch_scheduling(int& err) noexcept {
    sched_param sp{};
    sp.sched_priority = 0;  // the only priority of SCHED_BATCH
    err = pthread_setschedparam(pthread_self(), SCHED_BATCH, &sp);
    return err == 0;
}

}  // namespace fsmh_port
