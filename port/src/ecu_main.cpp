// fsmh-ecu — the reference as an ECU on a SocketCAN bus.
//
//   fsmh-ecu --bus IFACE [--lockstep | --period-ms N] [options]
//
// Lockstep (default): steps a slot whenever its sync frame arrives
// (deterministic; used for equivalence and replay). Real time: steps every N ms
// on an absolute-deadline CLOCK_MONOTONIC clock, counts overruns, and tries
// SCHED_FIFO + mlockall (one warning line when not permitted). Errors: one line
// on stderr, exit 2 (arguments) or 1 (bus). Counters are printed on exit.
// Host timing run (scripts/timing.sh): --bus unix:NAME (real time only) runs the
// same loop over an AF_UNIX datagram bus (unix_dgram_bus.hpp), no kernel CAN
// needed; --stats FILE writes the loop's timing histograms (timing_stats.hpp).
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "fsmh_port/clock.hpp"
#include "fsmh_port/ecu_core.hpp"
#include "fsmh_port/ecu_loop.hpp"
#include "fsmh_port/socketcan_bus.hpp"
#include "fsmh_port/timing_stats.hpp"
#include "fsmh_port/unix_dgram_bus.hpp"
#include "cli_numbers.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

int usage_error(const std::string& msg) {
    std::fprintf(stderr, "fsmh-ecu: %s (see fsmh-ecu --help)\n", msg.c_str());
    return 2;
}

const char* kHelp =
    "usage: fsmh-ecu --bus IFACE [--lockstep | --period-ms N] [options]\n"
    "\n"
    "  --bus IFACE          SocketCAN interface (e.g. vcan0, can0), or unix:NAME: an AF_UNIX datagram bus\n"
    "                       to fsmh-stimulus --bus unix:NAME (real time only; no kernel CAN needed)\n"
    "  --lockstep           step each slot when its FSMH_Sync frame arrives (default)\n"
    "  --period-ms N        real time: step every N ms on an absolute-deadline clock\n"
    "  --param-set NAME     paper (default) or jrc\n"
    "  --rate HZ            controller rate; dt = 1/HZ (default 10; real time: 1000/N)\n"
    "  --slots N            bench slots served, 1..16 (default 16)\n"
    "  --model NAME         real time: model of slots without a sync (fsm, fsm-lc, fsm-h, cc-driver, rss,\n"
    "                       reg157; default fsm-h)\n"
    "  --risk-rule R        when the CC driver and Reg157 perceive a risk: cut-in (default; the reference's\n"
    "                       cut-in checks) or immediate (every reported object is a risk: the cut-out and\n"
    "                       car-following scenarios)\n"
    "  --scenario S         the risk rule of fsmh-sim's scenario S: cut-in and cut-in-occupied -> cut-in,\n"
    "                       cut-out and car-following -> immediate (what fsmh-sim --scenario S runs in process)\n"
    "  --timeout-cycles N   a message is stale after N of its cycle times (default 3)\n"
    "  --idle-exit-s S      exit after S seconds without any frame (default: run until SIGINT/SIGTERM)\n"
    "  --duration-s S       exit after S seconds\n"
    "  --stats FILE         real time: write wake-up jitter, cycle and frame-in to frame-out latency\n"
    "                       histograms as JSON to FILE (atomically) and print them in one line\n"
    "  --quiet              no counter summary on exit\n";

using fsmh_port::cli::parse_double;
using fsmh_port::cli::parse_long;

void print_counters(const fsmh_port::EcuCounters& c, std::uint64_t sent) {
    std::fprintf(stderr,
                 "fsmh-ecu: rx %u frames, tx %llu frames, steps %u, status %u; rejected: crc %u, dlc %u, counter repeated %u; "
                 "counter skipped %u (frames lost %u), unknown id %u, wrong direction %u, sync out of sequence %u; "
                 "early %u, late %u; timeouts %u, fail-safe steps %u, overruns %u\n",
                 c.rx_frames, static_cast<unsigned long long>(sent), c.steps, c.status_frames, c.rx_crc_errors,
                 c.rx_dlc_errors, c.rx_counter_repeated, c.rx_counter_skipped, c.rx_counter_lost, c.rx_unknown_id,
                 c.rx_wrong_direction, c.sync_out_of_sequence, c.rx_early, c.rx_late, c.timeouts, c.failsafe_steps,
                 c.overruns);
}

}  // namespace

