// fsmh-replay — send the frames of a can-utils log (candump -L/-l format) onto
// SocketCAN. The project's own replayer (an alternative to can-utils canplayer)
// built on fsmh_port::SocketCanBus and the candump_log reader.
//
//   fsmh-replay --bus IFACE LOG [--ids LIST] [--gap-us N | --realtime]
//               [--iface-map FROM=TO]... [--skip-unsupported] [--verbose]
//
// Bad arguments, an unreadable log or a missing bus: one line on stderr and a
// non-zero exit (2 for usage errors, 1 for everything else).
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "fsmh_port/bus.hpp"
#include "fsmh_port/candump_log.hpp"
#include "fsmh_port/clock.hpp"
#include "fsmh_port/socketcan_bus.hpp"

namespace {

const char kUsage[] =
    "usage: fsmh-replay --bus IFACE LOG [--ids LIST] [--gap-us N | --realtime]\n"
    "                   [--iface-map FROM=TO]... [--skip-unsupported] [--verbose]\n"
    "\n"
    "Send the frames of a candump log (\"(SEC.USEC) IFACE ID#DATA\" lines, standard\n"
    "11-bit ids) onto SocketCAN.\n"
    "  --bus IFACE        send on IFACE (every log interface not named by --iface-map)\n"
    "  --iface-map FROM=TO  frames logged on FROM are sent on TO (repeatable); with maps\n"
    "                     and no --bus, frames of other log interfaces are skipped\n"
    "  --ids LIST         only these ids: comma-separated hex ids and ranges, e.g. 100-19F,7E0\n"
    "  --gap-us N         pause N microseconds between frames (default 200; 0 = as fast as\n"
    "                     possible, in batches)\n"
    "  --realtime         keep the log's relative timestamps instead of a fixed gap\n"
    "  --skip-unsupported skip extended/RTR/error/FD lines instead of failing\n"
    "  --verbose          print a summary line on stderr\n";

struct IdRange {
    std::uint32_t lo;
    std::uint32_t hi;
};

struct IfaceMap {
    std::string from;
    std::string to;
};

struct Options {
    std::string bus;
    std::string log;
    std::vector<IdRange> ids;
    std::vector<IfaceMap> maps;
    std::int64_t gap_us{200};
    bool gap_given{false};
    bool realtime{false};
    bool skip_unsupported{false};
    bool verbose{false};
};

[[noreturn]] void die(int code, const std::string& msg) {
    std::fprintf(stderr, "fsmh-replay: %s\n", msg.c_str());
    std::exit(code);
}

bool parse_hex_id(const std::string& s, std::uint32_t& out) {
    std::string t = s;
    if ((t.size() > 2U) && (t[0] == '0') && ((t[1] == 'x') || (t[1] == 'X'))) {
        t = t.substr(2U);
    }
    if (t.empty() || (t.size() > 3U)) {
        return false;
    }
    std::uint32_t v = 0U;
    for (const char c : t) {
        std::uint32_t d = 0U;
        if ((c >= '0') && (c <= '9')) {
            d = static_cast<std::uint32_t>(c - '0');
        } else if ((c >= 'A') && (c <= 'F')) {
            d = static_cast<std::uint32_t>(c - 'A' + 10);
        } else if ((c >= 'a') && (c <= 'f')) {
            d = static_cast<std::uint32_t>(c - 'a' + 10);
        } else {
            return false;
        }
        v = (v << 4U) | d;
    }
    if (v > 0x7FFU) {
        return false;
    }
    out = v;
    return true;
}

std::vector<IdRange> parse_id_list(const std::string& list) {
    std::vector<IdRange> out;
    std::size_t pos = 0U;
    if (list.empty()) {
        die(2, "--ids: empty list");
    }
    while (pos <= list.size()) {
        std::size_t comma = list.find(',', pos);
        if (comma == std::string::npos) {
            comma = list.size();
        }
        const std::string item = list.substr(pos, comma - pos);
        IdRange r{0U, 0U};
        const std::size_t dash = item.find('-');
        bool ok = false;
        if (dash == std::string::npos) {
            ok = parse_hex_id(item, r.lo);
            r.hi = r.lo;
        } else {
            ok = parse_hex_id(item.substr(0U, dash), r.lo) && parse_hex_id(item.substr(dash + 1U), r.hi) &&
                 (r.lo <= r.hi);
        }
        if (!ok) {
            die(2, "--ids: '" + item + "' is not a hex id 000..7FF or a range LO-HI");
        }
        out.push_back(r);
        pos = comma + 1U;
    }
    return out;
}

std::int64_t parse_gap(const std::string& s) {
    if (s.empty() || (s.size() > 9U)) {
        die(2, "--gap-us: '" + s + "' is not a number of microseconds 0..999999999");
    }
    std::int64_t v = 0;
    for (const char c : s) {
        if ((c < '0') || (c > '9')) {
            die(2, "--gap-us: '" + s + "' is not a number of microseconds 0..999999999");
        }
        v = v * 10 + static_cast<std::int64_t>(c - '0');
    }
    return v;
}

Options parse_args(int argc, char** argv) {
    Options o;
    std::vector<std::string> positional;
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        auto value = [&](const char* name) -> std::string {
            if (k + 1 >= argc) {
                die(2, std::string(name) + " needs a value (see --help)");
            }
            ++k;
            return std::string(argv[k]);
        };
        if ((a == "-h") || (a == "--help")) {
            std::fputs(kUsage, stdout);
            std::exit(0);
        } else if (a == "--bus") {
            if (!o.bus.empty()) {
                die(2, "--bus given twice");
            }
            o.bus = value("--bus");
            if (o.bus.empty()) {
                die(2, "--bus: empty interface name");
            }
        } else if (a == "--ids") {
            const std::vector<IdRange> r = parse_id_list(value("--ids"));
            o.ids.insert(o.ids.end(), r.begin(), r.end());
        } else if (a == "--gap-us") {
            o.gap_us = parse_gap(value("--gap-us"));
            o.gap_given = true;
        } else if (a == "--realtime") {
            o.realtime = true;
        } else if (a == "--iface-map") {
            const std::string m = value("--iface-map");
            const std::size_t eq = m.find('=');
            if ((eq == std::string::npos) || (eq == 0U) || (eq + 1U == m.size()) ||
                (m.find('=', eq + 1U) != std::string::npos)) {
                die(2, "--iface-map: '" + m + "' is not FROM=TO");
            }
            IfaceMap im{m.substr(0U, eq), m.substr(eq + 1U)};
            for (const IfaceMap& e : o.maps) {
                if (e.from == im.from) {
                    die(2, "--iface-map: log interface '" + im.from + "' mapped twice");
                }
            }
            o.maps.push_back(im);
        } else if (a == "--skip-unsupported") {
            o.skip_unsupported = true;
        } else if ((a == "-v") || (a == "--verbose")) {
            o.verbose = true;
        } else if ((a.size() > 1U) && (a[0] == '-')) {
            die(2, "unknown option '" + a + "' (see --help)");
        } else {
            positional.push_back(a);
        }
    }
    if (positional.empty()) {
        die(2, "no LOG file given (see --help)");
    }
    if (positional.size() > 1U) {
        die(2, "more than one LOG file given ('" + positional[1] + "')");
    }
    o.log = positional[0];
    if (o.bus.empty() && o.maps.empty()) {
        die(2, "no bus given: use --bus IFACE (or --iface-map FROM=TO)");
    }
    if (o.realtime && o.gap_given) {
        die(2, "--realtime and --gap-us exclude each other");
    }
    return o;
}

