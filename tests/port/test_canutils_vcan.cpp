// fsmh tests — compatibility with can-utils on a real vcan0: logs written by
// CandumpWriter are played by canplayer and by fsmh-replay, received by
// SocketCanBus and by `candump -L`, and candump's own output is parsed (and
// re-formatted byte for byte) and replayed. Run through scripts/with-vcan.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "fsmh_port/candump_log.hpp"
#include "fsmh_port/clock.hpp"
#include "fsmh_port/socketcan_bus.hpp"
#include "port_test_support.hpp"

namespace {

using fsmh_port::BusStatus;
using fsmh_port::SocketCanBus;
namespace pt = fsmh_port_test;

constexpr const char* kIface = "vcan0";
constexpr std::int64_t kT0us = 1700000000000000;  // 2023-11-14T22:13:20Z

std::vector<fsmh_can::Frame> reference_frames(std::size_t n) {
    std::vector<fsmh_can::Frame> v;
    for (std::size_t k = 0U; k < n; ++k) {
        fsmh_can::Frame f{};
        f.id = (k == 1U) ? 0x7FFU : static_cast<std::uint32_t>((k * 263U) & 0x7FFU);  // k=0: 0x000
        f.dlc = static_cast<std::uint8_t>(k % 9U);
        for (std::uint8_t b = 0U; b < f.dlc; ++b) {
            f.data[b] = static_cast<std::uint8_t>(k * 7U + b * 31U);
        }
        v.push_back(f);
    }
    return v;
}

std::string write_log(const std::string& name, const std::vector<fsmh_can::Frame>& frames, std::int64_t step_us,
                      const std::vector<std::string>& ifaces = {}) {
    const std::string path = pt::temp_path(name);
    fsmh_port::CandumpWriter w;
    std::string err;
    REQUIRE(w.open(path, err));
    for (std::size_t k = 0U; k < frames.size(); ++k) {
        const std::string& iface = ifaces.empty() ? std::string(kIface) : ifaces[k % ifaces.size()];
        REQUIRE(w.write(kT0us + static_cast<std::int64_t>(k) * step_us, iface.c_str(), frames[k]));
    }
    REQUIRE(w.close(err));
    return path;
}

void open_rx(SocketCanBus& bus) {
    std::string err;
    const bool ok = bus.open(kIface, nullptr, 0U, err);
    INFO(err);
    REQUIRE(ok);
}

/// Receive until `want` frames arrived or nothing came for `idle_ms`.
std::vector<fsmh_port::TimedFrame> receive(SocketCanBus& bus, std::size_t want, int idle_ms) {
    std::vector<fsmh_port::TimedFrame> got;
    got.reserve(want);
    std::int64_t deadline = fsmh_port::monotonic_ns() + static_cast<std::int64_t>(idle_ms) * 1000000;
    while (got.size() < want) {
        fsmh_port::TimedFrame tf{};
        const BusStatus s = bus.try_receive(tf);
        if (s == BusStatus::ok) {
            got.push_back(tf);
            deadline = fsmh_port::monotonic_ns() + static_cast<std::int64_t>(idle_ms) * 1000000;
        } else if ((s != BusStatus::would_block) || (bus.wait_until(deadline) != BusStatus::ok)) {
            break;
        }
    }
    return got;
}

std::size_t count_mismatches(const std::vector<fsmh_port::TimedFrame>& got,
                             const std::vector<fsmh_can::Frame>& want) {
    std::size_t bad = (got.size() > want.size()) ? got.size() - want.size() : want.size() - got.size();
    const std::size_t n = (got.size() < want.size()) ? got.size() : want.size();
    for (std::size_t k = 0U; k < n; ++k) {
        if (std::memcmp(&got[k].frame, &want[k], sizeof(fsmh_can::Frame)) != 0) {
            ++bad;
        }
    }
    return bad;
}

/// Raw receivers registered on vcan0 without a filter (candump's '0:0').
int rx_all_receivers() {
    std::ifstream in("/proc/net/can/rcvlist_all");
    if (!in) {
        return -1;
    }
    int n = 0;
    std::string line;
    while (std::getline(in, line)) {
        if ((line.find(" vcan0 ") != std::string::npos) && (line.find(" raw") != std::string::npos)) {
            ++n;
        }
    }
    return n;
}

/// `candump -L vcan0` capturing `count` frames into a file.
class Candump {
public:
    Candump(const std::string& name, std::size_t count) : path_(pt::temp_path(name)) {
        const int before = rx_all_receivers();
        pid_ = pt::spawn({"candump", "-L", "-r", "4194304", "-n", std::to_string(count), "-T", "15000", kIface},
                         path_, path_ + ".err");
        REQUIRE(pid_ > 0);
        // Ready when its socket is registered (no sleep-and-hope).
        const std::int64_t deadline = fsmh_port::monotonic_ns() + 5000000000;
        if (before < 0) {
            (void)fsmh_port::sleep_until_ns(fsmh_port::monotonic_ns() + 500000000);
        } else {
            while ((rx_all_receivers() <= before) && (fsmh_port::monotonic_ns() < deadline)) {
                (void)fsmh_port::sleep_until_ns(fsmh_port::monotonic_ns() + 1000000);
            }
            REQUIRE(rx_all_receivers() > before);
        }
    }
    ~Candump() {
        if (pid_ > 0) {
            (void)pt::wait_exit(pid_, 1);
        }
    }
    Candump(const Candump&) = delete;
    Candump& operator=(const Candump&) = delete;
    /// Wait for candump to exit (it stops after `count` frames); its output.
    std::string finish() {
        const int rc = pt::wait_exit(pid_, 15000);
        pid_ = -1;
        INFO("candump stderr: " << pt::read_text(path_ + ".err"));
        CHECK(rc == 0);
        return pt::read_text(path_);
    }
    const std::string& path() const { return path_; }

private:
    std::string path_;
    pid_t pid_{-1};
};

/// Parse candump -L output; every line must parse, be on vcan0, and format
/// back to exactly the same text.
std::vector<fsmh_port::TimedFrame> check_candump_text(const std::string& text) {
    std::vector<fsmh_port::TimedFrame> frames;
    std::size_t not_identical = 0U;
    for (const std::string& line : pt::split_lines(text)) {
        fsmh_port::TimedFrame tf{};
        char iface[16];
        const char* reason = nullptr;
        INFO("candump line: " << line);
        REQUIRE(fsmh_port::parse_candump_line(line.c_str(), tf, iface, sizeof(iface), &reason));
        CHECK(std::string(iface) == kIface);
        char again[fsmh_port::kCandumpLineMax];
        REQUIRE(fsmh_port::format_candump_line(again, sizeof(again), tf.rx_time_ns / 1000, iface, tf.frame) > 0);
        if (line != again) {
            ++not_identical;
            UNSCOPED_INFO("candump wrote \"" << line << "\", fsmh formats \"" << again << "\"");
        }
        frames.push_back(tf);
    }
    CHECK(not_identical == 0U);
    for (std::size_t k = 1U; k < frames.size(); ++k) {
        CHECK(frames[k].rx_time_ns >= frames[k - 1U].rx_time_ns);
    }
    return frames;
}

struct PlayResult {
    std::vector<fsmh_port::TimedFrame> received;
    double seconds;
};

/// Start a player, receive `want` frames on `rx` meanwhile, wait for the player.
PlayResult play(const std::vector<std::string>& argv, SocketCanBus& rx, std::size_t want) {
    const std::string err_path = pt::temp_path("player.err");
    const std::int64_t t0 = fsmh_port::monotonic_ns();
    const pid_t pid = pt::spawn(argv, "", err_path);
    REQUIRE(pid > 0);
    PlayResult r{receive(rx, want, 3000), 0.0};
    const int rc = pt::wait_exit(pid, 20000);
    r.seconds = static_cast<double>(fsmh_port::monotonic_ns() - t0) * 1e-9;
    INFO(argv[0] << " stderr: " << pt::read_text(err_path));
    CHECK(rc == 0);
    // Nothing beyond what was expected.
    fsmh_port::TimedFrame extra{};
    CHECK(rx.wait_until(fsmh_port::monotonic_ns() + 20000000) == BusStatus::timeout);
    CHECK(rx.try_receive(extra) == BusStatus::would_block);
    return r;
}

void require_can_utils() {
    const bool have = pt::have_program("candump") && pt::have_program("canplayer");
    INFO("can-utils (candump, canplayer) not in PATH: install can-utils");
    REQUIRE(have);
}

}  // namespace

