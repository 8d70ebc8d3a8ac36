// fsmh — test-side description of every generated message: one accessor per
// payload signal (written by hand from the DBC, so the tests notice when the
// generated structs and this list disagree), plus small helpers shared by the
// Catch2 tests and fsmh-can-selftest. Host test code: allocation is fine here.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "fsmh_can/fsmh_codec.hpp"

namespace fsmh_can_test {

using fsmh::real_t;
namespace msg = fsmh_can::msg;

template <class M>
struct Field {
    const char* name;
    void (*set)(M&, double);
    double (*get)(const M&);
    bool is_real;     ///< fsmh::real_t field (else an integer type)
    double type_min;  ///< range of the C++ field type
    double type_max;
};

#define FSMH_FIELD(M, F)                                                                            \
    Field<M> {                                                                                      \
        #F, [](M& m, double v) { m.F = static_cast<decltype(M::F)>(v); },                           \
            [](const M& m) { return static_cast<double>(m.F); },                                    \
            std::is_floating_point<decltype(M::F)>::value,                                          \
            static_cast<double>(std::numeric_limits<decltype(M::F)>::lowest()),                     \
            static_cast<double>(std::numeric_limits<decltype(M::F)>::max())                         \
    }

template <class M>
std::vector<Field<M>> fields();

template <>
inline std::vector<Field<msg::Sync>> fields<msg::Sync>() {
    using M = msg::Sync;
    return {FSMH_FIELD(M, Tick), FSMH_FIELD(M, Model), FSMH_FIELD(M, CaseStart), FSMH_FIELD(M, ObjectCount)};
}
template <>
inline std::vector<Field<msg::EgoLong>> fields<msg::EgoLong>() {
    using M = msg::EgoLong;
    return {FSMH_FIELD(M, EgoSpeed), FSMH_FIELD(M, EgoAccel)};
}
template <>
inline std::vector<Field<msg::EgoLat>> fields<msg::EgoLat>() {
    using M = msg::EgoLat;
    return {FSMH_FIELD(M, EgoLatPos), FSMH_FIELD(M, EgoLatSpeed), FSMH_FIELD(M, LeftLaneFree),
            FSMH_FIELD(M, RightLaneFree)};
}
template <>
inline std::vector<Field<msg::ObjectPos>> fields<msg::ObjectPos>() {
    using M = msg::ObjectPos;
    return {FSMH_FIELD(M, ObjIndex), FSMH_FIELD(M, ObjRelX), FSMH_FIELD(M, ObjRelY), FSMH_FIELD(M, ObjValid)};
}
template <>
inline std::vector<Field<msg::ObjectMotion>> fields<msg::ObjectMotion>() {
    using M = msg::ObjectMotion;
    return {FSMH_FIELD(M, ObjIndex), FSMH_FIELD(M, ObjSpeed), FSMH_FIELD(M, ObjLatSpeed)};
}
template <>
inline std::vector<Field<msg::ObjectSize>> fields<msg::ObjectSize>() {
    using M = msg::ObjectSize;
    return {FSMH_FIELD(M, ObjIndex), FSMH_FIELD(M, ObjLength), FSMH_FIELD(M, ObjWidth)};
}
template <>
inline std::vector<Field<msg::Command>> fields<msg::Command>() {
    using M = msg::Command;
    return {FSMH_FIELD(M, Ax), FSMH_FIELD(M, Ay), FSMH_FIELD(M, Phase), FSMH_FIELD(M, Faults),
            FSMH_FIELD(M, TickEcho)};
}
#define FSMH_EXPLAIN_FIELDS(T)                                                                       \
    template <>                                                                                      \
    inline std::vector<Field<msg::T>> fields<msg::T>() {                                             \
        using M = msg::T;                                                                            \
        return {FSMH_FIELD(M, Value), FSMH_FIELD(M, SafeDist), FSMH_FIELD(M, UnsafeDist),            \
                FSMH_FIELD(M, Branch)};                                                              \
    }
FSMH_EXPLAIN_FIELDS(ExplainPfs)
FSMH_EXPLAIN_FIELDS(ExplainCfs)
FSMH_EXPLAIN_FIELDS(ExplainPfsLc)
FSMH_EXPLAIN_FIELDS(ExplainCfsLc)
#undef FSMH_EXPLAIN_FIELDS
template <>
inline std::vector<Field<msg::ExplainLat>> fields<msg::ExplainLat>() {
    using M = msg::ExplainLat;
    return {FSMH_FIELD(M, LatRemaining), FSMH_FIELD(M, BrakeDemand), FSMH_FIELD(M, TicksLeft),
            FSMH_FIELD(M, EscapeSign), FSMH_FIELD(M, EscapeBlocked), FSMH_FIELD(M, Reacted)};
}
template <>
inline std::vector<Field<msg::ExplainRule>> fields<msg::ExplainRule>() {
    using M = msg::ExplainRule;
    return {FSMH_FIELD(M, Value),    FSMH_FIELD(M, Threshold), FSMH_FIELD(M, Quantity),
            FSMH_FIELD(M, Branch),   FSMH_FIELD(M, LargeTtc),  FSMH_FIELD(M, RuleObject)};
}
template <>
inline std::vector<Field<msg::EcuStatus>> fields<msg::EcuStatus>() {
    using M = msg::EcuStatus;
    return {FSMH_FIELD(M, EcuState),    FSMH_FIELD(M, Mode),          FSMH_FIELD(M, WireFaults),
            FSMH_FIELD(M, RxCrcErrors), FSMH_FIELD(M, RxCounterErrors), FSMH_FIELD(M, RxDlcErrors),
            FSMH_FIELD(M, RxTimeouts),  FSMH_FIELD(M, Overruns),      FSMH_FIELD(M, RxUnknownIds),
            FSMH_FIELD(M, RxWrongDirection)};
}

/// The metadata row of signal `name` of message M (nullptr if absent).
template <class M>
const fsmh_can::SignalInfo* signal_info(const char* name) {
    const fsmh_can::MessageInfo& mi = fsmh_can::kMessages[M::kIndex];
    for (std::uint32_t i = mi.first_signal; i < static_cast<std::uint32_t>(mi.first_signal + mi.signal_count);
         ++i) {
        if (std::strcmp(fsmh_can::kSignals[i].name, name) == 0) {
            return &fsmh_can::kSignals[i];
        }
    }
    return nullptr;
}

/// Physical value of a raw value as the decoder must produce it: the real_t
/// nearest the exact decimal raw * factor (parsed from its decimal string;
/// independent of the codec's arithmetic). Factor 1 signals: the raw value.
inline real_t exact_phys(const fsmh_can::SignalInfo& s, std::int64_t raw) {
    if (s.divisor <= 1) {
        return static_cast<real_t>(static_cast<double>(raw) * s.factor + s.offset);
    }
    // 10^k divisible by the divisor: raw / N = raw * (10^k / N) / 10^k, a finite decimal.
    std::int64_t pow10 = 1;
    int k = 0;
    while ((pow10 % s.divisor) != 0) {
        pow10 *= 10;
        ++k;
    }
    const std::int64_t scaled = raw * (pow10 / s.divisor);
    const std::int64_t mag = (scaled < 0) ? -scaled : scaled;
    std::string digits = std::to_string(mag);
    while (static_cast<int>(digits.size()) <= k) {
        digits.insert(digits.begin(), '0');
    }
    std::string text = (scaled < 0) ? "-" : "";
    text += digits.substr(0, digits.size() - static_cast<std::size_t>(k));
    text += ".";
    text += digits.substr(digits.size() - static_cast<std::size_t>(k));
#if defined(FSMH_SCALAR_FLOAT)
    return std::strtof(text.c_str(), nullptr);
#else
    return std::strtod(text.c_str(), nullptr);
#endif
}

/// Bit-by-bit Intel extraction of a raw field from a frame (independent of the
/// codec's 64-bit shifting). Signed fields are sign-extended.
inline std::int64_t extract_raw(const fsmh_can::Frame& f, std::uint32_t start, std::uint32_t length, bool is_signed) {
    std::uint64_t v = 0U;
    for (std::uint32_t i = 0U; i < length; ++i) {
        const std::uint32_t bit = start + i;
        const std::uint32_t bitval = (static_cast<std::uint32_t>(f.data[bit / 8U]) >> (bit % 8U)) & 1U;
        v |= static_cast<std::uint64_t>(bitval) << i;
    }
    if (is_signed && ((v >> (length - 1U)) & 1U) != 0U) {
        return static_cast<std::int64_t>(v) - (std::int64_t{1} << length);
    }
    return static_cast<std::int64_t>(v);
}

/// Bit-by-bit Intel insertion (test side), for hand-built frames.
inline void insert_raw(fsmh_can::Frame& f, std::uint32_t start, std::uint32_t length, std::int64_t raw) {
    const std::uint64_t v = static_cast<std::uint64_t>(raw);
    for (std::uint32_t i = 0U; i < length; ++i) {
        const std::uint32_t bit = start + i;
        const auto mask = static_cast<std::uint8_t>(1U << (bit % 8U));
        if (((v >> i) & 1U) != 0U) {
            f.data[bit / 8U] = static_cast<std::uint8_t>(f.data[bit / 8U] | mask);
        } else {
            f.data[bit / 8U] = static_cast<std::uint8_t>(f.data[bit / 8U] & static_cast<std::uint8_t>(~mask));
        }
    }
}

/// a == b without -Wfloat-equal noise (false for NaN).
inline bool exactly(double a, double b) { return !(a < b) && !(b < a) && !std::isnan(a) && !std::isnan(b); }

/// Allowed |decoded - encoded| for a scaled signal: half a step, plus the
/// representation error of the scalar type at |v|.
inline double tolerance(const fsmh_can::SignalInfo& s, double v) {
    const double eps = static_cast<double>(std::numeric_limits<real_t>::epsilon());
    return 0.5 * s.factor * (1.0 + 1e-9) + 4.0 * eps * std::fabs(v);
}

}  // namespace fsmh_can_test
