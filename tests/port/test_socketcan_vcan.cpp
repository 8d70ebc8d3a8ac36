// fsmh tests — SocketCanBus on a real vcan0. Run through scripts/with-vcan
// (native vcan0, else User-Mode Linux): see tests/port/CMakeLists.txt.
// Timing figures are printed, not asserted (inside UML they describe UML).
#include <catch2/catch.hpp>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <linux/can.h>
#include <sys/syscall.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include "counting_alloc.hpp"
#include "fsmh_port/clock.hpp"
#include "fsmh_port/socketcan_bus.hpp"
#include "port_test_support.hpp"

namespace {

using fsmh_port::BusStatus;
using fsmh_port::SocketCanBus;

constexpr const char* kIface = "vcan0";

fsmh_can::Frame make_frame(std::uint32_t id, std::uint8_t dlc, std::uint32_t seq) {
    fsmh_can::Frame f{};
    f.id = id;
    f.dlc = dlc;
    for (std::uint8_t k = 0U; k < dlc; ++k) {
        f.data[k] = static_cast<std::uint8_t>((seq >> ((k % 4U) * 8U)) + k);
    }
    return f;
}

bool same(const fsmh_can::Frame& a, const fsmh_can::Frame& b) { return std::memcmp(&a, &b, sizeof(a)) == 0; }

void open_or_fail(SocketCanBus& bus, const SocketCanBus::Filter* f = nullptr, std::size_t n = 0U) {
    std::string err;
    const bool ok = bus.open(kIface, f, n, err);
    INFO(err);
    REQUIRE(ok);
}

/// Wait up to timeout_ms for one frame.
BusStatus receive_within(SocketCanBus& bus, fsmh_port::TimedFrame& tf, int timeout_ms) {
    const std::int64_t deadline = fsmh_port::monotonic_ns() + static_cast<std::int64_t>(timeout_ms) * 1000000;
    for (;;) {
        const BusStatus s = bus.try_receive(tf);
        if (s != BusStatus::would_block) {
            return s;
        }
        const BusStatus w = bus.wait_until(deadline);
        if (w != BusStatus::ok) {
            return w;
        }
    }
}

/// A plain CAN_RAW socket for frames SocketCanBus refuses to send (EFF, RTR).
class RawSocket {
public:
    RawSocket() {
        fd_ = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
        if (fd_ < 0) {
            return;
        }
        ifreq ifr{};
        std::strncpy(ifr.ifr_name, kIface, IFNAMSIZ - 1);
        if (::ioctl(fd_, SIOCGIFINDEX, &ifr) != 0) {
            return;
        }
        sockaddr_can addr{};
        addr.can_family = AF_CAN;
        addr.can_ifindex = ifr.ifr_ifindex;
        ok_ = ::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) == 0;
    }
    ~RawSocket() {
        if (fd_ >= 0) {
            (void)::close(fd_);
        }
    }
    RawSocket(const RawSocket&) = delete;
    RawSocket& operator=(const RawSocket&) = delete;
    bool ok() const { return ok_; }
    bool send(canid_t id, std::uint8_t len) {
        can_frame cf{};
        cf.can_id = id;
        cf.len = len;
        for (std::uint8_t k = 0U; k < len; ++k) {
            cf.data[k] = static_cast<std::uint8_t>(0xA0U + k);
        }
        return ::write(fd_, &cf, sizeof(cf)) == static_cast<ssize_t>(sizeof(cf));
    }

private:
    int fd_{-1};
    bool ok_{false};
};

/// Sum of the per-CPU "dropped" column of /proc/net/softnet_stat: frames the
/// kernel lost in its receive backlog (netdev_max_backlog), which no socket
/// counter sees. -1 if unreadable.
long long backlog_drops() {
    std::FILE* f = std::fopen("/proc/net/softnet_stat", "r");
    if (f == nullptr) {
        return -1;
    }
    long long sum = 0;
    unsigned long long processed = 0U;
    unsigned long long dropped = 0U;
    char rest[512];
    while (std::fscanf(f, "%llx %llx", &processed, &dropped) == 2) {
        sum += static_cast<long long>(dropped);
        if (std::fgets(rest, sizeof(rest), f) == nullptr) {
            break;
        }
    }
    (void)std::fclose(f);
    return sum;
}

}  // namespace

