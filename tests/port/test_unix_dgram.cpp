// fsmh tests — AF_UNIX datagram bus (port/include/fsmh_port/unix_dgram_bus.hpp):
// frames both ways, batching into datagrams, CAN semantics of an absent or
// full receiver, malformed datagrams, deadlines, no allocation after open().
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>

#include <sys/socket.h>
#include <unistd.h>

#include "counting_alloc.hpp"
#include "fsmh_port/clock.hpp"
#include "fsmh_port/unix_dgram_bus.hpp"

namespace {

using fsmh_port::BusStatus;
using fsmh_port::UnixDgramBus;

fsmh_can::Frame make_frame(std::uint32_t id, std::uint8_t dlc, std::uint8_t seed) {
    fsmh_can::Frame f{};
    f.id = id;
    f.dlc = dlc;
    for (std::uint8_t k = 0U; k < dlc; ++k) {
        f.data[k] = static_cast<std::uint8_t>(seed + 7U * k);
    }
    return f;
}

bool same(const fsmh_can::Frame& a, const fsmh_can::Frame& b) { return std::memcmp(&a, &b, sizeof(a)) == 0; }

/// A bus name of this test process only (abstract names are host-wide).
std::string unique_name(const char* what) { return std::string("test-") + what + "-" + std::to_string(::getpid()); }

std::size_t max_dgram_qlen() {
    std::ifstream f("/proc/sys/net/unix/max_dgram_qlen");
    std::size_t n = 10U;
    f >> n;
    return n;
}

}  // namespace

TEST_CASE("unix bus: a pair carries frames both ways, in order, with receive times", "[port][unix]") {
    UnixDgramBus a;
    UnixDgramBus b;
    std::string err;
    REQUIRE(UnixDgramBus::open_pair(a, b, err));
    const std::int64_t before = fsmh_port::realtime_ns();
    const fsmh_can::Frame frames[3] = {make_frame(0x160U, 8U, 1U), make_frame(0x7FFU, 0U, 2U), make_frame(0x001U, 3U, 3U)};
    std::size_t sent = 0U;
    REQUIRE(a.send_batch(frames, 3U, sent) == BusStatus::ok);
    CHECK(sent == 3U);
    REQUIRE(b.send(make_frame(0x200U, 8U, 9U)) == BusStatus::ok);
    const std::int64_t after = fsmh_port::realtime_ns();
    CHECK(a.tx_syscall_count() == 1U);  // three frames, one datagram

    fsmh_port::TimedFrame tf{};
    for (const fsmh_can::Frame& f : frames) {
        REQUIRE(b.try_receive(tf) == BusStatus::ok);
        CHECK(same(tf.frame, f));
        CHECK(tf.rx_time_ns >= before);
        CHECK(tf.rx_time_ns <= after);
    }
    CHECK(b.try_receive(tf) == BusStatus::would_block);
    REQUIRE(a.try_receive(tf) == BusStatus::ok);
    CHECK(same(tf.frame, make_frame(0x200U, 8U, 9U)));
    CHECK(a.try_receive(tf) == BusStatus::would_block);  // own frames are not received
}

TEST_CASE("unix bus: a large batch is ceil(n / 64) datagrams and arrives whole", "[port][unix]") {
    UnixDgramBus a;
    UnixDgramBus b;
    std::string err;
    REQUIRE(UnixDgramBus::open_pair(a, b, err));
    fsmh_can::Frame frames[200];
    for (std::size_t k = 0U; k < 200U; ++k) {
        frames[k] = make_frame(static_cast<std::uint32_t>(0x100U + k), static_cast<std::uint8_t>(k % 9U),
                               static_cast<std::uint8_t>(k));
    }
    std::size_t sent = 0U;
    REQUIRE(a.send_batch(frames, 200U, sent) == BusStatus::ok);
    CHECK(sent == 200U);
    CHECK(a.tx_syscall_count() == 4U);  // 64 + 64 + 64 + 8
    fsmh_port::TimedFrame tf{};
    for (std::size_t k = 0U; k < 200U; ++k) {
        REQUIRE(b.try_receive(tf) == BusStatus::ok);
        CHECK(same(tf.frame, frames[k]));
    }
    CHECK(b.try_receive(tf) == BusStatus::would_block);
    CHECK(b.rx_syscall_count() == 2U);  // one recvmmsg took all 4 datagrams, one found nothing
}

TEST_CASE("unix bus: bytes past the DLC and the reserved bytes are not carried", "[port][unix]") {
    UnixDgramBus a;
    UnixDgramBus b;
    std::string err;
    REQUIRE(UnixDgramBus::open_pair(a, b, err));
    fsmh_can::Frame f = make_frame(0x123U, 2U, 0x10U);
    f.data[5] = 0xEEU;
    f.reserved[1] = 0x55U;
    REQUIRE(a.send(f) == BusStatus::ok);
    fsmh_port::TimedFrame tf{};
    REQUIRE(b.try_receive(tf) == BusStatus::ok);
    CHECK(same(tf.frame, make_frame(0x123U, 2U, 0x10U)));
}

