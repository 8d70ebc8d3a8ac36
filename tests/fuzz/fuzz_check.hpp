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

/// What each model may answer, beyond check_command (controllers.hpp, reference_models.hpp).
/// The fuzzy models leave the rule check unevaluated; cc_driver, rss and reg157 never steer,
/// leave the fuzzy metrics unevaluated, have only the nominal/perceiving/braking phases, brake
/// at most with their own limits, and decide with one of the RuleCheck branches.
inline void check_model_command(const fsmh::Setup& setup, fsmh::Model model, const fsmh::Command& c) {
    if (c.faults != 0U) {
        return;  // the fail-safe, checked by check_command
    }
    const bool reference = (model == fsmh::Model::cc_driver) || (model == fsmh::Model::rss) ||
                           (model == fsmh::Model::reg157);
    if (!reference) {
        require(c.why.rule.branch == fsmh::Branch::not_evaluated);
        return;
    }
    const fsmh::Params& p = setup.params;
    const double ax = static_cast<double>(c.ax_mps2);
    require(c.ay_mps2 == static_cast<fsmh::real_t>(0.0));
    require((c.phase == fsmh::Phase::nominal) || (c.phase == fsmh::Phase::perceiving) ||
            (c.phase == fsmh::Phase::braking));
    const fsmh::Branch b = c.why.rule.branch;
    require((b == fsmh::Branch::no_target) || (b == fsmh::Branch::gate_ahead) || (b == fsmh::Branch::gate_lateral) ||
            (b == fsmh::Branch::safe) || (b == fsmh::Branch::unsafe));
    require(static_cast<std::uint8_t>(c.why.rule.quantity) <= static_cast<std::uint8_t>(fsmh::RuleQuantity::ttc_s));
    require((c.why.rule.large_ttc <= 1U) && (c.why.reacted <= 1U) && (c.why.overlap <= 1U));
    require((c.why.rule.large_ttc == 0U) || ((model == fsmh::Model::cc_driver) && (b == fsmh::Branch::safe)));
    require((c.why.rule.reserved0 == 0U) && (c.why.rule.reserved1 == 0U));
    require((c.why.pfs.branch == fsmh::Branch::not_evaluated) && (c.why.cfs.branch == fsmh::Branch::not_evaluated) &&
            (c.why.pfs_lc.branch == fsmh::Branch::not_evaluated) &&
            (c.why.cfs_lc.branch == fsmh::Branch::not_evaluated));
    // The phase follows the check: anything but an unsafe check is nominal with a_x = 0, and a
    // reaction (perceiving or braking) is always on an unsafe tick, with reacted set.
    if (b != fsmh::Branch::unsafe) {
        require((c.phase == fsmh::Phase::nominal) && (ax == 0.0) && (c.why.ticks_left == 0));
    } else {
        require((c.phase != fsmh::Phase::nominal) && (c.why.reacted == 1U));
    }
    // The decision agrees with the numbers the explanation gives (a NaN threshold proves nothing).
    const double value = static_cast<double>(c.why.rule.value);
    const double threshold = static_cast<double>(c.why.rule.threshold);
    const fsmh::RuleQuantity q = c.why.rule.quantity;
    if (model == fsmh::Model::rss) {
        if (b == fsmh::Branch::safe) {
            require((q == fsmh::RuleQuantity::gap_m) && (value >= threshold));
        } else if (b == fsmh::Branch::unsafe) {
            require((q == fsmh::RuleQuantity::lat_gap_m) && (value < threshold));
        } else if (b == fsmh::Branch::gate_lateral) {
            require((q == fsmh::RuleQuantity::lat_gap_m) && (value >= threshold));
        } else {
            // no target, ego ahead: nothing compared
        }
    } else {
        // cc_driver and reg157: a TTC above the threshold is safe, at or below it (NaN too) unsafe.
        if (b == fsmh::Branch::safe) {
            require((q == fsmh::RuleQuantity::ttc_s) && (value > threshold));
        } else if ((b == fsmh::Branch::unsafe) && (q == fsmh::RuleQuantity::ttc_s)) {
            require(!(value > threshold));
        } else if (b == fsmh::Branch::gate_lateral) {
            require((q == fsmh::RuleQuantity::lat_gap_m) && (value > threshold));
        } else {
            // no target, ego ahead, or the immediate rule (quantity none)
        }
    }
    std::int32_t delay = setup.reg157_delay_ticks;
    double max_decel = static_cast<double>(p.reg157_decel_mps2);
    if (model == fsmh::Model::cc_driver) {
        delay = setup.cc_delay_ticks;
        max_decel = std::fmax(static_cast<double>(p.decel_cap_mps2), static_cast<double>(p.cc_release_decel_mps2));
    } else if (model == fsmh::Model::rss) {
        delay = setup.rss_delay_ticks;
        max_decel = static_cast<double>(p.decel_cap_mps2);
    } else {
        // reg157: its deceleration, constant after the delay
    }
    require((c.why.ticks_left >= 0) && (c.why.ticks_left <= delay));
    require((c.phase != fsmh::Phase::perceiving) || (c.why.ticks_left >= 1));
    require((c.phase != fsmh::Phase::braking) || (c.why.ticks_left == 0));
    require((ax <= 0.0) && (ax >= -max_decel));
    if ((model == fsmh::Model::reg157) && (c.phase == fsmh::Phase::braking)) {
        require(ax == -static_cast<double>(p.reg157_decel_mps2));
    }
    if ((model != fsmh::Model::cc_driver) && (c.phase == fsmh::Phase::perceiving)) {
        require(ax == 0.0);  // RSS and Reg157 hold the speed during their delay
    }
    if ((model == fsmh::Model::cc_driver) && (c.phase == fsmh::Phase::perceiving)) {
        require(ax == -static_cast<double>(p.cc_release_decel_mps2));
    }
}

inline void check_same(const fsmh::Command& a, const fsmh::Command& b) {
    // Command has no padding (static_assert in types.hpp): its bytes are its value.
    require(std::memcmp(&a, &b, sizeof a) == 0);
}

}  // namespace fsmh_fuzz
