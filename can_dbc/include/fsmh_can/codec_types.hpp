// fsmh — types shared by the generated codec (fsmh_can/fsmh_codec.hpp) and
// its users: encode/decode statuses, the wire fault bits, and the shape of the
// read-only signal/message metadata tables that the generator emits.
//
// ECU-side code: nothing here allocates, throws or touches the OS.
#pragma once

#include <cstdint>

namespace fsmh_can {

/// Number of bench slots of a multiplexed message (slot k uses id = base + k).
constexpr std::uint8_t kMaxSlots = 16U;

/// Result of encode(). Severity grows with the value; a frame is written for
/// ok, saturated and invalid, never for bad_slot.
enum class EncodeStatus : std::uint8_t {
    ok = 0,         ///< every signal within its raw range
    saturated = 1,  ///< at least one signal was clamped to its raw range (frame written)
    invalid = 2,    ///< at least one signal was NaN and was sent as raw 0 (frame written)
    bad_slot = 3,   ///< slot >= the message's slot count: `out` untouched, nothing to send
};

/// Result of decode(). The message, counter and slot outputs are written only for ok.
enum class DecodeStatus : std::uint8_t {
    ok = 0,
    wrong_id = 1,   ///< id is not base..base+slots-1 of this message
    wrong_dlc = 2,  ///< DLC != 8
    bad_crc = 3,    ///< CRC byte does not match Data ID + bytes 1..7
    bad_mux = 4,    ///< multiplexed message: the multiplexor (M) is outside its DBC [min|max]
};

/// "ok", "saturated", ... (static strings).
const char* encode_status_name(EncodeStatus status) noexcept;
const char* decode_status_name(DecodeStatus status) noexcept;

/// The worse of two encode statuses (bad_slot > invalid > saturated > ok).
constexpr EncodeStatus worst(EncodeStatus a, EncodeStatus b) noexcept {
    return (static_cast<std::uint8_t>(a) < static_cast<std::uint8_t>(b)) ? b : a;
}

/// Fault bits on the wire (FSMH_Command.Faults, 12 bits). The low byte is the
/// library's fsmh::fault::k* bits; bits 8..11 are set by the ECU port for wire
/// faults. FSMH_EcuStatus.WireFaults carries (faults >> 8) & 0x0F, ORed over the
/// interval since the previous status frame.
namespace wire_fault {
constexpr std::uint16_t kTimeout = 0x0100U;  ///< a perception message stopped arriving (stale)
constexpr std::uint16_t kCrc = 0x0200U;      ///< a frame was rejected for its CRC
constexpr std::uint16_t kCounter = 0x0400U;  ///< alive counter repeated (frame rejected) or skipped (frames lost)
constexpr std::uint16_t kDlc = 0x0800U;      ///< a frame was rejected for its DLC
constexpr std::uint16_t kMask = 0x0F00U;     ///< all wire fault bits
constexpr std::uint16_t kOnWire = 0x0FFFU;   ///< bits that FSMH_Command.Faults can carry
}  // namespace wire_fault

/// What a signal is, as the generator classified it from the DBC.
enum class SignalKind : std::uint8_t {
    crc = 0,      ///< <Msg>_CRC, byte 0 (E2E)
    counter = 1,  ///< <Msg>_Counter, bits 8..11 (E2E)
    scaled = 2,   ///< factor != 1 or offset != 0: fsmh::real_t field
    integer = 3,  ///< factor 1, offset 0, no value table: fixed-width integer field
    enumeration = 4,  ///< factor 1, offset 0, with a VAL_ table: fixed-width integer field
};

/// SignalInfo::mux of a signal present in every frame of its message (plain signals, also in a
/// multiplexed message), and of the multiplexor (`M`) itself; any other value N >= 0: an `mN`
/// signal, on the wire only when the multiplexor is N.
constexpr std::int32_t kMuxAlways = -1;
constexpr std::int32_t kMuxSelector = -2;

/// One signal of the DBC (generated table fsmh_can::kSignals).
struct SignalInfo {
    std::uint8_t message;      ///< index into kMessages
    const char* name;          ///< DBC signal name
    std::uint8_t start_bit;    ///< Intel (little-endian) start bit, 0..63
    std::uint8_t length;       ///< bits
    std::uint8_t is_signed;    ///< 1: two's complement
    SignalKind kind;
    double factor;             ///< as written in the DBC
    double offset;
    double min;                ///< physical [min|max] of the DBC
    double max;
    std::int64_t raw_min;      ///< raw saturation range = [min|max] in raw units
    std::int64_t raw_max;
    std::int64_t divisor;      ///< 1/factor when that is an integer (exact decoding), else 0
    const char* unit;
    const char* comment;
    std::int32_t mux;          ///< kMuxAlways, kMuxSelector (the `M` signal) or N of an `mN` signal
};

/// One message of the DBC (generated table fsmh_can::kMessages).
struct MessageInfo {
    const char* name;          ///< DBC message name
    std::uint32_t base_id;     ///< slot-0 id
    std::uint8_t dlc;
    std::uint8_t slots;        ///< 16 for bench-multiplexed messages, 1 for FSMH_EcuStatus
    std::uint16_t cycle_ms;    ///< GenMsgCycleTime
    std::uint8_t on_change;    ///< 1: GenMsgSendType CyclicAndSpontaneous
    std::uint8_t from_sim;     ///< 1: sent by SIM, 0: sent by FSMH_ECU
    std::uint8_t first_signal; ///< index into kSignals
    std::uint8_t signal_count; ///< including the CRC and counter signals
    const char* comment;
};

}  // namespace fsmh_can
