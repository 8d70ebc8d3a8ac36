// fsmh tests — in-memory loopback bus (port/include/fsmh_port/loopback_bus.hpp).
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>

#include "counting_alloc.hpp"
#include "fsmh_port/loopback_bus.hpp"

namespace {

fsmh_can::Frame make_frame(std::uint32_t id, std::uint8_t dlc, std::uint8_t seed) {
    fsmh_can::Frame f{};
    f.id = id;
    f.dlc = dlc;
    for (std::uint8_t k = 0U; k < dlc; ++k) {
        f.data[k] = static_cast<std::uint8_t>(seed + k);
    }
    return f;
}

bool same(const fsmh_can::Frame& a, const fsmh_can::Frame& b) { return std::memcmp(&a, &b, sizeof(a)) == 0; }

}  // namespace

TEST_CASE("loopback: frames arrive in order on the other endpoint", "[port][loopback]") {
    fsmh_port::LoopbackLink<16> link;
    fsmh_port::Bus& a = link.a();
    fsmh_port::Bus& b = link.b();
    for (std::uint8_t k = 0U; k < 10U; ++k) {
        REQUIRE(a.send(make_frame(0x100U + k, static_cast<std::uint8_t>(k % 9U), k)) == fsmh_port::BusStatus::ok);
    }
    // Own frames are not received.
    fsmh_port::TimedFrame tf{};
    CHECK(a.try_receive(tf) == fsmh_port::BusStatus::would_block);
    for (std::uint8_t k = 0U; k < 10U; ++k) {
        REQUIRE(b.try_receive(tf) == fsmh_port::BusStatus::ok);
        CHECK(same(tf.frame, make_frame(0x100U + k, static_cast<std::uint8_t>(k % 9U), k)));
        CHECK(tf.rx_time_ns == 0);
    }
    CHECK(b.try_receive(tf) == fsmh_port::BusStatus::would_block);
    CHECK(link.a().sent_count() == 10U);
    CHECK(link.b().received_count() == 10U);
}

TEST_CASE("loopback: both directions are independent", "[port][loopback]") {
    fsmh_port::LoopbackLink<4> link;
    REQUIRE(link.a().send(make_frame(0x001U, 1U, 0xA0U)) == fsmh_port::BusStatus::ok);
    REQUIRE(link.b().send(make_frame(0x002U, 2U, 0xB0U)) == fsmh_port::BusStatus::ok);
    REQUIRE(link.b().send(make_frame(0x003U, 3U, 0xC0U)) == fsmh_port::BusStatus::ok);
    CHECK(link.a().pending() == 2U);
    CHECK(link.b().pending() == 1U);
    fsmh_port::TimedFrame tf{};
    REQUIRE(link.a().try_receive(tf) == fsmh_port::BusStatus::ok);
    CHECK(tf.frame.id == 0x002U);
    REQUIRE(link.b().try_receive(tf) == fsmh_port::BusStatus::ok);
    CHECK(tf.frame.id == 0x001U);
    REQUIRE(link.a().try_receive(tf) == fsmh_port::BusStatus::ok);
    CHECK(tf.frame.id == 0x003U);
    CHECK(same(tf.frame, make_frame(0x003U, 3U, 0xC0U)));
}

TEST_CASE("loopback: a full ring says would_block and keeps what it has", "[port][loopback]") {
    fsmh_port::LoopbackLink<3> link;
    fsmh_port::Bus& a = link.a();
    for (std::uint8_t k = 0U; k < 3U; ++k) {
        REQUIRE(a.send(make_frame(k, 8U, k)) == fsmh_port::BusStatus::ok);
    }
    CHECK(a.send(make_frame(0x7FFU, 8U, 9U)) == fsmh_port::BusStatus::would_block);
    CHECK(link.a().full_count() == 1U);
    // The other direction is not affected by this one being full.
    CHECK(link.b().send(make_frame(0x55U, 0U, 0U)) == fsmh_port::BusStatus::ok);

    fsmh_port::TimedFrame tf{};
    REQUIRE(link.b().try_receive(tf) == fsmh_port::BusStatus::ok);
    CHECK(tf.frame.id == 0U);
    // One slot free again: the ring wraps around.
    REQUIRE(a.send(make_frame(0x3U, 8U, 3U)) == fsmh_port::BusStatus::ok);
    for (std::uint32_t want = 1U; want <= 3U; ++want) {
        REQUIRE(link.b().try_receive(tf) == fsmh_port::BusStatus::ok);
        CHECK(tf.frame.id == want);
    }
    CHECK(link.b().try_receive(tf) == fsmh_port::BusStatus::would_block);
}

