// fsmh fuzz targets — the invariants every step() answer must satisfy, whatever
// the input (docs/design.md: step is total and deterministic; the fail-safe of
// controllers.hpp). A violated invariant traps, which libFuzzer reports as a
// crash with the input that caused it.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "fsmh/controllers.hpp"

namespace fsmh_fuzz {

inline void require(bool ok) {
    if (!ok) {
        __builtin_trap();
    }
}

inline bool metric_ok(const fsmh::Metric& m, double lo, double hi) {
    const double v = static_cast<double>(m.value);
    return !std::isnan(v) && (v >= lo) && (v <= hi) && (static_cast<std::uint8_t>(m.branch) <= 9U);
}

/// The answer of any step(): defined, bounded, and the fail-safe exactly when a fault bit is set.
inline void check_command(const fsmh::Setup& setup, const fsmh::Command& c) {
    const double ax = static_cast<double>(c.ax_mps2);
    const double ay = static_cast<double>(c.ay_mps2);
    require(std::isfinite(ax) && std::isfinite(ay));
    require(static_cast<std::uint8_t>(c.phase) <= static_cast<std::uint8_t>(fsmh::Phase::fault));
    // Every acceleration limit of Params is at most 20 m/s^2 (params.hpp ranges); the
    // controllers never accelerate forwards.
    require((ax <= 0.0) && (ax >= -20.0) && (std::fabs(ay) <= 20.0));
    if (c.faults != 0U) {
        require(c.phase == fsmh::Phase::fault);
        require((c.faults & ~fsmh::fault::kLibMask) == 0U);
        const double decel = (setup.valid != 0U) ? static_cast<double>(setup.params.failsafe_decel_mps2)
                                                 : static_cast<double>(fsmh::kFallbackFailsafeDecel);
        require((ax == -decel) && (ay == 0.0));  // exact by contract
    } else {
        require(c.phase != fsmh::Phase::fault);
        require(metric_ok(c.why.pfs, 0.0, 1.0) && metric_ok(c.why.cfs, 0.0, 1.0));
        require(metric_ok(c.why.pfs_lc, 0.0, 1.0) && metric_ok(c.why.cfs_lc, -1.0, 1.0));
        require((c.why.escape_sign >= -1) && (c.why.escape_sign <= 1));
        require(c.why.ticks_left >= 0);
    }
}

inline void check_same(const fsmh::Command& a, const fsmh::Command& b) {
    // Command has no padding (static_assert in types.hpp): its bytes are its value.
    require(std::memcmp(&a, &b, sizeof a) == 0);
}

}  // namespace fsmh_fuzz
