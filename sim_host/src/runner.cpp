// fsmh-sim — the closed loop shared by every scenario (docs/reference-simulation.md
// "The closed loop"), the ideal transport, and the per-model parameters.
#include <algorithm>
#include <cmath>
#include <limits>

#include "fsmh/kinematics.hpp"
#include "fsmh_sim/geometry.hpp"
#include "fsmh_sim/overrides.hpp"
#include "fsmh_sim/scenario.hpp"

namespace fsmh_sim {

namespace {
double clampd(double v, double lo, double hi) { return std::max(lo, std::min(v, hi)); }
bool is_zero(double v) { return std::fpclassify(v) == FP_ZERO; }

/// PFS's safe distance S (metrics.cpp pfs_metric: eq. 1 with the JRC margins), in double, for an
/// ego at v behind a lead at u: the fast path's bounds on PFS are all taken on it.
double pfs_safe_distance_m(const fsmh::Params& p, double v, double u) {
    const double lead_stop_m = u * u / (2.0 * static_cast<double>(p.b_lead_max_mps2));
    return v * static_cast<double>(p.tau_s) + v * v / (2.0 * static_cast<double>(p.b_comf_mps2)) - lead_stop_m +
           static_cast<double>(p.d_margin_m);
}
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
    const std::size_t i = i_;
    const std::size_t prev = (i == 0) ? (w_.n_samples - 1) : (i - 1);  // Python v[-1] at i = 0
    const Track& e = w_.ego;
    // Written in place: start() cleared in_, and a case fills the same slots at every call.
    fsmh::Perception& in = in_;
    in.ego_speed_mps = static_cast<fsmh::real_t>(e.vx[i]);
    in.ego_accel_mps2 = static_cast<fsmh::real_t>((e.vx[i] - e.vx[prev]) * rate_);
    in.ego_lat_pos_m = static_cast<fsmh::real_t>(e.y[i]);
    in.ego_lat_speed_mps = static_cast<fsmh::real_t>(e.vy[i]);
    // Slot 0: the vehicle reacted to; with traffic, every other vehicle after it in vehicle order.
    // Sensor model: a vehicle beyond the sensor's range is not reported. The default range
    // (500 m) exceeds every distance at which a metric can be non-zero in these scenarios,
    // so `ideal` still matches the reference.
    const auto perceive = [&](const Track& o, fsmh::Object& obj) {
        obj.valid = (std::fabs(o.x[i] - e.x[i]) <= config_.sensor_range_m) ? 1U : 0U;
        obj.rel_x_m = static_cast<fsmh::real_t>(o.x[i] - e.x[i]);
        obj.rel_y_m = static_cast<fsmh::real_t>(o.y[i] - e.y[i]);
        obj.speed_mps = static_cast<fsmh::real_t>(o.vx[i]);
        obj.lat_speed_mps = static_cast<fsmh::real_t>(o.vy[i]);
        obj.length_m = static_cast<fsmh::real_t>(o.length_m);
        obj.width_m = static_cast<fsmh::real_t>(o.width_m);
    };
    if (!traffic_) {
        perceive(w_.others[target], in.objects[0]);  // the vehicle reacted to, alone
    } else {
        for (std::size_t slot = 0; slot < w_.n_others; ++slot) {
            perceive(w_.others[(slot == 0U) ? target : ((slot <= target) ? slot - 1U : slot)], in.objects[slot]);
        }
    }
    in.left_lane_free = 1U;  // the lanes' occupancy comes from the object list (docs/models.md "Escape feasibility")
    in.right_lane_free = 1U;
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

void CaseRunner::apply(const fsmh::Command& cmd) {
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
    if (cmd.phase == fsmh::Phase::evasive && cmd.why.cfs_lc.value > fsmh::R(0.0)) {
        r.cfs_lc_steered = true;
    }
    if (cmd.phase == fsmh::Phase::evasive && !r.steered) {
        r.steered = true;
        r.switch_step = idx;
        const double gap = (std::fabs(o.x[i] - e.x[i]) - e.length_m / 2.0) - o.length_m / 2.0;
        const double du = e.vx[i] - o.vx[i];
        r.switch_ttc = (du > 0.0) ? gap / du : std::numeric_limits<double>::infinity();
    }

    // Lateral chatter (issue 13): sign changes of the commanded a_y within one manoeuvre.
    const double vy_now = e.vy[i];
    const bool lateral_rest = (std::fabs(vy_now) <= lat_stop_speed_mps_) || ((i > 0) && (vy_now * e.vy[i - 1] < 0.0));
    if ((cmd.phase != fsmh::Phase::evasive) || lateral_rest) {
        manoeuvre_ay_sign_ = 0;
        manoeuvre_ay_changes_ = 0;
    }
    if (cmd.phase == fsmh::Phase::evasive) {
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
    if (traffic_ && !r.crash) {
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
    if (trace_ != nullptr) {
        record(i, target_, true, cmd, overlap);
    }
    has_last_ = true;
    last_nominal_zero_ = (cmd.phase == fsmh::Phase::nominal) && (cmd.faults == 0U) && is_zero(cmd.ax_mps2) &&
                         is_zero(cmd.ay_mps2);
    last_decel_mps2_ = (cmd.phase == fsmh::Phase::braking) ? -static_cast<double>(cmd.ax_mps2) : 0.0;
    ++calls_;
    r.end_step = idx;
    if (!rules_->after_tick(i, target_, w_, cmd, r)) {
        done_ = true;
        return;
    }
    ++i_;
    run_to_next_call();
}

bool CaseRunner::inert() const {
    if (!has_last_ || done_ || config_.scenario != ScenarioKind::cut_in || target_ != 0 || !last_nominal_zero_) {
        return false;
    }
    const std::size_t i = i_;
    const Track& e = w_.ego;
    const Track& o = w_.others[0];
    // Laterally still: no commanded a_y, and at most the residue of a manoeuvre's rounding in
    // v_y (a few 1e-17 m/s after a completion): 1e-9 m/s moves the ego by less than 1e-7 m over
    // any case, far inside every margin below (1 cm), and no metric, gate or fault reads it then.
    constexpr double kStill_mps = 1e-9;
    if (std::fabs(e.vy[i]) > kStill_mps || !is_zero(w_.ego_ay[i])) {
        return false;
    }
    const double length = (e.length_m + o.length_m) / 2.0;
    const double ahead_gap = (e.x[i] - o.x[i]) - length;   // > 0: ego fully ahead
    const double behind_gap = (o.x[i] - e.x[i]) - length;  // > 0: ego fully behind
    const double v = e.vx[i];
    const double u = o.vx[i];
    // (a) Ahead and not slower: the gate's "ego ahead" early-out holds for ever,
    // so every metric is 0 and every model nominal.
    // Both gaps need a margin over the rounding of the positions: at equal speeds a gap of a
    // few ulps stays one only on the precomputed profile; the loop's own running sum of the
    // positions can close it and make the footprints overlap (a crash at gap 0 found by a
    // sensitivity study with b_lead_max = 3 m/s^2, where PFS is 0 even at gap 0).
    constexpr double kGapEps_m = 1e-6;
    if (ahead_gap > kGapEps_m && v >= u) {
        return true;
    }
    // (c) Beside each other for good: both laterally still (the car's lane change is over), the
    // lateral gap positive by 1 cm. The threat gate then stays closed (gate_lateral: a gap with no
    // lateral approach) whatever the longitudinal distance, so every metric is 0 and every fuzzy
    // model nominal; no footprint can overlap, and each sample's TTC is at least its lateral part,
    // min(g_y / 0.001, 4) = 4 (docs/reference-simulation.md "Outputs per case").
    const fsmh::Model fuzzy = config_.model;
    const bool fuzzy_model = (fuzzy == fsmh::Model::fsm || fuzzy == fsmh::Model::fsm_lc || fuzzy == fsmh::Model::fsm_h);
    // With the ego's v_y residue the gate's closing speed is that residue (< 1e-9 m/s), and the
    // gate stays closed only if the pass time gross/du is finite: equal speeds give an infinite
    // one and an open gate, so the residue is accepted only with |du| > 1 cm/s (the pass time is
    // then below 1e6 s, the lateral gap over the closing speed above 1e7 s). Nominal commands
    // keep both speeds constant.
    const bool ego_lat_zero = is_zero(e.vy[i]) || (std::fabs(e.vx[i] - o.vx[i]) > 0.01);
    if (fuzzy_model && ego_lat_zero && i > w_.n_preroll && is_zero(o.vy[i])) {
        const double lat_gap_m = (std::fabs(o.y[i] - e.y[i]) - e.width_m / 2.0) - o.width_m / 2.0;
        if (lat_gap_m > 0.01) {
            return true;
        }
    }
    // (b) Behind, not faster: the gap never shrinks, CFS/CFS-LC are 0 (du <= 0), and PFS/PFS-LC
    // stay 0 if the gap exceeds their safe distance now (both speeds stay constant while the
    // commands are nominal, so the safe distance does), with a margin of 2 cm that covers the
    // wire's quantisation of what the controller sees. Only the fuzzy models are covered.
    const fsmh::Model model = config_.model;
    if (!(behind_gap > kGapEps_m && v <= u) ||
        (model != fsmh::Model::fsm && model != fsmh::Model::fsm_lc && model != fsmh::Model::fsm_h)) {
        return false;
    }
    constexpr double kMargin_m = 0.02;
    const fsmh::Params& p = setup_.params;
    const double tau = static_cast<double>(p.tau_s);
    const double lead_stop_m = u * u / (2.0 * static_cast<double>(p.b_lead_max_mps2));
    if (model == fsmh::Model::fsm_lc) {
        const double s_lc = std::max(
            v * (tau + static_cast<double>(setup_.t_lc_comf_s)) - lead_stop_m + static_cast<double>(p.d_margin_m),
            0.5 * v);
        return behind_gap > s_lc + kMargin_m;
    }
    const double s_pfs = pfs_safe_distance_m(p, v, u);
    return behind_gap - static_cast<double>(p.pfs_gap_margin_m) > s_pfs + kMargin_m;
}

void CaseRunner::fast_forward() {
    fsmh::Command nominal{};
    nominal.phase = fsmh::Phase::nominal;
    while (!done_) {
        apply(nominal);
    }
}

void CaseRunner::accumulate_ttc(std::size_t k) {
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

bool CaseRunner::outcome_settled() const {
    if (!has_last_ || done_ || config_.scenario != ScenarioKind::cut_in || target_ != 0 || trace_ != nullptr) {
        return false;
    }
    const fsmh::Model model = config_.model;
    if (model != fsmh::Model::fsm && model != fsmh::Model::fsm_lc && model != fsmh::Model::fsm_h) {
        return false;
    }
    const double min_ttc = r_.min_ttc;
    if (std::isnan(min_ttc)) {
        return false;
    }
    const std::size_t i = i_;  // the next index to run: every sample before it is final and counted
    const Track& e = w_.ego;
    const Track& o = w_.others[0];
    const double length = (e.length_m + o.length_m) / 2.0;  // centre distance at which the bumpers touch
    // (A) Inert: every future command is nominal, the ego keeps its speed, and the remaining
    // samples' TTC is 10 (ego fully ahead) or 4 (behind and not faster; docs "Outputs per case").
    if (inert()) {
        const bool ahead = (e.x[i] - o.x[i]) - length > 0.0;
        const bool beside = (std::fabs(o.y[i] - e.y[i]) - e.width_m / 2.0) - o.width_m / 2.0 > 0.01;
        return min_ttc <= ((ahead && !beside) ? 10.0 : 4.0);
    }
    // (B) A braking model that has reacted: its commanded a_x is never positive (FSM: -decel with
    // decel >= 0; FSM-H: -PFS b_comf or 0), so the ego's speed never rises again and du <= du_now.
    // The ego must also be laterally still: a lateral manoeuvre under way could still end in an
    // input fault (lateral position or speed out of the range table), and faults are an output.
    if (model == fsmh::Model::fsm_lc || r_.react_step < 0 || !is_zero(e.vy[i]) || !is_zero(w_.ego_ay[i])) {
        return false;
    }
    const fsmh::Params& p = setup_.params;
    constexpr double kEps_m = 1e-6;  // far above the rounding of any position over a case
    const double v = e.vx[i];
    const double u = o.vx[i];
    const double du = v - u;
    const double gap = (o.x[i] - e.x[i]) - length;  // bumper gap, ego behind
    const double horizon_s = static_cast<double>(w_.n_samples - i) / rate_;
    // No future gap is smaller: the ego at most keeps today's closing speed to the end, or, in
    // the braking tail (braking_tail_bound), its braking holds the gap above a level of its own.
    const TailBound tail = braking_tail_bound();
    const double gap_min = std::max(gap - std::max(du, 0.0) * horizon_s - kEps_m, tail.gap_low_m);
    if (!(gap_min > kEps_m)) {
        return false;  // a crash stays possible
    }
    // TTC: the longitudinal part alone is at least min(gap_min / du_now, 4): exactly the cap 4
    // when du <= 0 or gap_min / du_now >= 4 (min(., 4) of a larger value), else a bound that gets
    // a relative margin for its rounding.
    const double ratio = (du > 0.0) ? gap_min / du : 4.0;
    const bool capped = !(ratio < 4.0);
    if ((capped ? !(min_ttc <= 4.0) : !(min_ttc <= ratio * (1.0 - 1e-12))) && !tail_ttc_holds(tail, min_ttc)) {
        return false;
    }
    // PFS: S grows with the ego speed and S - U >= d_margin, so PFS <= (S(v_now) - d'_min)/d_margin.
    const double tau = static_cast<double>(p.tau_s);
    const double s_now = pfs_safe_distance_m(p, v, u);
    const double d_min = gap_min - static_cast<double>(p.pfs_gap_margin_m);
    if (tail.valid) {
        if (!(tail.pfs_max <= r_.max_pfs)) {
            return false;  // the tail's own bound on every future PFS
        }
    } else if (r_.max_pfs < 1.0 && s_now >= d_min) {
        const double d_margin = static_cast<double>(p.d_margin_m);
        if (!(d_margin > 0.0) || !((s_now - d_min) / d_margin < r_.max_pfs * (1.0 - 1e-9))) {
            return false;
        }
    }
    // min_brake_ax: with no future PFS above max_pfs (and CFS 0, below), no future demand exceeds
    // max_pfs b_comf, computed as the controller computes it (eq. 3 with CFS = 0, eq. 7; rounding
    // is monotone), and the ramp and cap only lower it. The deceleration applied so far must
    // have reached it already (the ramp or the delay may have held it back).
    // In the braking tail the tail's own bound may be the lower one (its slack covers the rounding).
    const fsmh::real_t peak_demand_mps2 = static_cast<fsmh::real_t>(r_.max_pfs) * p.b_comf_mps2;
    const bool demand_reached =
        (static_cast<double>(peak_demand_mps2) <= -r_.min_brake_ax) ||
        (tail.valid && (tail.pfs_max * static_cast<double>(p.b_comf_mps2) * (1.0 + 1e-6) <= -r_.min_brake_ax));
    if (!demand_reached) {
        return false;
    }
    if (du > 0.0) {
        double closing_bound_m = 0.0;
        if (model == fsmh::Model::fsm) {
            // CFS: with a_e <= 0, S <= du tau + du^2/(2 b_comf); the crisp branch's du^2/|2a| with
            // du < tau |a| is below tau^2 |a|/2, |a| at most the deceleration cap or b_comf.
            const double a_max = std::max(static_cast<double>(p.decel_cap_mps2), static_cast<double>(p.b_comf_mps2));
            closing_bound_m = std::max(du * tau + du * du / (2.0 * static_cast<double>(p.b_comf_mps2)),
                                       tau * tau * a_max / 2.0);
            if (r_.max_cfs >= 1.0 && !(-r_.min_brake_ax >= static_cast<double>(p.decel_cap_mps2))) {
                return false;  // CFS may still demand up to the cap, more than applied so far
            }
            if (r_.max_cfs >= 1.0) {
                closing_bound_m = 0.0;  // CFS cannot exceed 1: its maximum is already final
            }
        } else {
            // FSM-H: CFS-LC > 0 (which alone could start steering) needs gap < du (tau + t_reach),
            // t_reach at most the time to cover the whole clearance from rest with a_y_comf.
            const double t_reach = static_cast<double>(
                fsmh::time_to_cover_s(p.lat_clearance_m, fsmh::R(0.0), p.a_y_comf_mps2, p.lat_jerk_mps3));
            closing_bound_m = du * (tau + t_reach);
        }
        if (!(gap_min > closing_bound_m + kEps_m)) {
            return false;
        }
    }
    return true;
}

CaseRunner::TailBound CaseRunner::braking_tail_bound() const {
    // The braking tail of FSM and FSM-H after a cut-in: the ego behind the car, faster, braking
    // on PFS (eq. 3 with CFS = 0, eq. 7), both laterally still. Notation: v the ego's speed, u
    // the car's (constant), b = b_comf, g the bumper gap, S(v) = v tau + v^2/(2b) - u^2/(2 b_lead)
    // + d_margin and W(v) = S(v) - U(v) = v^2 (1/(2b) - 1/(2 b_max)) + d_margin, so that on the
    // ramp PFS = X/W with X = S(v) - (g - m). The speed never rises (a_x <= 0 once reacted), so
    // X(k+1) <= X(k) + (v(k+1) - u) dt, and while v(k+1) > u braking lowers S by at least
    // d(k) dt (tau + u/b). Claim: X <= B at every future tick, for B >= X now with
    //   du dt + W(v) (need/b + e) <= B,  need = du / (tau + u/b) <= min(rise per tick, cap),
    // du = v - u now (an upper bound of every future du). Induction: if X(k) <= B - du dt, one
    // tick adds at most du dt; otherwise PFS(k) >= (B - du dt)/W(v) - e >= need/b, so the
    // ramped deceleration is at least min(rise, cap, b PFS) >= need and the tick's braking
    // takes back at least the du dt it closes. Once v <= u, X and W fall together by at least
    // the same amount and PFS = X/W <= 1 cannot rise. Hence PFS <= B/W(u) + e for every future
    // tick (W grows with v) and g >= m + S(u) - B (S grows with v; the gap grows once v <= u).
    // e = 1e-3 covers the controller's rounding of its inputs (float32 included); the metres
    // get 1 mm. Everything else stays with outcome_settled(): CFS, CFS-LC and TTC on the gap
    // bound, and the deceleration that the bound on PFS demands against min_brake_ax.
    TailBound t{};
    const std::size_t i = i_;
    const Track& e = w_.ego;
    const Track& o = w_.others[0];
    const fsmh::Params& p = setup_.params;
    const double v = e.vx[i];
    const double u = o.vx[i];
    const double du = v - u;
    if (!(du > 0.0) || !(r_.min_brake_ax < 0.0) || (o.vy[i] > 0.0)) {
        return t;  // not closing, or never braked (the delay may still be running)
    }
    // The threat gate stays open (ramp) while the footprints overlap laterally. The cut-in's
    // lateral speed is never positive (it moves into the ego's lane and stops there,
    // scenario_cut_in.cpp), so its y is monotone and |dy| over the remaining samples is at most
    // the larger of now and the last sample's (the ego stays at its y).
    const double dy_max_m = std::max(std::fabs(o.y[i] - e.y[i]), std::fabs(o.y[w_.n_samples - 1U] - e.y[i]));
    const double lat_gap_max_m = (dy_max_m - e.width_m / 2.0) - o.width_m / 2.0;
    if (!(lat_gap_max_m < -1e-3)) {
        return t;
    }
    const double b = static_cast<double>(p.b_comf_mps2);
    const double b_max = static_cast<double>(p.b_max_mps2);
    const double tau = static_cast<double>(p.tau_s);
    const double d_margin = static_cast<double>(p.d_margin_m);
    if (!(b > 0.0) || !(b_max >= b) || !(d_margin > 0.0) || !(tau >= 0.0)) {
        return t;
    }
    const double dt = 1.0 / rate_;
    auto safe_m = [&](double s) { return pfs_safe_distance_m(p, s, u); };
    auto band_m = [&](double s) { return s * s / (2.0 * b) - s * s / (2.0 * b_max) + d_margin; };
    const double need = du / (tau + u / b);
    // The JRC ramp (FSM; FSM-H optionally) raises the deceleration by at most `rise` per tick:
    // from the state's last deceleration (never negative) it reaches `need` within K ticks of
    // a demand at least `need`, and from the last commanded one within K0 ticks; until then each
    // tick may still add du dt to X. Without the ramp the demand applies at once (K = K0 = 0).
    const bool ramped = (config_.model == fsmh::Model::fsm) || (p.fsm_h_brake_rise_limited != 0U);
    const double rise = static_cast<double>(setup_.decel_rise_per_tick_mps2);
    constexpr double kPfsEps = 1e-3;
    constexpr double kDistEps_m = 1e-3;
    if (!(need * (1.0 + 1e-6) < static_cast<double>(p.decel_cap_mps2)) || !(need * (1.0 + 1e-6) < b) ||
        (ramped && !(rise > 0.0))) {
        return t;
    }
    const double ramp_ticks = ramped ? std::ceil(need * (1.0 + 1e-6) / rise) : 0.0;
    const double ramp_ticks_now =
        ramped ? std::ceil(std::max(need * (1.0 + 1e-6) - last_decel_mps2_, 0.0) / rise) : 0.0;
    // X above `threshold` means PFS >= need/b + the rounding slack, so a demand of at least need.
    const double threshold = band_m(v) * (need / b + kPfsEps);
    const double gap = (o.x[i] - e.x[i]) - (e.length_m + o.length_m) / 2.0;
    const double excess_now = safe_m(v) - (gap - static_cast<double>(p.pfs_gap_margin_m));
    const double bound = std::max(excess_now + ramp_ticks_now * du * dt + kDistEps_m,
                                  threshold + (ramp_ticks + 1.0) * du * dt) *
                             (1.0 + 1e-9) +
                         kDistEps_m;
    const double w_u = band_m(u);
    t.valid = true;
    t.excess_max_m = bound;
    t.pfs_max = bound / w_u + kPfsEps;
    t.gap_low_m = static_cast<double>(p.pfs_gap_margin_m) + safe_m(u) - bound - kDistEps_m;
    return t;
}

bool CaseRunner::tail_ttc_holds(const TailBound& tail, double min_ttc) const {
    // In the braking tail no future sample's TTC is below min_ttc (<= 4, the cap): a sample with
    // du <= 0 has TTC 4 (docs "Outputs per case"), and one with du > 0 has v in (u, v_now] and
    // h = g + (L_c - L_e)/2 >= m + S(v) - B + (L_c - L_e)/2 (braking_tail_bound), so
    // h - T du >= f(v) = m + S(v) - B + (L_c - L_e)/2 - T (v - u), convex in v, minimal at
    // v = b (T - tau) clamped to [u, v_now]. f > 1e-6 m there gives h/du > T by far more than rounding.
    if (!tail.valid || !(min_ttc <= 4.0)) {
        return false;
    }
    const std::size_t i = i_;
    const Track& e = w_.ego;
    const Track& o = w_.others[0];
    const fsmh::Params& p = setup_.params;
    const double v_now = e.vx[i];
    const double u = o.vx[i];
    const double b = static_cast<double>(p.b_comf_mps2);
    const double tau = static_cast<double>(p.tau_s);
    const double v_worst = std::max(u, std::min(v_now, b * (min_ttc - tau)));
    const double safe_worst_m = pfs_safe_distance_m(p, v_worst, u);
    const double f_min = static_cast<double>(p.pfs_gap_margin_m) + safe_worst_m - tail.excess_max_m +
                         (o.length_m - e.length_m) / 2.0 - min_ttc * (v_worst - u);
    return f_min > 1e-6;
}

std::size_t CaseRunner::skip_quiet_prefix() {
    const fsmh::Model model = config_.model;
    if (done_ || has_last_ || i_ != 0U || config_.scenario != ScenarioKind::cut_in || trace_ != nullptr ||
        (model != fsmh::Model::fsm && model != fsmh::Model::fsm_lc && model != fsmh::Model::fsm_h)) {
        return 0U;
    }
    const fsmh::Params& p = setup_.params;
    Track& e = w_.ego;
    const Track& o = w_.others[0];
    const double u_e = e.vx[0];
    const double u_c = o.vx[0];
    const double du = u_e - u_c;
    if (!(du > 0.0)) {
        return 0U;  // not closing: the general loop (and inert()) handle it
    }
    const double tau = static_cast<double>(p.tau_s);
    const double lead_stop_m = u_c * u_c / (2.0 * static_cast<double>(p.b_lead_max_mps2));
    // The largest safe distance a triggering metric can have at these speeds (gap form).
    double threshold_m = 0.0;
    if (model == fsmh::Model::fsm || model == fsmh::Model::fsm_h) {
        // PFS on d' = gap - margin: S = u_e tau + u_e^2/(2 b_comf) - u_c^2/(2 b_lead) + d_margin.
        threshold_m = pfs_safe_distance_m(p, u_e, u_c) + static_cast<double>(p.pfs_gap_margin_m);
    }
    if (model == fsmh::Model::fsm) {
        // CFS at a_e = 0: u1 = u_e > u_c, S = du tau + du^2/(2 b_comf).
        threshold_m = std::max(threshold_m, du * tau + du * du / (2.0 * static_cast<double>(p.b_comf_mps2)));
    } else {
        // CFS-LC positive branch of a laterally still ego: S = du (tau + t_reach(D_rem, 0, a_y_comf))
        // with D_rem at most the clearance; FSM-LC's PFS-LC: max(u_e (tau + T_LC) - u_c^2/(2 b_lead)
        // + d_margin, u_e/2) on the plain gap.
        const double t_reach = static_cast<double>(
            fsmh::time_to_cover_s(p.lat_clearance_m, fsmh::R(0.0), p.a_y_comf_mps2, p.lat_jerk_mps3));
        threshold_m = std::max(threshold_m, du * (tau + t_reach));
        if (model == fsmh::Model::fsm_lc) {
            const double s_lc = std::max(u_e * (tau + static_cast<double>(setup_.t_lc_comf_s)) - lead_stop_m +
                                             static_cast<double>(p.d_margin_m),
                                         0.5 * u_e);
            threshold_m = std::max(threshold_m, s_lc);
        }
    }
    if (!std::isfinite(threshold_m)) {
        return 0U;
    }
    // Conservative margin: metres of rounding are impossible, a centimetre is plenty.
    constexpr double kMargin_m = 0.01;
    const double length = (e.length_m + o.length_m) / 2.0;
    std::size_t k = 0U;
    // Index k is skipped only if its own gap clears the threshold; the gap shrinks by about du/rate
    // per index, so the loop stops at the first index that does not (checked exactly, per index).
    while (k + 1U < w_.n_loop) {
        w_.ensure(k + 2U);
        const double gap = (o.x[k] - e.x[k]) - length;
        // Quiet at k: too far for any triggering metric, or (ego still behind the cut-in car's
        // rear) the JRC threat gate is closed, so every metric is 0 whatever the distance.
        const bool quiet = (gap > threshold_m + kMargin_m) || ((gap > kMargin_m) && threat_gate_closed(k));
        if (!quiet) {
            break;
        }
        // The nominal step of the loop (profile speed followed: u_e; no lateral motion).
        e.vx[k + 1] = std::max(std::min(e.vx[k + 1], u_e + 1.0 / rate_), u_e - 1.0 / rate_);
        e.x[k + 1] = e.x[k] + e.vx[k + 1] / rate_;
        ++k;
    }
    if (k == 0U) {
        return 0U;
    }
    // TTC of the skipped samples: h/du decreases along the approach, so their longitudinal TTC is
    // at least that of the last one (capped at 4: exactly 4 for all of them when the last one's
    // h/du is not below 4), and the TTC is at least its longitudinal part (no NaN: du > 0).
    const double h_last = (o.x[k - 1] - e.x[k - 1]) - length;
    skipped_ttc_bound_ = h_last / du;
    skipped_ttc_capped_ = !(skipped_ttc_bound_ < 4.0);
    skipped_ = k;
    ttc_next_ = k;
    i_ = k;
    calls_ = static_cast<std::int32_t>(k);
    r_.first_control_step = 0;  // the first call would have been at index 0
    run_to_next_call();
    return k;
}

bool CaseRunner::threat_gate_closed(std::size_t k) const {
    // fsmh::threat_gate (docs/models.md "Threat gating") for the cut-in car at sample k of the
    // nominal prefix, from the world's values in double, with margins that cover the rounding
    // of the perception to real_t (float32 included): closed only when it is closed by far.
    const Track& e = w_.ego;
    const Track& o = w_.others[0];
    const fsmh::Params& p = setup_.params;
    if (!is_zero(e.vy[k])) {
        return false;  // the nominal prefix has a laterally still ego; anything else steps
    }
    const double dy = o.y[k] - e.y[k];
    const double lat_gap_m =
        (std::fabs(dy) - static_cast<double>(p.ego_width_m) / 2.0) - o.width_m / 2.0;
    if (!(lat_gap_m > 1e-3)) {
        return false;
    }
    // Laterally still ego: the closing speed is the car's lateral speed towards the ego.
    const double closing_mps = (dy < 0.0) ? o.vy[k] : -o.vy[k];
    if (closing_mps < 0.0 || is_zero(closing_mps)) {
        return true;  // not approaching laterally: gate_lateral (the sign survives rounding)
    }
    const double du = e.vx[k] - o.vx[k];
    if (!(du > 1e-3)) {
        return false;  // equal or opening speeds: the gate's pass time is infinite or negative
    }
    const double gross_m =
        (std::fabs(o.x[k] - e.x[k]) + static_cast<double>(p.ego_length_m) / 2.0) + o.length_m / 2.0;
    const double pass_s = gross_m / du + static_cast<double>(p.gate_time_margin_s);
    return lat_gap_m / closing_mps > pass_s * (1.0 + 1e-4) + 1e-3;
}

void CaseRunner::settle() {
    settled_ = true;
    done_ = true;
    r_.end_step = static_cast<std::int32_t>(w_.n_loop) - 1;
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
