// fsmh — timing statistics of the real-time ECU loop (see timing_stats.hpp).
#include "fsmh_port/timing_stats.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <sys/stat.h>
#include <sys/utsname.h>
#include <unistd.h>

namespace fsmh_port {

// ---- TimeHistogram --------------------------------------------------------

std::size_t TimeHistogram::bucket_of(std::int64_t value_ns) noexcept {
    if (value_ns < static_cast<std::int64_t>(kSub)) {
        return (value_ns < 0) ? 0U : static_cast<std::size_t>(value_ns);
    }
    const auto v = static_cast<std::uint64_t>(value_ns);
    const unsigned e = 63U - static_cast<unsigned>(__builtin_clzll(v));  // floor(log2 v) >= kSubBits
    const unsigned shift = e - kSubBits;
    const std::size_t sub = static_cast<std::size_t>(v >> shift) - kSub;
    return static_cast<std::size_t>(e - kSubBits + 1U) * kSub + sub;
}

std::int64_t TimeHistogram::bucket_low(std::size_t index) noexcept {
    if (index < kSub) {
        return static_cast<std::int64_t>(index);
    }
    const std::size_t group = index / kSub;  // 1 for [128, 255], 2 for [256, 511], ...
    const std::size_t sub = index % kSub;
    return static_cast<std::int64_t>(static_cast<std::uint64_t>(kSub + sub) << (group - 1U));
}

std::int64_t TimeHistogram::bucket_high(std::size_t index) noexcept {
    if (index < kSub) {
        return static_cast<std::int64_t>(index);
    }
    const std::size_t group = index / kSub;
    const std::uint64_t width = std::uint64_t{1} << (group - 1U);
    return static_cast<std::int64_t>(static_cast<std::uint64_t>(bucket_low(index)) + (width - 1U));
}

void TimeHistogram::record(std::int64_t value_ns) noexcept {
    if (value_ns < 0) {
        ++negatives_;
        value_ns = 0;
    }
    ++buckets_[bucket_of(value_ns)];
    if ((count_ == 0U) || (value_ns < min_)) {
        min_ = value_ns;
    }
    if ((count_ == 0U) || (value_ns > max_)) {
        max_ = value_ns;
    }
    ++count_;
    sum_ += static_cast<double>(value_ns);
}

void TimeHistogram::clear() noexcept {
    buckets_.fill(0U);
    count_ = 0U;
    negatives_ = 0U;
    min_ = 0;
    max_ = 0;
    sum_ = 0.0;
}

double TimeHistogram::mean_ns() const noexcept {
    return (count_ == 0U) ? 0.0 : sum_ / static_cast<double>(count_);
}

std::int64_t TimeHistogram::percentile_ns(double q) const noexcept {
    if (count_ == 0U) {
        return 0;
    }
    if (!(q > 0.0)) {
        return min_;
    }
    if (q >= 1.0) {
        return max_;
    }
    // Nearest rank: the ceil(q * n)-th smallest sample (1-based).
    auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
    if (rank < 1U) {
        rank = 1U;
    }
    std::uint64_t seen = 0U;
    for (std::size_t k = 0U; k < kBuckets; ++k) {
        seen += buckets_[k];
        if (seen >= rank) {
            std::int64_t v = bucket_high(k);
            v = (v > max_) ? max_ : v;
            return (v < min_) ? min_ : v;
        }
    }
    return max_;
}

// ---- machine and process --------------------------------------------------

MachineInfo read_machine_info() {
    MachineInfo m;
    std::ifstream cpuinfo("/proc/cpuinfo");
    std::string line;
    while (std::getline(cpuinfo, line)) {
        if (line.rfind("model name", 0) == 0) {
            const std::size_t colon = line.find(':');
            if (colon != std::string::npos) {
                std::size_t from = line.find_first_not_of(" \t", colon + 1U);
                m.cpu_model = (from == std::string::npos) ? std::string() : line.substr(from);
            }
            break;
        }
    }
    const long n = sysconf(_SC_NPROCESSORS_ONLN);
    m.cpus = (n > 0) ? static_cast<int>(n) : 0;
    utsname u{};
    if (uname(&u) == 0) {
        m.kernel = std::string(u.sysname) + " " + u.release + " " + u.version + " " + u.machine;
    }
    std::ifstream load("/proc/loadavg");
    load >> m.loadavg[0] >> m.loadavg[1] >> m.loadavg[2];
    // "cpu  user nice system idle iowait irq softirq steal ..." in clock ticks.
    std::ifstream stat("/proc/stat");
    std::string cpu;
    unsigned long long fields[8] = {};
    stat >> cpu;
    for (unsigned long long& f : fields) {
        stat >> f;
    }
    const long ticks_per_s = sysconf(_SC_CLK_TCK);
    if ((cpu == "cpu") && (ticks_per_s > 0)) {
        m.steal_s = static_cast<double>(fields[7]) / static_cast<double>(ticks_per_s);
    }
    return m;
}

RealtimeState read_realtime_state(const std::string& setup_warning) {
    RealtimeState r;
    int policy = 0;
    sched_param sp{};
    if (pthread_getschedparam(pthread_self(), &policy, &sp) == 0) {
        r.sched_fifo = (policy == SCHED_FIFO);
        r.priority = sp.sched_priority;
    }
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line)) {
        if (line.rfind("VmLck:", 0) == 0) {
            long kib = 0;
            std::istringstream(line.substr(6)) >> kib;
            r.memory_locked = kib > 0;
            break;
        }
    }
    r.warning = setup_warning;
    return r;
}

