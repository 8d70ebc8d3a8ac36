// fsmh-stimulus — the simulator's side of the host timing run (scripts/timing.sh):
// sends a recorded case's perception frames to fsmh-ecu, one tick per period,
// over the AF_UNIX datagram bus, and reads what the ECU answers.
//
//   fsmh-stimulus --bus unix:NAME --period-ms N LOG [--duration-s S] [--wait-s S] [--lead F] [--quiet]
//
// LOG is a candump log of a case (fsmh-sim case ... --log FILE, at the ECU's
// rate: --dt 0.01 for 10 ms). Its SIM -> ECU frames (ids 0x100-0x1FF) are
// grouped by timestamp into ticks; every period one tick's group is sent, the
// case repeating from its first tick (whose FSMH_Sync has CaseStart, so the
// ECU restarts the controller as a bench running cases back to back would).
// The E2E alive counters of the log are replaced by one continuous sequence
// per id, with the CRC recomputed, so the ECU sees a clean stream across
// repetitions.
//
// Phase: the stimulus waits for the ECU's first frame (it sends FSMH_EcuStatus
// every cycle) and takes its kernel time as the ECU's deadline (it is later by
// the ECU's wake-up and cycle time), then sends each tick a fraction --lead
// (default 0.5) of a period before the next such deadline, on absolute
// CLOCK_MONOTONIC deadlines; so the ECU's frame-in to frame-out latency is
// about lead x period (a little less) plus its wake-up and cycle time. SCHED_FIFO 40 (below fsmh-ecu's 50) and
// mlockall are tried, with one warning line when refused.
//
// Ends after --duration-s, on SIGINT/SIGTERM, or when the ECU has sent nothing
// for a second (it has stopped). Prints one summary line on stderr. Errors:
// one line, exit 2 (arguments) or 1 (log, bus, no ECU).
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "fsmh_can/e2e.hpp"
#include "fsmh_can/fsmh_codec.hpp"
#include "fsmh_port/candump_log.hpp"
#include "fsmh_port/clock.hpp"
#include "fsmh_port/timing_stats.hpp"
#include "fsmh_port/unix_dgram_bus.hpp"
#include "cli_numbers.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

const char kUsage[] =
    "usage: fsmh-stimulus --bus unix:NAME --period-ms N LOG [--duration-s S] [--wait-s S] [--lead F] [--quiet]\n"
    "\n"
    "Send a recorded case (candump LOG of fsmh-sim case --log, SIM -> ECU ids 0x100-0x1FF,\n"
    "one tick per timestamp) to fsmh-ecu --bus unix:NAME --period-ms N, one tick every N ms,\n"
    "repeating the case; fresh alive counters and CRCs; reads the ECU's frames.\n"
    "  --bus unix:NAME   the sim end of fsmh-ecu's AF_UNIX datagram bus\n"
    "  --period-ms N     1..1000 ms, as the ECU's\n"
    "  --duration-s S    stop after S seconds (default: when the ECU stops, or on SIGINT/SIGTERM)\n"
    "  --wait-s S        wait at most S seconds for the ECU's first frame (default 10)\n"
    "  --lead F          send F periods before the ECU's next deadline, 0 < F < 1 (default 0.5)\n"
    "  --quiet           no summary line\n";

int usage_error(const std::string& msg) {
    std::fprintf(stderr, "fsmh-stimulus: %s (see fsmh-stimulus --help)\n", msg.c_str());
    return 2;
}

using fsmh_port::cli::parse_double;
using fsmh_port::cli::parse_long;

/// The ticks of a case: frames[first[k] .. first[k + 1]) are tick k.
struct Case {
    std::vector<fsmh_can::Frame> frames;
    std::vector<std::size_t> first;
    std::size_t ticks() const { return first.empty() ? 0U : first.size() - 1U; }
};

