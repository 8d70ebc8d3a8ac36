// fsmh — a classical CAN frame as every layer above the wire sees it.
#pragma once

#include <array>
#include <cstdint>

namespace fsmh_can {

constexpr std::uint8_t kMaxDlc = 8U;

/// Classical CAN data frame, 11-bit identifier (standard frame format).
struct Frame {
    std::uint32_t id;          ///< 11-bit identifier (0..0x7FF)
    std::uint8_t dlc;          ///< data length code, 0..8
    std::array<std::uint8_t, kMaxDlc> data;
    std::array<std::uint8_t, 3> reserved;  ///< zero; keeps the struct free of padding
};
static_assert(sizeof(Frame) == 16U, "Frame must have no padding");

}  // namespace fsmh_can