// ---- RealtimeStats --------------------------------------------------------

namespace {

std::string folder_of(const std::string& path) {
    const std::size_t slash = path.rfind('/');
    if (slash == std::string::npos) {
        return ".";
    }
    return (slash == 0U) ? std::string("/") : path.substr(0U, slash);
}

std::string json_string(const std::string& s) {
    std::string out = "\"";
    for (const char c : s) {
        const auto u = static_cast<unsigned char>(c);
        if ((c == '"') || (c == '\\')) {
            out += '\\';
            out += c;
        } else if (u < 0x20U) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(u));
            out += buf;
        } else {
            out += c;
        }
    }
    return out + "\"";
}

std::string us(std::int64_t ns) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f", static_cast<double>(ns) / 1e3);
    return buf;
}

std::string num(double v, const char* fmt) {
    char buf[48];
    std::snprintf(buf, sizeof buf, fmt, v);
    return buf;
}

std::string histogram_json(const TimeHistogram& h, const char* what, const std::string& indent) {
    std::string s = "{\n";
    const std::string in = indent + "  ";
    s += in + "\"what\": " + json_string(what) + ",\n";
    s += in + "\"count\": " + std::to_string(h.count()) + ",\n";
    s += in + "\"negatives\": " + std::to_string(h.negatives()) + ",\n";
    s += in + "\"min\": " + us(h.min_ns()) + ",\n";
    s += in + "\"mean\": " + num(h.mean_ns() / 1e3, "%.3f") + ",\n";
    s += in + "\"p50\": " + us(h.percentile_ns(0.50)) + ",\n";
    s += in + "\"p90\": " + us(h.percentile_ns(0.90)) + ",\n";
    s += in + "\"p99\": " + us(h.percentile_ns(0.99)) + ",\n";
    s += in + "\"p99_9\": " + us(h.percentile_ns(0.999)) + ",\n";
    s += in + "\"max\": " + us(h.max_ns()) + ",\n";
    // Non-empty buckets only: [low, high, count], low/high in us (inclusive range).
    s += in + "\"buckets\": [";
    bool first = true;
    for (std::size_t k = 0U; k < TimeHistogram::kBuckets; ++k) {
        if (h.bucket_count(k) == 0U) {
            continue;
        }
        s += first ? "" : ", ";
        first = false;
        s += "[" + us(TimeHistogram::bucket_low(k)) + ", " + us(TimeHistogram::bucket_high(k)) + ", " +
             std::to_string(h.bucket_count(k)) + "]";
    }
    s += "]\n" + indent + "}";
    return s;
}

std::string loadavg_json(const MachineInfo& m) {
    return "[" + num(m.loadavg[0], "%.2f") + ", " + num(m.loadavg[1], "%.2f") + ", " + num(m.loadavg[2], "%.2f") + "]";
}