TEST_CASE("can-utils: canplayer -t plays a CandumpWriter log; SocketCanBus and candump -L agree",
          "[vcan][canutils]") {
    require_can_utils();
    const std::vector<fsmh_can::Frame> frames = reference_frames(300U);
    const std::string log = write_log("canplayer_t.log", frames, 500);
    SocketCanBus rx;
    open_rx(rx);
    Candump cd("canplayer_t.candump", frames.size());
    const PlayResult r = play({"canplayer", "-I", log, "-t", "vcan0=vcan0"}, rx, frames.size());
    CHECK(count_mismatches(r.received, frames) == 0U);
    const std::vector<fsmh_port::TimedFrame> dumped = check_candump_text(cd.finish());
    CHECK(count_mismatches(dumped, frames) == 0U);
    // Kernel timestamps (SocketCanBus) and candump's timestamps are the same clock.
    if (!dumped.empty() && !r.received.empty()) {
        const std::int64_t d = dumped.front().rx_time_ns - r.received.front().rx_time_ns;
        CHECK(((d > -1000000000) && (d < 1000000000)));
    }
    std::printf("can-utils: canplayer -t: %zu frames in %.3f s\n", r.received.size(), r.seconds);
}

TEST_CASE("can-utils: canplayer with the log's timestamps", "[vcan][canutils]") {
    require_can_utils();
    const std::vector<fsmh_can::Frame> frames = reference_frames(100U);
    const std::string log = write_log("canplayer_ts.log", frames, 1000);  // 0.1 s of log
    SocketCanBus rx;
    open_rx(rx);
    const PlayResult r = play({"canplayer", "-I", log, "vcan0=vcan0"}, rx, frames.size());
    CHECK(count_mismatches(r.received, frames) == 0U);
    REQUIRE(r.received.size() == frames.size());
    const double span = static_cast<double>(r.received.back().rx_time_ns - r.received.front().rx_time_ns) * 1e-9;
    std::printf("can-utils: canplayer with timestamps: log span 0.099 s, received span %.3f s\n", span);
}