TEST_CASE("socketcan: open fails with a one-line error string", "[vcan][socketcan]") {
    SocketCanBus bus;
    std::string err;
    CHECK_FALSE(bus.open("nosuchcan0", nullptr, 0U, err));
    CHECK(err == "SocketCAN nosuchcan0: no such interface (No such device)");
    CHECK(bus.last_error() == ENODEV);
    CHECK_FALSE(bus.is_open());

    CHECK_FALSE(bus.open("lo", nullptr, 0U, err));
    CHECK(err == "SocketCAN lo: not a CAN interface (No such device)");

    CHECK_FALSE(bus.open("", nullptr, 0U, err));
    CHECK(err == "SocketCAN (no interface): empty interface name (Invalid argument)");
    CHECK_FALSE(bus.open(nullptr, nullptr, 0U, err));
    CHECK_FALSE(bus.open("abcdefghijklmnop", nullptr, 0U, err));
    CHECK(err.find("longer than 15") != std::string::npos);
    CHECK_FALSE(bus.open(kIface, nullptr, 3U, err));
    CHECK(err.find("filter count") != std::string::npos);
    CHECK(err.find('\n') == std::string::npos);

    CHECK(SocketCanBus::create("nosuchcan0", nullptr, 0U, err) == nullptr);
    CHECK(err.find("no such interface") != std::string::npos);

    // A closed bus reports errors, never crashes.
    fsmh_port::TimedFrame tf{};
    CHECK(bus.send(make_frame(1U, 1U, 1U)) == BusStatus::error);
    CHECK(bus.last_error() == EBADF);
    CHECK(bus.try_receive(tf) == BusStatus::error);
    CHECK(bus.wait_until(0) == BusStatus::error);
    std::size_t sent = 7U;
    CHECK(bus.send_batch(nullptr, 0U, sent) == BusStatus::error);
    CHECK(sent == 0U);
}

TEST_CASE("socketcan: two buses exchange frames, own frames are not received", "[vcan][socketcan]") {
    SocketCanBus a;
    SocketCanBus b;
    open_or_fail(a);
    open_or_fail(b);
    std::printf("socketcan: rcvbuf %d bytes, sndbuf %d bytes (asked %d; kernel reports double)\n", b.rcvbuf_bytes(),
                b.sndbuf_bytes(), SocketCanBus::kWantedBufferBytes);
    CHECK(std::string(a.iface()) == kIface);
    CHECK(a.fd() >= 0);

    fsmh_port::TimedFrame tf{};
    CHECK(b.try_receive(tf) == BusStatus::would_block);  // empty bus, non-blocking

    const fsmh_can::Frame f = make_frame(0x123U, 8U, 0xCAFEU);
    REQUIRE(a.send(f) == BusStatus::ok);
    REQUIRE(receive_within(b, tf, 2000) == BusStatus::ok);
    CHECK(same(tf.frame, f));
    CHECK(tf.rx_time_ns > 0);
    CHECK(b.try_receive(tf) == BusStatus::would_block);
    // Own frame not received by the sender (CAN_RAW_RECV_OWN_MSGS off).
    CHECK(a.wait_until(fsmh_port::monotonic_ns() + 20000000) == BusStatus::timeout);
    CHECK(a.try_receive(tf) == BusStatus::would_block);

    // And back, every DLC.
    for (std::uint8_t dlc = 0U; dlc <= 8U; ++dlc) {
        REQUIRE(b.send(make_frame(0x7FFU - dlc, dlc, dlc)) == BusStatus::ok);
    }
    for (std::uint8_t dlc = 0U; dlc <= 8U; ++dlc) {
        REQUIRE(receive_within(a, tf, 2000) == BusStatus::ok);
        CHECK(same(tf.frame, make_frame(0x7FFU - dlc, dlc, dlc)));
    }

    // Invalid frames are refused before the system call.
    fsmh_can::Frame bad = f;
    bad.id = 0x800U;
    CHECK(a.send(bad) == BusStatus::error);
    CHECK(a.last_error() == EINVAL);
    bad = f;
    bad.dlc = 9U;
    CHECK(a.send(bad) == BusStatus::error);
}