bool load_case(const std::string& path, Case& c, std::string& error) {
    std::vector<fsmh_port::TimedFrame> log;
    if (!fsmh_port::read_candump_file(path, log, error)) {
        return false;
    }
    bool any_sync = false;
    std::int64_t tick_time = 0;
    for (const fsmh_port::TimedFrame& tf : log) {
        const fsmh_can::Frame& f = tf.frame;
        if ((f.id < 0x100U) || (f.id > 0x1FFU)) {
            continue;  // the ECU's answers in a full log, or foreign ids
        }
        if (f.dlc < 2U) {
            error = "'" + path + "': frame " + std::to_string(f.id) + " has no room for the E2E bytes (DLC < 2)";
            return false;
        }
        if (c.first.empty() || (tf.rx_time_ns != tick_time)) {
            c.first.push_back(c.frames.size());
            tick_time = tf.rx_time_ns;
        }
        std::uint8_t slot = 0U;
        any_sync = any_sync || (fsmh_can::identify(f.id, slot) == fsmh_can::MessageKind::Sync);
        c.frames.push_back(f);
    }
    if (c.frames.empty()) {
        error = "'" + path + "' has no SIM -> ECU frame (ids 0x100-0x1FF); record one with fsmh-sim case ... --log FILE";
        return false;
    }
    if (!any_sync) {
        error = "'" + path + "' has no FSMH_Sync frame (0x100-0x10F): the ECU could not tell the model or the case start";
        return false;
    }
    c.first.push_back(c.frames.size());
    // FSMH_Sync first in its tick. In real time the ECU steps on its own clock
    // and a sync only selects the model and marks a case start, at which the
    // ECU takes the data it already holds as received at time 0 (the lockstep
    // meaning); a real-time ECU then counts the on-change messages stale until
    // they are sent again (up to 1000 ms of fail-safe steps per case start).
    // Sent after the sync, the tick's data belong to the new case.
    for (std::size_t k = 0U; k + 1U < c.first.size(); ++k) {
        std::stable_partition(c.frames.begin() + static_cast<std::ptrdiff_t>(c.first[k]),
                              c.frames.begin() + static_cast<std::ptrdiff_t>(c.first[k + 1U]),
                              [](const fsmh_can::Frame& f) {
                                  std::uint8_t slot = 0U;
                                  return fsmh_can::identify(f.id, slot) == fsmh_can::MessageKind::Sync;
                              });
    }
    return true;
}

struct FromEcu {
    std::int64_t newest_rx_ns{0};  ///< kernel receive time (CLOCK_REALTIME) of the newest frame
    std::uint64_t frames{0U};
    std::uint64_t commands{0U};
    std::uint64_t failsafe{0U};   ///< commands with a wire or timeout fault bit (0x100-0x800)
    std::uint64_t timeouts{0U};   ///< of which the timeout bit 0x100
    std::uint64_t malformed{0U};  ///< commands whose decode failed (CRC, DLC)
};

/// Take every frame the ECU has sent; false on a bus error.
bool drain(fsmh_port::Bus& bus, FromEcu& from) {
    fsmh_port::TimedFrame tf{};
    for (;;) {
        const fsmh_port::BusStatus s = bus.try_receive(tf);
        if (s == fsmh_port::BusStatus::would_block) {
            return true;
        }
        if (s != fsmh_port::BusStatus::ok) {
            return false;
        }
        ++from.frames;
        from.newest_rx_ns = tf.rx_time_ns;
        std::uint8_t slot = 0U;
        if (fsmh_can::identify(tf.frame.id, slot) != fsmh_can::MessageKind::Command) {
            continue;
        }
        fsmh_can::msg::Command cmd{};
        std::uint8_t counter = 0U;
        if (fsmh_can::decode(tf.frame, cmd, counter, slot) != fsmh_can::DecodeStatus::ok) {
            ++from.malformed;
            continue;
        }
        ++from.commands;
        if ((cmd.Faults & 0xF00U) != 0U) {
            ++from.failsafe;
        }
        if ((cmd.Faults & fsmh_can::wire_fault::kTimeout) != 0U) {
            ++from.timeouts;
        }
    }
}

}  // namespace

