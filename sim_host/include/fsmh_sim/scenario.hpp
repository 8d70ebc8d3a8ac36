// fsmh-sim — the UN R157 cut-in scenario and its closed loop (host only).
//
// The `jrc` scenario reproduces the public JRC-FSM reference cut-in exactly
// (docs/reference-simulation.md): 10 Hz, pre-roll, lateral step profile, collision on index i.
// The same loop, extended, lets the ego integrate its commanded lateral
// acceleration (optionally rate-limited by the lateral jerk limit) so that
// FSM-LC and FSM-H can steer away; the collision test then uses the ego's
// lateral position. The host always computes in double; the library's scalar
// (double or float) is what the controller sees.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fsmh/controllers.hpp"

namespace fsmh_sim {

/// One logical-scenario case, in the units of the published case lists.
struct CaseSpec {
    double ego_kmh = 0.0;
    double cutin_kmh = 0.0;
    double long_dist_m = 0.0;  ///< initial bumper gap D
    double lat_vel_mps = 0.0;  ///< cut-in lateral speed w (> 0 towards the ego lane; 0: no cut-in)
};

enum class ParamSet : std::uint8_t { jrc = 0, paper = 1 };
const char* param_set_name(ParamSet set);

/// Lateral actuation of the simulated ego (docs/models.md FSM-LC [decision]).
enum class LatActuation : std::uint8_t { limited = 0, unlimited = 1 };

struct SimConfig {
    fsmh::Model model = fsmh::Model::fsm;
    ParamSet param_set = ParamSet::paper;
    std::int32_t rate_hz = 10;                   ///< 10 (JRC) or 100; dt = 1/rate_hz
    LatActuation lat_actuation = LatActuation::unlimited;
    double sensor_range_m = 500.0;               ///< targets farther than this (|dx|) are not perceived
    /// fsmh::Params::lat_completion_latched for FSM-LC and FSM-H: 1 latched (default), 0 eq. 6
    /// re-evaluated every tick (fsmh before issue 13; `fsmh-sim --lat-completion reevaluated`).
    std::uint8_t lat_completion_latched = 1U;
    /// End the exchange with the reference once the rest of the case is inert
    /// (CaseRunner::inert()): the remaining ticks are run with the nominal
    /// command the reference would give. Outcomes are unchanged (tested on the
    /// full paper grid); traces are not available for skipped ticks.
    bool fast_forward = false;
};

/// "latched" or "reevaluated" (SimConfig::lat_completion_latched; fsmh-sim --lat-completion).
const char* lat_completion_name(const SimConfig& config);

/// The parameters a configuration runs with: param set, dt = 1/rate, the lateral
/// completion, and the per-model delay counting of fsmh::params_for_model.
fsmh::Params params_for(const SimConfig& config);
fsmh::Params params_for(const SimConfig& config, fsmh::Model model);
/// The parameter set with dt = 1/rate and the configuration's lateral completion, before
/// the per-model delay counting (what an ECU is configured with).
fsmh::Params params_for_set(const SimConfig& config);

/// Interface between the world loop and the reference. A transport serves
/// `slots()` cases side by side in lockstep (bus transports multiplex them on
/// the wire; in-process transports just keep one controller per slot). One
/// call to exchange() is one tick for every active slot.
class Transport {
public:
    virtual ~Transport() = default;
    virtual std::size_t slots() const { return 1U; }
    /// Start a new case in `slot` (its controller is reset before its next step).
    virtual void begin_case(std::size_t slot, fsmh::Model model) = 0;
    /// One lockstep tick: for each slot k < count with active[k] != 0, hand
    /// in[k] (at case-local tick tick[k]) to the reference and fill out[k].
    virtual bool exchange(std::size_t count, const std::uint8_t* active, const std::int32_t* tick,
                          const fsmh::Perception* in, fsmh::Command* out) = 0;
    /// One line describing a failure of exchange() (bus transports).
    virtual std::string error() const { return {}; }
};

/// In-process, no quantisation (paper reproduction).
class IdealTransport final : public Transport {
public:
    IdealTransport(const SimConfig& config, std::size_t slots);
    std::size_t slots() const override { return states_.size(); }
    void begin_case(std::size_t slot, fsmh::Model model) override;
    bool exchange(std::size_t count, const std::uint8_t* active, const std::int32_t* tick,
                  const fsmh::Perception* in, fsmh::Command* out) override;

private:
    fsmh::Setup setups_[3]{};
    std::vector<fsmh::AnyState> states_;
};

/// One tick of a trace: world truth, what the controller saw and answered.
struct TraceRow {
    std::int32_t index;       ///< loop index i (0 = first pre-roll sample)
    double time_s;            ///< i / rate
    double time_from_cutin_s; ///< (i - n_preroll) / rate: 0 when the cut-in starts moving laterally
    double ego_x_m, ego_y_m, ego_vx_mps, ego_vy_mps, ego_ax_mps2, ego_ay_mps2;
    double cut_x_m, cut_y_m, cut_vx_mps, cut_vy_mps;
    fsmh::Perception perception;
    fsmh::Command command;
    bool overlap;
};

struct CaseResult {
    bool ok = true;                ///< false: the transport failed (bus error); the rest is meaningless
    bool crash = false;
    std::int32_t crash_type = 0;   ///< 0 none, 1 ego ahead of the cut-in's centre, 2 behind
    std::int32_t crash_step = -1;
    double impact_speed_ego = 0.0;  ///< valid when crash
    double impact_speed_rel = 0.0;  ///< du at the first overlap, valid when crash
    std::int32_t react_step = -1;   ///< first tick whose command left nominal
    double max_pfs = 0.0;
    double max_cfs = 0.0;           ///< FSM: CFS; lateral models: max |CFS-LC|
    double min_ttc = 0.0;
    bool steered = false;           ///< any evasive tick
    bool cfs_lc_steered = false;    ///< an evasive tick commanding a_y with CFS-LC > 0 (evasive, not PFS-LC comfort)
    bool pfs_only = false;          ///< reacted, never steered, no crash (braking alone resolved it)
    std::int32_t switch_step = -1;  ///< first evasive tick
    double switch_ttc = 0.0;        ///< gap/du at switch_step (valid when switch_step >= 0)
    double min_brake_ax = 0.0;      ///< most negative commanded a_x
    /// Most sign changes of the commanded a_y within one lateral manoeuvre (a run of
    /// evasive ticks; a tick where the ego's lateral speed is back to 0, |v_y| <=
    /// lat_stop_speed_mps, or has changed sign starts a new one; a_y = 0 ticks are skipped).
    std::int32_t ay_sign_changes_max = 0;
    std::int32_t n_preroll = 0;
    std::int32_t n_samples = 0;
    std::uint16_t faults_seen = 0;
};

/// One case as a steppable closed loop (docs/reference-simulation.md "The closed loop"), so
/// that a transport can run several side by side. Usage:
///   CaseRunner r(spec, config, trace); while (!r.done()) r.apply(step(r.perception())); r.finish();
class CaseRunner {
public:
    CaseRunner(const CaseSpec& spec, const SimConfig& config, std::vector<TraceRow>* trace);
    bool done() const { return i_ + 1U >= n_; }
    std::int32_t tick() const { return static_cast<std::int32_t>(i_); }
    /// What the ego's sensors report at the current index i.
    const fsmh::Perception& perception() const { return in_; }
    /// Apply the reference's command for index i and advance to i + 1.
    void apply(const fsmh::Command& cmd);
    /// Outcome (computes min_ttc over all samples); call once done().
    CaseResult finish();
    /// True when no future command can differ from nominal zero and no future
    /// tick can change the outcome: the ego is fully ahead of the target and not
    /// slower, or fully behind, not faster, and every metric safely 0; the last
    /// command nominal; no lateral motion. Only after apply().
    bool inert() const;
    /// Run the remaining ticks with the nominal zero command (see inert()).
    void fast_forward();

private:
    void make_perception();
    SimConfig config_;
    double rate_ = 10.0;
    double u_e_ = 0.0;
    double jerk_step_ = 0.0;
    std::size_t n_ = 0;
    std::size_t n_pre_ = 0;
    std::size_t i_ = 0;
    std::vector<double> cut_x_, cut_y_, cut_vx_, cut_vy_;
    std::vector<double> ego_x_, ego_y_, ego_vx_, ego_vy_, ego_ay_;
    bool ego_reacted_ = false;
    double lat_stop_speed_mps_ = 0.0;        ///< the model's end of a manoeuvre, for ay_sign_changes_max
    std::int32_t manoeuvre_ay_sign_ = 0;     ///< sign of the last non-zero a_y of the current manoeuvre
    std::int32_t manoeuvre_ay_changes_ = 0;  ///< its sign changes so far
    fsmh::Command last_cmd_{};
    bool has_last_ = false;
    fsmh::Perception in_{};
    CaseResult r_;
    std::vector<TraceRow>* trace_ = nullptr;
};

/// Run one case in slot 0 of a transport. `trace`, if given, receives one row per loop index.
CaseResult run_case(const CaseSpec& spec, const SimConfig& config, Transport& transport,
                    std::vector<TraceRow>* trace);

/// Convenience: ideal transport with the configuration's parameters.
CaseResult run_case_ideal(const CaseSpec& spec, const SimConfig& config, std::vector<TraceRow>* trace = nullptr);

/// Python's float floor division (a // b) for b > 0, used by the cut-in profile.
double python_floor_div(double a, double b);

}  // namespace fsmh_sim
