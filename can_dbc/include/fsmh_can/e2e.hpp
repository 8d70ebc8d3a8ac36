// fsmh — E2E protection of every fsmh frame (see can_dbc/README.md):
//   byte 0      CRC-8 SAE J1850 (poly 0x1D, init 0xFF, final XOR 0xFF, not
//               reflected; check value 0x4B over ASCII "123456789") computed
//               over the 2-byte Data ID (the CAN id, low byte first) and data
//               bytes 1..7;
//   bits 8..11  alive counter 0..15, +1 per transmission of the message in
//               its slot, wrapping 15 -> 0.
//
// ECU-side code: no allocation, no exceptions, no OS, no state but the
// caller's CounterState.
#pragma once

#include <cstddef>
#include <cstdint>

namespace fsmh_can {

/// CRC-8 SAE J1850 over `len` bytes, final XOR 0xFF applied.
/// `init` is the start value (0xFF for a fresh computation). To continue a
/// computation over a second block, pass the previous result XOR 0xFF:
///   crc8_j1850(b, nb, crc8_j1850(a, na) ^ 0xFF) == crc8_j1850(a||b, na+nb).
std::uint8_t crc8_j1850(const std::uint8_t* data, std::size_t len, std::uint8_t init = 0xFFU) noexcept;

/// The E2E CRC of a frame: CRC-8 J1850 over {id & 0xFF, (id >> 8) & 0xFF,
/// bytes1to7[0..6]}. `bytes1to7` points at data[1] of the frame.
std::uint8_t e2e_crc(std::uint32_t id, const std::uint8_t* bytes1to7) noexcept;

/// Receive-side alive-counter state, one per message per slot. Zero-initialise
/// (CounterState{}) or reset_counter() before the first frame.
struct CounterState {
    std::uint8_t last;   ///< last accepted counter
    std::uint8_t valid;  ///< 0: no frame accepted yet
};

enum class CounterResult : std::uint8_t {
    first = 0,     ///< no previous counter: accepted
    ok = 1,        ///< delta 1: accepted
    repeated = 2,  ///< delta 0: the same frame again, reject (state unchanged)
    skipped = 3,   ///< delta 2..15: accepted, delta-1 frames were lost
};

inline void reset_counter(CounterState& state) noexcept {
    state.last = 0U;
    state.valid = 0U;
}

/// Check a received counter (its low 4 bits) against the state and update the
/// state for every accepted result (first, ok, skipped).
CounterResult check_counter(CounterState& state, std::uint8_t counter) noexcept;
/// As above; `lost` is set to the number of frames lost (delta - 1 for
/// skipped, else 0).
CounterResult check_counter(CounterState& state, std::uint8_t counter, std::uint8_t& lost) noexcept;

/// true for the results whose frame is accepted (first, ok, skipped).
constexpr bool counter_accepted(CounterResult result) noexcept {
    return result != CounterResult::repeated;
}

/// "first", "ok", "repeated", "skipped" (static strings).
const char* counter_result_name(CounterResult result) noexcept;

/// The next counter to send after `counter` (0..15, wrapping).
constexpr std::uint8_t next_counter(std::uint8_t counter) noexcept {
    return static_cast<std::uint8_t>((counter + 1U) & 0x0FU);
}

}  // namespace fsmh_can