TEST_CASE("socketcan: wait_until times out near its deadline", "[vcan][socketcan]") {
    SocketCanBus b;
    open_or_fail(b);
    // A deadline in the past: timeout at once.
    CHECK(b.wait_until(0) == BusStatus::timeout);
    CHECK(b.wait_until(fsmh_port::monotonic_ns()) == BusStatus::timeout);
    for (const int ms : {5, 20, 50}) {
        const std::int64_t t0 = fsmh_port::monotonic_ns();
        const std::int64_t deadline = t0 + static_cast<std::int64_t>(ms) * 1000000;
        const BusStatus s = b.wait_until(deadline);
        const std::int64_t t1 = fsmh_port::monotonic_ns();
        CHECK(s == BusStatus::timeout);
        // Never early by more than the clock's rounding; lateness only printed.
        CHECK(t1 >= deadline - 1000000);
        std::printf("socketcan: wait_until(+%d ms) returned after %.3f ms (%+.3f ms vs deadline)\n", ms,
                    static_cast<double>(t1 - t0) * 1e-6, static_cast<double>(t1 - deadline) * 1e-6);
    }
}

TEST_CASE("socketcan: wait_for_ns (relative timeout, no clock read)", "[vcan][socketcan]") {
    SocketCanBus a;
    SocketCanBus b;
    open_or_fail(a);
    open_or_fail(b);
    CHECK(b.wait_for_ns(0) == BusStatus::timeout);
    const std::int64_t t0 = fsmh_port::monotonic_ns();
    CHECK(b.wait_for_ns(10000000) == BusStatus::timeout);
    const std::int64_t t1 = fsmh_port::monotonic_ns();
    CHECK(t1 - t0 >= 9000000);
    REQUIRE(a.send(make_frame(0x42U, 1U, 1U)) == BusStatus::ok);
    CHECK(b.wait_for_ns(2000000000) == BusStatus::ok);
    fsmh_port::TimedFrame tf{};
    REQUIRE(b.try_receive(tf) == BusStatus::ok);
    CHECK(tf.frame.id == 0x42U);
    std::printf("socketcan: wait_for_ns(10 ms) returned after %.3f ms\n", static_cast<double>(t1 - t0) * 1e-6);
}

TEST_CASE("socketcan: acceptance filters; EFF, RTR and error frames never reach the caller", "[vcan][socketcan]") {
    SocketCanBus tx;
    SocketCanBus all;
    SocketCanBus some;
    open_or_fail(tx);
    open_or_fail(all);
    const SocketCanBus::Filter filters[] = {{0x100U, 0x7F0U}, {0x7FFU, 0x7FFU}};
    open_or_fail(some, filters, 2U);

    const std::uint32_t ids[] = {0x105U, 0x200U, 0x10FU, 0x0FFU, 0x110U, 0x7FFU};
    for (const std::uint32_t id : ids) {
        REQUIRE(tx.send(make_frame(id, 2U, id)) == BusStatus::ok);
    }
    fsmh_port::TimedFrame tf{};
    std::vector<std::uint32_t> got;
    while (receive_within(some, tf, 100) == BusStatus::ok) {
        got.push_back(tf.frame.id);
    }
    CHECK(got == std::vector<std::uint32_t>{0x105U, 0x10FU, 0x7FFU});  // 0x200, 0x0FF, 0x110 filtered out
    got.clear();
    while (receive_within(all, tf, 100) == BusStatus::ok) {
        got.push_back(tf.frame.id);
    }
    CHECK(got == std::vector<std::uint32_t>(std::begin(ids), std::end(ids)));

    // Frames fsmh does not use, from a plain CAN_RAW socket.
    RawSocket raw;
    REQUIRE(raw.ok());
    REQUIRE(raw.send(0x123U | CAN_EFF_FLAG, 3U));  // extended id 0x00000123
    REQUIRE(raw.send(0x124U | CAN_RTR_FLAG, 0U));  // remote frame
    REQUIRE(raw.send(0x7FFU | CAN_EFF_FLAG, 1U));  // extended id matching the 0x7FF filter's low bits
    REQUIRE(raw.send(0x321U, 1U));                 // the only one to arrive
    got.clear();
    while (receive_within(all, tf, 100) == BusStatus::ok) {
        got.push_back(tf.frame.id);
    }
    CHECK(got == std::vector<std::uint32_t>{0x321U});
    CHECK(receive_within(some, tf, 50) == BusStatus::timeout);
    CHECK(all.rejected_count() == 0U);  // dropped by the kernel filter already
}