int main(int argc, char** argv) {
    std::string bus_arg;
    std::string log_path;
    long period_ms = 0;
    double duration_s = 0.0;
    double wait_s = 10.0;
    double lead = 0.5;
    bool quiet = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if ((a == "--help") || (a == "-h")) {
            std::fputs(kUsage, stdout);
            return 0;
        }
        if (a == "--quiet") {
            quiet = true;
            continue;
        }
        if (a.rfind("--", 0) != 0) {
            if (!log_path.empty()) {
                return usage_error("one LOG only (got '" + log_path + "' and '" + a + "')");
            }
            log_path = a;
            continue;
        }
        if (i + 1 >= argc) {
            return usage_error(a + " needs a value");
        }
        const char* v = argv[++i];
        if (a == "--bus") {
            bus_arg = v;
        } else if (a == "--period-ms") {
            if (!parse_long(v, period_ms) || (period_ms < 1) || (period_ms > 1000)) {
                return usage_error("--period-ms needs a whole number of milliseconds in 1..1000");
            }
        } else if (a == "--duration-s") {
            if (!parse_double(v, duration_s) || !(duration_s > 0.0)) {
                return usage_error("--duration-s needs a positive number of seconds");
            }
        } else if (a == "--wait-s") {
            if (!parse_double(v, wait_s) || !(wait_s > 0.0)) {
                return usage_error("--wait-s needs a positive number of seconds");
            }
        } else if (a == "--lead") {
            if (!parse_double(v, lead) || !(lead > 0.0) || !(lead < 1.0)) {
                return usage_error("--lead needs a fraction of a period, 0 < F < 1");
            }
        } else {
            return usage_error("unknown option '" + a + "'");
        }
    }
    if (bus_arg.rfind("unix:", 0) != 0) {
        return usage_error("--bus unix:NAME is required (the AF_UNIX datagram bus of fsmh-ecu --bus unix:NAME)");
    }
    if (period_ms == 0) {
        return usage_error("--period-ms N is required");
    }
    if (log_path.empty()) {
        return usage_error("a LOG of a case is required (fsmh-sim case ... --log FILE)");
    }

    Case c;
    std::string error;
    if (!load_case(log_path, c, error)) {
        std::fprintf(stderr, "fsmh-stimulus: %s\n", error.c_str());
        return 1;
    }
    fsmh_port::UnixDgramBus bus;
    if (!bus.open(bus_arg.c_str() + 5, fsmh_port::UnixDgramBus::End::sim, error)) {
        std::fprintf(stderr, "fsmh-stimulus: %s\n", error.c_str());
        return 1;
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::string warning;
    if (!fsmh_port::try_realtime_setup(40, warning)) {
        std::fprintf(stderr, "fsmh-stimulus: warning: %s\n", warning.c_str());
    }
    const fsmh_port::RealtimeState rt = fsmh_port::read_realtime_state(warning);

    // Everything is allocated above; the loop below does not allocate.
    std::vector<fsmh_can::Frame> out(c.frames.size());
    std::uint8_t counters[0x100] = {};  // next alive counter per id 0x100..0x1FF
    auto jitter = std::make_unique<fsmh_port::TimeHistogram>();
    FromEcu from;

    const std::int64_t period_ns = period_ms * 1000000;
    const std::int64_t t0 = fsmh_port::monotonic_ns();
    std::int64_t first_ecu = 0;
    while ((g_stop == 0) && (first_ecu == 0)) {
        const fsmh_port::BusStatus s = bus.wait_until(t0 + static_cast<std::int64_t>(wait_s * 1e9));
        if (s == fsmh_port::BusStatus::error) {
            std::fprintf(stderr, "fsmh-stimulus: bus %s failed: %s\n", bus_arg.c_str(), std::strerror(bus.last_error()));
            return 1;
        }
        if (s == fsmh_port::BusStatus::timeout) {
            std::fprintf(stderr, "fsmh-stimulus: no frame from the ECU within %.1f s (is fsmh-ecu --bus %s --period-ms "
                         "%ld running?)\n", wait_s, bus_arg.c_str(), period_ms);
            return 1;
        }
        const std::uint64_t before = from.frames;
        if (!drain(bus, from)) {
            std::fprintf(stderr, "fsmh-stimulus: bus %s failed: %s\n", bus_arg.c_str(), std::strerror(bus.last_error()));
            return 1;
        }
        if (from.frames > before) {
            // The newest frame's kernel time, on CLOCK_MONOTONIC (frames may
            // have waited in the queue before this process looked).
            const std::int64_t mono = fsmh_port::monotonic_ns();
            const std::int64_t age = fsmh_port::realtime_ns() - from.newest_rx_ns;
            first_ecu = ((from.newest_rx_ns != 0) && (age >= 0) && (age < 1000000000)) ? mono - age : mono;
        }
    }
    if (first_ecu == 0) {
        return 0;  // stopped by a signal before the ECU was heard
    }
    // The ECU woke at about first_ecu (its cycle takes microseconds): its
    // deadlines are whole periods later; send `lead` periods before one.
    const auto lead_ns = static_cast<std::int64_t>(lead * static_cast<double>(period_ns));
    std::int64_t deadline = first_ecu + period_ns - lead_ns;
    const std::int64_t now0 = fsmh_port::monotonic_ns();
    while (deadline < now0) {
        deadline += period_ns;
    }
    const std::int64_t start = deadline;
    const std::int64_t end = (duration_s > 0.0) ? start + static_cast<std::int64_t>(duration_s * 1e9) : 0;
    std::uint64_t ticks = 0U;
    std::uint64_t frames_sent = 0U;
    std::uint64_t late = 0U;
    std::int64_t last_from_ecu = first_ecu;
    bool ecu_stopped = false;
    int status = 0;
    while (g_stop == 0) {
        // Until the deadline, take what the ECU sends (it answers every period).
        fsmh_port::BusStatus s = fsmh_port::BusStatus::ok;
        while ((g_stop == 0) && ((s = bus.wait_until(deadline)) == fsmh_port::BusStatus::ok)) {
            const std::uint64_t before = from.frames;
            if (!drain(bus, from)) {
                s = fsmh_port::BusStatus::error;
                break;
            }
            if (from.frames > before) {
                last_from_ecu = fsmh_port::monotonic_ns();
            }
        }
        if (s == fsmh_port::BusStatus::error) {
            std::fprintf(stderr, "fsmh-stimulus: bus %s failed: %s\n", bus_arg.c_str(), std::strerror(bus.last_error()));
            status = 1;
            break;
        }
        const std::int64_t now = fsmh_port::monotonic_ns();
        if ((g_stop != 0) || ((end != 0) && (now >= end))) {
            break;
        }
        if (now - last_from_ecu > 1000000000) {
            ecu_stopped = true;  // nothing from the ECU for a second
            break;
        }
        jitter->record(now - deadline);
        // One tick of the case, with this stream's counters and CRCs.
        const std::size_t k = static_cast<std::size_t>(ticks % c.ticks());
        const std::size_t lo = c.first[k];
        const std::size_t n = c.first[k + 1U] - lo;
        for (std::size_t j = 0U; j < n; ++j) {
            fsmh_can::Frame f = c.frames[lo + j];
            std::uint8_t& counter = counters[f.id - 0x100U];
            f.data[1] = static_cast<std::uint8_t>((f.data[1] & 0xF0U) | counter);
            counter = fsmh_can::next_counter(counter);
            f.data[0] = fsmh_can::e2e_crc(f.id, &f.data[1]);
            out[j] = f;
        }
        std::size_t sent = 0U;
        if (bus.send_batch(out.data(), n, sent) != fsmh_port::BusStatus::ok) {
            std::fprintf(stderr, "fsmh-stimulus: bus %s failed: %s\n", bus_arg.c_str(), std::strerror(bus.last_error()));
            status = 1;
            break;
        }
        frames_sent += sent;
        ++ticks;
        deadline += period_ns;
        const std::int64_t after = fsmh_port::monotonic_ns();
        while (after > deadline) {  // missed a period: count it, keep the phase
            ++late;
            deadline += period_ns;
        }
    }
    if (!quiet) {
        const double seconds = static_cast<double>(fsmh_port::monotonic_ns() - start) / 1e9;
        std::string rts = rt.sched_fifo ? "SCHED_FIFO " + std::to_string(rt.priority) : std::string("SCHED_OTHER");
        rts += rt.memory_locked ? ", memory locked" : ", memory not locked";
        std::fprintf(stderr,
                     "fsmh-stimulus: %ld Hz over %.1f s: %llu ticks of a %zu-tick case, %llu frames sent (lost: %llu with no "
                     "ECU, %llu with its queue full); from the ECU %llu frames, %llu commands, %llu fail-safe (%llu timeout), "
                     "%llu malformed; send wake-up p99 %.1f us, max %.1f us; %llu late periods; %s%s\n",
                     1000L / period_ms, seconds, static_cast<unsigned long long>(ticks), c.ticks(),
                     static_cast<unsigned long long>(frames_sent),
                     static_cast<unsigned long long>(bus.no_peer_drop_count()),
                     static_cast<unsigned long long>(bus.peer_full_drop_count()),
                     static_cast<unsigned long long>(from.frames), static_cast<unsigned long long>(from.commands),
                     static_cast<unsigned long long>(from.failsafe), static_cast<unsigned long long>(from.timeouts),
                     static_cast<unsigned long long>(from.malformed),
                     static_cast<double>(jitter->percentile_ns(0.99)) / 1e3,
                     static_cast<double>(jitter->max_ns()) / 1e3, static_cast<unsigned long long>(late), rts.c_str(),
                     ecu_stopped ? "; the ECU stopped" : "");
    }
    if ((status == 0) && (from.commands == 0U)) {
        std::fprintf(stderr, "fsmh-stimulus: the ECU answered no command\n");
        status = 1;
    }
    return status;
}