std::string quantiles_text(const TimeHistogram& h) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "p50 %.1f us, p99 %.1f us, p99.9 %.1f us, max %.1f us",
                  static_cast<double>(h.percentile_ns(0.50)) / 1e3, static_cast<double>(h.percentile_ns(0.99)) / 1e3,
                  static_cast<double>(h.percentile_ns(0.999)) / 1e3, static_cast<double>(h.max_ns()) / 1e3);
    return buf;
}

}  // namespace

bool RealtimeStats::begin(const std::string& path, std::string& error) {
    path_ = path;
    struct stat st {};
    const std::string dir = folder_of(path);
    if (path.empty() || (path.back() == '/')) {
        error = "--stats needs a file name";
        return false;
    }
    if ((::stat(dir.c_str(), &st) != 0) || !S_ISDIR(st.st_mode)) {
        error = "cannot write the statistics file '" + path + "': no folder '" + dir + "'";
        return false;
    }
    if (::access(dir.c_str(), W_OK) != 0) {
        error = "cannot write the statistics file '" + path + "': folder '" + dir + "' is not writable (" +
                std::strerror(errno) + ")";
        return false;
    }
    if ((::stat(path.c_str(), &st) == 0) && S_ISDIR(st.st_mode)) {
        error = "cannot write the statistics file '" + path + "': it is a folder";
        return false;
    }
    return true;
}

void RealtimeStats::start(const std::string& setup_warning, std::int64_t start_ns) {
    machine_start_ = read_machine_info();
    realtime_ = read_realtime_state(setup_warning);
    start_ns_ = start_ns;
    last_done_ns_ = start_ns;
}

void RealtimeStats::record_cycle(std::int64_t deadline_ns, std::int64_t woke_ns, std::int64_t done_ns,
                                 LatencyLog& latency) noexcept {
    ++cycles_;
    jitter_.record(woke_ns - deadline_ns);
    cycle_.record(done_ns - woke_ns);
    for (std::size_t k = 0U; k < latency.count; ++k) {
        latency_.record(latency.samples_ns[k]);
    }
    latency.count = 0U;
    last_done_ns_ = done_ns;
}

std::string RealtimeStats::summary(const Totals& t) const {
    const EcuCounters& c = t.counters;
    const double seconds = static_cast<double>(last_done_ns_ - start_ns_) / 1e9;
    char head[320];
    std::snprintf(head, sizeof head,
                  "%s: timing %ld Hz (%ld ms) over %.1f s: %llu cycles, %u steps computed (%u fail-safe), %u overruns",
                  t.tool.c_str(), (t.period_ms > 0) ? 1000L / t.period_ms : 0L, t.period_ms, seconds,
                  static_cast<unsigned long long>(cycles_), c.steps - c.failsafe_steps, c.failsafe_steps,
                  c.overruns);
    std::string rt = realtime_.sched_fifo ? "SCHED_FIFO " + std::to_string(realtime_.priority) : "SCHED_OTHER";
    rt += realtime_.memory_locked ? ", memory locked" : ", memory not locked";
    return std::string(head) + "; wake-up jitter " + quantiles_text(jitter_) + "; frame-in to frame-out " +
           quantiles_text(latency_) + "; cycle p99 " + num(static_cast<double>(cycle_.percentile_ns(0.99)) / 1e3, "%.1f") +
           " us; " + rt;
}