TEST_CASE("fsmh-replay: default gap; SocketCanBus and candump -L see the log", "[vcan][canutils][replay]") {
    require_can_utils();
    const std::vector<fsmh_can::Frame> frames = reference_frames(300U);
    const std::string log = write_log("replay_gap.log", frames, 500);
    SocketCanBus rx;
    open_rx(rx);
    Candump cd("replay_gap.candump", frames.size());
    const PlayResult r = play({FSMH_REPLAY_EXE, "--bus", kIface, log}, rx, frames.size());
    CHECK(count_mismatches(r.received, frames) == 0U);
    const std::vector<fsmh_port::TimedFrame> dumped = check_candump_text(cd.finish());
    CHECK(count_mismatches(dumped, frames) == 0U);
    REQUIRE(r.received.size() == frames.size());
    const double span = static_cast<double>(r.received.back().rx_time_ns - r.received.front().rx_time_ns) * 1e-9;
    // 299 gaps of at least 200 us each.
    CHECK(span >= 299 * 200e-6 * 0.9);
    std::printf("fsmh-replay: default --gap-us 200: %zu frames over %.3f s (mean gap %.0f us)\n",
                r.received.size(), span, span / 299.0 * 1e6);
}

TEST_CASE("fsmh-replay: --gap-us 0 sends in batches as fast as the bus takes them", "[vcan][canutils][replay]") {
    const std::vector<fsmh_can::Frame> frames = reference_frames(2000U);
    const std::string log = write_log("replay_burst.log", frames, 100);
    SocketCanBus rx;
    open_rx(rx);
    const PlayResult r = play({FSMH_REPLAY_EXE, "--bus", kIface, "--gap-us", "0", "--verbose", log}, rx,
                              frames.size());
    CHECK(count_mismatches(r.received, frames) == 0U);
    CHECK(rx.kernel_drop_count() == 0U);
    REQUIRE(r.received.size() == frames.size());
    const double span = static_cast<double>(r.received.back().rx_time_ns - r.received.front().rx_time_ns) * 1e-9;
    std::printf("fsmh-replay: --gap-us 0: 2000 frames on the wire within %.3f ms (%.0f frames/s); process %.3f s\n",
                span * 1e3, (span > 0.0) ? 1999.0 / span : 0.0, r.seconds);
}

TEST_CASE("fsmh-replay: --realtime keeps the log's relative timestamps", "[vcan][canutils][replay]") {
    std::vector<fsmh_can::Frame> frames = reference_frames(40U);
    // Uneven log timing: 40 frames, 5 ms apart, one 100 ms pause.
    const std::string path = pt::temp_path("replay_rt.log");
    {
        fsmh_port::CandumpWriter w;
        std::string err;
        REQUIRE(w.open(path, err));
        for (std::size_t k = 0U; k < frames.size(); ++k) {
            const std::int64_t t = kT0us + static_cast<std::int64_t>(k) * 5000 + ((k >= 20U) ? 100000 : 0);
            REQUIRE(w.write(t, kIface, frames[k]));
        }
        REQUIRE(w.close(err));
    }
    SocketCanBus rx;
    open_rx(rx);
    const PlayResult r = play({FSMH_REPLAY_EXE, "--bus", kIface, "--realtime", path}, rx, frames.size());
    CHECK(count_mismatches(r.received, frames) == 0U);
    REQUIRE(r.received.size() == frames.size());
    const double span = static_cast<double>(r.received.back().rx_time_ns - r.received.front().rx_time_ns) * 1e-9;
    const double pause = static_cast<double>(r.received[20].rx_time_ns - r.received[19].rx_time_ns) * 1e-9;
    // Log: 0.295 s in total, 0.105 s between frames 19 and 20. Sleeping is never
    // early, so only a lower bound is asserted; lateness is printed.
    CHECK(span >= 0.295 * 0.95);
    CHECK(pause >= 0.105 * 0.9);
    std::printf("fsmh-replay: --realtime: log span 0.295 s -> received %.3f s; pause 0.105 s -> %.3f s\n", span,
                pause);
}

