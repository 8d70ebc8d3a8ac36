// E2E: CRC-8 SAE J1850 (the library's table against a bit-serial LFSR written
// here) and the alive-counter check.
#include <catch2/catch.hpp>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "fsmh_can/e2e.hpp"
#include "fsmh_can/fsmh_codec.hpp"

namespace {

/// Bit-serial CRC-8, poly 0x1D, init 0xFF, final XOR 0xFF, MSB first: each
/// message bit is shifted into the register one at a time (no table).
std::uint8_t crc_bitwise(const std::vector<std::uint8_t>& bytes) {
    std::uint32_t reg = 0xFFU;
    for (const std::uint8_t byte : bytes) {
        for (int bit = 7; bit >= 0; --bit) {
            const std::uint32_t in = (static_cast<std::uint32_t>(byte) >> static_cast<std::uint32_t>(bit)) & 1U;
            const std::uint32_t top = (reg >> 7U) & 1U;
            reg = (reg << 1U) & 0xFFU;
            if ((top ^ in) != 0U) {
                reg ^= 0x1DU;
            }
        }
    }
    return static_cast<std::uint8_t>(reg ^ 0xFFU);
}

std::vector<std::uint8_t> data_id_and_payload(std::uint32_t id, const std::uint8_t* bytes1to7) {
    std::vector<std::uint8_t> v(9U, 0U);
    v[0] = static_cast<std::uint8_t>(id & 0xFFU);
    v[1] = static_cast<std::uint8_t>((id >> 8U) & 0xFFU);
    for (std::size_t i = 0U; i < 7U; ++i) {
        v[2U + i] = bytes1to7[i];
    }
    return v;
}

std::uint8_t lib_crc(const std::vector<std::uint8_t>& v) {
    return fsmh_can::crc8_j1850(v.data(), v.size());
}

}  // namespace

TEST_CASE("crc8_j1850: check value 0x4B over \"123456789\"", "[e2e]") {
    const std::vector<std::uint8_t> check{'1', '2', '3', '4', '5', '6', '7', '8', '9'};
    CHECK(lib_crc(check) == 0x4BU);
    CHECK(crc_bitwise(check) == 0x4BU);
}

TEST_CASE("crc8_j1850: AUTOSAR SAE J1850 test vectors", "[e2e]") {
    struct Vector {
        std::vector<std::uint8_t> data;
        std::uint8_t crc;
    };
    const std::vector<Vector> vectors{
        {{0x00, 0x00, 0x00, 0x00}, 0x59},
        {{0xF2, 0x01, 0x83}, 0x37},
        {{0x0F, 0xAA, 0x00, 0x55}, 0x79},
        {{0x00, 0xFF, 0x55, 0x11}, 0xB8},
        {{0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF}, 0xCB},
        {{0x92, 0x6B, 0x55}, 0x8C},
        {{0xFF, 0xFF, 0xFF, 0xFF}, 0x74},
    };
    for (const auto& v : vectors) {
        CHECK(crc_bitwise(v.data) == v.crc);
        CHECK(lib_crc(v.data) == v.crc);
    }
}

TEST_CASE("crc8_j1850: empty input, null pointer and chaining", "[e2e]") {
    CHECK(fsmh_can::crc8_j1850(nullptr, 0U) == 0x00U);  // 0xFF ^ 0xFF
    CHECK(fsmh_can::crc8_j1850(nullptr, 5U) == 0x00U);  // null is treated as empty
    const std::vector<std::uint8_t> all{'1', '2', '3', '4', '5', '6', '7', '8', '9'};
    const std::uint8_t first = fsmh_can::crc8_j1850(all.data(), 4U);
    const auto second = fsmh_can::crc8_j1850(all.data() + 4, 5U, static_cast<std::uint8_t>(first ^ 0xFFU));
    CHECK(second == 0x4BU);
}

