// fsmh — internal helpers of the generated codec (fsmh_codec.cpp): bit
// packing (Intel byte order), round-half-away scaling with saturation, frame
// checks. Not installed, not part of the public API.
#pragma once

#include <cmath>
#include <cstdint>

#include "fsmh/scalar.hpp"
#include "fsmh_can/codec_types.hpp"
#include "fsmh_can/e2e.hpp"
#include "fsmh_can/frame.hpp"

namespace fsmh_can::detail {

using fsmh::real_t;

/// The 64 data bits of a frame being encoded, and what went wrong so far.
struct Packer {
    std::uint64_t bits;
    std::uint8_t saturated;
    std::uint8_t invalid;
};

constexpr std::uint64_t field_mask(std::uint32_t length) noexcept {
    return (length >= 64U) ? ~std::uint64_t{0U} : ((std::uint64_t{1U} << length) - 1U);
}

inline void put_raw(Packer& p, std::int64_t raw, std::uint32_t start, std::uint32_t length) noexcept {
    // Two's complement of a negative raw value: the conversion to uint64 is
    // modular (well defined), the mask keeps the field's bits.
    const std::uint64_t field = static_cast<std::uint64_t>(raw) & field_mask(length);
    p.bits |= field << start;
}

/// Clamp an integer to [lo, hi], recording saturation.
inline std::int64_t clamp_raw(Packer& p, std::int64_t raw, std::int64_t lo, std::int64_t hi) noexcept {
    if (raw < lo) {
        p.saturated = 1U;
        return lo;
    }
    if (raw > hi) {
        p.saturated = 1U;
        return hi;
    }
    return raw;
}

/// Integer signal (factor 1, offset 0).
/// The multiplexor value a frame carries (the encoder clamps it to [lo, hi] like any signal).
inline std::int64_t clamp_page(std::int64_t value, std::int64_t lo, std::int64_t hi) noexcept {
    return (value < lo) ? lo : ((value > hi) ? hi : value);
}

inline void put_int(Packer& p, std::int64_t value, std::int64_t lo, std::int64_t hi, std::uint32_t start,
                    std::uint32_t length) noexcept {
    put_raw(p, clamp_raw(p, value, lo, hi), start, length);
}

/// Round half away from zero a scaled value x (already (phys - offset)/factor)
/// and saturate it to [lo, hi]; NaN gives 0 and marks the packer invalid.
inline std::int64_t scaled_to_raw(Packer& p, real_t x, std::int64_t lo, std::int64_t hi) noexcept {
    if (std::isnan(x)) {
        p.invalid = 1U;
        return 0;
    }
    const real_t r = std::round(x);
    if (r < static_cast<real_t>(lo)) {  // includes -inf
        p.saturated = 1U;
        return lo;
    }
    if (r > static_cast<real_t>(hi)) {  // includes +inf
        p.saturated = 1U;
        return hi;
    }
    // |r| <= max(|lo|, |hi|) (+1 ulp in float): the conversion is defined; the
    // integer clamp catches a bound that was not exactly representable.
    return clamp_raw(p, static_cast<std::int64_t>(r), lo, hi);
}

/// Scaled signal whose 1/factor is the integer `divisor`: raw = round(phys * divisor).
inline void put_scaled_mul(Packer& p, real_t phys_minus_offset, real_t divisor, std::int64_t lo, std::int64_t hi,
                           std::uint32_t start, std::uint32_t length) noexcept {
    put_raw(p, scaled_to_raw(p, phys_minus_offset * divisor, lo, hi), start, length);
}

/// Scaled signal with any other factor: raw = round(phys / factor).
inline void put_scaled_div(Packer& p, real_t phys_minus_offset, real_t factor, std::int64_t lo, std::int64_t hi,
                           std::uint32_t start, std::uint32_t length) noexcept {
    put_raw(p, scaled_to_raw(p, phys_minus_offset / factor, lo, hi), start, length);
}

/// Write the frame: id, DLC 8, data bytes (Intel), counter nibble, CRC.
inline EncodeStatus finish(const Packer& p, std::uint32_t id, std::uint8_t counter, Frame& out) noexcept {
    const std::uint64_t bits = p.bits | (static_cast<std::uint64_t>(counter & 0x0FU) << 8U);
    out.id = id;
    out.dlc = 8U;
    for (std::uint32_t i = 0U; i < 8U; ++i) {
        out.data[i] = static_cast<std::uint8_t>((bits >> (8U * i)) & 0xFFU);
    }
    out.reserved[0] = 0U;
    out.reserved[1] = 0U;
    out.reserved[2] = 0U;
    out.data[0] = e2e_crc(id, &out.data[1]);
    if (p.invalid != 0U) {
        return EncodeStatus::invalid;
    }
    return (p.saturated != 0U) ? EncodeStatus::saturated : EncodeStatus::ok;
}

/// id within [base, base + slots), DLC 8, CRC: the checks of every decode().
inline DecodeStatus check_frame(const Frame& in, std::uint32_t base, std::uint32_t slots) noexcept {
    if ((in.id < base) || (in.id >= (base + slots))) {
        return DecodeStatus::wrong_id;
    }
    if (in.dlc != 8U) {
        return DecodeStatus::wrong_dlc;
    }
    if (e2e_crc(in.id, &in.data[1]) != in.data[0]) {
        return DecodeStatus::bad_crc;
    }
    return DecodeStatus::ok;
}

inline std::uint64_t load_bits(const Frame& in) noexcept {
    std::uint64_t bits = 0U;
    for (std::uint32_t i = 0U; i < 8U; ++i) {
        bits |= static_cast<std::uint64_t>(in.data[i]) << (8U * i);
    }
    return bits;
}

inline std::uint64_t get_unsigned(std::uint64_t bits, std::uint32_t start, std::uint32_t length) noexcept {
    return (bits >> start) & field_mask(length);
}

inline std::int64_t get_signed(std::uint64_t bits, std::uint32_t start, std::uint32_t length) noexcept {
    const std::uint64_t field = get_unsigned(bits, start, length);
    const std::uint64_t sign = std::uint64_t{1U} << (length - 1U);
    if ((field & sign) == 0U) {
        return static_cast<std::int64_t>(field);
    }
    // field - 2^length, computed without overflow: -(2^length - field).
    return -static_cast<std::int64_t>((field_mask(length) - field) + 1U);
}

/// raw / divisor: both exact in real_t (|raw| <= 2^24 is checked by the
/// generator for float), so the quotient is the real_t nearest the decimal.
inline real_t raw_div(std::int64_t raw, real_t divisor) noexcept {
    return static_cast<real_t>(raw) / divisor;
}

inline real_t raw_mul(std::int64_t raw, real_t factor) noexcept {
    return static_cast<real_t>(raw) * factor;
}

inline std::uint8_t counter_of(const Frame& in) noexcept {
    return static_cast<std::uint8_t>(in.data[1] & 0x0FU);
}

}  // namespace fsmh_can::detail