TEST_CASE("loopback: send_batch queues what fits and reports it", "[port][loopback]") {
    fsmh_port::LoopbackLink<5> link;
    fsmh_can::Frame frames[8];
    for (std::uint8_t k = 0U; k < 8U; ++k) {
        frames[k] = make_frame(0x200U + k, 4U, k);
    }
    std::size_t sent = 99U;
    CHECK(link.a().send_batch(frames, 3U, sent) == fsmh_port::BusStatus::ok);
    CHECK(sent == 3U);
    CHECK(link.a().send_batch(frames + 3, 5U, sent) == fsmh_port::BusStatus::would_block);
    CHECK(sent == 2U);
    CHECK(link.a().send_batch(frames, 0U, sent) == fsmh_port::BusStatus::ok);
    CHECK(sent == 0U);
    fsmh_port::TimedFrame tf{};
    for (std::uint8_t k = 0U; k < 5U; ++k) {
        REQUIRE(link.b().try_receive(tf) == fsmh_port::BusStatus::ok);
        CHECK(same(tf.frame, frames[k]));
    }
    CHECK(link.b().try_receive(tf) == fsmh_port::BusStatus::would_block);
}

TEST_CASE("loopback: wait_until never sleeps", "[port][loopback]") {
    fsmh_port::LoopbackLink<2> link;
    // A deadline far in the future still returns at once: single-threaded use.
    CHECK(link.b().wait_until(INT64_MAX) == fsmh_port::BusStatus::timeout);
    REQUIRE(link.a().send(make_frame(0x10U, 1U, 1U)) == fsmh_port::BusStatus::ok);
    CHECK(link.b().wait_until(0) == fsmh_port::BusStatus::ok);
    CHECK(link.a().wait_until(0) == fsmh_port::BusStatus::timeout);
    CHECK(link.b().last_error() == 0);
    link.clear();
    CHECK(link.b().pending() == 0U);
}

TEST_CASE("loopback: send, receive and wait allocate nothing", "[port][loopback][alloc]") {
    fsmh_port::LoopbackLink<64> link;
    fsmh_port::Bus& a = link.a();
    fsmh_port::Bus& b = link.b();
    fsmh_can::Frame batch[16];
    for (std::uint8_t k = 0U; k < 16U; ++k) {
        batch[k] = make_frame(k, 8U, k);
    }
    std::size_t received = 0U;
    std::size_t refused = 0U;
    fsmh_alloc::clear();
    {
        fsmh_alloc::ArmedScope armed;
        fsmh_port::TimedFrame tf{};
        for (int round = 0; round < 100; ++round) {
            std::size_t sent = 0U;
            (void)a.send_batch(batch, 16U, sent);
            for (std::uint8_t k = 0U; k < 60U; ++k) {
                if (a.send(batch[k % 16U]) != fsmh_port::BusStatus::ok) {
                    ++refused;
                }
            }
            while (b.wait_until(0) == fsmh_port::BusStatus::ok) {
                if (b.try_receive(tf) == fsmh_port::BusStatus::ok) {
                    ++received;
                }
            }
            (void)b.send(batch[0]);
            (void)a.try_receive(tf);
        }
    }
    const fsmh_alloc::Counts c = fsmh_alloc::counts();
    CHECK(c.total() == 0U);
    CHECK(received == 6400U);
    CHECK(refused == 1200U);
}

TEST_CASE("loopback: usable through the Bus interface with the default send_batch semantics",
          "[port][loopback]") {
    // LoopbackLink is a drop-in Bus: a function written against Bus& works.
    fsmh_port::LoopbackLink<8> link;
    auto echo_once = [](fsmh_port::Bus& bus) {
        fsmh_port::TimedFrame tf{};
        if (bus.try_receive(tf) != fsmh_port::BusStatus::ok) {
            return false;
        }
        tf.frame.id = (tf.frame.id + 1U) & 0x7FFU;
        return bus.send(tf.frame) == fsmh_port::BusStatus::ok;
    };
    REQUIRE(link.a().send(make_frame(0x7FFU, 2U, 7U)) == fsmh_port::BusStatus::ok);
    REQUIRE(echo_once(link.b()));
    fsmh_port::TimedFrame tf{};
    REQUIRE(link.a().try_receive(tf) == fsmh_port::BusStatus::ok);
    CHECK(tf.frame.id == 0x000U);
    CHECK(tf.frame.data[1] == 8U);
}