TEST_CASE("e2e_crc: Data ID low byte first, then bytes 1..7 (known answers)", "[e2e]") {
    // Computed with the bit-serial CRC above (and an independent Python one).
    const std::uint8_t zeros[7] = {0, 0, 0, 0, 0, 0, 0};
    const std::uint8_t status[7] = {0x15, 0, 0, 0, 0, 0, 0};
    const std::uint8_t ones[7] = {0xF0, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
    const std::uint8_t seq[7] = {1, 2, 3, 4, 5, 6, 7};
    CHECK(fsmh_can::e2e_crc(0x100U, zeros) == 0x23U);
    CHECK(fsmh_can::e2e_crc(0x300U, status) == 0x10U);
    CHECK(fsmh_can::e2e_crc(0x2A0U, ones) == 0x6CU);
    CHECK(fsmh_can::e2e_crc(0x123U, seq) == 0xFEU);
    CHECK(crc_bitwise(data_id_and_payload(0x100U, zeros)) == 0x23U);
    CHECK(crc_bitwise(data_id_and_payload(0x123U, seq)) == 0xFEU);
    // The Data ID is part of the CRC: the same payload on another id differs.
    CHECK(fsmh_can::e2e_crc(0x101U, zeros) != fsmh_can::e2e_crc(0x100U, zeros));
}

TEST_CASE("e2e_crc: frames from the codec match the bit-serial CRC", "[e2e]") {
    std::mt19937 rng(20240601U);
    std::uniform_int_distribution<std::uint32_t> byte(0U, 255U);
    for (int n = 0; n < 2000; ++n) {
        std::uint8_t bytes[7];
        for (auto& b : bytes) {
            b = static_cast<std::uint8_t>(byte(rng));
        }
        const std::uint32_t id = (byte(rng) << 3U) & 0x7FFU;
        REQUIRE(fsmh_can::e2e_crc(id, bytes) == crc_bitwise(data_id_and_payload(id, bytes)));
    }
    fsmh_can::msg::Sync sync{};
    sync.Tick = 123456U;
    sync.Model = 2U;
    sync.CaseStart = 1U;
    fsmh_can::Frame f{};
    REQUIRE(fsmh_can::encode(sync, 5U, 3U, f) == fsmh_can::EncodeStatus::ok);
    CHECK(f.id == 0x103U);
    CHECK(f.data[0] == crc_bitwise(data_id_and_payload(0x103U, &f.data[1])));
    CHECK((f.data[1] & 0x0FU) == 5U);
}

TEST_CASE("check_counter: first, ok, repeated, skipped, wrap 15 -> 0", "[e2e]") {
    using fsmh_can::CounterResult;
    fsmh_can::CounterState s{};
    std::uint8_t lost = 99U;
    CHECK(fsmh_can::check_counter(s, 7U, lost) == CounterResult::first);
    CHECK(lost == 0U);
    CHECK(s.valid == 1U);
    CHECK(s.last == 7U);
    CHECK(fsmh_can::check_counter(s, 8U, lost) == CounterResult::ok);
    CHECK(lost == 0U);
    CHECK(fsmh_can::check_counter(s, 8U, lost) == CounterResult::repeated);
    CHECK(s.last == 8U);
    CHECK_FALSE(fsmh_can::counter_accepted(CounterResult::repeated));
    CHECK(fsmh_can::check_counter(s, 11U, lost) == CounterResult::skipped);
    CHECK(lost == 2U);
    CHECK(s.last == 11U);
    CHECK(fsmh_can::counter_accepted(CounterResult::skipped));

    SECTION("wrap 15 -> 0 is ok") {
        fsmh_can::CounterState w{};
        CHECK(fsmh_can::check_counter(w, 14U) == CounterResult::first);
        CHECK(fsmh_can::check_counter(w, 15U) == CounterResult::ok);
        CHECK(fsmh_can::check_counter(w, 0U) == CounterResult::ok);
        CHECK(fsmh_can::check_counter(w, 1U) == CounterResult::ok);
        CHECK(fsmh_can::check_counter(w, 1U) == CounterResult::repeated);
    }
    SECTION("skips across the wrap, and delta 15") {
        fsmh_can::CounterState w{};
        CHECK(fsmh_can::check_counter(w, 14U) == CounterResult::first);
        CHECK(fsmh_can::check_counter(w, 2U, lost) == CounterResult::skipped);
        CHECK(lost == 3U);
        CHECK(fsmh_can::check_counter(w, 1U, lost) == CounterResult::skipped);  // delta 15
        CHECK(lost == 14U);
    }
    SECTION("every delta from every previous value") {
        for (std::uint8_t prev = 0U; prev < 16U; ++prev) {
            for (std::uint8_t delta = 0U; delta < 16U; ++delta) {
                fsmh_can::CounterState w{prev, 1U};
                const auto next = static_cast<std::uint8_t>((prev + delta) & 0x0FU);
                const CounterResult r = fsmh_can::check_counter(w, next, lost);
                if (delta == 0U) {
                    CHECK(r == CounterResult::repeated);
                } else if (delta == 1U) {
                    CHECK(r == CounterResult::ok);
                } else {
                    CHECK(r == CounterResult::skipped);
                    CHECK(lost == delta - 1U);
                }
                CHECK(w.last == next);
            }
        }
    }
    SECTION("only the low 4 bits count; reset and next_counter") {
        fsmh_can::CounterState w{};
        CHECK(fsmh_can::check_counter(w, 0x13U) == CounterResult::first);
        CHECK(w.last == 3U);
        CHECK(fsmh_can::check_counter(w, 0x24U) == CounterResult::ok);
        fsmh_can::reset_counter(w);
        CHECK(fsmh_can::check_counter(w, 4U) == CounterResult::first);
        CHECK(fsmh_can::next_counter(15U) == 0U);
        CHECK(fsmh_can::next_counter(3U) == 4U);
        CHECK(std::string(fsmh_can::counter_result_name(CounterResult::skipped)) == "skipped");
    }
}