bool RealtimeStats::write_json(const Totals& t, std::string& error) const {
    const EcuCounters& c = t.counters;
    const MachineInfo end = read_machine_info();
    const double seconds = static_cast<double>(last_done_ns_ - start_ns_) / 1e9;
    std::string s = "{\n";
    s += "  \"tool\": " + json_string(t.tool) + ",\n";
    s += "  \"bus\": " + json_string(t.bus) + ",\n";
    s += "  \"period_ms\": " + std::to_string(t.period_ms) + ",\n";
    s += "  \"rate_hz\": " + std::to_string((t.period_ms > 0) ? 1000L / t.period_ms : 0L) + ",\n";
    s += "  \"duration_s\": " + num(seconds, "%.3f") + ",\n";
    s += "  \"cycles\": " + std::to_string(cycles_) + ",\n";
    s += "  \"steps\": " + std::to_string(c.steps) + ",\n";
    s += "  \"steps_computed\": " + std::to_string(c.steps - c.failsafe_steps) + ",\n";
    s += "  \"failsafe_steps\": " + std::to_string(c.failsafe_steps) + ",\n";
    s += "  \"timeouts\": " + std::to_string(c.timeouts) + ",\n";
    s += "  \"overruns\": " + std::to_string(c.overruns) + ",\n";
    s += "  \"rx_frames\": " + std::to_string(c.rx_frames) + ",\n";
    s += "  \"tx_frames\": " + std::to_string(t.frames_sent) + ",\n";
    s += "  \"rx_early\": " + std::to_string(c.rx_early) + ",\n";
    s += "  \"rx_late\": " + std::to_string(c.rx_late) + ",\n";
    s += "  \"rx_rejected\": " + std::to_string(c.rx_crc_errors + c.rx_dlc_errors + c.rx_counter_repeated) + ",\n";
    s += "  \"rx_counter_skipped\": " + std::to_string(c.rx_counter_skipped) + ",\n";
    s += "  \"bus_tx_dropped\": " + std::to_string(t.bus_tx_dropped) + ",\n";
    s += "  \"bus_rx_rejected\": " + std::to_string(t.bus_rx_rejected) + ",\n";
    s += "  \"realtime\": {\"sched_fifo\": " + std::string(realtime_.sched_fifo ? "true" : "false") +
         ", \"priority\": " + std::to_string(realtime_.priority) +
         ", \"memory_locked\": " + std::string(realtime_.memory_locked ? "true" : "false") +
         ", \"warning\": " + json_string(realtime_.warning) + "},\n";
    s += "  \"machine\": {\"cpu_model\": " + json_string(machine_start_.cpu_model) +
         ", \"cpus\": " + std::to_string(machine_start_.cpus) + ", \"kernel\": " + json_string(machine_start_.kernel) +
         ", \"loadavg_start\": " + loadavg_json(machine_start_) + ", \"loadavg_end\": " + loadavg_json(end) +
         ", \"cpu_steal_s\": " + num(end.steal_s - machine_start_.steal_s, "%.2f") + "},\n";
    s += "  \"wakeup_jitter_us\": " +
         histogram_json(jitter_, "CLOCK_MONOTONIC at wake-up minus the absolute deadline slept to", "  ") + ",\n";
    s += "  \"cycle_us\": " + histogram_json(cycle_, "wake-up to the cycle's last frame sent", "  ") + ",\n";
    s += "  \"latency_us\": " +
         histogram_json(latency_,
                        "frame in (kernel receive time of the newest FSMH_ObjectPos used) to frame out (after the "
                        "cycle's send), CLOCK_REALTIME",
                        "  ") +
         "\n";
    s += "}\n";

    // Atomic: write a temporary file beside FILE, flush it to disk, rename.
    const std::string tmp = path_ + ".tmp." + std::to_string(static_cast<long>(::getpid()));
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
        error = "cannot write the statistics file '" + path_ + "' (" + std::strerror(errno) + ")";
        return false;
    }
    std::size_t done = 0U;
    bool ok = true;
    while (ok && (done < s.size())) {
        const ssize_t w = ::write(fd, s.data() + done, s.size() - done);
        if (w < 0) {
            if (errno == EINTR) {
                continue;
            }
            ok = false;
        } else {
            done += static_cast<std::size_t>(w);
        }
    }
    const int err_write = ok ? 0 : errno;
    ok = ok && (::fsync(fd) == 0);
    const int err_sync = ok ? 0 : errno;
    ok = (::close(fd) == 0) && ok;
    if (ok && (::rename(tmp.c_str(), path_.c_str()) != 0)) {
        ok = false;
    }
    if (!ok) {
        const int err = (err_write != 0) ? err_write : ((err_sync != 0) ? err_sync : errno);
        (void)::unlink(tmp.c_str());
        error = "cannot write the statistics file '" + path_ + "' (" + std::strerror(err) + ")";
        return false;
    }
    return true;
}

}  // namespace fsmh_port