TEST_CASE("socketcan: kernel receive timestamps are present and increasing", "[vcan][socketcan]") {
    SocketCanBus a;
    SocketCanBus b;
    open_or_fail(a);
    open_or_fail(b);
    std::vector<std::int64_t> stamps;
    const std::int64_t before = fsmh_port::realtime_ns();
    for (std::uint32_t k = 0U; k < 20U; ++k) {
        REQUIRE(a.send(make_frame(0x300U, 4U, k)) == BusStatus::ok);
        (void)fsmh_port::sleep_until_ns(fsmh_port::monotonic_ns() + 1000000);
    }
    fsmh_port::TimedFrame tf{};
    while (receive_within(b, tf, 300) == BusStatus::ok) {
        stamps.push_back(tf.rx_time_ns);
    }
    const std::int64_t after = fsmh_port::realtime_ns();
    REQUIRE(stamps.size() == 20U);
    for (std::size_t k = 0U; k < stamps.size(); ++k) {
        CHECK(stamps[k] >= before);
        CHECK(stamps[k] <= after);
        if (k > 0U) {
            CHECK(stamps[k] > stamps[k - 1U]);
        }
    }
    std::printf("socketcan: 20 frames sent 1 ms apart: kernel timestamps span %.3f ms (CLOCK_REALTIME)\n",
                static_cast<double>(stamps.back() - stamps.front()) * 1e-6);
}