bool id_selected(const Options& o, std::uint32_t id) {
    if (o.ids.empty()) {
        return true;
    }
    for (const IdRange& r : o.ids) {
        if ((id >= r.lo) && (id <= r.hi)) {
            return true;
        }
    }
    return false;
}

struct Target {
    std::string name;
    std::unique_ptr<fsmh_port::SocketCanBus> bus;
};

struct Planned {
    fsmh_can::Frame frame;
    std::int64_t log_ns;
    std::size_t target;
    std::size_t line;
};

/// Send frames[0..n) (all to the same target); exits with a message on failure.
void send_or_die(Target& t, const fsmh_can::Frame* frames, std::size_t n, std::size_t first_line) {
    std::size_t sent = 0U;
    const fsmh_port::BusStatus s = t.bus->send_batch(frames, n, sent);
    if (s != fsmh_port::BusStatus::ok) {
        const int err = t.bus->last_error();
        const std::string why = (s == fsmh_port::BusStatus::would_block) ? "transmit queue stayed full" : "send failed";
        die(1, "bus " + t.name + ": " + why + " at the frame of log line " + std::to_string(first_line) + " (" +
                   std::strerror(err) + ")");
    }
}

}  // namespace

int main(int argc, char** argv) {
    const Options o = parse_args(argc, argv);

    // Read the whole log first: a bad line fails before anything is sent.
    std::vector<fsmh_port::CandumpRecord> recs;
    std::string error;
    fsmh_port::CandumpReadOptions ropt;
    ropt.skip_unsupported = o.skip_unsupported;
    std::size_t unsupported = 0U;
    if (!fsmh_port::read_candump_file(o.log, recs, error, ropt, &unsupported)) {
        die(1, error);
    }

    // Targets: --bus (index 0 when given), then every distinct --iface-map TO.
    std::vector<Target> targets;
    auto target_index = [&](const std::string& name) -> std::size_t {
        for (std::size_t k = 0U; k < targets.size(); ++k) {
            if (targets[k].name == name) {
                return k;
            }
        }
        targets.push_back(Target{name, nullptr});
        return targets.size() - 1U;
    };
    const std::size_t kNone = static_cast<std::size_t>(-1);
    const std::size_t default_target = o.bus.empty() ? kNone : target_index(o.bus);
    std::vector<std::size_t> map_target;
    for (const IfaceMap& m : o.maps) {
        map_target.push_back(target_index(m.to));
    }

    std::vector<Planned> plan;
    plan.reserve(recs.size());
    std::size_t skipped_id = 0U;
    std::size_t skipped_iface = 0U;
    for (const fsmh_port::CandumpRecord& r : recs) {
        std::size_t t = default_target;
        for (std::size_t k = 0U; k < o.maps.size(); ++k) {
            if (o.maps[k].from == r.iface) {
                t = map_target[k];
                break;
            }
        }
        if (t == kNone) {
            ++skipped_iface;
            continue;
        }
        if (!id_selected(o, r.frame.frame.id)) {
            ++skipped_id;
            continue;
        }
        plan.push_back(Planned{r.frame.frame, r.frame.rx_time_ns, t, r.line});
    }

    for (Target& t : targets) {
        t.bus.reset(new fsmh_port::SocketCanBus());
        if (!t.bus->open_send_only(t.name.c_str(), error)) {
            die(1, error);
        }
        // A replay must not drop frames: wait up to 1 s for a full queue to drain.
        t.bus->set_send_retry_budget_ns(1000000000);
    }

    const std::int64_t start = fsmh_port::monotonic_ns();
    constexpr std::size_t kBatch = 256U;
    fsmh_can::Frame batch[kBatch];
    std::size_t k = 0U;
    if (o.realtime) {
        // deadline_i = start + (t_i - t_0); timestamps going backwards send at once.
        const std::int64_t t0 = plan.empty() ? 0 : plan[0].log_ns;
        std::int64_t last_offset = 0;
        while (k < plan.size()) {
            std::int64_t offset = plan[k].log_ns - t0;
            if (offset < last_offset) {
                offset = last_offset;
            }
            last_offset = offset;
            (void)fsmh_port::sleep_until_ns(start + offset);
            // Everything due by now and for the same bus goes in one batch.
            const std::int64_t now = fsmh_port::monotonic_ns();
            std::size_t n = 0U;
            const std::size_t first = k;
            while ((k < plan.size()) && (n < kBatch) && (plan[k].target == plan[first].target)) {
                std::int64_t off = plan[k].log_ns - t0;
                if (off < last_offset) {
                    off = last_offset;
                }
                if (start + off > now) {
                    break;
                }
                last_offset = off;
                batch[n++] = plan[k].frame;
                ++k;
            }
            send_or_die(targets[plan[first].target], batch, n, plan[first].line);
        }
    } else if (o.gap_us == 0) {
        while (k < plan.size()) {
            std::size_t n = 0U;
            const std::size_t first = k;
            while ((k < plan.size()) && (n < kBatch) && (plan[k].target == plan[first].target)) {
                batch[n++] = plan[k].frame;
                ++k;
            }
            send_or_die(targets[plan[first].target], batch, n, plan[first].line);
        }
    } else {
        // Relative sleeps: the gap is a minimum, and no clock read per frame
        // (2 system calls per frame instead of 3; they are slow inside UML).
        const std::int64_t gap_ns = o.gap_us * 1000;
        for (; k < plan.size(); ++k) {
            if (k > 0U) {
                (void)fsmh_port::sleep_for_ns(gap_ns);
            }
            send_or_die(targets[plan[k].target], &plan[k].frame, 1U, plan[k].line);
        }
    }
    const double secs = static_cast<double>(fsmh_port::monotonic_ns() - start) * 1e-9;

    if (o.verbose) {
        std::fprintf(stderr,
                     "fsmh-replay: %s: sent %zu frames on %zu bus(es) in %.3f s (%zu skipped by --ids, %zu by "
                     "interface, %zu unsupported lines skipped)\n",
                     o.log.c_str(), plan.size(), targets.size(), secs, skipped_id, skipped_iface, unsupported);
    }
    return 0;
}
