// fsmh — timing statistics of the real-time ECU loop (fsmh-ecu --period-ms N
// --stats FILE; scripts/timing.sh). Three histograms per run:
//
//   wakeup_jitter  CLOCK_MONOTONIC after clock_nanosleep returned, minus the
//                  absolute deadline it slept to (the scheduler's and the
//                  timer's lateness; >= 0 by construction);
//   cycle          wake-up to the cycle's last frame sent (the loop's own work:
//                  drain the input, step every slot, encode, send);
//   latency        frame in to frame out: the kernel receive time of the
//                  newest FSMH_ObjectPos a step used (SO_TIMESTAMPNS,
//                  CLOCK_REALTIME) to CLOCK_REALTIME after the cycle's send
//                  call (EcuLoop::cycle's LatencyLog samples). It includes the
//                  wait from the frame's arrival to the ECU's next deadline,
//                  i.e. the phase between the sender's and the ECU's periods.
//
// TimeHistogram: log-linear buckets (HDR style: 128 per power of two, so a
// value is known to within 1/128 = 0.8 %; values below 128 ns exactly),
// fixed arrays, nothing allocates in record(); count, min, max and sum are
// exact. percentile(q) is the largest value of the bucket holding the
// ceil(q * count)-th smallest sample (the nearest-rank definition), clamped
// to [min, max]; so p50 <= p99 <= p99.9 <= max always holds.
//
// RealtimeStats gathers the three during the loop (record_cycle allocates
// nothing; the object is large, create it before the loop) and, at the end,
// writes a JSON report atomically (a temporary file in the same folder,
// renamed over FILE: a reader never sees half a report) and one summary line.
// The JSON's keys are listed in write_json() and checked by
// tests/timing/check_stats.py.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fsmh_port/ecu_core.hpp"
#include "fsmh_port/ecu_loop.hpp"

namespace fsmh_port {

class TimeHistogram {
public:
    static constexpr unsigned kSubBits = 7U;                    ///< 2^7 = 128 buckets per power of two
    static constexpr std::size_t kSub = std::size_t{1} << kSubBits;
    static constexpr std::size_t kBuckets = (63U - kSubBits + 1U) * kSub;

    /// Record one value in ns; negative values count as 0 (and in negatives()).
    void record(std::int64_t value_ns) noexcept;
    void clear() noexcept;

    std::uint64_t count() const noexcept { return count_; }
    std::uint64_t negatives() const noexcept { return negatives_; }
    std::int64_t min_ns() const noexcept { return (count_ == 0U) ? 0 : min_; }
    std::int64_t max_ns() const noexcept { return max_; }
    double mean_ns() const noexcept;
    /// Nearest-rank percentile, q in [0, 1] (0 -> min); 0 when empty.
    std::int64_t percentile_ns(double q) const noexcept;

    /// Bucket index of a value >= 0 and the range [lo, hi] of values it holds.
    static std::size_t bucket_of(std::int64_t value_ns) noexcept;
    static std::int64_t bucket_low(std::size_t index) noexcept;
    static std::int64_t bucket_high(std::size_t index) noexcept;
    std::uint64_t bucket_count(std::size_t index) const noexcept { return buckets_[index]; }

private:
    std::array<std::uint64_t, kBuckets> buckets_{};
    std::uint64_t count_{0U};
    std::uint64_t negatives_{0U};
    std::int64_t min_{0};
    std::int64_t max_{0};
    double sum_{0.0};
};

/// What the host and the process were, for the report (read at start and end).
struct MachineInfo {
    std::string cpu_model;   ///< /proc/cpuinfo "model name" (first)
    int cpus{0};             ///< online processors
    std::string kernel;      ///< uname: sysname release version machine
    double loadavg[3]{0.0, 0.0, 0.0};  ///< /proc/loadavg: 1, 5, 15 minutes
    /// /proc/stat "steal" of all CPUs in seconds: time a hypervisor ran something
    /// else while this (virtual) machine wanted to run (0 on bare metal).
    double steal_s{0.0};
};
MachineInfo read_machine_info();

/// Whether the calling thread runs SCHED_FIFO (and at which priority) and
/// whether the process's memory is locked (/proc/self/status VmLck > 0).
struct RealtimeState {
    bool sched_fifo{false};
    int priority{0};
    bool memory_locked{false};
    std::string warning;     ///< try_realtime_setup's line when refused, else empty
};
RealtimeState read_realtime_state(const std::string& setup_warning);

class RealtimeStats {
public:
    /// Check that FILE's folder exists and is writable (so a long run does not
    /// fail only at its end). False and `error` set otherwise.
    bool begin(const std::string& path, std::string& error);
    /// The real-time setup's outcome (after try_realtime_setup), and the start.
    void start(const std::string& setup_warning, std::int64_t start_ns);

    /// One cycle: the deadline slept to, the wake-up time, the time after the
    /// sends (CLOCK_MONOTONIC); takes (and empties) the loop's latency samples.
    void record_cycle(std::int64_t deadline_ns, std::int64_t woke_ns, std::int64_t done_ns, LatencyLog& latency) noexcept;

    /// The run's identity and totals for the report.
    struct Totals {
        std::string tool;        ///< "fsmh-ecu"
        std::string bus;         ///< "unix:NAME" or the SocketCAN interface
        long period_ms{0};
        EcuCounters counters{};
        std::uint64_t frames_sent{0U};
        std::uint64_t bus_tx_dropped{0U};   ///< backend drops (no peer, peer full), 0 if none are counted
        std::uint64_t bus_rx_rejected{0U};  ///< malformed frames the backend discarded
    };
    /// Write the JSON report atomically and return true; false and `error`
    /// (one line) if it cannot be written (no partial file is left).
    bool write_json(const Totals& totals, std::string& error) const;
    /// "fsmh-ecu: timing 100 Hz, 600.0 s: 60000 cycles, ... " (one line, no newline).
    std::string summary(const Totals& totals) const;

    const TimeHistogram& latency() const noexcept { return latency_; }
    const TimeHistogram& wakeup_jitter() const noexcept { return jitter_; }
    const TimeHistogram& cycle() const noexcept { return cycle_; }
    std::uint64_t cycles() const noexcept { return cycles_; }

private:
    std::string path_;
    MachineInfo machine_start_;
    RealtimeState realtime_;
    std::int64_t start_ns_{0};
    std::int64_t last_done_ns_{0};
    std::uint64_t cycles_{0U};
    TimeHistogram latency_;
    TimeHistogram jitter_;
    TimeHistogram cycle_;
};

}  // namespace fsmh_port