TEST_CASE("socketcan: a burst of 2000 frames via send_batch arrives complete and in order", "[vcan][socketcan]") {
    SocketCanBus a;
    SocketCanBus b;
    open_or_fail(a);
    open_or_fail(b);
    constexpr std::uint32_t kBurst = 2000U;
    std::vector<fsmh_can::Frame> frames;
    for (std::uint32_t k = 0U; k < kBurst; ++k) {
        fsmh_can::Frame f = make_frame((k * 263U) & 0x7FFU, 8U, k);
        f.data[0] = static_cast<std::uint8_t>(k & 0xFFU);  // sequence number
        f.data[1] = static_cast<std::uint8_t>(k >> 8U);
        frames.push_back(f);
    }

    // Receive concurrently, so the test does not depend on the socket buffer
    // holding the whole burst (unprivileged hosts cap it at rmem_max).
    std::vector<fsmh_port::TimedFrame> rx(kBurst);
    std::atomic<std::size_t> n_rx{0U};
    std::atomic<bool> rx_error{false};
    std::atomic<std::int64_t> rx_done_ns{0};
    std::thread receiver([&] {
        const std::int64_t deadline = fsmh_port::monotonic_ns() + 15000000000;
        std::size_t n = 0U;
        // No clock read per frame: inside UML clock_gettime is a system call.
        while (n < kBurst) {
            fsmh_port::TimedFrame tf{};
            const BusStatus s = b.try_receive(tf);
            if (s == BusStatus::ok) {
                rx[n] = tf;
                ++n;
            } else if (s == BusStatus::would_block) {
                const BusStatus w = b.wait_until(deadline);
                if (w == BusStatus::timeout) {
                    break;
                }
                if (w != BusStatus::ok) {
                    rx_error = true;
                    break;
                }
            } else {
                rx_error = true;
                break;
            }
        }
        n_rx = n;
        rx_done_ns = fsmh_port::monotonic_ns();
    });

    const long long drops0 = backlog_drops();
    const std::int64_t t0 = fsmh_port::monotonic_ns();
    std::size_t sent = 0U;
    const BusStatus s = a.send_batch(frames.data(), frames.size(), sent);
    const std::int64_t t1 = fsmh_port::monotonic_ns();
    receiver.join();
    CHECK(s == BusStatus::ok);
    CHECK(sent == kBurst);
    CHECK_FALSE(rx_error.load());
    REQUIRE(n_rx.load() == kBurst);
    std::size_t mismatches = 0U;
    for (std::uint32_t k = 0U; k < kBurst; ++k) {
        if (!same(rx[k].frame, frames[k])) {
            ++mismatches;
        }
    }
    CHECK(mismatches == 0U);
    CHECK(b.kernel_drop_count() == 0U);
    const double send_s = static_cast<double>(t1 - t0) * 1e-9;
    const double all_s = static_cast<double>(rx_done_ns.load() - t0) * 1e-9;
    std::printf("socketcan: burst of %u frames: send_batch %.3f ms (%.0f frames/s, %llu sendmmsg calls, %llu "
                "retries), all received after %.3f ms (%.0f frames/s, %llu recvmmsg calls, backlog drops %lld)%s\n",
                kBurst, send_s * 1e3, kBurst / send_s, static_cast<unsigned long long>(a.tx_syscall_count()),
                static_cast<unsigned long long>(a.tx_retry_count()), all_s * 1e3, kBurst / all_s,
                static_cast<unsigned long long>(b.rx_syscall_count()), backlog_drops() - drops0,
                (std::getenv("FSMH_IN_UML") != nullptr) ? " [inside User-Mode Linux]" : "");

    // The same burst received by one thread after the send (needs a socket
    // buffer that holds it: granted to root, or with net.core.rmem_max >= 4 MiB).
    if (b.rcvbuf_bytes() >= SocketCanBus::kWantedBufferBytes) {
        const std::uint64_t calls0 = b.rx_syscall_count();
        const long long drops1 = backlog_drops();
        const std::int64_t u0 = fsmh_port::monotonic_ns();
        REQUIRE(a.send_batch(frames.data(), frames.size(), sent) == BusStatus::ok);
        const std::int64_t u1 = fsmh_port::monotonic_ns();
        std::size_t n = 0U;
        mismatches = 0U;
        fsmh_port::TimedFrame tf{};
        // vcan hands frames to the receive softirq (netif_rx): they may land
        // a little after send_batch returns, so wait rather than give up.
        const std::int64_t deadline = u1 + 5000000000;
        while (n < kBurst) {
            const BusStatus st = b.try_receive(tf);
            if (st == BusStatus::ok) {
                if (!same(tf.frame, frames[n])) {
                    ++mismatches;
                }
                ++n;
            } else if ((st != BusStatus::would_block) || (b.wait_until(deadline) != BusStatus::ok)) {
                break;
            }
        }
        const std::int64_t u2 = fsmh_port::monotonic_ns();
        CHECK(n == kBurst);
        CHECK(mismatches == 0U);
        CHECK(b.kernel_drop_count() == 0U);
        std::printf("socketcan: burst of %u frames, single thread: send_batch %.3f ms, then drain %.3f ms (%.1f us "
                    "per frame, %llu recvmmsg calls, backlog drops %lld)\n",
                    kBurst, static_cast<double>(u1 - u0) * 1e-6, static_cast<double>(u2 - u1) * 1e-6,
                    static_cast<double>(u2 - u1) * 1e-3 / kBurst,
                    static_cast<unsigned long long>(b.rx_syscall_count() - calls0), backlog_drops() - drops1);
    } else {
        std::printf("socketcan: rcvbuf %d bytes < 4 MiB: single-thread burst drain not measured\n", b.rcvbuf_bytes());
    }
}

