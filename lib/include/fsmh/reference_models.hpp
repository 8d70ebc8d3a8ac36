// fsmh — the regulation's other reference models, as the public JRC reference
// implements them (docs/models.md "The regulation's other reference models"):
//
//   cc_driver  UN R157 Annex 3 competent and careful human driver
//   rss        Responsibility-Sensitive Safety, longitudinal safe distance (+ lateral part)
//   reg157     the ALKS minimum performance behaviour of UN R157 5.2.5.2
//
// Same shape and guarantees as the fuzzy models (controllers.hpp): reset/step,
// caller-owned State, noexcept, no heap, no statics; the same input check and
// fail-safe. Each model's check gives "safe" or "unsafe" this tick (RuleCheck in
// the explanation says what it compared); the delay counts unsafe ticks only,
// as the reference counts its reaction-time counters (tau_counting: the JRC
// float counting gives 8 ticks for 0.75 s and 4 for 0.35 s at 10 Hz).
//
// Commands (a_x only; these models never steer):
//   cc_driver  in its delay: -cc_release_decel (pedal released); then the
//              deceleration rises by decel_rise_limit*dt per unsafe tick, from the
//              release deceleration, up to decel_cap.
//   rss        in its delay: 0; then the same rise from 0 up to decel_cap.
//   reg157     in its delay: 0; then -reg157_decel at once.
// A safe tick after a reaction commands 0 with phase nominal; a host that, like
// the reference, holds the speed once the ego has reacted, keeps it.
#pragma once

#include <array>

#include "fsmh/params.hpp"
#include "fsmh/types.hpp"

namespace fsmh {

/// CC driver's check (RiskRule::cut_in, the reference's cut-in check): safe when
/// the ego is ahead of the target; safe when the lateral gap is positive (the
/// target has not yet reached the ego's path); safe with large_ttc when
/// |gap/du| > cc_critical_ttc_s; otherwise unsafe. RiskRule::immediate: any
/// reported target is unsafe.
RuleCheck cc_driver_check(const Params& p, const Perception& in) noexcept;

/// RSS longitudinal safe distance [Shalev-Shwartz et al. 2017, Def. 1]:
/// v rho + a_acc rho^2/2 + (v + rho a_acc)^2/(2 b_min) - v_o^2/(2 b_max,o).
real_t rss_longitudinal_safe_distance_m(const Params& p, real_t ego_speed_mps, real_t other_speed_mps) noexcept;
/// RSS lateral safe distance as the reference arranges it, for the other
/// vehicle's lateral speed v_lat (magnitude): mu + |(2 v_lat + a_lat rho) rho/2| + (v_lat + a_lat rho)^2/(2 a_lat).
real_t rss_lateral_safe_distance_m(const Params& p, real_t other_lat_speed_mps) noexcept;
/// RSS check: safe when the ego is ahead, or the gap is not below the
/// longitudinal safe distance, or the lateral gap is not below the lateral one.
/// A longitudinal safe distance that is not a number (inf - inf with extreme
/// braking limits) does not make the gap safe: the lateral test decides.
RuleCheck rss_check(const Params& p, const Perception& in) noexcept;

/// Reg157's check (RiskRule::cut_in): safe when the ego is ahead; safe when the
/// lateral gap exceeds reg157_lat_safe_dist_m; safe when
/// |gap/du| > du/(2 reg157_decel) + reg157_reaction_time + reg157_ttc_margin;
/// otherwise unsafe. RiskRule::immediate: any reported target is unsafe.
RuleCheck reg157_check(const Params& p, const Perception& in) noexcept;

namespace cc_driver {
struct State {
    real_t decel_mps2;           ///< current deceleration (release deceleration during the delay)
    std::int32_t unsafe_ticks;   ///< unsafe ticks counted, saturating at the delay
    std::uint8_t reacted;
    std::array<std::uint8_t, 3> reserved;
};
void reset(State& state) noexcept;
Command step(const Setup& setup, const Perception& in, State& state) noexcept;
}  // namespace cc_driver

namespace rss {
struct State {
    real_t decel_mps2;
    std::int32_t unsafe_ticks;
    std::uint8_t reacted;
    std::array<std::uint8_t, 3> reserved;
};
void reset(State& state) noexcept;
Command step(const Setup& setup, const Perception& in, State& state) noexcept;
}  // namespace rss

namespace reg157 {
struct State {
    std::int32_t unsafe_ticks;
    std::uint8_t reacted;
    std::array<std::uint8_t, 3> reserved;
};
void reset(State& state) noexcept;
Command step(const Setup& setup, const Perception& in, State& state) noexcept;
}  // namespace reg157

}  // namespace fsmh
