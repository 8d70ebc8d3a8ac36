// fsmh — clocks, absolute-deadline sleep and optional real-time setup for the
// Linux port (docs/design.md "Determinism and timing": the real-time ECU loop uses
// absolute-deadline clock_nanosleep, optional SCHED_FIFO/mlockall with a clear
// warning when not permitted).
//
// monotonic_ns / realtime_ns / sleep_until_ns allocate nothing and may be used
// in the ECU loop. try_realtime_setup is a start-up call (it may allocate the
// warning string).
#pragma once

#include <cstdint>
#include <string>

namespace fsmh_port {

/// CLOCK_MONOTONIC in nanoseconds (the clock of Bus::wait_until deadlines).
std::int64_t monotonic_ns() noexcept;

/// CLOCK_REALTIME in nanoseconds (the clock of SocketCAN receive timestamps).
std::int64_t realtime_ns() noexcept;

/// Sleep until CLOCK_MONOTONIC reaches deadline_ns (absolute; a deadline in
/// the past returns at once). Restarts after signals (EINTR), so it never
/// returns early. Returns 0, or the error number clock_nanosleep reported
/// (EINVAL for a negative deadline).
int sleep_until_ns(std::int64_t deadline_ns) noexcept;

/// Sleep for `duration_ns` (relative, CLOCK_MONOTONIC; <= 0 returns at once).
/// Restarts with the remaining time after EINTR. One system call where
/// "read the clock + sleep_until_ns" would be two (inside User-Mode Linux every
/// system call, clock_gettime included, costs ~0.1-0.2 ms). Returns 0 or the
/// error number.
int sleep_for_ns(std::int64_t duration_ns) noexcept;

/// Lock memory (mlockall(MCL_CURRENT | MCL_FUTURE)) and switch the calling
/// thread to SCHED_FIFO at `priority` (clamped to the system's range).
/// Returns true when both succeeded. Otherwise returns false (whichever of
/// the two succeeded stays in effect) and sets `warning` to one line naming
/// what failed and why (e.g. "real-time setup: mlockall failed (Operation not
/// permitted); SCHED_FIFO 80 failed (Operation not permitted): running with
/// normal scheduling"). On success `warning` is cleared.
bool try_realtime_setup(int priority, std::string& warning);

/// Switch the calling thread to SCHED_BATCH (no privilege needed): a thread
/// woken by a frame then does not preempt the sender, which keeps the CPU until
/// it blocks. For the two ends of a lockstep exchange (fsmh-ecu --lockstep, the
/// simulator's socketcan transport) that turns "one wake-up, one context switch
/// and one recvmmsg per frame" (sendmmsg yields to the woken reader after every
/// message) into one of each per tick and side: inside User-Mode Linux, where
/// every switch and system call costs ~0.1-0.3 ms, the over-vcan equivalence
/// runs several times faster (README: over-bus speed). Results do not depend on
/// it (lockstep). Returns false, with the error number in `err`, when refused.
bool try_batch_scheduling(int& err) noexcept;

}  // namespace fsmh_port