TEST_CASE("socketcan: a short receive batch answers the next empty-ring call without a system call",
          "[vcan][socketcan]") {
    SocketCanBus a;
    SocketCanBus b;
    open_or_fail(a);
    open_or_fail(b);
    std::vector<fsmh_can::Frame> frames;
    for (std::uint32_t k = 0U; k < 3U; ++k) {
        frames.push_back(make_frame(0x120U + k, 8U, k));
    }
    std::size_t sent = 0U;
    REQUIRE(a.send_batch(frames.data(), frames.size(), sent) == BusStatus::ok);
    REQUIRE(sent == 3U);
    fsmh_port::TimedFrame tf{};
    std::size_t n = 0U;
    while ((n < 3U) && (receive_within(b, tf, 2000) == BusStatus::ok)) {
        CHECK(same(tf.frame, frames[n]));
        ++n;
    }
    REQUIRE(n == 3U);
    // Whatever batches the kernel handed over, the last one was short (3 < kRxBatch):
    const std::uint64_t calls = b.rx_syscall_count();
    CHECK(b.try_receive(tf) == BusStatus::would_block);  // no recvmmsg
    CHECK(b.rx_syscall_count() == calls);
    CHECK(b.try_receive(tf) == BusStatus::would_block);  // this one asks the kernel
    CHECK(b.rx_syscall_count() == calls + 1U);
    // A frame arriving after the drain is received by the next call.
    REQUIRE(a.send(frames[0]) == BusStatus::ok);
    REQUIRE(receive_within(b, tf, 2000) == BusStatus::ok);
    CHECK(same(tf.frame, frames[0]));
}

TEST_CASE("socketcan: send_batch stops at an invalid frame and says how many were sent", "[vcan][socketcan]") {
    SocketCanBus a;
    SocketCanBus b;
    open_or_fail(a);
    open_or_fail(b);
    std::vector<fsmh_can::Frame> frames;
    for (std::uint32_t k = 0U; k < 150U; ++k) {
        frames.push_back(make_frame(0x400U + (k % 16U), 1U, k));
    }
    frames[130].id = 0x800U;  // beyond kTxBatch (128): in the second chunk
    std::size_t sent = 0U;
    CHECK(a.send_batch(frames.data(), frames.size(), sent) == BusStatus::error);
    CHECK(sent == 130U);
    CHECK(a.last_error() == EINVAL);
    fsmh_port::TimedFrame tf{};
    std::size_t n = 0U;
    while (receive_within(b, tf, 300) == BusStatus::ok) {
        CHECK(same(tf.frame, frames[n]));
        ++n;
    }
    CHECK(n == 130U);
    CHECK(a.send_batch(frames.data(), 0U, sent) == BusStatus::ok);
    CHECK(sent == 0U);
}

TEST_CASE("socketcan: send, send_batch, try_receive and wait_until allocate nothing", "[vcan][socketcan][alloc]") {
    SocketCanBus a;
    SocketCanBus b;
    open_or_fail(a);
    open_or_fail(b);
    std::vector<fsmh_can::Frame> frames;
    for (std::uint32_t k = 0U; k < 300U; ++k) {
        frames.push_back(make_frame(k & 0x7FFU, static_cast<std::uint8_t>(k % 9U), k));
    }
    std::size_t received = 0U;
    std::size_t sent_ok = 0U;
    fsmh_alloc::clear();
    {
        fsmh_alloc::ArmedScope armed;
        for (std::size_t k = 0U; k < 50U; ++k) {
            if (a.send(frames[k]) == BusStatus::ok) {
                ++sent_ok;
            }
        }
        std::size_t sent = 0U;
        if (a.send_batch(frames.data() + 50, 250U, sent) == BusStatus::ok) {
            sent_ok += sent;
        }
        const std::int64_t deadline = fsmh_port::monotonic_ns() + 5000000000;
        fsmh_port::TimedFrame tf{};
        while ((received < 300U) && (fsmh_port::monotonic_ns() < deadline)) {
            if (b.try_receive(tf) == BusStatus::ok) {
                ++received;
            } else {
                (void)b.wait_until(deadline);
            }
        }
        (void)b.wait_until(fsmh_port::monotonic_ns() + 1000000);  // and one timeout
    }
    CHECK(fsmh_alloc::counts().total() == 0U);
    CHECK(sent_ok == 300U);
    CHECK(received == 300U);
}

