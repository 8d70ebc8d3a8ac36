// fsmh — E2E CRC-8 SAE J1850 (table-driven) and the alive-counter check.
#include "fsmh_can/e2e.hpp"

#include <array>

namespace fsmh_can {
namespace {

constexpr std::uint8_t kPoly = 0x1DU;
constexpr std::uint8_t kXorOut = 0xFFU;

/// 256-entry table for the MSB-first CRC-8 with polynomial 0x1D, built at
/// compile time (read-only data, no dynamic initialisation).
constexpr std::array<std::uint8_t, 256> make_table() noexcept {
    std::array<std::uint8_t, 256> table{};
    for (std::uint32_t byte = 0U; byte < 256U; ++byte) {
        std::uint32_t crc = byte;
        for (std::uint32_t bit = 0U; bit < 8U; ++bit) {
            crc = ((crc & 0x80U) != 0U) ? (((crc << 1U) ^ kPoly) & 0xFFU) : ((crc << 1U) & 0xFFU);
        }
        table[byte] = static_cast<std::uint8_t>(crc);
    }
    return table;
}

constexpr std::array<std::uint8_t, 256> kTable = make_table();
static_assert(kTable[1] == kPoly, "CRC table: entry 1 is the polynomial");

}  // namespace

std::uint8_t crc8_j1850(const std::uint8_t* data, std::size_t len, std::uint8_t init) noexcept {
    std::uint8_t crc = init;
    if (data != nullptr) {
        for (std::size_t i = 0U; i < len; ++i) {
            // NOLINTNEXTLINE(cppcoreguidelines-pro-bounds-pointer-arithmetic): D-06, a caller's byte range bounded by len
            crc = kTable[static_cast<std::uint8_t>(crc ^ data[i])];
        }
    }
    return static_cast<std::uint8_t>(crc ^ kXorOut);
}

std::uint8_t e2e_crc(std::uint32_t id, const std::uint8_t* bytes1to7) noexcept {
    std::array<std::uint8_t, 9> buf{};
    buf[0] = static_cast<std::uint8_t>(id & 0xFFU);
    buf[1] = static_cast<std::uint8_t>((id >> 8U) & 0xFFU);
    for (std::size_t i = 0U; i < 7U; ++i) {
        // NOLINTNEXTLINE(cppcoreguidelines-pro-bounds-pointer-arithmetic): D-06, data[1..7] of a CAN frame (7 bytes)
        buf[2U + i] = (bytes1to7 != nullptr) ? bytes1to7[i] : std::uint8_t{0U};
    }
    return crc8_j1850(buf.data(), buf.size(), 0xFFU);
}

CounterResult check_counter(CounterState& state, std::uint8_t counter, std::uint8_t& lost) noexcept {
    const auto c = static_cast<std::uint8_t>(counter & 0x0FU);
    lost = 0U;
    if (state.valid == 0U) {
        state.last = c;
        state.valid = 1U;
        return CounterResult::first;
    }
    // Modulo-16 difference computed in unsigned arithmetic (MISRA 7.0.4: no bitwise operator on a signed operand).
    const auto delta =
        static_cast<std::uint8_t>((static_cast<std::uint32_t>(c) - static_cast<std::uint32_t>(state.last)) & 0x0FU);
    if (delta == 0U) {
        return CounterResult::repeated;
    }
    state.last = c;
    if (delta == 1U) {
        return CounterResult::ok;
    }
    lost = static_cast<std::uint8_t>(delta - 1U);
    return CounterResult::skipped;
}

CounterResult check_counter(CounterState& state, std::uint8_t counter) noexcept {
    std::uint8_t lost = 0U;
    return check_counter(state, counter, lost);
}

const char* counter_result_name(CounterResult result) noexcept {
    switch (result) {
        case CounterResult::first: return "first";
        case CounterResult::ok: return "ok";
        case CounterResult::repeated: return "repeated";
        case CounterResult::skipped: return "skipped";
    }
    return "unknown";
}


}  // namespace fsmh_can
