// fsmh-sim — the closed loop shared by every scenario (docs/reference-simulation.md
// "The closed loop"), the ideal transport, and the per-model parameters.
#include <algorithm>
#include <cmath>
#include <limits>

#include "fsmh_sim/geometry.hpp"
#include "fsmh_sim/known_command.hpp"
#include "fsmh_sim/overrides.hpp"
#include "fsmh_sim/scenario.hpp"
#include "scenario_cut_in_world.hpp"

namespace fsmh_sim {

namespace {
double clampd(double v, double lo, double hi) { return std::max(lo, std::min(v, hi)); }
bool is_zero(double v) { return std::fpclassify(v) == FP_ZERO; }

}  // namespace

const char* scenario_name(ScenarioKind kind) {
    switch (kind) {
        case ScenarioKind::cut_in:
            return "cut-in";
        case ScenarioKind::cut_out:
            return "cut-out";
        case ScenarioKind::car_following:
            return "car-following";
        case ScenarioKind::cut_in_occupied:
            return "cut-in-occupied";
    }
    return "?";
}

bool parse_scenario(const std::string& text, ScenarioKind& kind) {
    for (std::uint8_t k = 0; k < kScenarioCount; ++k) {
        if (text == scenario_name(static_cast<ScenarioKind>(k))) {
            kind = static_cast<ScenarioKind>(k);
            return true;
        }
    }
    return false;
}

const char* param_set_name(ParamSet set) { return (set == ParamSet::jrc) ? "jrc" : "paper"; }

const char* lat_completion_name(const SimConfig& config) {
    return (config.lat_completion_latched != 0U) ? "latched" : "reevaluated";
}

const char* lat_command_name(const SimConfig& config) {
    return (params_for_set(config).lat_jerk_limited != 0U) ? "jerk-limited" : "step";
}

fsmh::Params params_for_set(const SimConfig& config) {
    fsmh::Params p = (config.param_set == ParamSet::jrc) ? fsmh::params_jrc() : fsmh::params_paper();
    p.dt_s = static_cast<fsmh::real_t>(1.0 / static_cast<double>(config.rate_hz));
    p.lat_completion_latched = config.lat_completion_latched;
    if (config.lat_command == LatCommand::jerk_limited) {
        p.lat_jerk_limited = 1U;
    } else if ((config.lat_command == LatCommand::step) || (config.lat_completion_latched == 0U)) {
        p.lat_jerk_limited = 0U;  // the re-evaluated completion is defined for the step command only
    } else if (config.lat_actuation == LatActuation::limited) {
        // docs/models.md "Jerk-limited lateral command": a vehicle whose a_y follows at most at J_y
        // follows only a jerk-limited command; the steps would leave it drifting after the manoeuvre.
        p.lat_jerk_limited = 1U;
    } else {
        // the parameter set's own lateral command
    }
    // The reference runs the CC driver and Reg157 with their cut-in checks in the cut-in and
    // with their plain checks (every reported target is a risk) in the other scenarios.
    p.risk_rule = is_cut_in_family(config.scenario) ? fsmh::RiskRule::cut_in : fsmh::RiskRule::immediate;
    apply_overrides(config.overrides, p);
    return p;
}

fsmh::Params params_for(const SimConfig& config, fsmh::Model model) {
    return fsmh::params_for_model(params_for_set(config), model);
}

fsmh::Params params_for(const SimConfig& config) { return params_for(config, config.model); }

ModelSetups::ModelSetups(const SimConfig& config) {
    for (std::uint8_t m = 0; m < fsmh::kModelCount; ++m) {
        (void)fsmh::prepare(params_for(config, static_cast<fsmh::Model>(m)), setups[m]);
    }
}

IdealTransport::IdealTransport(const SimConfig& config, std::size_t slots) : setups_(config), states_(slots) {
    for (auto& st : states_) {
        fsmh::reset(st, fsmh::Model::fsm);
    }
}

void IdealTransport::begin_case(std::size_t slot, fsmh::Model model) { fsmh::reset(states_[slot], model); }

bool IdealTransport::exchange(std::size_t count, const std::uint8_t* active, const std::int32_t* /*tick*/,
                              const fsmh::Perception* in, fsmh::Command* out) {
    for (std::size_t k = 0; k < count; ++k) {
        if (active[k] != 0U) {
            out[k] = fsmh::step(setups_[states_[k].model], in[k], states_[k]);
        }
    }
    return true;
}

const ScenarioRules& cut_in_rules();
const ScenarioRules& cut_out_rules();
const ScenarioRules& car_following_rules();
const ScenarioRules& cut_in_occupied_rules();

const ScenarioRules& scenario_rules(ScenarioKind kind) {
    switch (kind) {
        case ScenarioKind::cut_out:
            return cut_out_rules();
        case ScenarioKind::car_following:
            return car_following_rules();
        case ScenarioKind::cut_in_occupied:
            return cut_in_occupied_rules();
        default:
            break;
    }
    return cut_in_rules();
}

// ------------------------------------------------------------- CaseRunner --

CaseRunner::CaseRunner(const CaseSpec& spec, const SimConfig& config, std::vector<TraceRow>* trace) {
    start(spec, config, trace);
}

void CaseRunner::start(const CaseSpec& spec, const SimConfig& config, std::vector<TraceRow>* trace) {
    rules_ = &scenario_rules(config.scenario);
    traffic_ = rules_->traffic();
    config_ = config;
    trace_ = trace;
    rate_ = static_cast<double>(config.rate_hz);
    // The Setup depends on these fields only: prepare once for a run of cases that share them.
    if (setup_.valid == 0U || prepared_.param_set != config.param_set || prepared_.rate_hz != config.rate_hz ||
        prepared_.model != config.model || prepared_.scenario != config.scenario ||
        prepared_.lat_completion_latched != config.lat_completion_latched || prepared_.overrides != config.overrides ||
        prepared_.lat_command != config.lat_command) {
        (void)fsmh::prepare(params_for(config), setup_);
        prepared_ = config;
    }
    jerk_step_ = static_cast<double>(setup_.params.lat_jerk_mps3) / rate_;
    lat_stop_speed_mps_ = static_cast<double>(setup_.params.lat_stop_speed_mps);
    manoeuvre_ay_sign_ = 0;
    manoeuvre_ay_changes_ = 0;
    r_ = CaseResult{};
    r_.min_ttc = std::numeric_limits<double>::quiet_NaN();
    ttc_next_ = 0U;
    settled_ = false;
    skipped_ = 0U;
    wait_stats_ = WaitStats{};
    skipped_ttc_bound_ = 0.0;
    skipped_ttc_capped_ = false;
    r_.has_min_ttc = rules_->has_min_ttc();
    w_.frozen.fill(false);
    w_.recorded_first_call = false;
    w_.n_preroll = 0U;
    w_.deferred.fill = nullptr;
    rules_->build(spec, config, w_, r_);
    if (w_.deferred.fill == nullptr) {
        w_.ego_ay.assign(w_.n_samples, 0.0);
        w_.filled = w_.n_samples;
    }
    r_.n_preroll = static_cast<std::int32_t>(w_.n_preroll);
    r_.n_samples = static_cast<std::int32_t>(w_.n_samples);
    i_ = 0U;
    target_ = -1;
    calls_ = 0;
    done_ = false;
    ego_reacted_ = false;
    has_last_ = false;
    last_nominal_zero_ = false;
    last_decel_mps2_ = 0.0;
    last_completion_ = false;
    last_lat_remaining_m_ = 0.0;
    in_ = fsmh::Perception{};
    // Telemetry of the metrics (max_pfs / max_cfs per model, see README); the regulation's
    // rule-based models have none (the reference writes PFS/CFS for the FSM only).
    switch (config.model) {
        case fsmh::Model::fsm:
            pfs_metric_ = &fsmh::Explanation::pfs;
            cfs_metric_ = &fsmh::Explanation::cfs;
            break;
        case fsmh::Model::fsm_lc:
            pfs_metric_ = &fsmh::Explanation::pfs_lc;
            cfs_metric_ = &fsmh::Explanation::cfs_lc;
            break;
        case fsmh::Model::fsm_h:
            pfs_metric_ = &fsmh::Explanation::pfs;
            cfs_metric_ = &fsmh::Explanation::cfs_lc;
            break;
        default:
            pfs_metric_ = nullptr;
            cfs_metric_ = nullptr;
            break;
    }
    if (trace_ != nullptr) {
        trace_->clear();
        trace_->reserve(w_.n_loop);
    }
    run_to_next_call();
}

void CaseRunner::run_to_next_call() {
    static const fsmh::Command kNoCall{};
    while (i_ < w_.n_loop) {
        w_.ensure(i_ + 2U);  // the call at i reads samples i and i + 1 (the profile's next speed)
        target_ = rules_->before_tick(i_, w_, r_);
        if (target_ >= 0) {
            make_perception(static_cast<std::size_t>(target_));
            return;
        }
        // No control call at i: the ego keeps its precomputed sample i+1 and no overlap is tested.
        if (trace_ != nullptr) {
            record(i_, -1, false, kNoCall, false);
        }
        r_.end_step = static_cast<std::int32_t>(i_);
        if (!rules_->after_tick(i_, -1, w_, kNoCall, r_)) {
            done_ = true;
            return;
        }
        ++i_;
    }
    done_ = true;
}

void CaseRunner::make_perception(std::size_t target) {
    // Written in place: start() cleared in_, and a case fills the same slots at every call.
    fill_perception(i_, target, in_);
}

void CaseRunner::fill_perception(std::size_t i, std::size_t target, fsmh::Perception& in) const {
    // Slot 0: the vehicle reacted to; with traffic, every other vehicle after it in vehicle order.
    fill_perception_alone(i, target, in);
    if (traffic_) {
        for (std::size_t slot = 1U; slot < w_.n_others; ++slot) {
            perceive(w_.others[(slot <= target) ? slot - 1U : slot], i, in.objects[slot]);
        }
    }
}

void CaseRunner::record(std::size_t i, std::int32_t target, bool called, const fsmh::Command& cmd, bool overlap) {
    const Track& e = w_.ego;
    const Track& o = w_.others[(target >= 0) ? static_cast<std::size_t>(target) : 0U];
    TraceRow row{};
    row.index = static_cast<std::int32_t>(i);
    row.time_s = static_cast<double>(i) / rate_;
    row.time_from_cutin_s = (static_cast<double>(i) - static_cast<double>(w_.n_preroll)) / rate_;
    row.ego_x_m = e.x[i];
    row.ego_y_m = e.y[i];
    row.ego_vx_mps = e.vx[i];
    row.ego_vy_mps = e.vy[i];
    row.ego_ax_mps2 = (e.vx[i + 1] - e.vx[i]) * rate_;
    row.ego_ay_mps2 = w_.ego_ay[i + 1];
    row.cut_x_m = o.x[i];
    row.cut_y_m = o.y[i];
    row.cut_vx_mps = o.vx[i];
    row.cut_vy_mps = o.vy[i];
    row.perception = called ? in_ : fsmh::Perception{};
    row.command = cmd;
    row.overlap = overlap;
    row.called = called;
    row.target = target;
    trace_->push_back(row);
}

inline void CaseRunner::accumulate_ttc(std::size_t k) {
    // min_ttc over all samples in index order (docs/reference-simulation.md "Outputs per case"):
    // np.nanmin of the per-sample TTC.
    const Track& e = w_.ego;
    const Track& o = w_.others[0];
    ttc_next_ = k + 1U;
    if (!std::isnan(r_.min_ttc)) {
        // The sample's TTC is at least its longitudinal part, max(lon, lat) >= lon: when that part
        // alone is not below the minimum, the sample cannot lower it and its divisions are skipped.
        // Same rules as ttc_sample(): 4 where du < 0, 10 where h < -2L, 0 where -2L < h <= 0,
        // else min(h/du, 4), which is exactly 4 when h >= 4 du (with margin for the product's rounding).
        const double length = e.length_m;
        const double h = (o.x[k] - e.x[k]) - (length + length) / 2.0;
        const double du = e.vx[k] - o.vx[k];
        double lon_lower = -1.0;  // unknown
        if (h < -2.0 * length) {
            lon_lower = 10.0;
        } else if (h <= 0.0) {
            lon_lower = 0.0;
        } else if (!(du > 0.0) || h >= 4.0 * du * (1.0 + 1e-12)) {
            lon_lower = 4.0;
        } else {
            // needs the division
        }
        if (lon_lower >= r_.min_ttc) {
            return;
        }
    }
    const double t = ttc_sample(o.x[k], e.x[k], o.y[k], e.y[k], e.vx[k], o.vx[k], o.vy[k], e.length_m, e.width_m);
    if (!std::isnan(t) && (std::isnan(r_.min_ttc) || t < r_.min_ttc)) {
        r_.min_ttc = t;
    }
}

void CaseRunner::apply(const fsmh::Command& cmd) { apply_tick<CommandShape::any>(cmd); }

template <CaseRunner::CommandShape kShape>
void CaseRunner::apply_tick(const fsmh::Command& cmd) {
    // kShape cut_in_no_steer (apply_no_steer): a command that is not evasive and carries no rule flag
    // (the FSM's computed braking, a reaction's waiting command, FSM-H's computed lane-check braking)
    // in a cut-in without traffic or trace, the car the target; the parts of the tick that such a
    // command cannot reach are left out. kShape cut_in_alone (apply_fast): any command in such a
    // case; only the traffic, the trace and the scenario's virtual hooks are left out (the cut-in's
    // hooks written out: after_tick is cut_in_after_tick, before_tick picks the car at every index).
    constexpr bool kAny = (kShape == CommandShape::any);
    constexpr bool kAnyCommand = (kShape != CommandShape::cut_in_no_steer);
    if (done_) {
        return;
    }
    const std::size_t i = i_;
    const double rate = rate_;
    Track& e = w_.ego;
    const Track& o = w_.others[static_cast<std::size_t>(target_)];
    CaseResult& r = r_;
    r.faults_seen = static_cast<std::uint16_t>(r.faults_seen | cmd.faults);
    const bool intervening = (cmd.phase != fsmh::Phase::nominal);
    const auto idx = static_cast<std::int32_t>(i);
    if (r.first_control_step < 0) {
        r.first_control_step = idx;
    }
    if (intervening && (r.react_step < 0)) {
        r.react_step = idx;
    }

    if (pfs_metric_ != nullptr) {
        r.max_pfs = std::max(r.max_pfs, static_cast<double>((cmd.why.*pfs_metric_).value));
        r.max_cfs = std::max(r.max_cfs, static_cast<double>((cmd.why.*cfs_metric_).value));
    }
    r.min_brake_ax = std::min(r.min_brake_ax, static_cast<double>(cmd.ax_mps2));
    if (kAnyCommand && cmd.phase == fsmh::Phase::evasive && cmd.why.cfs_lc.value > fsmh::R(0.0)) {
        r.cfs_lc_steered = true;
    }
    if (kAnyCommand && cmd.phase == fsmh::Phase::evasive && !r.steered) {
        r.steered = true;
        r.switch_step = idx;
        const double gap = (std::fabs(o.x[i] - e.x[i]) - e.length_m / 2.0) - o.length_m / 2.0;
        const double du = e.vx[i] - o.vx[i];
        r.switch_ttc = (du > 0.0) ? gap / du : std::numeric_limits<double>::infinity();
    }

    // Lateral chatter (issue 13): sign changes of the commanded a_y within one manoeuvre.
    const double vy_now = e.vy[i];
    if (!kAnyCommand || (cmd.phase != fsmh::Phase::evasive) || (std::fabs(vy_now) <= lat_stop_speed_mps_) ||
        ((i > 0) && (vy_now * e.vy[i - 1] < 0.0))) {
        // no manoeuvre, or one at lateral rest: the count starts again
        manoeuvre_ay_sign_ = 0;
        manoeuvre_ay_changes_ = 0;
    }
    if (kAnyCommand && cmd.phase == fsmh::Phase::evasive) {
        const std::int32_t sign = (cmd.ay_mps2 > fsmh::R(0.0)) ? 1 : ((cmd.ay_mps2 < fsmh::R(0.0)) ? -1 : 0);
        if ((sign != 0) && (manoeuvre_ay_sign_ != 0) && (sign != manoeuvre_ay_sign_)) {
            ++manoeuvre_ay_changes_;
            r.ay_sign_changes_max = std::max(r.ay_sign_changes_max, manoeuvre_ay_changes_);
        }
        manoeuvre_ay_sign_ = (sign != 0) ? sign : manoeuvre_ay_sign_;
    }
    if (r.steered && (cmd.phase != fsmh::Phase::evasive) && (std::fabs(vy_now) > lat_stop_speed_mps_)) {
        r.lat_drift = true;
    }

    // Ego speed for i+1 (docs/reference-simulation.md "The closed loop", step 2).
    const double v = e.vx[i];
    double v_next;
    if (!intervening && !ego_reacted_) {
        // Follow the profile speed, limited to +-1 m/s^2 (the reference's min/max form).
        v_next = std::max(std::min(e.vx[i + 1], v + 1.0 / rate), v - 1.0 / rate);
    } else if (!intervening) {
        v_next = v;  // reacted before: hold, no re-acceleration
    } else {
        v_next = std::max(v + static_cast<double>(cmd.ax_mps2) / rate, 0.0);
    }
    ego_reacted_ = ego_reacted_ || intervening;
    e.vx[i + 1] = v_next;

    // Lateral: commanded a_y, optionally rate-limited by the lateral jerk limit. A command within
    // the limit is applied as it is; the relative 1e-6 lets a jerk-limited command through whose
    // change of exactly J_y dt the rounding of the library's scalar made a few ulps larger, so that
    // the limited actuation reproduces it bit for bit (docs/models.md "Jerk-limited lateral command").
    const double ay_cmd = static_cast<double>(cmd.ay_mps2);
    const double ay_change = ay_cmd - w_.ego_ay[i];
    const double ay = ((config_.lat_actuation == LatActuation::limited) &&
                       (std::fabs(ay_change) > jerk_step_ * (1.0 + 1e-6)))
                          ? w_.ego_ay[i] + clampd(ay_change, -jerk_step_, jerk_step_)
                          : ay_cmd;
    w_.ego_ay[i + 1] = ay;
    e.vy[i + 1] = e.vy[i] + ay / rate;

    // Step 3: positions for i+1.
    e.x[i + 1] = e.x[i] + e.vx[i + 1] / rate;
    e.y[i + 1] = e.y[i] + e.vy[i + 1] / rate;

    // Step 4: collision with the vehicle reacted to, on the positions at index i (with traffic:
    // with any vehicle, the first in vehicle order; the trace's overlap is the reacted-to one's).
    const bool overlap = footprints_overlap(e.x[i] - o.x[i], e.y[i] - o.y[i], e.length_m, e.width_m, o.length_m,
                                            o.width_m);
    std::int32_t hit = (overlap && !traffic_) ? target_ : -1;
    if (kAny && traffic_ && !r.crash) {
        for (std::size_t k = 0; k < w_.n_others && hit < 0; ++k) {
            const Track& other = w_.others[k];
            if (footprints_overlap(e.x[i] - other.x[i], e.y[i] - other.y[i], e.length_m, e.width_m, other.length_m,
                                   other.width_m)) {
                hit = static_cast<std::int32_t>(k);
            }
        }
    }
    if (hit >= 0 && !r.crash) {
        const Track& other = w_.others[static_cast<std::size_t>(hit)];
        r.crash = true;
        r.crash_step = idx;
        r.crash_with = hit;
        r.crash_type = (e.x[i] > other.x[i]) ? 1 : 2;
        r.impact_speed_ego = e.vx[i];
        r.impact_speed_rel = e.vx[i] - other.vx[i];
    }
    if (r.has_min_ttc) {
        accumulate_ttc(i);  // sample i is final: the ego's was written at i-1, the others' are open loop
    }
    if (kAny && trace_ != nullptr) {
        record(i, target_, true, cmd, overlap);
    }
    has_last_ = true;
    last_nominal_zero_ = (cmd.phase == fsmh::Phase::nominal) && (cmd.faults == 0U) && is_zero(cmd.ax_mps2) &&
                         is_zero(cmd.ay_mps2);
    last_decel_mps2_ = (cmd.phase == fsmh::Phase::braking) ? -static_cast<double>(cmd.ax_mps2) : 0.0;
    last_completion_ = (cmd.phase == fsmh::Phase::evasive) && (cmd.why.cfs_lc.branch == fsmh::Branch::completion);
    last_lat_remaining_m_ = static_cast<double>(cmd.why.lat_remaining_m);
    ++calls_;
    r.end_step = idx;
    if constexpr (kAny) {
        if (!rules_->after_tick(i, target_, w_, cmd, r)) {
            done_ = true;
            return;
        }
        ++i_;
        run_to_next_call();
    } else {
        // The cut-in's after_tick ends a case on a rule flag only (cut_in_no_steer: none), and its
        // before_tick calls the controller at every index with the car as target: run_to_next_call()
        // in short.
        if constexpr (kAnyCommand) {
            if (!cut_in_after_tick(i, target_, cmd, r)) {
                done_ = true;
                return;
            }
        }
        ++i_;
        if (i_ < w_.n_loop) {
            w_.ensure(i_ + 2U);
            fill_perception_alone(i_, 0U, in_);  // make_perception(0) without traffic
        } else {
            done_ = true;
        }
    }
}

bool CaseRunner::cut_in_alone() const {
    return (config_.scenario == ScenarioKind::cut_in) && !traffic_ && (trace_ == nullptr) && (target_ == 0);
}

template <CaseRunner::CommandShape kShape>
void CaseRunner::apply_where_alone(const fsmh::Command& cmd) {
    if (cut_in_alone()) {
        apply_tick<kShape>(cmd);
    } else {
        apply(cmd);
    }
}

void CaseRunner::apply_fast(const fsmh::Command& cmd) { apply_where_alone<CommandShape::cut_in_alone>(cmd); }

void CaseRunner::apply_no_steer(const fsmh::Command& cmd) { apply_where_alone<CommandShape::cut_in_no_steer>(cmd); }

std::int32_t CaseRunner::run_fsm_braking(const fsmh::Setup& setup, fsmh::fsm::State& state, fsmh::Command& known,
                                         std::int32_t tick_end) {
    // What apply_tick<cut_in_no_steer> assumes (cut_in_alone); and what
    // fsm_braking_command_slot_zero() assumes of the perception (only_slot_zero), which of the object
    // list fill_perception() writes only slot 0 and the lane flags of without traffic. Elsewhere (the
    // other scenarios, a trace): one tick through apply(), with the whole check.
    if (done_ || (config_.model != fsmh::Model::fsm)) {
        return 0;
    }
    if (!cut_in_alone() || !only_slot_zero(in_)) {
        if (!fsm_braking_command(setup, in_, state, known)) {
            return 0;
        }
        apply(known);
        return 1;
    }
    std::int32_t ran = 0;
    while (!done_ && (calls_ < tick_end) && fsm_braking_command_slot_zero(setup, in_, state, known)) {
        apply_tick<CommandShape::cut_in_no_steer>(known);
        ++ran;
    }
    return ran;
}

CaseResult CaseRunner::finish() {
    CaseResult& r = r_;
    r.pfs_only = (r.react_step >= 0) && !r.steered && !r.crash;
    const bool skipped_clear = skipped_ttc_capped_ ? (r.min_ttc <= 4.0)
                                                   : (r.min_ttc <= skipped_ttc_bound_ * (1.0 - 1e-12));
    if (r.has_min_ttc && skipped_ > 0U && (std::isnan(r.min_ttc) || !skipped_clear)) {
        // The skipped prefix's bound does not clear the minimum: take its samples exactly (the
        // minimum does not depend on the order of the samples).
        const std::size_t resume = ttc_next_;
        for (std::size_t k = 0; k < skipped_; ++k) {
            accumulate_ttc(k);
        }
        ttc_next_ = resume;
    }
    if (r.has_min_ttc) {
        // The samples the loop did not reach: after the last control call, or after an early end
        // (their values are the precomputed profile's). A settled case skips them: its proof
        // bounds their TTC from below by the minimum already found.
        if (!settled_) {
            w_.ensure(w_.n_samples);
            for (std::size_t k = ttc_next_; k < w_.n_samples; ++k) {
                accumulate_ttc(k);
            }
        }
    } else {
        r.min_ttc = 0.0;
    }
    return r;
}

CaseResult run_case(const CaseSpec& spec, const SimConfig& config, Transport& transport,
                    std::vector<TraceRow>* trace) {
    CaseRunner runner(spec, config, trace);
    transport.begin_case(0, config.model);
    const std::uint8_t active = 1U;
    while (!runner.done()) {
        fsmh::Command cmd{};
        const std::int32_t tick = runner.tick();
        if (!transport.exchange(1, &active, &tick, &runner.perception(), &cmd)) {
            CaseResult failed;
            failed.ok = false;
            return failed;
        }
        runner.apply(cmd);
        if (config.fast_forward && trace == nullptr && runner.inert()) {
            runner.fast_forward();
        }
    }
    return runner.finish();
}

CaseResult run_case_ideal(const CaseSpec& spec, const SimConfig& config, std::vector<TraceRow>* trace) {
    IdealTransport transport(config, 1);
    return run_case(spec, config, transport, trace);
}

}  // namespace fsmh_sim