TEST_CASE("environment: cost of a system call here (informational)", "[vcan][env]") {
    constexpr int kCalls = 200;
    const std::int64_t t0 = fsmh_port::monotonic_ns();
    for (int k = 0; k < kCalls; ++k) {
        (void)::syscall(SYS_getppid);
    }
    const std::int64_t t1 = fsmh_port::monotonic_ns();
    for (int k = 0; k < kCalls; ++k) {
        (void)fsmh_port::monotonic_ns();
    }
    const std::int64_t t2 = fsmh_port::monotonic_ns();
    std::printf("environment: getppid %.2f us/call, clock_gettime %.2f us/call%s\n",
                static_cast<double>(t1 - t0) * 1e-3 / kCalls, static_cast<double>(t2 - t1) * 1e-3 / kCalls,
                (std::getenv("FSMH_IN_UML") != nullptr) ? " [inside User-Mode Linux: no vDSO]" : "");
    CHECK(t2 >= t0);
}

TEST_CASE("socketcan: interface going down is reported as an error, and recovers", "[vcan][socketcan]") {
    if (std::getenv("FSMH_IN_UML") == nullptr) {
        // Only inside the throw-away User-Mode Linux guest: do not take a
        // developer's vcan0 down.
        std::printf("socketcan: interface-down case skipped (not inside User-Mode Linux)\n");
        return;
    }
    SocketCanBus a;
    SocketCanBus b;
    open_or_fail(a);
    open_or_fail(b);
    struct LinkUp {
        ~LinkUp() { (void)fsmh_port_test::run({"ip", "link", "set", "up", kIface}, 10000); }
    } restore;
    REQUIRE(fsmh_port_test::run({"ip", "link", "set", "down", kIface}, 10000).exit_code == 0);
    const BusStatus s = a.send(make_frame(0x111U, 1U, 1U));
    CHECK(s == BusStatus::error);
    std::printf("socketcan: send on a down interface: status %d, errno %d (%s)\n", static_cast<int>(s),
                a.last_error(), std::strerror(a.last_error()));
    std::size_t sent = 0U;
    const fsmh_can::Frame two[2] = {make_frame(0x112U, 1U, 2U), make_frame(0x113U, 1U, 3U)};
    CHECK(a.send_batch(two, 2U, sent) == BusStatus::error);
    CHECK(sent == 0U);
    const BusStatus w = b.wait_until(fsmh_port::monotonic_ns() + 50000000);
    fsmh_port::TimedFrame tf{};
    const BusStatus r = b.try_receive(tf);
    std::printf("socketcan: receiver after the interface went down: wait_until %d (errno %d), try_receive %d\n",
                static_cast<int>(w), b.last_error(), static_cast<int>(r));
    CHECK(w != BusStatus::ok);
    CHECK(r != BusStatus::ok);

    SocketCanBus c;
    std::string err;
    CHECK_FALSE(c.open(kIface, err));
    CHECK(err == "SocketCAN vcan0: interface is down (ip link set up vcan0) (Network is down)");

    REQUIRE(fsmh_port_test::run({"ip", "link", "set", "up", kIface}, 10000).exit_code == 0);
    REQUIRE(a.send(make_frame(0x114U, 1U, 4U)) == BusStatus::ok);
    REQUIRE(receive_within(b, tf, 2000) == BusStatus::ok);
    CHECK(tf.frame.id == 0x114U);
}