TEST_CASE("unix bus: invalid frames are refused with EINVAL after the valid ones", "[port][unix]") {
    UnixDgramBus a;
    UnixDgramBus b;
    std::string err;
    REQUIRE(UnixDgramBus::open_pair(a, b, err));
    const fsmh_can::Frame frames[3] = {make_frame(0x100U, 8U, 1U), make_frame(0x800U, 8U, 2U), make_frame(0x101U, 8U, 3U)};
    std::size_t sent = 99U;
    CHECK(a.send_batch(frames, 3U, sent) == BusStatus::error);
    CHECK(sent == 1U);
    CHECK(a.last_error() == EINVAL);
    fsmh_can::Frame long_frame = make_frame(0x100U, 8U, 1U);
    long_frame.dlc = 9U;
    CHECK(a.send(long_frame) == BusStatus::error);
    fsmh_port::TimedFrame tf{};
    REQUIRE(b.try_receive(tf) == BusStatus::ok);
    CHECK(tf.frame.id == 0x100U);
    CHECK(b.try_receive(tf) == BusStatus::would_block);
}

TEST_CASE("unix bus: malformed datagrams and frames are dropped and counted", "[port][unix]") {
    UnixDgramBus a;
    UnixDgramBus b;
    std::string err;
    REQUIRE(UnixDgramBus::open_pair(a, b, err));
    // Written behind the bus's back on a's socket: 15 bytes (not whole frames),
    // then two frames of which the first has id 0x800 and the second is good.
    const unsigned char junk[15] = {1, 2, 3};
    REQUIRE(::send(a.fd(), junk, sizeof junk, 0) == static_cast<ssize_t>(sizeof junk));
    fsmh_can::Frame two[2] = {make_frame(0x100U, 8U, 1U), make_frame(0x101U, 8U, 2U)};
    two[0].id = 0x800U;
    REQUIRE(::send(a.fd(), two, sizeof two, 0) == static_cast<ssize_t>(sizeof two));
    fsmh_port::TimedFrame tf{};
    REQUIRE(b.try_receive(tf) == BusStatus::ok);
    CHECK(same(tf.frame, make_frame(0x101U, 8U, 2U)));
    CHECK(b.try_receive(tf) == BusStatus::would_block);
    CHECK(b.rejected_count() == 2U);  // the 15-byte datagram, the id-0x800 frame
}

TEST_CASE("unix bus: frames to an absent end are lost and counted, the send succeeds", "[port][unix]") {
    const std::string name = unique_name("absent");
    UnixDgramBus ecu;
    std::string err;
    REQUIRE(ecu.open(name.c_str(), UnixDgramBus::End::ecu, err));
    const fsmh_can::Frame frames[2] = {make_frame(0x300U, 8U, 1U), make_frame(0x200U, 8U, 2U)};
    std::size_t sent = 0U;
    CHECK(ecu.send_batch(frames, 2U, sent) == BusStatus::ok);
    CHECK(sent == 2U);
    CHECK(ecu.no_peer_drop_count() == 2U);
    CHECK(ecu.peer_full_drop_count() == 0U);

    // Once the sim end is there, frames arrive; when it has gone, they are lost again.
    {
        UnixDgramBus sim;
        REQUIRE(sim.open(name.c_str(), UnixDgramBus::End::sim, err));
        REQUIRE(ecu.send(frames[0]) == BusStatus::ok);
        REQUIRE(sim.send(frames[1]) == BusStatus::ok);
        fsmh_port::TimedFrame tf{};
        REQUIRE(sim.try_receive(tf) == BusStatus::ok);
        CHECK(same(tf.frame, frames[0]));
        REQUIRE(ecu.try_receive(tf) == BusStatus::ok);
        CHECK(same(tf.frame, frames[1]));
    }
    CHECK(ecu.send(frames[0]) == BusStatus::ok);
    CHECK(ecu.no_peer_drop_count() == 3U);
}