TEST_CASE("fsmh-replay: --ids replays only the selected ids", "[vcan][canutils][replay]") {
    const std::vector<fsmh_can::Frame> frames = reference_frames(300U);
    const std::string log = write_log("replay_ids.log", frames, 500);
    std::vector<fsmh_can::Frame> want;
    for (const fsmh_can::Frame& f : frames) {
        if (((f.id >= 0x100U) && (f.id <= 0x1FFU)) || (f.id == 0x7FFU) || (f.id == 0x000U)) {
            want.push_back(f);
        }
    }
    REQUIRE(want.size() > 10U);
    REQUIRE(want.size() < frames.size());
    SocketCanBus rx;
    open_rx(rx);
    const PlayResult r =
        play({FSMH_REPLAY_EXE, "--bus", kIface, "--gap-us", "0", "--ids", "100-1FF,7ff,0x000", log}, rx, want.size());
    CHECK(count_mismatches(r.received, want) == 0U);
    std::printf("fsmh-replay: --ids 100-1FF,7ff,0x000: %zu of %zu frames replayed\n", r.received.size(),
                frames.size());
}

TEST_CASE("fsmh-replay: --iface-map selects and routes log interfaces", "[vcan][canutils][replay]") {
    const std::vector<fsmh_can::Frame> frames = reference_frames(60U);
    const std::string log = write_log("replay_map.log", frames, 500, {"can0", "can1"});
    std::vector<fsmh_can::Frame> can1;
    for (std::size_t k = 1U; k < frames.size(); k += 2U) {
        can1.push_back(frames[k]);
    }
    SocketCanBus rx;
    open_rx(rx);
    // Only can1's frames, sent on vcan0.
    PlayResult r = play({FSMH_REPLAY_EXE, "--iface-map", "can1=vcan0", "--gap-us", "0", log}, rx, can1.size());
    CHECK(count_mismatches(r.received, can1) == 0U);
    // With --bus as well: can1 mapped, the rest to --bus, order kept.
    r = play({FSMH_REPLAY_EXE, "--bus", kIface, "--iface-map", "can1=vcan0", "--gap-us", "0", log}, rx,
             frames.size());
    CHECK(count_mismatches(r.received, frames) == 0U);
    // (A mapping to a missing bus is checked in test_replay_cli.cpp.)
}

TEST_CASE("can-utils: real candump -L output is parsed and replayed by fsmh-replay and canplayer",
          "[vcan][canutils][replay]") {
    require_can_utils();
    const std::vector<fsmh_can::Frame> frames = reference_frames(200U);
    // Produce traffic with SocketCanBus, record it with candump.
    std::string capture;
    {
        Candump cd("real.candump", frames.size());
        SocketCanBus tx;
        std::string err;
        REQUIRE(tx.open_send_only(kIface, err));
        std::size_t sent = 0U;
        REQUIRE(tx.send_batch(frames.data(), frames.size(), sent) == BusStatus::ok);
        REQUIRE(sent == frames.size());
        capture = cd.path();
        const std::vector<fsmh_port::TimedFrame> dumped = check_candump_text(cd.finish());
        CHECK(count_mismatches(dumped, frames) == 0U);
    }
    // read_candump_file reads candump's file as is.
    std::vector<fsmh_port::CandumpRecord> recs;
    std::string err;
    REQUIRE(fsmh_port::read_candump_file(capture, recs, err));
    REQUIRE(recs.size() == frames.size());
    CHECK(std::string(recs[0].iface) == kIface);

    SocketCanBus rx;
    open_rx(rx);
    PlayResult r = play({FSMH_REPLAY_EXE, "--bus", kIface, "--gap-us", "0", capture}, rx, frames.size());
    CHECK(count_mismatches(r.received, frames) == 0U);
    r = play({"canplayer", "-I", capture, "-t"}, rx, frames.size());  // no assignment: back to vcan0
    CHECK(count_mismatches(r.received, frames) == 0U);
}