int main(int argc, char** argv) {
    std::string iface;
    bool lockstep = true;
    long period_ms = 0;
    std::string param_set = "paper";
    long rate_hz = 0;
    long slots = 16;
    long timeout_cycles = 3;
    double idle_exit_s = 0.0;
    double duration_s = 0.0;
    bool quiet = false;
    std::string stats_path;
    fsmh::Model model = fsmh::Model::fsm_h;
    fsmh::RiskRule risk_rule = fsmh::RiskRule::cut_in;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            std::fputs(kHelp, stdout);
            return 0;
        }
        if (a == "--lockstep") {
            lockstep = true;
            continue;
        }
        if (a == "--quiet") {
            quiet = true;
            continue;
        }
        if (i + 1 >= argc) {
            return usage_error(a.rfind("--", 0) == 0 ? a + " needs a value" : "unexpected argument '" + a + "'");
        }
        const char* v = argv[++i];
        if (a == "--bus") {
            iface = v;
        } else if (a == "--period-ms") {
            if (!parse_long(v, period_ms) || period_ms < 1 || period_ms > 1000) {
                return usage_error("--period-ms needs a whole number of milliseconds in 1..1000");
            }
            lockstep = false;
        } else if (a == "--param-set") {
            param_set = v;
            if (param_set != "paper" && param_set != "jrc") {
                return usage_error("--param-set must be paper or jrc");
            }
        } else if (a == "--rate") {
            if (!parse_long(v, rate_hz) || rate_hz < 1 || rate_hz > 1000) {
                return usage_error("--rate needs a whole number of Hz in 1..1000");
            }
        } else if (a == "--slots") {
            if (!parse_long(v, slots) || slots < 1 || slots > 16) {
                return usage_error("--slots needs a number in 1..16");
            }
        } else if (a == "--timeout-cycles") {
            if (!parse_long(v, timeout_cycles) || timeout_cycles < 1 || timeout_cycles > 100) {
                return usage_error("--timeout-cycles needs a number in 1..100");
            }
        } else if (a == "--idle-exit-s") {
            if (!parse_double(v, idle_exit_s) || !(idle_exit_s > 0.0)) {
                return usage_error("--idle-exit-s needs a positive number of seconds");
            }
        } else if (a == "--duration-s") {
            if (!parse_double(v, duration_s) || !(duration_s > 0.0)) {
                return usage_error("--duration-s needs a positive number of seconds");
            }
        } else if (a == "--stats") {
            stats_path = v;
        } else if (a == "--model") {
            bool known = false;
            for (std::uint8_t m = 0U; m < fsmh::kModelCount; ++m) {
                if (std::strcmp(v, fsmh::model_name(static_cast<fsmh::Model>(m))) == 0) {
                    model = static_cast<fsmh::Model>(m);
                    known = true;
                }
            }
            if (!known) {
                return usage_error("--model must be fsm, fsm-lc, fsm-h, cc-driver, rss or reg157");
            }
        } else if (a == "--risk-rule") {
            const std::string r = v;
            if (r == "cut-in") {
                risk_rule = fsmh::RiskRule::cut_in;
            } else if (r == "immediate") {
                risk_rule = fsmh::RiskRule::immediate;
            } else {
                return usage_error("--risk-rule must be cut-in or immediate");
            }
        } else if (a == "--scenario") {
            // The same choice as fsmh-sim's params_for_set(): the reference runs the CC driver and
            // Reg157 with their cut-in checks in the cut-in only.
            const std::string s = v;
            if (s == "cut-in" || s == "cut-in-occupied") {
                risk_rule = fsmh::RiskRule::cut_in;
            } else if (s == "cut-out" || s == "car-following") {
                risk_rule = fsmh::RiskRule::immediate;
            } else {
                return usage_error("--scenario must be cut-in, cut-in-occupied, cut-out or car-following");
            }
        } else {
            return usage_error("unknown option '" + a + "'");
        }
    }
    if (iface.empty()) {
        return usage_error("--bus IFACE is required");
    }
    const bool unix_bus = iface.rfind("unix:", 0) == 0;
    if (unix_bus && lockstep) {
        return usage_error("--bus unix:NAME runs in real time only (--period-ms N)");
    }
    if (!stats_path.empty() && lockstep) {
        return usage_error("--stats FILE needs real time (--period-ms N)");
    }
    std::unique_ptr<fsmh_port::RealtimeStats> stats;
    if (!stats_path.empty()) {
        stats = std::make_unique<fsmh_port::RealtimeStats>();
        std::string stats_error;
        if (!stats->begin(stats_path, stats_error)) {
            return usage_error(stats_error);
        }
    }
    if (rate_hz == 0) {
        rate_hz = lockstep ? 10 : (1000 / period_ms);
    }

    fsmh_port::EcuConfig config;
    config.params = (param_set == "jrc") ? fsmh::params_jrc() : fsmh::params_paper();
    config.params.dt_s = static_cast<fsmh::real_t>(1.0 / static_cast<double>(rate_hz));
    config.params.risk_rule = risk_rule;
    config.slots = static_cast<std::uint8_t>(slots);
    config.mode = lockstep ? fsmh_port::EcuMode::lockstep : fsmh_port::EcuMode::realtime;
    config.timeout_cycles = static_cast<std::int32_t>(timeout_cycles);
    config.default_model = model;
    auto core = std::make_unique<fsmh_port::EcuCore>();
    const char* bad_field = "";
    if (!core->init(config, bad_field)) {
        return usage_error(std::string("invalid configuration: ") + bad_field);
    }

    // Receive every standard frame: the SIM -> ECU messages, and everything
    // else so that unknown ids and ECU -> SIM ids sent by another node are
    // counted (FSMH_EcuStatus RxUnknownIds, RxWrongDirection). Own frames are
    // not received (CAN_RAW_RECV_OWN_MSGS 0).
    fsmh_port::SocketCanBus bus;
    fsmh_port::UnixDgramBus ubus;
    fsmh_port::Bus& io = unix_bus ? static_cast<fsmh_port::Bus&>(ubus) : bus;
    std::string error;
    if (unix_bus ? !ubus.open(iface.c_str() + 5, fsmh_port::UnixDgramBus::End::ecu, error)
                 : !bus.open(iface.c_str(), nullptr, 0U, error)) {
        std::fprintf(stderr, "fsmh-ecu: %s\n", error.c_str());
        return 1;
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);

    auto loop = std::make_unique<fsmh_port::EcuLoop>(io, *core);
    auto latency = std::make_unique<fsmh_port::LatencyLog>();
    latency->count = 0U;
    const std::int64_t start = fsmh_port::monotonic_ns();
    const std::int64_t end = (duration_s > 0.0) ? start + static_cast<std::int64_t>(duration_s * 1e9) : 0;
    std::int64_t last_rx = start;
    bool bus_failed = false;
    int status = 0;

    std::uint64_t waits = 0U;
    if (lockstep) {
        // SCHED_BATCH: a sync burst wakes this loop once, not once per frame (see
        // fsmh_port::try_batch_scheduling); refused, it only runs slower.
        int sched_err = 0;
        if (!fsmh_port::try_batch_scheduling(sched_err) && !quiet) {
            std::fprintf(stderr, "fsmh-ecu: note: SCHED_BATCH refused (%s): lockstep wakes per frame\n",
                         std::strerror(sched_err));
        }
        // The clock (a system call inside User-Mode Linux) is read only when a wait
        // brought no frame, and every 256 busy wake-ups for --duration-s: lockstep
        // steps by syncs, so `now` only serves the exit conditions (the core ignores it).
        std::int64_t now = start;
        bool read_clock = true;
        std::uint32_t busy = 0U;
        bool rx_since_clock = false;
        // Everything above allocated; the loop below does not (tests/port counts it).
        while (g_stop == 0) {
            ++waits;
            if (read_clock) {
                now = fsmh_port::monotonic_ns();
                if (rx_since_clock) {
                    last_rx = now;
                    rx_since_clock = false;
                }
                busy = 0U;
                if ((end != 0) && (now >= end)) {
                    break;
                }
                if ((idle_exit_s > 0.0) && (now - last_rx) > static_cast<std::int64_t>(idle_exit_s * 1e9)) {
                    break;
                }
            }
            const fsmh_port::BusStatus w = bus.wait_for_ns(100000000);  // wake at least every 100 ms (no clock read)
            if (w == fsmh_port::BusStatus::error) {
                std::fprintf(stderr, "fsmh-ecu: bus %s failed: %s\n", iface.c_str(), std::strerror(bus.last_error()));
                status = 1;
                break;
            }
            const bool got = loop->poll(now, bus_failed) > 0U;
            if (got) {
                rx_since_clock = true;
                ++busy;
            }
            read_clock = !got || (busy >= 256U);
            if (bus_failed) {
                std::fprintf(stderr, "fsmh-ecu: bus %s failed: %s\n", iface.c_str(), std::strerror(bus.last_error()));
                status = 1;
                break;
            }
        }
    } else {
        std::string warning;
        if (!fsmh_port::try_realtime_setup(50, warning)) {
            std::fprintf(stderr, "fsmh-ecu: warning: %s\n", warning.c_str());
        }
        const std::int64_t period_ns = period_ms * 1000000;
        std::int64_t deadline = fsmh_port::monotonic_ns() + period_ns;
        if (stats) {
            stats->start(warning, deadline - period_ns);
        }
        while (g_stop == 0) {
            (void)fsmh_port::sleep_until_ns(deadline);
            const std::int64_t now = fsmh_port::monotonic_ns();
            if ((end != 0) && (now >= end)) {
                break;
            }
            loop->cycle(now, latency.get(), bus_failed);
            if (bus_failed) {
                std::fprintf(stderr, "fsmh-ecu: bus %s failed: %s\n", iface.c_str(), std::strerror(io.last_error()));
                status = 1;
                break;
            }
            deadline += period_ns;
            const std::int64_t after = fsmh_port::monotonic_ns();
            if (stats) {
                stats->record_cycle(deadline - period_ns, now, after, *latency);  // takes the latency samples
            }
            if (after > deadline) {
                // Missed one or more deadlines: count each and resynchronise to the next one.
                while (after > deadline) {
                    core->note_overrun();
                    deadline += period_ns;
                }
            }
        }
        if (!quiet && latency->count > 0U) {
            std::vector<std::int64_t> v(latency->samples_ns, latency->samples_ns + latency->count);
            std::sort(v.begin(), v.end());
            const auto at = [&](double q) {
                return static_cast<double>(v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1U))]) / 1e3;
            };
            std::fprintf(stderr,
                         "fsmh-ecu: real time %ld ms: %zu cycles with fresh input; frame-in to frame-out latency "
                         "median %.1f us, p99 %.1f us, max %.1f us; overruns %u\n",
                         period_ms, v.size(), at(0.5), at(0.99), at(1.0), core->counters().overruns);
        }
        if (stats) {
            fsmh_port::RealtimeStats::Totals totals;
            totals.tool = "fsmh-ecu";
            totals.bus = iface;
            totals.period_ms = period_ms;
            totals.counters = core->counters();
            totals.frames_sent = loop->frames_sent();
            totals.bus_tx_dropped = unix_bus ? ubus.no_peer_drop_count() + ubus.peer_full_drop_count() : 0U;
            totals.bus_rx_rejected = unix_bus ? ubus.rejected_count() : bus.rejected_count();
            std::string stats_error;
            if (!stats->write_json(totals, stats_error)) {
                std::fprintf(stderr, "fsmh-ecu: %s\n", stats_error.c_str());
                status = 1;
            }
            std::fprintf(stderr, "%s\n", stats->summary(totals).c_str());
        }
    }
    if (!quiet) {
        print_counters(core->counters(), loop->frames_sent());
        if (!unix_bus) {
            // Where the time goes inside User-Mode Linux: system calls and wake-ups (README: over-bus speed).
            std::fprintf(stderr, "fsmh-ecu: bus %s: %llu recvmmsg, %llu sendmmsg, %llu yields, %llu waits\n",
                         iface.c_str(), static_cast<unsigned long long>(bus.rx_syscall_count()),
                         static_cast<unsigned long long>(bus.tx_syscall_count()),
                         static_cast<unsigned long long>(bus.tx_yield_count()), static_cast<unsigned long long>(waits));
        }
    }
    return status;
}
