// fsmh — the three reference controllers, one shape each:
//   reset(State&)                                   initial state
//   step(const Setup&, const Perception&, State&)   -> Command, noexcept, total
//
// State is caller-owned (no statics, no globals): any number of instances can
// run side by side. Timers are integer ticks (Setup converts delays once).
//
// Fail-safe (any fault bit set: Setup invalid, or an input outside the
// documented range, NaN or inf): a_x = -failsafe_decel_mps2 (4 m/s^2 by
// default; kFallbackFailsafeDecel when the Setup itself is invalid), a_y = 0,
// phase = fault. State is left unchanged by a faulted tick, so timers neither
// advance nor reset while the input is bad.
#pragma once

#include <array>

#include "fsmh/metrics.hpp"
#include "fsmh/params.hpp"
#include "fsmh/reference_models.hpp"
#include "fsmh/types.hpp"

namespace fsmh {

constexpr real_t kFallbackFailsafeDecel = R(4.0);

/// FSM, braking [paper eq. 1-3, JRC reaction]. Counts tau only on unsafe
/// ticks (JRC); after it, b = CFS (b_max - b_comf) + b_comf if CFS != 0 else
/// PFS b_comf, rising by at most decel_rise_limit*dt per tick and capped.
namespace fsm {
struct State {
    real_t decel_mps2;           ///< current deceleration (persists across ticks, JRC)
    std::int32_t unsafe_ticks;   ///< unsafe ticks counted so far, saturating at tau_ticks
    std::uint8_t reacted;        ///< 1 once a deceleration was commanded
    std::array<std::uint8_t, 3> reserved;  ///< zero; keeps the struct free of padding
};
void reset(State& state) noexcept;
Command step(const Setup& setup, const Perception& in, State& state) noexcept;
}  // namespace fsm

/// FSM-LC, evasive lane change, lateral only [paper eq. 4-6]. Never brakes.
namespace fsm_lc {
struct State {
    /// The jerk-limited lateral command's acceleration at the end of the last tick (world frame,
    /// + left; Params::lat_jerk_limited): the next tick's profile starts from it. 0 while no
    /// manoeuvre is under way, and with the step command.
    real_t lat_accel_mps2;
    std::int32_t stage_ticks;      ///< ticks spent in the current stage
    std::uint8_t stage;            ///< 0 idle, 1 tau, 2 lane check, 3 reacting
    std::int8_t escape_sign;       ///< latched at the trigger
    std::uint8_t steering;         ///< 1 while a lateral manoeuvre is under way
    std::uint8_t reacted;
};
void reset(State& state) noexcept;
Command step(const Setup& setup, const Perception& in, State& state) noexcept;
}  // namespace fsm_lc

/// FSM-H, hybrid [paper section II-B, eq. 7-8, Fig. 3; docs/models.md phases].
namespace fsm_h {
struct State {
    real_t decel_mps2;             ///< only used with fsm_h_brake_rise_limited
    real_t lat_accel_mps2;         ///< as fsm_lc::State::lat_accel_mps2
    std::int32_t stage_ticks;
    std::uint8_t stage;            ///< 0 idle, 1 tau, 2 lane check (braking), 3 deciding
    std::int8_t escape_sign;
    std::uint8_t steering;         ///< 1 once steering started, until v_y is back to 0
    std::uint8_t reacted;
    std::uint8_t fsm_like;         ///< 1 after a tick of FSM-like braking (no side free), until its demand is 0
    std::array<std::uint8_t, 3> reserved;  ///< zero
};
void reset(State& state) noexcept;
Command step(const Setup& setup, const Perception& in, State& state) noexcept;
}  // namespace fsm_h

/// Every model behind one tagged value, for hosts and the ECU that select a
/// model at run time. Plain data; no virtual dispatch, no heap. The values are
/// the wire's (FSMH_Sync.Model).
enum class Model : std::uint8_t { fsm = 0, fsm_lc = 1, fsm_h = 2, cc_driver = 3, rss = 4, reg157 = 5 };
constexpr std::uint8_t kModelCount = 6U;

struct AnyState {
    Model model;
    fsm::State fsm;
    fsm_lc::State fsm_lc;
    fsm_h::State fsm_h;
    cc_driver::State cc_driver;
    rss::State rss;
    reg157::State reg157;
};
void reset(AnyState& state, Model model) noexcept;
/// Dispatches on state.model; a model tag outside the enum gives the fail-safe with fault::kParams.
Command step(const Setup& setup, const Perception& in, AnyState& state) noexcept;

/// The parameters a model runs with from a parameter set: the set's delay
/// counting applies to the braking FSM and the regulation's reference models
/// (the reference's own counting); FSM-LC and FSM-H count their delays exactly
/// (docs/models.md "Delays in ticks").
Params params_for_model(const Params& set, Model model) noexcept;

/// "fsm", "fsm-lc", "fsm-h", "cc-driver", "rss", "reg157" (static strings).
const char* model_name(Model model) noexcept;
const char* phase_name(Phase phase) noexcept;

}  // namespace fsmh