TEST_CASE("unix bus: a receiver that does not read loses what its queue cannot hold", "[port][unix]") {
    // Named ends (as fsmh-ecu and fsmh-stimulus use them): the kernel queues at
    // most net.unix.max_dgram_qlen (+1) datagrams for a receiver whose peer is
    // not the sender. (A socketpair's ends are each other's peers: there only
    // the sender's socket buffer limits the queue.)
    const std::string name = unique_name("full");
    UnixDgramBus a;
    UnixDgramBus b;
    std::string err;
    REQUIRE(a.open(name.c_str(), UnixDgramBus::End::ecu, err));
    REQUIRE(b.open(name.c_str(), UnixDgramBus::End::sim, err));
    const std::size_t qlen = max_dgram_qlen();
    const std::size_t n = qlen + 8U;
    for (std::size_t k = 0U; k < n; ++k) {
        REQUIRE(a.send(make_frame(0x100U, 8U, static_cast<std::uint8_t>(k))) == BusStatus::ok);
    }
    fsmh_port::TimedFrame tf{};
    std::size_t received = 0U;
    while (b.try_receive(tf) == BusStatus::ok) {
        CHECK(tf.frame.data[0] == static_cast<std::uint8_t>(received));  // the first ones, in order
        ++received;
    }
    INFO("max_dgram_qlen " << qlen << ", received " << received);
    CHECK(received >= qlen);
    CHECK(received < n);
    CHECK(received + a.peer_full_drop_count() == n);
}

TEST_CASE("unix bus: names are checked, an end is bound once", "[port][unix]") {
    UnixDgramBus bus;
    std::string err;
    CHECK_FALSE(bus.open("", UnixDgramBus::End::ecu, err));
    CHECK(err.find("the name must be") != std::string::npos);
    CHECK_FALSE(bus.open("has/slash", UnixDgramBus::End::ecu, err));
    CHECK_FALSE(bus.open(std::string(UnixDgramBus::kNameMax + 1U, 'x').c_str(), UnixDgramBus::End::ecu, err));
    CHECK_FALSE(bus.is_open());
    const std::string name = unique_name("twice");
    REQUIRE(bus.open(name.c_str(), UnixDgramBus::End::ecu, err));
    UnixDgramBus again;
    CHECK_FALSE(again.open(name.c_str(), UnixDgramBus::End::ecu, err));
    CHECK(err == "unix:" + name + ": the ecu end cannot be bound: it is already in use (Address already in use)");
    CHECK(again.last_error() == EADDRINUSE);
    CHECK(again.open(name.c_str(), UnixDgramBus::End::sim, err));  // the other end is free
}

TEST_CASE("unix bus: wait_until returns at a frame or at the deadline, never before it", "[port][unix]") {
    UnixDgramBus a;
    UnixDgramBus b;
    std::string err;
    REQUIRE(UnixDgramBus::open_pair(a, b, err));
    const std::int64_t deadline = fsmh_port::monotonic_ns() + 20000000;  // 20 ms
    CHECK(b.wait_until(deadline) == BusStatus::timeout);
    CHECK(fsmh_port::monotonic_ns() >= deadline);
    CHECK(b.wait_until(0) == BusStatus::timeout);  // a past deadline: at once
    REQUIRE(a.send(make_frame(0x100U, 8U, 1U)) == BusStatus::ok);
    CHECK(b.wait_until(fsmh_port::monotonic_ns() + 1000000000) == BusStatus::ok);
    fsmh_port::TimedFrame tf{};
    REQUIRE(b.try_receive(tf) == BusStatus::ok);
    CHECK(b.wait_until(0) == BusStatus::timeout);
    UnixDgramBus closed;
    CHECK(closed.wait_until(0) == BusStatus::error);
    CHECK(closed.last_error() == EBADF);
    CHECK(closed.send(make_frame(0x100U, 8U, 1U)) == BusStatus::error);
    CHECK(closed.try_receive(tf) == BusStatus::error);
}

TEST_CASE("unix bus: send, receive and wait allocate nothing after open", "[port][unix][alloc]") {
    UnixDgramBus a;
    UnixDgramBus b;
    std::string err;
    REQUIRE(UnixDgramBus::open_pair(a, b, err));
    fsmh_can::Frame frames[70];
    for (std::size_t k = 0U; k < 70U; ++k) {
        frames[k] = make_frame(static_cast<std::uint32_t>(0x100U + k), 8U, static_cast<std::uint8_t>(k));
    }
    std::size_t received = 0U;
    std::size_t sent = 0U;
    bool ok = true;
    fsmh_alloc::clear();
    {
        fsmh_alloc::ArmedScope armed;
        for (int round = 0; round < 50; ++round) {
            ok = ok && (a.send_batch(frames, 70U, sent) == BusStatus::ok) && (sent == 70U);
            ok = ok && (b.wait_until(fsmh_port::monotonic_ns() + 1000000000) == BusStatus::ok);
            fsmh_port::TimedFrame tf{};
            while (b.try_receive(tf) == BusStatus::ok) {
                ++received;
            }
            ok = ok && (b.send(frames[0]) == BusStatus::ok) && (a.try_receive(tf) == BusStatus::ok);
        }
    }
    CHECK(ok);
    CHECK(received == 50U * 70U);
    CHECK(fsmh_alloc::counts().total() == 0U);
}
